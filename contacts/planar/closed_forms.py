"""The thesis's closed-form planar constraints, eqs 2.10–2.31, typed separately.

These are written from the printed equations (with the corrections listed in
``docs/errata.md``), *not* derived from :mod:`contacts.planar.statics`; the
test-suite checks that both agree to 1e-9.  Conventions as in
:mod:`contacts.planar`: θ is the tilt of unprimed configurations, φ of primed
ones (both > 0), m = M/F, F = 1.

Each function returns a :class:`ClosedForm`: the lower and upper α-limits
(``None`` where the thesis gives none, i.e. the range is −π/2 … π/2) and the
moment boundary ``m_boundary(α)`` with its side (``">="`` or ``"<="``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from contacts.errors import MechanicsError


@dataclass(frozen=True)
class ClosedForm:
    alpha_lower: tuple[float, ...]  # every printed lower limit (α ≥ each)
    alpha_upper: tuple[float, ...]  # every printed upper limit (α ≤ each)
    m_boundary: Callable[[np.ndarray], np.ndarray]
    m_sense: str  # ">=" or "<="
    equation: str


def _c3(th, mu, d, D, L):
    A = L + D * (mu * math.cos(th) - math.sin(th)) / (mu**2 + 1)
    B = -d / 2 + D * (math.cos(th) + mu * math.sin(th)) / (mu**2 + 1)
    return A, B


def _c5(th, mu, d, D, L):
    den = 1 - (mu * math.sin(th) - math.cos(th)) ** 2
    A = L - (D * (mu * math.cos(th) + math.sin(th))
             + d * ((mu**2 - 1) / 2 * math.sin(2 * th) - mu * math.cos(2 * th))) / den
    B = (d + D * (mu * math.sin(th) - math.cos(th))) / den - d / 2
    return A, B


def delta_coefficient_3(th, mu, D):
    """Coefficient of δ in eq. 2.13 (positive ⇒ the side of eq. 2.14 is M/F ≥ …)."""
    return D * (mu * (math.sin(th) - math.cos(th)) + math.sin(th) + math.cos(th)) / (mu**2 + 1)


def delta_coefficient_5(th, mu, d, D):
    """Coefficient of δ in eq. 2.16."""
    den = 1 - (mu * math.sin(th) - math.cos(th)) ** 2
    return (D - d) * (1 + math.cos(th) - mu * math.sin(th)) / den


def _two_point_form(label: str, t: float, mu: float, d: float, D: float, L: float) -> ClosedForm:
    """Two-point configurations 3, 3′ (eqs 2.12, 2.14, 2.27) and 5, 5′ (2.17, 2.29)."""
    atan = math.atan
    sa = np.sin
    ca = np.cos
    if label == "3":
        A, B = _c3(t, mu, d, D, L)
        return ClosedForm((atan(-1 / mu) if mu > 0 else -math.pi / 2, atan(mu)), (),
                          lambda a: A * sa(a) + B * ca(a), ">=", "2.12, 2.14")
    if label == "3'":
        A, B = _c3(t, mu, d, D, L)
        return ClosedForm((), (atan(1 / mu) if mu > 0 else math.pi / 2, atan(-mu)),
                          lambda a: A * sa(a) - B * ca(a), "<=", "2.27")
    if label == "5":
        A, B = _c5(t, mu, d, D, L)
        return ClosedForm((atan((mu * math.sin(t) - math.cos(t)) / (mu * math.cos(t) + math.sin(t))),),
                          (atan(1 / mu) if mu > 0 else math.pi / 2,),
                          lambda a: A * sa(a) + B * ca(a), ">=", "2.17")
    # 5'
    A, B = _c5(t, mu, d, D, L)
    return ClosedForm((atan(-1 / mu) if mu > 0 else -math.pi / 2,),
                      (atan((math.cos(t) - mu * math.sin(t)) / (mu * math.cos(t) + math.sin(t))),),
                      lambda a: A * sa(a) - B * ca(a), "<=", "2.29")


def _face_form(label: str, mu: float, d: float, L: float, parameter: float | None) -> ClosedForm:
    """One-point configurations placed by their free parameter: 4, 4′ (s) and 2, 2′ (l)."""
    atan = math.atan
    sa = np.sin
    ca = np.cos
    if label in ("4", "4'"):
        if parameter is None:
            raise MechanicsError("configuration 4 needs s")
        s = parameter
        if label == "4":
            return ClosedForm((atan(mu),), (),
                              lambda a: L * sa(a) + (d / 2 - s) * ca(a), "<=", "2.19, 2.20")
        return ClosedForm((), (atan(-mu),),
                          lambda a: L * sa(a) - (d / 2 - s) * ca(a), ">=", "2.28")
    # 2 or 2'
    if parameter is None:
        raise MechanicsError("configuration 2 needs l")
    l = parameter
    if label == "2":
        return ClosedForm((0.0,), (atan(1 / mu) if mu > 0 else math.pi / 2,),
                          lambda a: (L - l) * sa(a) - d / 2 * ca(a), ">=", "2.22")
    return ClosedForm((atan(-1 / mu) if mu > 0 else -math.pi / 2,), (0.0,),
                      lambda a: (L - l) * sa(a) + d / 2 * ca(a), "<=", "2.26")


def _corner_form(label: str, t: float, mu: float, d: float, L: float) -> ClosedForm:
    """One-point configurations of the peg's bottom corner: 1, 6, 7 and their mirrors."""
    atan = math.atan
    sa = np.sin
    ca = np.cos
    if label == "1":
        return ClosedForm((t - math.pi / 2,),
                          (atan((math.sin(t) - mu * math.cos(t)) / (math.cos(t) + mu * math.sin(t))),),
                          lambda a: L * sa(a) - d / 2 * ca(a), ">=", "2.21")
    if label == "1'":
        return ClosedForm((atan((mu * math.cos(t) - math.sin(t)) / (math.cos(t) + mu * math.sin(t))),),
                          (math.pi / 2 - t,),
                          lambda a: L * sa(a) + d / 2 * ca(a), "<=", "2.25")
    if label == "6":
        return ClosedForm((atan((mu * math.sin(t) - math.cos(t)) / (mu * math.cos(t) + math.sin(t))),),
                          (t,), lambda a: L * sa(a) + d / 2 * ca(a), "<=", "2.23")
    if label == "6'":
        return ClosedForm((-t,),
                          (atan((math.cos(t) - mu * math.sin(t)) / (mu * math.cos(t) + math.sin(t))),),
                          lambda a: L * sa(a) - d / 2 * ca(a), ">=", "2.30")
    if label == "7":
        # Printed: α ≥ arctan((sin θ − μ cos θ)/(cos θ + μ sin θ)) = θ − arctan μ.
        # Derived (errata): sliding toward the hole (+x′) needs α ≥ θ + arctan μ.
        return ClosedForm((t - math.pi / 2,
                           atan((math.sin(t) + mu * math.cos(t)) / (math.cos(t) - mu * math.sin(t)))),
                          (), lambda a: L * sa(a) - d / 2 * ca(a), ">=", "2.24 (corrected)")
    # 7'
    return ClosedForm((), (math.pi / 2 - t,
                           atan((math.sin(t) + mu * math.cos(t)) / (mu * math.sin(t) - math.cos(t)))),
                      lambda a: L * sa(a) + d / 2 * ca(a), "<=", "2.31")


def closed_form(label: str, tilt: float, mu: float, d: float, D: float, L: float,
                parameter: float | None = None) -> ClosedForm:
    """Closed-form constraints of configuration ``label`` (``parameter``: s for 4/4′, l for 2/2′)."""
    t = tilt
    if label in ("3", "3'", "5", "5'"):
        return _two_point_form(label, t, mu, d, D, L)
    if label in ("4", "4'", "2", "2'"):
        return _face_form(label, mu, d, L, parameter)
    if label in ("1", "1'", "6", "6'", "7", "7'"):
        return _corner_form(label, t, mu, d, L)
    raise MechanicsError(f"no closed form for configuration {label!r}")
