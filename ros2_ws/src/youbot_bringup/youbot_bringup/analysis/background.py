"""One output drawn on the second core: a forked child renders it while the parent draws the rest.

``youbot-analyze`` spends most of its time in matplotlib, single-threaded; ``animation.gif`` alone
is about as much work as every other output together (B9 in ``make bench``). The child is forked
after the signals are extracted and matplotlib is imported, so it starts with everything in
memory and costs no start-up. It reports each step (a frame) and, if it fails, its error over a
pipe; the parent turns those into progress and into the same one-line error a sequential run
gives. Without ``os.fork`` (not POSIX) the job runs in the parent when it is joined.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Callable

from youbot_core.errors import YoubotError

Progress = Callable[[int], None]
_STEP, _ERROR = b".", b"!"


class BackgroundJob:
    """``job(progress)`` in a forked child; :meth:`join` waits for it and raises what it raised."""

    def __init__(self, job: Callable[[Progress], object], what: str) -> None:
        self.what = what
        self._job: Callable[[Progress], object] | None = None
        self._pid = 0
        if not hasattr(os, "fork"):
            self._job = job
            return
        read_end, write_end = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: never returns into the caller's code
            os.close(read_end)
            code = 0
            try:
                job(lambda n=1: os.write(write_end, _STEP * n))
            except BaseException as exc:  # noqa: BLE001 - everything goes back to the parent as one line
                text = str(exc) if isinstance(exc, YoubotError) else f"{type(exc).__name__}: {exc}"
                os.write(write_end, _ERROR + text.encode("utf-8", "replace"))
                code = 1
            finally:
                os._exit(code)
        os.close(write_end)
        self._pid, self._pipe = pid, read_end

    def join(self, progress: Progress | None = None) -> None:
        """Wait for the child, passing its steps to ``progress``; YoubotError if the job failed."""
        if self._job is not None:
            job, self._job = self._job, None
            job(progress or (lambda n=1: None))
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
            os.close(self._pipe)
            _, status = os.waitpid(self._pid, 0)
            self._pid = 0
        error = bytes(received).partition(_ERROR)[2]
        if error or os.waitstatus_to_exitcode(status) != 0:
            why = error.decode("utf-8", "replace") or f"the drawing process ended with status {status}"
            raise YoubotError(f"drawing {self.what} failed: {why}")

    def cancel(self) -> None:
        """Stop the child (the parent failed first) and reap it."""
        if self._pid:
            try:
                os.kill(self._pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            os.waitpid(self._pid, 0)
            os.close(self._pipe)
            self._pid = 0
        self._job = None
