"""The integrity mark of report.yaml: the last line says what the text above it hashes to.

A report is user input when it is read back (``check``, ``simulate``, ``export``,
``--refine-from``).  A report cut short at a line boundary is still valid YAML, and a
3-D report cut in half used to be simulated and rewritten without the sections it had
lost.  So every report.yaml is written with a last line

    integrity: sha256:<hex digest of the UTF-8 text above this line>

written last, and every reader checks it before it parses the text:

* no mark on the last line: cut short, or written by a chamferless older than the mark;
* a mark that does not match: cut short or changed after it was written;
* ``integrity: edited``: the user says the report was edited on purpose; it is read and
  validated field by field (:mod:`planner.feasibility.report_check`) as before.

Each refusal is one line naming REPORT, the file and the reason.  A report that is
whole but written by another version is read; its fields are validated as any report's.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from contacts.errors import InputError

KEY = "integrity"
EDITED = "edited"
_PREFIX = f"{KEY}: "
_RERUN = "re-run 'chamferless plan'"


def digest(body: str) -> str:
    """The mark of ``body``: ``sha256:`` and the hex digest of its UTF-8 bytes."""
    return "sha256:" + hashlib.sha256(body.encode("utf-8")).hexdigest()


def marked(body: str) -> str:
    """``body`` (YAML text ending in a newline, without a mark) with its mark appended."""
    if not body.endswith("\n"):
        body += "\n"
    return f"{body}{_PREFIX}{digest(body)}\n"


def check_mark(text: str, path: Path | str) -> None:
    """Refuse ``text`` (the whole of a report.yaml) unless its last line is a mark that
    matches the text above it, or ``integrity: edited``."""
    stripped = text[:-1] if text.endswith("\n") else text
    cut = stripped.rfind("\n") + 1
    last, body = stripped[cut:], text[:cut]
    if not last.startswith(_PREFIX):
        raise InputError("REPORT", str(path),
                         "has no integrity mark on its last line, so it may be cut short (or it "
                         f"was written by a chamferless older than the mark): {_RERUN}")
    mark = last[len(_PREFIX):].strip()
    if mark == EDITED or mark == digest(body):
        return
    raise InputError("REPORT", str(path),
                     "does not match its integrity mark (cut short or changed after it was "
                     f"written): {_RERUN}, or, if you edited it on purpose, make its last line "
                     f"'{_PREFIX}{EDITED}'")
