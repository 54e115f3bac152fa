"""Outcome of a simulated trial, and the static-hold certificate of a jam.

A trial ends

* ``inserted`` - the peg's highest bottom corner reached the goal depth;
* ``jammed`` - the peg stopped and the static-hold LP, run on the contacts
  MuJoCo reports at that moment (points and normals in the peg frame) and the
  active wrench, finds contact forces inside every friction cone that hold
  it: Coulomb statics agrees that the peg can stick there;
* ``contact lost`` - no contact at all for ``lost_time`` after the load ramp;
* ``timeout`` - none of these within ``timeout`` (this includes a peg that
  stopped where the LP finds *no* holding forces: the stop is not a jam by
  Coulomb statics, e.g. a soft-contact creep, and is reported as such).

The planar LP is :func:`contacts.planar.statics.static_hold`; the spatial one
is the static-hold part (ii) of :func:`contacts.spatial.statics.lp_check`
(linearised cones: only a "yes" certifies).
"""

from __future__ import annotations

import numpy as np

from contacts.planar.model import PlanarContact
from contacts.planar.statics import static_hold
from planner.feasibility.sim.driver import SimContact, WrenchStep

OUTCOMES = ("inserted", "jammed", "contact lost", "timeout")


def hold_lp(kind: str, contacts: list[SimContact], step: WrenchStep, mu: float) -> dict:
    """Static-hold LP on simulated contacts (lengths in metres, per unit force)."""
    if not contacts:
        return {"holds": False, "slack": None, "contacts": 0}
    if kind == "planar":
        pcs = []
        for c in contacts:
            n2 = np.array([c.normal[0], c.normal[2]])
            n2 /= np.linalg.norm(n2)
            pcs.append(PlanarContact(c.name, np.array([c.point[0], c.point[2]]), n2,
                                     np.array([-n2[1], n2[0]])))
        alpha, m = step.planar_alpha_m()
        res = static_hold(tuple(pcs), mu, alpha, m)
        return {"holds": bool(res["holds"]), "slack": res["slack"], "contacts": len(pcs)}
    from contacts.spatial.statics import StaticsState, lp_check

    pts = np.array([c.point for c in contacts])
    nrm = tuple(c.normal / np.linalg.norm(c.normal) for c in contacts)
    st = StaticsState(pts, nrm, np.zeros_like(pts), mu)
    res = lp_check(st, np.concatenate([step.force, step.moment]))
    return {"holds": res.hold == "yes", "hold": res.hold, "contacts": len(contacts),
            "residual_inner": res.hold_residual_inner}


def certifier(kind: str, mu: float, log: list | None = None):
    """The ``certify`` callback of :meth:`Driver.run`; records every LP answer in ``log``."""

    def certify(contacts: list[SimContact], step: WrenchStep) -> bool:
        res = hold_lp(kind, contacts, step, mu)
        if log is not None:
            log.append(res)
        return res["holds"]

    return certify
