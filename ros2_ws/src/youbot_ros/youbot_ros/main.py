"""The entry point every node's ``main()`` uses: init, spin, clean shutdown, clear errors.

Exit codes: 0 after SIGINT/SIGTERM or a normal finish; 2 when the node refuses to
start because of a bad parameter (the message names it).
"""

from __future__ import annotations

import gc
import os
import re
import signal
import sys
from collections.abc import Callable, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.node import Node

from youbot_core.cli_args import ExitCode, raise_interrupt
from youbot_core.errors import YoubotError
from youbot_ros.dds import ensure_profile
from youbot_ros.diagnostics import NodeDiagnostics

#: The executors ``YOUBOT_EXECUTOR`` may name (see :func:`make_executor`).
EXECUTORS = ("events", "single", "multi", "per-node")


def executor_kind() -> str:
    """``YOUBOT_EXECUTOR`` (default ``events``), checked: one of :data:`EXECUTORS`."""
    kind = os.environ.get("YOUBOT_EXECUTOR", "events")
    if kind not in EXECUTORS:
        raise YoubotError(f"YOUBOT_EXECUTOR must be one of {', '.join(EXECUTORS)}, got {kind!r}")
    return kind


def make_executor(context: rclpy.context.Context | None = None):
    """The executor every node spins on: ``YOUBOT_EXECUTOR`` = ``events`` (default), ``single``
    (rclpy's SingleThreadedExecutor), ``multi`` (its MultiThreadedExecutor, a thread per core) or
    ``per-node`` (an events executor per node: in one process, youbot_bringup.inprocess spins each in
    a thread of its own; a process of one node has one anyway). B3 measures them in one process.

    rclpy's EventsExecutor cuts the per-message cost several-fold (see the README's benchmark
    table). Its ``spin()`` was seen busy-looping and ignoring SIGINT, so we never call it:
    callers loop on ``spin_once(timeout)`` and check ``rclpy.ok()``, which SIGINT clears.
    """
    kind = executor_kind()
    if kind == "single":
        return SingleThreadedExecutor(context=context)
    if kind == "multi":
        return MultiThreadedExecutor(context=context)
    from rclpy.experimental import EventsExecutor

    return EventsExecutor(context=context)


def flush(node: Node, timeout_s: float = 2.0) -> None:
    """Wait until reliable subscribers acknowledged everything ``node`` published (before exit)."""
    from rclpy.duration import Duration

    for pub in list(node.publishers):
        try:
            pub.wait_for_all_acked(Duration(seconds=timeout_s))
        except Exception:
            pass


def rcl_init_error(exc: BaseException) -> str:
    """rcl's refusal of a node's arguments, on one line without its C source locations, with a hint for
    the usual cause: a list mixing integers and floats, which rcl's YAML parser refuses.

    >>> print(rcl_init_error(RuntimeError(
    ...       "failed to initialize rcl: Couldn't parse params file: '--params-file a.yaml'. "
    ...       "Error: Sequence should be of same type. Value type 'integer' do not belong at line_num 50, at "
    ...       "/project/src/parse.c:350, at /project/src/rcl/arguments.c:415")))
    rcl cannot read the arguments: Couldn't parse params file: '--params-file a.yaml'. Error: Sequence should be of same
    type. Value type 'integer' do not belong at line_num 50 (a list mixing integers and floats, such as [1.0, 0]: write
    0.0; youbot-launch and youbot-replay convert such lists themselves)
    """
    text = re.sub(r", at /\S+:\d+", "", str(exc)).removeprefix("failed to initialize rcl: ")
    hint = (
        " (a list mixing integers and floats, such as [1.0, 0]: write 0.0; youbot-launch and youbot-replay convert "
        "such lists themselves)"
        if "Sequence should be of same type" in text
        else ""
    )
    return f"rcl cannot read the arguments: {text}{hint}"


def run_node(factory: Callable[[], Node], args: Sequence[str] | None = None) -> int:
    """Create the node with ``factory`` and spin it until shutdown or until it asks to stop.

    A node may set ``node.finished = True`` to end the spin (for example the plant when
    the task is done), and ``node.exit_code`` for the process' exit code (default 0). While the node is being made
    (imports, loading the compiled kernel: seconds
    on a loaded machine) SIGINT and SIGTERM abort at once. While it spins they only ask the spin
    loop to stop (it looks every 0.1 s): rclpy's own SIGINT handling raises KeyboardInterrupt
    wherever Python happens to be, and inside a callback (the servo kernel's, most of a tick) the
    executor swallowed it and the node spun on.
    """
    from rclpy.signals import SignalHandlerOptions

    stop_requested: list[int] = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, raise_interrupt)
    try:
        ensure_profile()  # Fast DDS: peers found and lost samples repaired in 0.1 s (youbot_ros.dds)
        rclpy.init(args=list(args) if args is not None else sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    except RuntimeError as exc:  # rclpy's RCLError: rcl could not take the arguments (a params file it cannot parse)
        print(
            f"[{getattr(factory, '__name__', 'node')}] refusing to start: {rcl_init_error(exc)}",
            file=sys.stderr,
            flush=True,
        )
        return ExitCode.BAD_INPUT
    node = None
    try:
        try:
            node = factory()
        except YoubotError as exc:
            print(f"[{getattr(factory, '__name__', 'node')}] refusing to start: {exc}", file=sys.stderr, flush=True)
            return ExitCode.BAD_INPUT
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, lambda number, _frame: stop_requested.append(number))
        executor = make_executor()
        executor.add_node(node)
        while rclpy.ok() and not stop_requested and not getattr(node, "finished", False):
            executor.spin_once(timeout_sec=0.1)
        if rclpy.ok() and isinstance(diagnostics := getattr(node, "diag", None), NodeDiagnostics):
            diagnostics.flush()  # the running counts not yet published
        if rclpy.ok() and not stop_requested:
            flush(node)
        return getattr(node, "exit_code", ExitCode.OK)  # a node that ends by refusing sets its code
    except (KeyboardInterrupt, ExternalShutdownException):
        return ExitCode.OK
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        # The interpreter's last garbage collections walk every object numba's import made: a
        # second or two of a Ctrl-C on a loaded machine, for nothing (the process is ending).
        gc.freeze()
