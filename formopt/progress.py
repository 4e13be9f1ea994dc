"""Progress feedback on stderr, through tqdm: rate and ETA for counted work, one updating line on
a terminal, plain lines (no ``\\r``) when stderr is not a terminal, nothing when quiet.

Two kinds of work report progress:

- counted work (a sweep's cases, Monte Carlo draws, deputies): :func:`bar` / :class:`CountBar`,
  ``update(ok=True)`` per finished item. On a terminal a tqdm bar ``cases: 5/12 [00:02<00:03,
  2.3cases/s, 1 failed]`` updated in place; elsewhere (a log file, a pipe, CI) plain lines
  ``sweep x: 5/12 cases, 1 failed [00:02<00:03, 2.31 cases/s]``, at most one every
  ``plain_interval`` seconds (default :data:`PLAIN_INTERVAL_S`) and, when the work lasted that
  long, a last one at its end: a long job's log shows the counts, the rate and the ETA, a short
  one prints nothing (an error stays the one line on stderr).
- steps of one long command (propagate, correct, solve): :class:`Progress`, ``say(msg)`` per
  step. On a terminal one tqdm status line (elapsed time and the message; a message ending in
  ``(k/N)`` also sets the count, so rate and ETA appear); elsewhere a plain line only when the
  work has run ``plain_interval`` seconds since the last line (short commands print nothing, so
  an error stays the one line on stderr).

Quiet: ``Progress(quiet=True)`` / ``bar(..., quiet=True)`` or, for the whole process,
:func:`set_quiet` (the CLI's ``-q/--quiet``).
"""
from __future__ import annotations

import io
import os
import re
import sys
import time
from typing import Optional

from tqdm import tqdm

PLAIN_INTERVAL_S = 30.0     # non-terminal output: at most one line per this many seconds (read at each display's start)
TERMINAL_INTERVAL_S = 0.2   # terminal: redraw at most this often
_COUNT = re.compile(r"\((\d+)/(\d+)\)\s*$")
_QUIET = False


def set_quiet(quiet: bool = True) -> None:
    """Silence (True) or allow (False) every progress display of this process."""
    global _QUIET
    _QUIET = bool(quiet)


def is_quiet() -> bool:
    """True when :func:`set_quiet` silenced progress for the whole process."""
    return _QUIET


def is_terminal(stream) -> bool:
    """True when ``stream`` is an interactive terminal."""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):   # no isatty, or a closed stream
        return False


def _width_options(stream) -> dict:
    """tqdm size options: follow the terminal's size, or 80 x 24 where the terminal reports none
    (a pseudo-terminal of size 0 x 0, where tqdm would hide the bar)."""
    try:
        size = os.get_terminal_size(stream.fileno())
        if size.columns > 0 and size.lines > 0:
            return {"dynamic_ncols": True}
    except (AttributeError, ValueError, OSError, io.UnsupportedOperation):
        pass
    return {"ncols": 80, "nrows": 24}


def _write_line(stream, text: str) -> None:
    try:
        stream.write(text + "\n")
        stream.flush()
    except (OSError, ValueError):   # a closed or broken stderr never stops the work
        pass


class CountBar:
    """Counted work: ``total`` items (``initial`` of them already done, e.g. a resumed sweep),
    ``update(ok)`` per finished item, ``close()`` at the end (also a context manager).

    Shown on stderr (or ``stream``): a tqdm bar on a terminal, plain lines otherwise; nothing when
    ``quiet`` or :func:`set_quiet`. ``failed`` counts the items that did not end ok."""

    def __init__(self, total: int, desc: str = "", unit: str = "it", initial: int = 0, quiet: bool = False,
                 stream=None, plain_interval: Optional[float] = None):
        self.stream = stream if stream is not None else sys.stderr
        self.total, self.initial, self.n = int(total), int(initial), int(initial)
        self.desc, self.unit = desc, unit
        self.failed = 0
        self.enabled = not (quiet or _QUIET)
        self.terminal = self.enabled and is_terminal(self.stream)
        self.plain_interval = float(PLAIN_INTERVAL_S if plain_interval is None else plain_interval)
        self.t0 = time.perf_counter()
        self._last_plain = self.t0
        self._plain_lines = 0
        self._written_n = None      # the count of the last plain line
        self._closed = False
        self._tq = None
        if self.terminal:
            self._tq = tqdm(total=self.total, initial=self.initial, desc=desc, unit=unit, file=self.stream,
                            mininterval=TERMINAL_INTERVAL_S, leave=True, postfix="0 failed", **_width_options(self.stream))

    def update(self, ok: bool = True, n: int = 1) -> None:
        """``n`` more items finished (``ok`` False: they failed)."""
        self.n += n
        if not ok:
            self.failed += n
        if self._tq is not None:
            self._tq.set_postfix_str(f"{self.failed} failed", refresh=False)
            self._tq.update(n)
        elif self.enabled:
            now = time.perf_counter()
            if now - self._last_plain >= self.plain_interval and self.n < self.total:
                self._last_plain = now
                self._plain_lines += 1
                self._written_n = self.n
                _write_line(self.stream, self.line())

    def line(self) -> str:
        """The current state as one plain line: counts, failures, elapsed<remaining, rate."""
        elapsed = time.perf_counter() - self.t0
        done = self.n - self.initial
        rate = done / elapsed if elapsed > 0 and done > 0 else None
        left = tqdm.format_interval((self.total - self.n) / rate) if rate else "?"
        speed = (f"{rate:.2f} {self.unit}/s" if rate >= 1 else f"{1 / rate:.2f} s/{self.unit}") if rate else f"? {self.unit}/s"
        head = f"{self.desc}: " if self.desc else ""
        return (f"{head}{self.n}/{self.total} {self.unit}, {self.failed} failed "
                f"[{tqdm.format_interval(elapsed)}<{left}, {speed}]")

    def close(self) -> None:
        """End the display: the bar stays on a terminal; elsewhere a last plain line if the work
        lasted ``plain_interval`` seconds (or lines were written already)."""
        if self._closed:
            return
        self._closed = True
        if self._tq is not None:
            self._tq.close()
        elif (self.enabled and self._written_n != self.n
              and (self._plain_lines or time.perf_counter() - self.t0 >= self.plain_interval)):
            _write_line(self.stream, self.line())

    def __enter__(self) -> "CountBar":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def bar(total: int, desc: str = "", unit: str = "it", initial: int = 0, quiet: bool = False, stream=None,
        plain_interval: Optional[float] = None) -> CountBar:
    """A :class:`CountBar` (rate and ETA for ``total`` items)."""
    return CountBar(total, desc, unit, initial, quiet, stream, plain_interval)


class Progress:
    """Steps of one long command: ``say(msg)`` (or call it) per step, ``done()`` at the end.

    On a terminal (stderr, or ``stream``) one tqdm status line: elapsed time and the message; a
    message ending in ``(k/N)`` (e.g. "propagating d1 in truth (1/3)") sets the count to k - 1 of
    N done, so rate and ETA appear. Elsewhere a plain ``[elapsed] msg`` line, only when
    ``plain_interval`` seconds passed since the start or the last line. Nothing when quiet."""

    def __init__(self, quiet: bool = False, stream=None, plain_interval: Optional[float] = None):
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = not (quiet or _QUIET)
        self.terminal = self.enabled and is_terminal(self.stream)
        self.plain_interval = float(PLAIN_INTERVAL_S if plain_interval is None else plain_interval)
        self.t0 = time.perf_counter()
        self._last_plain = self.t0
        self._tq = None

    def say(self, msg: str) -> None:
        """Report the step ``msg`` (whitespace collapsed; a trailing ``(k/N)`` sets the count): the
        terminal status line, else a plain line if ``plain_interval`` s have passed; nothing when quiet."""
        if not self.enabled:
            return
        msg = " ".join(str(msg).split())
        m = _COUNT.search(msg)
        if self.terminal:
            if self._tq is None:
                self._tq = tqdm(total=None, desc=msg[:100], file=self.stream, mininterval=TERMINAL_INTERVAL_S,
                                leave=False, bar_format="{desc} [{elapsed}]", **_width_options(self.stream))
            if m and int(m.group(2)) > 0:
                k, total = int(m.group(1)), int(m.group(2))
                if self._tq.total != total:
                    self._tq.reset(total=total)
                    self._tq.bar_format = "{desc} [{elapsed}<{remaining}, {rate_fmt}]"
                    self._tq.unit = " step"
                self._tq.n = max(0, min(k - 1, total))
            self._tq.set_description_str(msg[:100], refresh=False)
            self._tq.refresh()
            return
        now = time.perf_counter()
        if now - self._last_plain >= self.plain_interval:
            self._last_plain = now
            _write_line(self.stream, f"[{now - self.t0:7.1f} s] {msg}"[:200])

    __call__ = say

    def done(self) -> None:
        """Close the terminal status line (it leaves nothing behind); safe to call twice."""
        if self._tq is not None:
            self._tq.close()
            self._tq = None


__all__ = ["Progress", "CountBar", "bar", "set_quiet", "is_quiet", "is_terminal", "PLAIN_INTERVAL_S"]
