"""Writing a command's output to standard output so that a closed pipe is seen.

CPython's buffered writer can lose the ``EPIPE`` of a single write larger than the
pipe: the first 64 KiB go through, the reader leaves, and the rest is dropped with
no error, so ``chamferless enumerate --dim 3 | head -c 10`` used to exit 0.  Writing
in pieces no larger than a pipe, each flushed, makes the next write after the
reader leaves fail whole, which raises :class:`BrokenPipeError` for the entry point
to turn into exit 141.
"""

from __future__ import annotations

import sys

PIECE = 1 << 14  # characters: at most 64 KiB, one Linux pipe buffer, even at 4 bytes each


def write_stdout(text: str) -> None:
    """Write ``text`` to ``sys.stdout`` in flushed pieces (see the module doc)."""
    out = sys.stdout
    for start in range(0, len(text), PIECE):
        out.write(text[start:start + PIECE])
        out.flush()
