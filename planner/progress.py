"""Progress on stderr for the runs that take more than about a second.

One mechanism for every command (it began as ``simulate``'s trial bar): a line on
stderr, never stdout, so that ``--format json`` output stays parseable and a pipe
reads only the answer.  ``--quiet`` turns it off.  On a terminal the line is
redrawn in place (``\\r``); when stderr is a file or a pipe (a CI log) each
phase is written once as a plain line and the counts only when a phase ends,
so that a log is not filled with redrawn bars.
"""

from __future__ import annotations

import sys
import time

WIDTH = 30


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

    def _write(self, text: str, end: str = "\n") -> None:
        print(text, end=end, file=self.stream, flush=True)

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
        if self.tty:
            self._write("\r" + line, end="")
            self._open = True
            if done >= total:
                self._end_line()
        elif (done == 0 and (self._last or ("",))[0] != label) or done >= total:
            self._write(line)
        self._last = state

    def close(self) -> None:
        """End a redrawn line (the run is over or failed)."""
        if self.enabled:
            self._end_line()

    def elapsed(self) -> float:
        return time.monotonic() - self._t0
