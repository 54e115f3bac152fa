"""Validation of command-line option values, shared by the sub-commands.

Every float an option takes is parsed here: NaN, infinities and values out of
the option's range are refused with the one-line ``field: value: rule`` form
(exit 2), like a bad spec value.
"""

from __future__ import annotations

import argparse
import math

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
