"""What the planar and the spatial dense checks share: the names of the three
tests, the verdict from their margins, the default admittance metric, and how
margins are written to YAML.

The three tests at a sampled state, under the wrench actually applied:

``contact``
    every planned contact keeps a normal force >= 0 in the damped Coulomb mode;
``no_hold``
    the hold LP finds no set of contact forces inside the friction cones that
    balances the wrench (the peg does not jam or wedge);
``sliding``
    the mode moves the peg as planned (every contact slides against its friction).
"""

from __future__ import annotations

import math

import numpy as np

TESTS = ("contact", "no_hold", "sliding")


def failed_tests(contact: float, holds: bool, sliding: float) -> list[str]:
    """The tests that fail, in :data:`TESTS` order.  A contact force of exactly 0 is
    kept (the contact is about to break, not broken); a sliding speed of 0 is not
    motion, so it fails."""
    out = []
    if contact < 0:
        out.append("contact")
    if holds:
        out.append("no_hold")
    if sliding <= 0:
        out.append("sliding")
    return out


def damping_metric(n_linear: int, n_angular: int, length: float) -> np.ndarray:
    """The default admittance metric: unit translational damping and rotational
    damping ``length**2`` (a damping length of the force distance plus the peg's
    largest size, in the units the caller's moments use), diagonal."""
    return np.diag([1.0] * n_linear + [length * length] * n_angular)


def yaml_number(v, digits: int | None = None):
    """A margin as YAML writes it: ``None`` stays, an infinity becomes the string
    ``.inf`` / ``-.inf`` (never a float inf in the report), a finite value is
    rounded to ``digits`` significant digits when given."""
    if v is None:
        return None
    v = float(v)
    if not math.isfinite(v):
        return ".inf" if v > 0 else "-.inf"
    return float(f"{v:.{digits}g}") if digits else v
