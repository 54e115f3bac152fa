"""The §4.1 passive linkage on the corner-crossing plot: which of its wrenches are admissible."""

from __future__ import annotations

import math

import numpy as np

from contacts.errors import InputError
from contacts.linkage import linkage_envelope
from contacts.spec import PlanarSpec

DEFAULTS = {"l1": 5.50, "l2": 2.80, "theta2_deg": [40.0, 80.0], "phi_deg": [2.0, 30.0]}


def passive_params(spec: PlanarSpec) -> dict:
    """Linkage lengths (metres) and angle ranges (rad) from the spec's ``passive:`` section.

    Lengths are in the spec's unit; the thesis's linkage has l1 = 5.50 in and
    l2 = 2.80 in.  The ranges of θ2 and φ are not printed in the thesis;
    the defaults span the positions the linkage of Fig. 4.2 plausibly sweeps.
    """
    sec = dict(spec.extra.get("passive", {}))
    for k in sec:
        if k not in DEFAULTS:
            raise InputError(f"passive.{k}", sec[k], f"unknown key (allowed: {', '.join(DEFAULTS)})")
    out = {}
    for k in ("l1", "l2"):
        v = sec.get(k, DEFAULTS[k])
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise InputError(f"passive.{k}", v, "must be a finite number > 0")
        out[k] = float(v) * spec.scale
    for k in ("theta2_deg", "phi_deg"):
        v = sec.get(k, DEFAULTS[k])
        if (not isinstance(v, list) or len(v) != 2
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
                or not v[0] < v[1]):
            raise InputError(f"passive.{k}", v, "must be [low, high] in degrees with low < high")
        out[k[:-4]] = (math.radians(v[0]), math.radians(v[1]))
    return out


def passive_summary(spec: PlanarSpec, cc: dict) -> dict:
    p = passive_params(spec)
    a, m = linkage_envelope(p["l1"], p["l2"], p["theta2"], p["phi"])
    inside = cc["overlap"].contains(a, m)
    frac = float(np.mean(inside))
    to = spec.to_display
    return {
        "l1": float(f"{to(p['l1']):.10g}"), "l2": float(f"{to(p['l2']):.10g}"),
        "theta2_range_rad": [float(f"{x:.10g}") for x in p["theta2"]],
        "phi_range_rad": [float(f"{x:.10g}") for x in p["phi"]],
        "alpha_range": [float(f"{a.min():.10g}"), float(f"{a.max():.10g}")],
        "m_over_f_range": [float(f"{to(m.min()):.10g}"), float(f"{to(m.max()):.10g}")],
        "fraction_in_corner_crossing_region": float(f"{frac:.6g}"),
        "summary": (f"The linkage (l1 = {to(p['l1']):.4g}, l2 = {to(p['l2']):.4g} {spec.units}; eqs "
                    f"4.86-4.87) produces alpha in [{a.min():.3f}, {a.max():.3f}] rad and M/F in "
                    f"[{to(m.min()):.3f}, {to(m.max()):.3f}] {spec.units} as theta2 and phi vary; "
                    f"{100 * frac:.1f}% of the sampled linkage positions fall in the corner-crossing "
                    "overlap region (see passive_linkage.png)."),
    }
