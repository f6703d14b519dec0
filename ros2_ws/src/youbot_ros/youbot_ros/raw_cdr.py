"""Raw CDR on the tick's path: publish pre-serialised bytes, read ``raw=True`` subscriptions with numpy.

The topics keep their standard types: what goes out is the exact CDR of the message a node would have
published, so the recorder, Foxglove and anyone's own nodes see nothing new. Only the Python work
changes: no message object is filled or serialised, none is deserialised or converted.

- :class:`CdrTemplate`: made once from an example message (the node's current builder makes it: e.g.
  ``convert.command_joint_state(Time(), ARM_JOINT_NAMES, velocities=np.zeros(5))``). It keeps the
  message's clean bytes (:mod:`youbot_ros.cdr_layout`) in a bytearray, with writable numpy views at
  the offsets of the stamp and of every numeric field, and checks once that its bytes equal
  ``serialize_message`` of the example (padding and serialize_message's trailing bytes aside).
- :class:`RawPublisher`: ``publish(stamp_ns, velocity=v)`` patches the views and publishes the bytes.
- :class:`RawReader`: the subscription hands its callback a :class:`Sample`. When the received bytes
  have the template's layout (:meth:`~youbot_ros.cdr_layout.CdrLayout.same_layout`: the same
  encapsulation, joint names, frame ids and sequence lengths; every message is checked, which is
  cheaper than tracking publishers and also catches a publisher that changes its names), its values
  are ``numpy.frombuffer`` views at the template's offsets. Otherwise (another joint order, extra
  joints, another frame id, big-endian CDR) the message is decoded the slow way
  (``deserialize_message``), its keyed fields are reordered to the template's names, and the reader
  counts it in :attr:`RawReader.slow`. No message is ever read at offsets that are not its own.
  (A check by publisher GID is not to be had: rclpy's MessageInfo carries none, and on the
  EventsExecutor a callback that asks for MessageInfo fails in rclpy 7.1.6.)

Fast-path arrays are read-only views into the received bytes: copy one to change it or keep it past the
message (a kept view keeps the bytes alive, nothing worse).

Paths name fields as in the message: ``position``, ``header.stamp.sec``, ``pose.pose`` (7 float64:
position x y z, orientation x y z w), ``twist.twist.linear`` (3), ``points[1].positions``. A field
keyed by names (a JointState's arrays by ``name``, a JointTrajectory's point arrays by
``joint_names``: :data:`KEYS`) reads in the template's name order whatever the publisher's order.

>>> from sensor_msgs.msg import JointState
>>> t = CdrTemplate(JointState(name=["a", "b"], position=[0.0, 0.0]))
>>> t.patch(1_500_000_007, position=[0.25, -1.0])
>>> s = t.decode(t.payload())
>>> s.fast, s.stamp_ns, s.values("position").tolist()
(True, 1500000007, [0.25, -1.0])
>>> s = t.decode(serialize_message(JointState(name=["b", "a", "c"], position=[2.0, 1.0, 9.0])))
>>> s.fast, s.values("position").tolist()
(False, [1.0, 2.0])
"""

from __future__ import annotations

import copy
import re
import struct
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus
from numpy.typing import ArrayLike, NDArray
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message, serialize_message

from youbot_core.errors import InputError
from youbot_core.stamps import ns_to_stamp, stamp_to_ns
from youbot_ros import qos, topics
from youbot_ros.cdr_layout import CdrLayout, LayoutError, Span, layout_of, pattern_of

#: Fields read by name, per message type: path pattern -> the path of the names they follow.
KEYS: dict[str, dict[str, str]] = {
    "sensor_msgs/msg/JointState": {"position": "name", "velocity": "name", "effort": "name"},
    "trajectory_msgs/msg/JointTrajectory": {
        f"points[].{f}": "joint_names" for f in ("positions", "velocities", "accelerations", "effort")
    },
}
_STAMP = struct.Struct("<iI")  # builtin_interfaces/Time: int32 sec, uint32 nanosec
_ELEMENT = re.compile(r"\[(\d+)\]")  # an element's index in a path


def field_at(msg: Any, path: str) -> Any:
    """The field of a message object at ``path`` ('pose.pose.position', 'points[1].positions')."""
    value = msg
    for part in path.split("."):
        name, _, index = part.partition("[")
        value = getattr(value, name)
        if index:
            value = value[int(index[:-1])]
    return value


def numbers_of(value: Any) -> NDArray[np.float64] | NDArray[Any]:
    """A field of a message object as a numpy array: a number, a numeric array or sequence, or a nested
    message's numeric fields in order (a Pose: x y z, then the quaternion x y z w)."""
    if hasattr(value, "get_fields_and_field_types"):
        return (
            np.concatenate([numbers_of(getattr(value, f)) for f in value.get_fields_and_field_types()])
            if value.get_fields_and_field_types()
            else np.zeros(0)
        )
    return np.atleast_1d(np.asarray(value))


class Sample:
    """One received message: its stamp and its fields as arrays, the same whichever way it was decoded."""

    __slots__ = ("fast", "_data", "_template", "_msg")

    def __init__(self, template: CdrTemplate, data: bytes | None, msg: Any = None) -> None:
        # The bytes are read only in the fast case, which has them; a deserialised sample keeps none.
        self._template, self._data, self._msg = template, b"" if data is None else data, msg
        self.fast = msg is None  #: True: read in place from the bytes; False: deserialised

    @property
    def template(self) -> CdrTemplate:
        """The template it was read against (its type, names and paths)."""
        return self._template

    @property
    def stamp_ns(self) -> int:
        """The message's stamp (header.stamp, Clock.clock), integer ns; LayoutError for a type without one."""
        offset = self._template.stamp_offset
        if self._template.stamp_path is None or offset is None:
            raise LayoutError(f"{self._template.msgtype} has no stamp")
        if self.fast:
            return stamp_to_ns(*_STAMP.unpack_from(self._data, offset))
        t = field_at(self._msg, self._template.stamp_path)
        return stamp_to_ns(t.sec, t.nanosec)

    def values(self, path: str) -> NDArray[Any]:
        """The field at ``path`` as an array (read-only in the fast case), keyed fields in the template's
        name order; InputError when a keyed field lacks one of the template's names or has not one value
        per name."""
        if self.fast:
            span = self._template.span(path)
            return np.frombuffer(self._data, dtype=span.dtype, count=span.count, offset=span.offset)
        return self._template.slow_values(self._msg, path)

    def stack(self, pattern: str) -> NDArray[Any]:
        """The field ``pattern`` (with ``[]``: ``points[].positions``) of every element, one row each: a
        reference's rows k and k+1 as a (2, 13) array. The message's own element count (the template's when
        read in place); InputError if the rows differ in length."""
        head, _, tail = pattern.partition("[]")
        n = self._template.counts.get(head, 0) if self.fast else len(field_at(self._msg, head))
        rows = [self.values(f"{head}[{i}]{tail}") for i in range(n)]
        if len({len(r) for r in rows}) > 1:
            raise InputError(f"{self._template.msgtype} {pattern}: rows of {sorted({len(r) for r in rows})} values")
        return np.stack(rows) if rows else np.zeros((0, 0))

    def message(self) -> Any:
        """The message object (deserialised on demand in the fast case): for what the arrays do not carry."""
        if self._msg is None:
            self._msg = deserialize_message(self._data, self._template.msg_class)
        return self._msg


class CdrTemplate:
    """An example message's CDR bytes, patched in place through numpy views, and the reader of its layout.

    ``example``: the message as the node publishes it (names, frames, sequence lengths, covariances: what
    never changes). Raises LayoutError if the layout computed from the definition disagrees with
    ``serialize_message`` (it cannot on the types of this graph: a test checks each).
    """

    def __init__(self, example: Any, keys: Mapping[str, str] | None = None) -> None:
        self.msg_class = type(example)
        self.example = copy.deepcopy(example)
        self.layout: CdrLayout = layout_of(example)
        self.msgtype = self.layout.msgtype
        self.keys: dict[str, str] = dict(KEYS.get(self.msgtype, {}) if keys is None else keys)
        check_against_rmw(self.layout, example)
        self.buffer = bytearray(self.layout.data)
        self.stamp_offset = self.layout.stamp
        self.stamp_path = next(
            (p[:-4] for p, s in self.layout.values.items() if p.endswith(".sec") and s.offset == self.stamp_offset),
            None,
        )
        self._views: dict[str, NDArray[Any]] = {}
        self._names = {k: list(field_at(example, k)) for k in set(self.keys.values())}
        self._dtypes = {pattern_of(p): s.dtype for p, s in self.layout.values.items()}  # any element's fields
        #: element counts of the example's sequences of messages, by path ('points': 2)
        self.counts: dict[str, int] = {}
        for p in self.layout.values:
            for m in _ELEMENT.finditer(p):
                self.counts[p[: m.start()]] = max(self.counts.get(p[: m.start()], 0), int(m.group(1)) + 1)

    # --- writing ------------------------------------------------------------------------------------
    def span(self, path: str) -> Span:
        try:
            return self.layout.values[path]
        except KeyError:
            raise LayoutError(
                f"{self.msgtype} template has no numeric field {path!r}; it has {', '.join(self.layout.values)}"
            ) from None

    def view(self, path: str) -> NDArray[Any]:
        """A writable numpy view of the field at ``path`` in :attr:`buffer` (e.g. ``view('velocity')[:] = v``)."""
        v = self._views.get(path)
        if v is None:
            span = self.span(path)
            v = self._views[path] = np.frombuffer(self.buffer, dtype=span.dtype, count=span.count, offset=span.offset)
        return v

    def set_stamp_ns(self, ns: int) -> None:
        """Write the stamp (integer ns; sec may be negative, nanosec in [0, 1e9))."""
        if self.stamp_offset is None:
            raise LayoutError(f"{self.msgtype} has no stamp")
        _STAMP.pack_into(self.buffer, self.stamp_offset, *ns_to_stamp(ns))

    def patch(self, stamp_ns: int | None = None, /, **values: ArrayLike) -> None:
        """Write the stamp (ns) and fields by name (``position=q``); a dotted path goes through :meth:`view`."""
        if stamp_ns is not None:
            self.set_stamp_ns(stamp_ns)
        for path, v in values.items():
            self.view(path)[:] = v

    def payload(self) -> bytes:
        """The message's CDR bytes as they stand (a copy: rclpy publishes ``bytes`` only)."""
        return bytes(self.buffer)

    # --- reading ------------------------------------------------------------------------------------
    def decode(self, data: bytes) -> Sample:
        """A received message: in place when it has the template's layout, else deserialised; InputError
        for bytes that are no CDR of the template's type (cut short, say)."""
        if self.layout.same_layout(data):
            return Sample(self, data)
        try:
            return Sample(self, None, deserialize_message(data, self.msg_class))
        except Exception as exc:
            raise InputError(f"{len(data)} bytes are no {self.msgtype} ({type(exc).__name__})") from None

    def slow_values(self, msg: Any, path: str) -> NDArray[Any]:
        """The field at ``path`` of a message object, keyed fields reordered to the template's names."""
        dtype = self._dtypes.get(pattern_of(path))
        if dtype is None:
            self.span(path)  # the fast case's error
        values = numbers_of(field_at(msg, path)).astype(dtype, copy=False)
        key = self.keys.get(pattern_of(path))
        if key is None:
            return values
        ours, theirs = self._names[key], list(field_at(msg, key))
        if len(values) != len(theirs):
            raise InputError(f"{self.msgtype} {path}: {len(values)} values for {len(theirs)} names")
        if theirs == ours:
            return values
        index = {n: i for i, n in enumerate(theirs)}
        missing = [n for n in ours if n not in index]
        if missing:
            raise InputError(f"{self.msgtype} {path}: missing {missing} (it names {theirs})")
        return values[[index[n] for n in ours]]


def check_against_rmw(layout: CdrLayout, example: Any) -> None:
    """LayoutError unless ``layout``'s bytes equal ``serialize_message(example)`` on every byte that is not
    padding (serialize_message leaves padding and a few trailing bytes uninitialised)."""
    ref = serialize_message(example)
    mask = layout.meaningful
    ours = np.frombuffer(layout.data, dtype=np.uint8)
    if len(ref) < len(ours) or not np.array_equal(np.frombuffer(ref, np.uint8, len(ours))[mask], ours[mask]):
        raise LayoutError(f"{layout.msgtype}: the computed CDR layout differs from serialize_message's")


def _topic(topic: topics.Topic | str, template: CdrTemplate) -> topics.Topic:
    spec = topic if isinstance(topic, topics.Topic) else topics.spec(topic)
    if template.msgtype not in (spec.type_on(True), spec.type_on(False)):  # a plain Twist /cmd_vel too
        raise LayoutError(f"{spec.path} carries {spec.msgtype}, the template is a {template.msgtype}")
    return spec


class RawPublisher:
    """A publisher of one declared topic that sends its template's bytes.

    ``template``: a :class:`CdrTemplate` or an example message; ``qos_profile``: default the topic's kind
    (:func:`youbot_ros.qos.profile`); pass the node's own where its endpoint differs (the LINK kind).
    """

    def __init__(
        self,
        node: Node,
        topic: topics.Topic | str,
        template: CdrTemplate | Any,
        qos_profile: QoSProfile | None = None,
    ) -> None:
        self.template = template if isinstance(template, CdrTemplate) else CdrTemplate(template)
        self.topic = _topic(topic, self.template)
        self.publisher = node.create_publisher(
            self.template.msg_class,
            self.topic.name,
            qos_profile if qos_profile is not None else qos.profile(self.topic.qos),
        )

    @property
    def topic_name(self) -> str:
        """The resolved topic name, as rclpy's Publisher has it."""
        return self.publisher.topic_name

    def get_subscription_count(self) -> int:
        return self.publisher.get_subscription_count()

    def __getitem__(self, path: str) -> NDArray[Any]:
        return self.template.view(path)

    def publish(self, stamp_ns: int | None = None, /, **values: ArrayLike) -> None:
        """Patch the stamp (ns) and fields (``velocity=v``, as :meth:`CdrTemplate.patch`), then publish."""
        if stamp_ns is not None or values:
            self.template.patch(stamp_ns, **values)
        self.publisher.publish(bytes(self.template.buffer))


class RawReader:
    """A ``raw=True`` subscription of one declared topic; ``callback`` gets a :class:`Sample`.

    :attr:`fast` and :attr:`slow` count the messages read in place and those decoded the slow way (a
    publisher whose layout differs from the template); the first slow one is logged once. Bytes that do not
    decode at all are dropped, counted in :attr:`bad` and logged (the first); the callback never sees them.

    ``diagnostics``: the node's :class:`youbot_ros.diagnostics.NodeDiagnostics`; the slow count then shows
    on /diagnostics too, as the OK status ``slow_path <topic>`` with its ``count`` (an OK status: another
    layout is read correctly, only slower), and a drop as the WARN status ``bad_message <topic>``.
    """

    def __init__(
        self,
        node: Node,
        topic: topics.Topic | str,
        template: CdrTemplate | Any,
        callback: Callable[[Sample], None],
        qos_profile: QoSProfile | None = None,
        diagnostics: Any = None,
    ) -> None:
        self.template = template if isinstance(template, CdrTemplate) else CdrTemplate(template)
        self.topic = _topic(topic, self.template)
        self.callback = callback
        self.fast = 0
        self.slow = 0
        self.bad = 0
        self.diagnostics = diagnostics
        self._logger = node.get_logger()
        self.subscription = node.create_subscription(
            self.template.msg_class,
            self.topic.name,
            self._on_bytes,
            qos_profile if qos_profile is not None else qos.profile(self.topic.qos),
            raw=True,
        )

    def _on_bytes(self, data: bytes) -> None:
        try:
            sample = self.template.decode(data)
        except InputError as exc:
            self.bad += 1
            if self.diagnostics is not None:
                self.diagnostics.reject(
                    self.diagnostics.now,
                    f"{self.topic.path}: dropped a message: {exc}",
                    kind=f"bad_message {self.topic.path}",
                )
            elif self.bad == 1:
                self._logger.warning(f"{self.topic.path}: dropped a message: {exc}")
            return
        if sample.fast:
            self.fast += 1
        else:
            self.slow += 1
            if self.slow == 1:
                self._logger.info(
                    f"{self.topic.path}: a publisher's names, frames or lengths differ from this "
                    "node's; its messages are deserialised (slower, still read by name)"
                )
            if self.diagnostics is not None:
                self.diagnostics.set(
                    self.diagnostics.now,
                    f"slow_path {self.topic.path}",
                    DiagnosticStatus.OK,
                    "messages of another layout (names, frames, lengths) read the slow way",
                    tally={"count": self.slow},
                )
        self.callback(sample)
