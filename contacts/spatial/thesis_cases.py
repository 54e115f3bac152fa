"""The four 3-D cases of the thesis (§3.3.2, Figs 3.10-3.13, Appendices A and C).

Each case is a configuration (contact list in the element names of
:mod:`contacts.elements`) with the thesis's parameter names, plus *states*:
the Appendix C state, and the state that the case's printed MACSYMA values
file (vals1, vals2, vals3a, case4) actually produces.  The two are not always
the same; see docs/errata.md and docs/spatial.md.

All printed lengths are inches (spec ``configs/thesis-3d.yaml``); values here
are in inches and converted with the spec's scale when used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from contacts.errors import InputError
from contacts.shipped import shipped_path
from contacts.spatial.kinematics import Configuration3D, Pose, build_configuration, solve_pose
from contacts.spatial.statics import StaticsState, statics_state
from contacts.spec import SpatialSpec, load_spec

SPEC_PATH = shipped_path("thesis-3d")


@dataclass(frozen=True)
class ThesisCase:
    number: int
    title: str
    contacts: tuple[tuple[str, str], ...]
    names: tuple  # per contact: (peg names, hole names)
    labels: tuple[str, ...]  # force labels as in the MACSYMA files (f1.. / f2..f4)
    appendix_c: dict[str, float]  # printed state variables (inches, radians)


@dataclass(frozen=True)
class CaseState:
    """A state of a thesis case: independent position values, rates, corner angles."""

    case: int
    source: str
    independent: dict[str, float]  # inches / radians
    rates: dict[str, float]
    phi: dict[int, float] = field(default_factory=dict)  # 0-based contact index -> our phi
    note: str = ""


CASES: dict[int, ThesisCase] = {
    1: ThesisCase(1, "3 pt. edge-edge contact (SE1.BE2A:TE3)",
                  (("BEy-", "TExl"), ("SE--", "TEy0"), ("BEx-", "TEx0")),
                  ((("a",), ("ap",)), (("b",), ("bp",)), (("c",), ("cp",))),
                  ("f1", "f2", "f3"),
                  {"a": 0.1446, "b": 0.2390, "c": 0.1621, "ap": 0.2666, "bp": 0.1560,
                   "cp": 0.1478, "Rx": -0.7752, "Ry": -0.4646, "Rz": -1.7386,
                   "b_dot": -0.3, "bp_dot": -0.5, "cp_dot": -1.0}),
    2: ThesisCase(2, "bottom edge in corner",
                  (("BEy-", "TExl"), ("SE--", "TEy0"), ("BEx-", "C0w")),
                  ((("a",), ("ap",)), (("b",), ("bp",)), (("c",), ())),
                  ("f1", "f2", "f3"),
                  {"a": 0.0854, "b": 0.1949, "c": 0.0107, "ap": 0.1333, "bp": 0.0818,
                   "cp": 0.0, "Rx": -0.7055, "Ry": -0.4909, "Rz": -1.7935,
                   "b_dot": -0.5, "bp_dot": -1.0, "phi3": math.pi / 4}),
    3: ThesisCase(3, "bottom edge in corner, side edge in corner",
                  (("BEy-", "TExl"), ("SE--", "C00"), ("BEx-", "C0w")),
                  ((("a",), ("ap",)), (("b",), ()), (("c",), ())),
                  ("f1", "f2", "f3"),
                  {"a": 0.0043, "b": 0.1540, "c": 0.0069, "ap": 0.0236, "bp": 0.0,
                   "cp": 0.0, "Rx": -0.6250, "Ry": -0.5000, "Rz": -1.8461,
                   "b_dot": -1.0, "phi2": math.pi / 4, "phi3": math.pi / 4}),
    4: ThesisCase(4, "peg in the hole (SE2A.V1:TE2A.S1), (SE1.V1:TE1.S1)",
                  (("SE--", "C00"), ("SE-+", "TEx0"), ("V++", "Syw")),
                  ((("b",), ()), (("nc",), ("cp",)), ((), ("dp", "ep"))),
                  ("f2", "f3", "f4"),
                  {"b": 0.1041, "nc": 0.0282, "cp": 0.0021, "dp": 0.0047, "ep": 0.0102,
                   "Rx": -0.6250, "Ry": -0.5000, "Rz": -1.8959,
                   "dp_dot": 0.0, "ep_dot": 1.0, "phi2": math.pi / 8}),
}

# The case-4 file (nandv4/frcbl4) writes normal 2 as n2s sin(phi2) + n2c cos(phi2)
# with n2s from the hole's y'-edge, the reverse of cases 2 and 3 and of
# spatial_contacts' convention; its phi2 = pi/8 is our pi/2 - pi/8.
CASE4_PHI = math.pi / 2 - math.pi / 8

STATES: dict[str, CaseState] = {
    # --- Appendix C states -------------------------------------------------
    "case1": CaseState(1, "Appendix C", {"ap": 0.2666, "b": 0.2390, "cp": 0.1478},
                       {"bp": -0.5, "b": -0.3, "cp": -1.0},
                       note="position from (a', b, c') as in §3.5.1; angles unprinted"),
    "case2": CaseState(2, "Appendix C", {"tx": -0.20915, "tz": -0.11218},
                       {"b": -0.5, "bp": -1.0}, {2: math.pi / 4},
                       note="angles of vals2 (ty from the corner constraint)"),
    "case3": CaseState(3, "Appendix C", {"b": 0.15395}, {"b": -1.0},
                       {1: math.pi / 4, 2: math.pi / 4},
                       note="b = 0.15395, the only value consistent with the printed b and Rz"),
    "case4": CaseState(4, "Appendix C", {"nc": 0.0282, "ep": 0.0102}, {"dp": 0.0, "ep": 1.0},
                       {0: CASE4_PHI},
                       note="exact-constraint pose nearest the print; b, Rz differ by 1e-4"),
    # --- what the printed values files produce ------------------------------
    "vals1": CaseState(1, "vals1 MEC", {"tx": -0.20915, "ty": 0.14324, "tz": -0.11218},
                       {"bp": -0.5, "b": -0.3, "cp": -1.0},
                       note="c' = -4.7e-5: just past the corner, the case-2 position"),
    "vals2": CaseState(2, "vals2 MEC", {"tx": -0.20915, "tz": -0.11218},
                       {"b": -1.0, "bp": -1.0}, {2: math.pi / 4},
                       note="Appendix C case-2 position, but b_dot = -1 (printed -0.5)"),
    "vals3a": CaseState(3, "vals3a MEC", {"tx": -0.15491}, {"b": -1.0},
                        {1: math.pi / 2, 2: 0.0},
                        note="tx printed '-0.1549i'; phi2 = pi/2, phi3 = 0 (App. C: pi/4)"),
    "vals4": CaseState(4, "case4 MEC (values)", {"tx": -0.07573, "tz": -0.00108},
                       {"dp": 0.0, "ep": 1.0}, {0: CASE4_PHI},
                       note="tol = 0.006 (l' = 1.256, w' = 1.006): a deeper pose than App. C"),
    "vals4_tol005": CaseState(4, "case4 MEC angles, tol 0.005",
                              {"tx": -0.07573, "tz": -0.00108}, {"dp": 0.0, "ep": 1.0},
                              {0: CASE4_PHI}, note="vals4 angles with the spec's clearance"),
}
STATE_CLEARANCE = {"vals4": 0.006}


def thesis_spec(clearance_in: float | None = None) -> SpatialSpec:
    spec = load_spec(SPEC_PATH)
    if clearance_in is not None:
        c = clearance_in * spec.scale
        spec = spec.replace(lp=spec.l + c, wp=spec.w + c)
    return spec


def configuration(case: int, spec: SpatialSpec | None = None) -> Configuration3D:
    if case not in CASES:
        raise InputError("thesis case", case, "must be 1, 2, 3 or 4")
    c = CASES[case]
    return build_configuration(c.contacts, spec or thesis_spec(), c.names)


def state_pose(key: str, spec: SpatialSpec | None = None, require_valid: bool = True) -> Pose:
    st = _state(key)
    spec = spec or thesis_spec(STATE_CLEARANCE.get(key))
    cfg = configuration(st.case, spec)
    s = spec.scale
    ind = {k: (v if k in ("tx", "ty", "tz") else v * s) for k, v in st.independent.items()}
    return solve_pose(cfg, independent=ind, require_valid=require_valid)


def state_statics(key: str, spec: SpatialSpec | None = None, phi: dict | None = None,
                  require_valid: bool = True) -> StaticsState:
    st = _state(key)
    pose = state_pose(key, spec, require_valid)
    s = pose.config.spec.scale
    rates = {k: (v if k in ("tx", "ty", "tz") else v * s) for k, v in st.rates.items()}
    ss = statics_state(pose, rates, st.phi if phi is None else phi)
    return StaticsState(ss.points, ss.normals, ss.velocities, ss.mu, ss.phi,
                        CASES[st.case].labels)


def _state(key: str) -> CaseState:
    if key not in STATES:
        raise InputError("thesis state", key, f"must be one of {', '.join(STATES)}")
    return STATES[key]


def macsyma_linear_solve(case: int, angles, drop_rows=(), spec: SpatialSpec | None = None
                         ) -> dict[str, float]:
    """The kin MEC procedure: all three angles given, linear unknowns from a square subset.

    MACSYMA's kin files solve the linear unknowns from the non-redundant
    equations only (``drop_rows``: indices into the 3 n contact equations)
    and take the dependent angle from a ``zsolve`` of the redundant one with
    ``zsolveeps: 1e-4``; the dropped equations are then satisfied only to
    that tolerance.  Returns inches and the residuals of the dropped rows.
    """
    spec = spec or thesis_spec()
    cfg = configuration(case, spec)
    x = np.zeros(len(cfg.unknowns))
    x[:3] = angles
    J = cfg.jacobian(x)
    r = cfg.residual(x)
    keep = [i for i in range(J.shape[0]) if i not in set(drop_rows)]
    cols = list(range(3, len(x)))
    sub = J[np.ix_(keep, cols)]
    if sub.shape[0] != sub.shape[1]:
        raise InputError("drop_rows", list(drop_rows), f"must leave {sub.shape[1]} equations")
    x[cols] = np.linalg.solve(sub, -r[keep])
    out = {n: float(v / spec.scale) for n, v in zip(cfg.unknowns[3:], x[3:], strict=False)}
    res = cfg.residual(x) / spec.scale
    out.update({f"residual{i}": float(res[i]) for i in drop_rows})
    return out


# Angles at which the case-4 procedure (kin4 drops e3, the x equation of
# contact 3, row index 3) reproduces every Appendix C value of case 4; fitted
# to the print (three angles to six values), see docs/errata.md.
CASE4_MACSYMA_ANGLES = (-0.0757674, 0.0142916, -0.0010761)
CASE4_DROPPED_ROW = 3

# The two My/F surfaces printed in the intsect file (Appendix A).
INTSECT = {
    1: (4.77672637, -10.9350841, 0.49162517),
    2: (-0.486644814, -1.75717762, 0.342795227),
}
