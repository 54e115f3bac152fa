"""Seeded generator of rectangular peg-and-hole specs, for testing the planner on parts it
was never tuned on (issues 20 and 21: "test on generated specs").

The ranges are those the planner is meant to handle (issue 21, "Any rectangular peg"):

* aspect ratio l / w of the 3-D peg 1 to 10 (planar: the slab has no aspect);
* diametral clearance (hole width − peg width, the same on both axes) 0.1 to 2 % of the
  peg's width;
* Coulomb friction μ 0.1 to 0.8;
* force point L above the tip 1 to 10 × the peg's width;
* units mm (width 4 to 40 mm) or in (0.15 to 1.5 in), chosen at random;
* position uncertainty ε 1 to 4 × the clearance (the shipped specs lie in that band:
  industreal 1.1 ×, thesis-3d 4 ×); planar initial tilt 0.1 to 0.3 rad, and at least
  0.02 rad above the corner-crossing tilt θc = arccos(d/D) (``plan`` refuses a start at or
  below it; a draw below is redrawn in [θc + 0.02, θc + 0.12]).

Log-uniform where the range spans a factor of ten or more (clearance, aspect, L),
uniform otherwise.  Lengths are written to six significant digits, as a person writes a
spec, so the clearance is exact only to 1e-5 of the length it is a difference of (on a
long peg's long axis a percent or two of itself).  Every spec is a plain mapping, as a
YAML file would hold it, and is validated by :func:`contacts.spec.spec_from_dict` before
it is returned; a draw the spec rules refuse (none in these ranges so far) is drawn
again, at most :data:`MAX_DRAWS` times.  The draws depend only on ``(seed, index)``, so
spec ``i`` of a seed is the same whatever ``n``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from contacts.errors import InputError
from contacts.spec import spec_from_dict

MAX_DRAWS = 20
WIDTHS = {"mm": (4.0, 40.0), "in": (0.15, 1.5)}  # peg width range per unit
TILT_ABOVE_CROSSING = 0.02  # rad: the planar start tilt's least excess over θc = arccos(d/D)


@dataclass(frozen=True)
class Ranges:
    """The generator's ranges (see the module doc); ``(lo, hi)`` each."""

    aspect: tuple[float, float] = (1.0, 10.0)
    clearance_fraction: tuple[float, float] = (0.001, 0.02)
    mu: tuple[float, float] = (0.1, 0.8)
    force_distance_widths: tuple[float, float] = (1.0, 10.0)
    uncertainty_clearances: tuple[float, float] = (1.0, 4.0)
    initial_tilt: tuple[float, float] = (0.1, 0.3)


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def _round(x: float) -> float:
    return float(f"{x:.6g}")  # as a person writes a spec: six digits survive YAML unchanged


def draw(kind: str, rng: np.random.Generator, ranges: Ranges = Ranges(), name: str = "") -> dict:
    """One spec mapping of ``kind`` (planar or spatial) from ``rng``."""
    units = "mm" if rng.random() < 0.5 else "in"
    w = _log_uniform(rng, *WIDTHS[units])
    c = w * _log_uniform(rng, *ranges.clearance_fraction)
    out: dict = {"kind": kind, "name": name, "units": units,
                 "force_distance": _round(w * _log_uniform(rng, *ranges.force_distance_widths)),
                 "mu": _round(rng.uniform(*ranges.mu)),
                 "uncertainty": _round(c * rng.uniform(*ranges.uncertainty_clearances))}
    if kind == "planar":
        out["peg"] = {"width": _round(w)}
        out["hole"] = {"width": _round(w + c)}
        tilt = rng.uniform(*ranges.initial_tilt)
        crossing = math.acos(w / (w + c))  # θc: the start must be the two-point contact above it
        if tilt < crossing + TILT_ABOVE_CROSSING:  # redrawn above it (the other draws unchanged)
            tilt = crossing + TILT_ABOVE_CROSSING + rng.uniform(0.0, 0.1)
        out["initial_tilt"] = _round(tilt)
    else:
        length = w * _log_uniform(rng, *ranges.aspect) if ranges.aspect[1] > 1 else w
        out["peg"] = {"length": _round(length), "width": _round(w)}
        out["hole"] = {"length": _round(length + c), "width": _round(w + c)}
    return out


def generated_spec(kind: str, seed: int, index: int, ranges: Ranges = Ranges()) -> dict:
    """Spec ``index`` of ``seed``: a mapping that :func:`spec_from_dict` accepts."""
    if kind not in ("planar", "spatial"):
        raise InputError("kind", kind, "must be planar or spatial")
    rng = np.random.default_rng([int(seed), int(index), 0 if kind == "planar" else 1])
    name = f"gen-{kind}-{seed}-{index}"
    for _ in range(MAX_DRAWS):
        data = draw(kind, rng, ranges, name)
        try:
            spec_from_dict(data, name)
        except InputError:
            continue
        return data
    raise InputError("ranges", ranges, f"no valid {kind} spec in {MAX_DRAWS} draws")


def generated_specs(kind: str, n: int, seed: int = 0, ranges: Ranges = Ranges()) -> list[dict]:
    """Specs ``0 .. n-1`` of ``seed`` (see :func:`generated_spec`)."""
    return [generated_spec(kind, seed, i, ranges) for i in range(n)]


def clearance_fraction(data: dict) -> float:
    """The spec's clearance as a fraction of its peg's width (the narrower axis in 3-D)."""
    return (data["hole"]["width"] - data["peg"]["width"]) / data["peg"]["width"]
