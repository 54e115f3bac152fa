"""Progress on stderr for the runs that take more than about a second.

One mechanism for every command (it began as ``simulate``'s trial bar): a line on
stderr, never stdout, so that ``--format json`` output stays parseable and a pipe
reads only the answer.  ``--quiet`` turns it off.  On a terminal the line is
redrawn in place (``\\r``), with the time left once a count has started; when
stderr is a file or a pipe (a CI log) each phase is written once as a plain line,
then the count at least every :data:`PIPE_EVERY` seconds while it moves and when the
phase ends, so that a log is neither filled with redrawn bars nor silent.
"""

from __future__ import annotations

import sys
import time

WIDTH = 30
PIPE_EVERY = 10.0  # s: the longest a piped progress log stays silent while a count moves


class Progress:
    """A phase counter: ``update(done)`` out of ``total`` (a bar), or ``phase(text)``
    for a step without a count.  Disabled (``enabled=False``) it writes nothing."""

    def __init__(self, enabled: bool = True, stream=None):
        self.enabled = enabled
        self.stream = sys.stderr if stream is None else stream
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._open = False  # a redrawn line is on screen
        self._last: tuple | None = None  # (label, done, total) last written
        self._t0 = time.monotonic()
        self._phase_t0 = self._t0  # when the current label's count began
        self._written = self._t0  # when a line was last written

    def _write(self, text: str, end: str = "\n") -> None:
        print(text, end=end, file=self.stream, flush=True)
        self._written = time.monotonic()

    def _end_line(self) -> None:
        if self._open:
            self._write("")
            self._open = False

    def phase(self, text: str) -> None:
        """A step of the run, e.g. ``searching the configuration graph``."""
        if not self.enabled:
            return
        self._end_line()
        self._write(text)

    def update(self, label: str, done: int, total: int, unit: str = "") -> None:
        """``label [####......] done/total unit``; on a non-terminal only at the ends."""
        if not self.enabled:
            return
        k = int(WIDTH * done / max(total, 1))
        line = f"{label} [{'#' * k}{'.' * (WIDTH - k)}] {done}/{total}" + (f" {unit}" if unit else "")
        state = (label, done, total)
        if state == self._last:
            return  # nothing new to say
        now = time.monotonic()
        new_phase = (self._last or ("",))[0] != label
        if new_phase or done == 0:
            self._phase_t0 = now
        if self.tty:
            # erase the line first (ANSI EL): a shorter redraw would leave the last one's tail
            self._write("\r\x1b[K" + line + self._left(done, total, now), end="")
            self._open = True
            if done >= total:
                self._end_line()
        elif (done == 0 and new_phase) or done >= total or now - self._written >= PIPE_EVERY:
            self._write(line)
        self._last = state

    def _left(self, done: int, total: int, now: float) -> str:
        """`` ~12 s left`` from the pace of the count so far (nothing before it moves)."""
        if done <= 0 or done >= total:
            return ""
        left = (now - self._phase_t0) / done * (total - done)
        return f" ~{left:.0f} s left" if left < 120 else f" ~{left / 60:.0f} min left"

    def close(self) -> None:
        """End a redrawn line (the run is over or failed)."""
        if self.enabled:
            self._end_line()

    def elapsed(self) -> float:
        return time.monotonic() - self._t0
