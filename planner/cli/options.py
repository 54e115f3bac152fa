"""Validation of command-line option values, shared by the sub-commands.

Every float an option takes is parsed here: NaN, infinities and values out of
the option's range are refused with the one-line ``field: value: rule`` form
(exit 2), like a bad spec value.
"""

from __future__ import annotations

import argparse
import math
import os

from contacts.errors import InputError, short


def number(text: str, field: str, lo: float | None = None, hi: float | None = None) -> float:
    """``text`` as a finite float in [lo, hi] (InputError naming ``field`` otherwise)."""
    if len(text) > 100:
        raise InputError(field, text, "must be a number")
    try:
        v = float(text)
    except ValueError:
        raise InputError(field, text, "must be a number") from None
    if not math.isfinite(v):
        raise InputError(field, text, "must be finite")
    if lo is not None and v < lo:
        raise InputError(field, text, f"must be >= {lo:g}")
    if hi is not None and v > hi:
        raise InputError(field, text, f"must be <= {hi:g}")
    return v


def finite_float(lo: float | None = None, hi: float | None = None):
    """An argparse ``type`` for a finite float in [lo, hi]."""

    def parse(text: str) -> float:
        try:
            return number(text, "value", lo, hi)
        except InputError as exc:
            raise argparse.ArgumentTypeError(f"{short(text)}: {exc.rule}") from None

    parse.__name__ = "number"
    return parse


def weight_pairs(items: list[str] | None) -> tuple[tuple[str, float], ...]:
    """``--weight NAME=VALUE`` items as (name, finite value) pairs; the planner checks the
    names and the range (:func:`planner.pipelines.plan.validate_weights`)."""
    out = []
    for item in items or ():
        if "=" not in item:
            raise InputError("--weight", item, "must be NAME=VALUE")
        k, v = item.split("=", 1)
        out.append((k, number(v, f"--weight {k}")))
    return tuple(out)


WORKERS_ENV = "CHAMFERLESS_WORKERS"


def usable_cores() -> int:
    """The cores this process may run on (its affinity mask, which a container or
    ``taskset`` narrows; ``os.cpu_count`` would count the whole machine)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # not Linux
        return os.cpu_count() or 1


def default_workers() -> int:
    """The one ``--workers`` default of every command: ``$CHAMFERLESS_WORKERS`` when set
    (a whole number, or ``auto``), else one worker process per usable core."""
    raw = os.environ.get(WORKERS_ENV, "auto").strip()
    if raw.lower() == "auto":
        return usable_cores()
    if not raw.isdigit() or int(raw) < 1:
        raise InputError(WORKERS_ENV, raw, "must be a whole number >= 1 or auto")
    return int(raw)


def _workers(text: str) -> int | None:
    if text.strip().lower() == "auto":
        return None  # resolved by resolve_workers, after parsing (its errors are one line too)
    if not text.strip().isdigit():
        raise argparse.ArgumentTypeError(f"{short(text)}: must be a whole number >= 1 or auto")
    return int(text)


_workers.__name__ = "workers"


def add_workers(p, what: str) -> None:
    """``--workers N|auto`` with the default every command shares (:func:`default_workers`)."""
    p.add_argument("--workers", type=_workers, default=None, metavar="N|auto",
                   help=f"worker processes for {what} (default auto: ${WORKERS_ENV}, else one "
                        f"per usable core; 1 runs in this process; results do not depend on it)")


def resolve_workers(value: int | None) -> int:
    """The ``--workers`` value given, or the shared default."""
    return default_workers() if value is None else value


def add_quiet_verbose(p, quiet: str = "no progress output") -> None:
    """``-q`` (less) and ``-v`` (more: each phase's time, every trial's outcome), one or
    the other."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("-q", "--quiet", action="store_true", help=quiet)
    g.add_argument("-v", "--verbose", action="store_true",
                   help="also log each phase's duration and every trial's or point's outcome "
                        "on stderr")
