"""Sensitivity factor S_A (thesis eq. 3.84): grid integral vs a semi-analytic integral,
finite differences recomputed independently, mirror symmetry, the tie-break key."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from contacts import elements as E
from contacts.spatial.kinematics import solve_pose
from contacts.spatial.statics import statics_state, thesis_regions
from contacts.spec import load_spec
from planner.spatial.graph import canonical, model, node_id
from planner.spatial.graph.route import start_state
from planner.spatial.graph.states import State, choose_independent, make_pose
from planner.spatial.thesis.sensitivity import (
    D_MU,
    interval_symdiff,
    rank_key,
    state_sensitivity,
    trapezoid_weights,
    volume_change,
)
from planner.spatial.thesis.strategy import alpha_beta_grid, region_arrays, state_region

ROOT = Path(__file__).resolve().parent.parent
ANGLES = ("tx", "ty", "tz")


@pytest.fixture(scope="module")
def case1():
    """The thesis's Case 1 start (Appendix C position) with a fixed unit velocity."""
    spec = load_spec(ROOT / "configs" / "thesis-3d.yaml")
    contacts, x = start_state(spec)
    cfg = model(contacts, spec)
    ind = choose_independent(cfg, x)
    rates = {ind[0]: -1.0, ind[1]: -0.5, ind[2]: -0.3}
    st = State(node_id(contacts), contacts, make_pose(cfg, x, ind), ind, rates, "start")
    return spec, contacts, x, st


def _alpha_interval(fc_list, b):
    """[lo, hi] of alpha in [-pi/2, pi/2] with every f_i = D sin a - c_z cos a >= 0."""
    lo, hi = -math.pi / 2, math.pi / 2
    for fc in fc_list:
        for kx, ky, kz in fc:
            D = kx * math.cos(b) + ky * math.sin(b)
            if abs(D) < 1e-14:
                if kz > 0:
                    return None
                continue
            a0 = math.atan(kz / D)
            if D > 0:
                lo = max(lo, a0)
            else:
                hi = min(hi, a0)
    return (lo, hi) if lo < hi else None


def _abs_sin_integral(p, q, lo, hi):
    """Exact integral of |p sin a + q cos a| over [lo, hi]."""
    R = math.hypot(p, q)
    if R == 0:
        return 0.0
    ph = math.atan2(q, p)  # p sin a + q cos a = R sin(a + ph)
    cuts = [lo, hi]
    k0 = math.ceil((lo + ph) / math.pi)
    k1 = math.floor((hi + ph) / math.pi)
    cuts += [k * math.pi - ph for k in range(k0, k1 + 1)]
    cuts = sorted(c for c in cuts if lo <= c <= hi)
    F = [-R * math.cos(c + ph) for c in cuts]
    return float(sum(abs(F[i + 1] - F[i]) for i in range(len(cuts) - 1)))


def semi_analytic(st_a, st_b) -> float:
    """Eq. 3.84's integral for two three-contact states: exact in alpha, quad in beta."""
    ra, rb = thesis_regions(st_a, 0.0, 0.0), thesis_regions(st_b, 0.0, 0.0)
    assert ra.eliminated == ("Fx", "Fy", "Fz") == rb.eliminated
    sa = {s.row: s.coeff for s in ra.surfaces}
    sb = {s.row: s.coeff for s in rb.surfaces}

    def inner(b):
        iv = _alpha_interval([ra.force_coeff, rb.force_coeff], b)
        if iv is None:
            return 0.0
        tot = 0.0
        for m in ("Mx", "My", "Mz"):
            d = {k: sa[m][k] - sb[m][k] for k in ("Fx", "Fy", "Fz")}
            # G = cx sin a cos b + cy sin a sin b - cz cos a
            p = d["Fx"] * math.cos(b) + d["Fy"] * math.sin(b)
            tot += _abs_sin_integral(p, -d["Fz"], *iv)
        return tot

    return quad(inner, -math.pi / 2, math.pi / 2, limit=400, epsabs=1e-10)[0]


def test_grid_integral_matches_semi_analytic(case1):
    spec, contacts, x, st = case1
    cfg = st.pose.config
    eps = spec.uncertainty
    # perturbed state solved independently with solve_pose (not the module's projection)
    vals = {n: float(x[cfg.unknowns.index(n)]) for n in st.independent}
    vals[st.independent[0]] += eps
    pb = solve_pose(cfg, independent=vals)
    pb = make_pose(cfg, pb.x, st.independent)
    st_a = statics_state(st.pose, st.rates)
    st_b = statics_state(pb, st.rates)
    exact = semi_analytic(st_a, st_b)
    assert exact > 1e-4
    big = 1e6  # no cap inside the grid: the one-sided intervals share their far end
    for n, tol in ((121, 0.05), (241, 0.025)):
        A, B = alpha_beta_grid(n)
        W = trapezoid_weights(A, B)
        v, _ = volume_change(region_arrays(st_a, A, B, big), region_arrays(st_b, A, B, big), W)
        assert v == pytest.approx(exact, rel=tol)


def test_state_sensitivity_is_the_central_difference(case1):
    spec, contacts, x, st = case1
    A, B = alpha_beta_grid(61)
    cap = 9.75
    reg = state_region(st, A, B, cap)
    s = state_sensitivity(st, reg, spec, A, B, cap)
    W = trapezoid_weights(A, B)
    cfg = st.pose.config
    eps_in = spec.to_display(spec.uncertainty)
    for n in st.independent:
        vs = []
        for sgn in (1, -1):
            vals = {m: float(x[cfg.unknowns.index(m)]) for m in st.independent}
            vals[n] += sgn * spec.uncertainty
            p = make_pose(cfg, solve_pose(cfg, independent=vals).x, st.independent)
            r = region_arrays(statics_state(p, st.rates), A, B, cap)
            vs.append(volume_change((reg.mask, reg.lower, reg.upper), r, W)[0] / eps_in)
        assert s.by_parameter[n] == pytest.approx(np.mean(vs), rel=1e-6)
    assert s.position == pytest.approx(math.sqrt(sum(v * v for v in s.by_parameter.values())))
    # mu: the statics with mu +- D_MU, pose held
    from dataclasses import replace

    vs = [volume_change((reg.mask, reg.lower, reg.upper),
                        region_arrays(replace(reg.statics, mu=spec.mu + sg * D_MU), A, B, cap),
                        W)[0] / D_MU for sg in (1, -1)]
    assert s.mu == pytest.approx(np.mean(vs), rel=1e-9)
    assert s.position > 0 and s.mu > 0 and s.clearance > 0


def test_mirror_placement_gives_the_same_factors(case1):
    spec, contacts, x, st = case1
    A, B = alpha_beta_grid(61)
    cap = 9.75
    from contacts.spatial.contact_frames import pose_rates

    xd = pose_rates(st.pose, st.rates)
    ra = dict(zip(ANGLES, map(float, xd[:3]), strict=True))
    cfg = st.pose.config
    s0 = State(st.config_id, contacts, make_pose(cfg, x, ANGLES), ANGLES, ra, "start")
    mx = next(g for g in E.rectangle_symmetries() if g.name == "mirror_x")
    cm = canonical(tuple((mx(E.element(p)).name, mx(E.element(q)).name) for p, q in contacts))
    cfgm = model(cm, spec)
    pm = solve_pose(cfgm, independent={"tx": x[0], "ty": -x[1], "tz": -x[2]})
    # the mirror image: contact points reflected x -> -x in the peg frame
    P = sorted(map(tuple, np.round(s0.pose.points_peg() * [-1, 1, 1], 9)))
    Q = sorted(map(tuple, np.round(pm.points_peg(), 9)))
    assert np.allclose(P, Q)
    rm = {"tx": ra["tx"], "ty": -ra["ty"], "tz": -ra["tz"]}
    s1 = State(node_id(cm), cm, make_pose(cfgm, pm.x, ANGLES), ANGLES, rm, "start")
    r0, r1 = state_region(s0, A, B, cap), state_region(s1, A, B, cap)
    assert r0.area_fraction == pytest.approx(r1.area_fraction)
    a = state_sensitivity(s0, r0, spec, A, B, cap)
    b = state_sensitivity(s1, r1, spec, A, B, cap)
    assert a.position > 0
    for name in ("position", "mu", "clearance"):
        assert b.value(name) == pytest.approx(a.value(name), rel=1e-3, abs=1e-9), name
    for n in ANGLES:
        assert b.by_parameter[n] == pytest.approx(a.by_parameter[n], rel=1e-3, abs=1e-9)


def test_interval_symdiff():
    lo1, hi1 = np.array([0.0, 0.0, 0.0, 2.0]), np.array([1.0, 1.0, 3.0, 1.0])
    lo2, hi2 = np.array([0.5, 2.0, 1.0, 0.0]), np.array([1.5, 3.0, 2.0, 1.0])
    assert np.allclose(interval_symdiff(lo1, hi1, lo2, hi2), [1.0, 2.0, 2.0, 1.0])


def test_rank_key_breaks_ties_only():
    paths = [(10.0, 5.0), (10.0, 2.0), (9.0, 50.0), (10.0, None), (10.0 + 1e-13, 1.0)]
    order = sorted(paths, key=lambda p: rank_key(*p))
    assert order[0] == (9.0, 50.0)  # a better score wins whatever its sensitivity
    assert order[1:] == [(10.0 + 1e-13, 1.0), (10.0, 2.0), (10.0, 5.0), (10.0, None)]
    assert rank_key(10.0, 1.0) < rank_key(10.1, 0.0)
