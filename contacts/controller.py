"""The spec's ``controller:`` section: the robot's admittance (planar and 3-D).

A damper controller moves the peg with twist V = C⁻¹ W: the translational
damping is the unit, and the rotational damping is that times ``ℓ²``, where
``ℓ`` is the **rotational damping length**.  C is diagonal at the **compliance
centre**, a point on the peg axis.  Keys (lengths in the spec's unit):

* ``rotational_damping_length``: ℓ (> 0). Default: L + d in the plane,
  L + max(l, w) in 3-D, the metric the MuJoCo model damps with.
* ``compliance_centre``: the centre's height above the peg's tip (> 0).
  Default: L, the force point.
* ``rotational_damping_length_range``: [low, high], planar only. The exact
  planner certifies over the whole range (:class:`planner.planar.exact.steps.ExactOptions`).
"""

from __future__ import annotations

import math

from contacts.errors import InputError

ALLOWED = ("rotational_damping_length", "compliance_centre")


def controller_values(spec) -> dict[str, float]:
    """The section's lengths in metres (only the keys given); bad input raises InputError."""
    raw = spec.extra.get("controller", {}) or {}
    if not isinstance(raw, dict):
        raise InputError("controller", raw, "must be a mapping")
    for k in raw:
        if k not in (*ALLOWED, "rotational_damping_length_range"):  # the range: ExactOptions
            raise InputError(f"controller.{k}", raw[k], f"unknown key (allowed: {', '.join(ALLOWED)}, "
                             "rotational_damping_length_range)")
    if getattr(spec, "kind", "planar") != "planar" and "rotational_damping_length_range" in raw:
        raise InputError("controller.rotational_damping_length_range", raw["rotational_damping_length_range"],
                         "is planar only (the 3-D pivot is certified at one damping length)")
    vals = {}
    for k in ALLOWED:
        if k in raw:
            v = raw[k]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                raise InputError(f"controller.{k}", v, "must be a finite number > 0")
            vals[k] = float(v) * spec.scale
    return vals


def certified_run(ok, factors) -> tuple[int, int] | None:
    """The run of sweep samples around the spec's own length over which a certificate
    holds: ``ok(j)`` for sample ``j`` of ``factors`` (multiples of the spec's length,
    increasing), walked outward from the sample nearest 1 to the first failure on each
    side.  ``(lo, hi)`` sample indices, or None when it fails at the spec's length."""
    j0 = min(range(len(factors)), key=lambda j: abs(math.log(factors[j])))
    if not ok(j0):
        return None
    lo = j0
    while lo > 0 and ok(lo - 1):
        lo -= 1
    hi = j0
    while hi < len(factors) - 1 and ok(hi + 1):
        hi += 1
    return lo, hi
