"""``-v``: the library's INFO log (each phase's duration, every trial's and sweep
point's outcome) on stderr, for the run of one command.

The library only logs (``logging.getLogger(__name__)`` in the modules that have
something to say); the command line decides where it goes, so that API callers
keep their own logging configuration.
"""

from __future__ import annotations

import logging
import sys
from collections.abc import Iterator
from contextlib import contextmanager

LOGGERS = ("planner", "contacts")


class _Handler(logging.StreamHandler):
    """A stderr line per record; on a terminal it first erases the progress bar being
    redrawn on that line, which the bar's next update draws again below."""

    def emit(self, record: logging.LogRecord) -> None:
        stream = sys.stderr  # looked up each time: tests and pipes replace it
        try:
            lead = "\r\x1b[K" if getattr(stream, "isatty", lambda: False)() else ""
            stream.write(f"{lead}chamferless: {self.format(record)}\n")
            stream.flush()
        except Exception:  # a log line must never end the run
            self.handleError(record)


@contextmanager
def verbose_logging(enabled: bool) -> Iterator[None]:
    """INFO records of :data:`LOGGERS` on stderr while inside, when ``enabled``."""
    if not enabled:
        yield
        return
    handler = _Handler()
    saved = []
    for name in LOGGERS:
        log = logging.getLogger(name)
        saved.append((log, log.level))
        log.addHandler(handler)
        log.setLevel(logging.INFO)
    try:
        yield
    finally:
        for log, level in saved:
            log.removeHandler(handler)
            log.setLevel(level)
