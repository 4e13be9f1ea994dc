"""Progress feedback: one updating line on a terminal (stderr), silent otherwise or with -q."""
from __future__ import annotations

import sys
import time


class Progress:
    """``Progress(enabled)``; call ``say(msg)`` for each step, ``done()`` at the end.

    Shown only when stderr is a terminal and not quiet; each message replaces the previous one
    (``\\r``), prefixed with the elapsed time, so long solves and propagations show they live.
    """

    def __init__(self, quiet: bool = False, stream=None):
        self.stream = stream or sys.stderr
        self.enabled = (not quiet) and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.t0 = time.perf_counter()
        self._width = 0

    def say(self, msg: str) -> None:
        if not self.enabled:
            return
        text = f"[{time.perf_counter() - self.t0:6.1f} s] {msg}"[:120]
        self.stream.write("\r" + text.ljust(self._width))
        self.stream.flush()
        self._width = len(text)

    __call__ = say

    def done(self) -> None:
        if self.enabled and self._width:
            self.stream.write("\r" + " " * self._width + "\r")
            self.stream.flush()
            self._width = 0
