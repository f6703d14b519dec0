"""One output drawn on the second core: a forked child renders it while the parent does the rest.

``youbot-analyze`` spends most of its time in matplotlib, single-threaded; ``animation.gif``
alone is about as much work as every other output together (B9 in ``make bench`` prints each
part). The child is forked first thing, imports matplotlib (``prepare``) while the parent reads the
bag, then waits for its input: the extracted signals, pickled into a shared anonymous file so that
the parent never blocks on a slow reader. The child reports
each step (a frame) and, if it fails, its error over a pipe; the parent turns those into progress
and into the same one-line error a sequential run gives. Without ``os.fork`` (not POSIX) the job
runs in the parent when it is joined.
"""

from __future__ import annotations

import os
import pickle
import signal
import struct
import tempfile
from collections.abc import Callable
from typing import Any

from youbot_core.errors import YoubotError

Progress = Callable[[int], None]
_STEP, _ERROR = b".", b"!"
_SIZE = struct.Struct("<Q")


class BackgroundJob:
    """``job(payload, progress)`` in a forked child: :meth:`send` the payload, :meth:`join` the result."""

    def __init__(self, job: Callable[[Any, Progress], object], what: str,
                 prepare: Callable[[], object] | None = None) -> None:
        self.what = what
        self._job: Callable[[Any, Progress], object] | None = None
        self._payload: Any = None
        self._pid = 0
        if not hasattr(os, "fork"):
            self._job = job
            return
        self._file = tempfile.TemporaryFile()
        ready_r, self._ready = os.pipe()
        self._pipe, report = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: never returns into the caller's code
            os.close(self._ready)
            os.close(self._pipe)
            os._exit(_child(job, prepare, ready_r, self._file.fileno(), report))
        os.close(ready_r)
        os.close(report)
        self._pid = pid

    def send(self, payload: Any) -> None:
        """Give the child its input (it starts working at once)."""
        if not self._pid:
            self._payload = payload
            return
        data = pickle.dumps(payload, protocol=pickle.HIGHEST_PROTOCOL)
        self._file.write(data)
        self._file.flush()
        os.write(self._ready, _SIZE.pack(len(data)))
        os.close(self._ready)
        self._ready = -1

    def join(self, progress: Progress | None = None) -> None:
        """Wait for the child, passing its steps to ``progress``; YoubotError if the job failed."""
        if self._job is not None:
            job, self._job = self._job, None
            job(self._payload, progress or (lambda n=1: None))
            return
        if not self._pid:
            return
        received = bytearray()
        try:
            while chunk := os.read(self._pipe, 65536):
                steps = 0 if _ERROR in received else len(chunk.partition(_ERROR)[0])
                received += chunk
                if progress is not None and steps:
                    progress(steps)
        finally:
            status = self._reap()
        error = bytes(received).partition(_ERROR)[2]
        if error or os.waitstatus_to_exitcode(status) != 0:
            why = error.decode("utf-8", "replace") or f"the drawing process ended with status {status}"
            raise YoubotError(f"drawing {self.what} failed: {why}")

    def cancel(self) -> None:
        """Stop the child (the parent failed first, or was interrupted) and reap it."""
        if self._pid:
            try:
                os.kill(self._pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            self._reap()
        self._job = None

    def _reap(self) -> int:
        _, status = os.waitpid(self._pid, 0)
        self._pid = 0
        for fd in (self._pipe, self._ready):
            if fd >= 0:
                os.close(fd)
        self._pipe = self._ready = -1
        self._file.close()
        return status


def _child(job: Callable[[Any, Progress], object], prepare: Callable[[], object] | None, ready: int, payload_fd: int,
           report: int) -> int:
    """The child's whole life; returns its exit code."""
    try:
        if prepare is not None:
            prepare()
        size = os.read(ready, _SIZE.size)
        if len(size) < _SIZE.size:
            return 0  # cancelled before any input: nothing to do
        (n,) = _SIZE.unpack(size)
        data = bytearray()
        while len(data) < n:
            chunk = os.pread(payload_fd, n - len(data), len(data))
            if not chunk:
                raise EOFError(f"the input ended after {len(data)} of {n} bytes")
            data += chunk
        payload = pickle.loads(data)
        job(payload, lambda k=1: os.write(report, _STEP * k))
        return 0
    except BaseException as exc:  # noqa: BLE001 - everything goes back to the parent as one line
        text = str(exc) if isinstance(exc, YoubotError) else f"{type(exc).__name__}: {exc}"
        os.write(report, _ERROR + text.encode("utf-8", "replace"))
        return 1
