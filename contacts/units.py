"""Length units.  Everything is converted once, on load, to the spec's own unit
for reporting and to metres only where a physics engine needs SI."""

from __future__ import annotations

TO_METRE: dict[str, float] = {"in": 0.0254, "mm": 0.001, "m": 1.0}


def convert(value: float, from_unit: str, to_unit: str) -> float:
    return value * TO_METRE[from_unit] / TO_METRE[to_unit]
