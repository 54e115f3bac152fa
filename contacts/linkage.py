"""The passive planar insertion linkage of thesis §4.1 (Figs 4.1–4.2, eqs 4.85–4.87).

A four-link, one-DOF mechanism pushes the peg.  Quasi-static equilibrium of
the linkage (4.85) and the law of cosines (4.86) give the force angle and
moment per unit force it exerts on the peg:

    l     = l2 sin θ2 + sqrt(l1² − l2² cos² θ2)                    (4.86)
    m/f   = l sin φ,        α_linkage = θ2 − φ                       (4.87)

The thesis notes that m/f and α are *opposite in sense* to the terms applied
directly to the peg in Chapter 2.  Mirroring a planar problem (x → −x)
reverses both α and M, so the linkage's (α_linkage, m/f) is exactly the
Chapter-2 wrench of the mirror-image problem: a peg tilted the other way
(configurations 3′ → 5′) gets (−α_linkage, −m/f); by the mirror symmetry of
the model the constraint regions of 3′/5′ are those of 3/5 reflected
through the origin, so the linkage's points can be drawn directly on the
unprimed corner-crossing plot.  :func:`linkage_wrench` returns the wrench
in that unprimed convention, (θ2 − φ, l sin φ).
"""

from __future__ import annotations

import numpy as np

from contacts.errors import InputError


def linkage_length(l1: float, l2: float, theta2):
    """Eq. 4.86.  Requires l1 ≥ l2 |cos θ2| (else the linkage cannot close)."""
    theta2 = np.asarray(theta2, dtype=float)
    disc = l1**2 - (l2 * np.cos(theta2)) ** 2
    if np.any(disc < 0):
        raise InputError("passive.l1", l1, "must be >= l2·|cos θ2| for every θ2 (eq. 4.86)")
    return l2 * np.sin(theta2) + np.sqrt(disc)


def linkage_wrench(l1: float, l2: float, theta2, phi):
    """(α, M/F) in the Chapter-2 convention of the unprimed problem (eq. 4.87)."""
    theta2 = np.asarray(theta2, dtype=float)
    phi = np.asarray(phi, dtype=float)
    return theta2 - phi, linkage_length(l1, l2, theta2) * np.sin(phi)


def linkage_envelope(l1: float, l2: float, theta2_range, phi_range, n: int = 41):
    """Sampled (α, M/F) points covering the linkage's range as θ2 and φ vary."""
    t = np.linspace(theta2_range[0], theta2_range[1], n)
    p = np.linspace(phi_range[0], phi_range[1], n)
    T, P = np.meshgrid(t, p)
    a, m = linkage_wrench(l1, l2, T, P)
    return a, m
