"""Progress on stderr for the runs that take more than about a second.

One mechanism for every command (it began as ``simulate``'s trial bar): a line on
stderr, never stdout, so that ``--format json`` output stays parseable and a pipe
reads only the answer.  ``--quiet`` turns it off.  On a terminal the line is
redrawn in place (``\\r``), with the time left once a count has started; when
stderr is a file or a pipe (a CI log) each phase is written once as a plain line,
then the count at least every :data:`PIPE_EVERY` seconds while it moves and when the
phase ends, so that a log is neither filled with redrawn bars nor silent.  A phase
whose count does not move for that long (one long item, or a phase with no count) is
repeated by a heartbeat thread with the time spent so far, so that a piped log is
never silent for :data:`PIPE_EVERY` seconds while the run is alive.
"""

from __future__ import annotations

import logging
import sys
import threading
import time
import weakref

WIDTH = 30
PIPE_EVERY = 10.0  # s: the longest a piped progress log stays silent while a count moves
LOG = logging.getLogger(__name__)
BEAT_POLL = 0.5  # s: how often the heartbeat looks; it writes 1 s early to stay under PIPE_EVERY
# Bars nest (a plan's phases, its verification's trial count inside): only the innermost open
# bar beats, and the silence it measures is since any bar last wrote.
_OPEN: list[weakref.ref] = []
_LAST_WRITE = [time.monotonic()]


class Progress:
    """A phase counter: ``update(done)`` out of ``total`` (a bar), or ``phase(text)``
    for a step without a count.  Disabled (``enabled=False``) it writes nothing."""

    def __init__(self, enabled: bool = True, stream=None, heartbeat: bool | None = None):
        """``heartbeat``: repeat a stalled line on a pipe (default: when writing to the
        process's own stderr, not to a stream a caller passes, which it reads itself)."""
        self.enabled = enabled
        self.stream = sys.stderr if stream is None else stream
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._open = False  # a redrawn line is on screen
        self._last: tuple | None = None  # (label, done, total) last written
        self._t0 = time.monotonic()
        self._phase_t0 = self._t0  # when the current label's count began
        self._written = self._t0  # when a line was last written
        self._timed: tuple[str, float] | None = None  # (phase, start) for -v's durations
        self._unit = ""  # of the last count, for tick()
        self._said: str | None = None  # the newest line (written or not), for the heartbeat
        self._lock = threading.RLock()  # the heartbeat thread writes too
        self._stop = threading.Event()
        if enabled and not self.tty and (stream is None if heartbeat is None else heartbeat):
            _OPEN.append(weakref.ref(self))
            threading.Thread(target=_heartbeat, args=(weakref.ref(self), self._stop),
                             name="chamferless-progress", daemon=True).start()

    def _beat(self) -> None:
        """The heartbeat: the newest line again, once it is nearly :data:`PIPE_EVERY` old."""
        live = [r for r in _OPEN if r() is not None]
        if not live or live[-1]() is not self:
            return  # an inner bar speaks for the run
        with self._lock:
            now = time.monotonic()
            if self._said is not None and now - _LAST_WRITE[0] >= PIPE_EVERY - 1.0:
                self._write(self._stalled(self._said, now))

    def _time_phase(self, label: str | None) -> None:
        """``-v``: log how long the phase that ends now took (a new label ends it)."""
        now = time.monotonic()
        if self._timed is not None and self._timed[0] != label:
            LOG.info("%s: %.1f s", self._timed[0], now - self._timed[1])
        if label is not None and (self._timed is None or self._timed[0] != label):
            self._timed = (label, now)
        elif label is None:
            self._timed = None

    def _write(self, text: str, end: str = "\n") -> None:
        with self._lock:
            print(text, end=end, file=self.stream, flush=True)
            self._written = _LAST_WRITE[0] = time.monotonic()

    def _end_line(self) -> None:
        if self._open:
            self._write("")
            self._open = False

    def phase(self, text: str) -> None:
        """A step of the run, e.g. ``searching the configuration graph``."""
        self._time_phase(text)
        if not self.enabled:
            return
        with self._lock:
            self._end_line()
            self._phase_t0 = time.monotonic()
            self._said = text
            self._write(text)

    def update(self, label: str, done: int, total: int, unit: str = "") -> None:
        """``label [####......] done/total unit``; on a non-terminal only at the ends."""
        self._time_phase(label)
        if not self.enabled:
            return
        with self._lock:
            self._count(label, done, total, unit)

    def _count(self, label: str, done: int, total: int, unit: str) -> None:
        line = _bar(label, done, total, unit)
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
        self._unit = unit
        self._said = line

    def tick(self) -> None:
        """The run is alive but its count has not moved (a long item): on a terminal
        redraw the time left; on a pipe repeat the count once :data:`PIPE_EVERY` has
        passed since the last line, with the time spent so far."""
        if not self.enabled or self._last is None:
            return
        label, done, total = self._last
        now = time.monotonic()
        line = _bar(label, done, total, self._unit)
        if self.tty:
            self._write("\r\x1b[K" + line + self._left(done, total, now), end="")
            self._open = True
        elif now - self._written >= PIPE_EVERY:
            self._write(self._stalled(line, now))

    def _stalled(self, line: str, now: float) -> str:
        """A line repeated because nothing moved (tick and the heartbeat say it alike)."""
        return f"{line} ({now - self._phase_t0:.0f} s so far)"

    def _left(self, done: int, total: int, now: float) -> str:
        """`` ~12 s left`` from the pace of the count so far (nothing before it moves)."""
        if done <= 0 or done >= total:
            return ""
        left = (now - self._phase_t0) / done * (total - done)
        return f" ~{left:.0f} s left" if left < 120 else f" ~{left / 60:.0f} min left"

    def close(self) -> None:
        """End a redrawn line (the run is over or failed); stop the heartbeat."""
        self._stop.set()
        self._said = None
        _OPEN[:] = [r for r in _OPEN if r() is not None and r() is not self]
        self._time_phase(None)
        if self.enabled:
            self._end_line()

    def elapsed(self) -> float:
        return time.monotonic() - self._t0


def _bar(label: str, done: int, total: int, unit: str) -> str:
    k = int(WIDTH * done / max(total, 1))
    return f"{label} [{'#' * k}{'.' * (WIDTH - k)}] {done}/{total}" + (f" {unit}" if unit else "")


def _heartbeat(ref: weakref.ref, stop: threading.Event) -> None:
    """Until ``stop`` or the bar is gone (a bar never closed must not beat forever)."""
    while not stop.wait(BEAT_POLL):
        bar = ref()
        if bar is None:
            return
        bar._beat()
        del bar
