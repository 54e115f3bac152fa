"""The exact damped-Coulomb formulation (contacts.planar.exact, planar_motion, planar_steps)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import write_edited_report
from hypothesis import given, settings
from hypothesis import strategies as st

from contacts.planar.exact import (
    Motion,
    admittance_from_spec,
    hold_escape,
    solve_modes,
    state_from_planar,
    state_margin,
    wrench_rows,
)
from contacts.planar.model import corner_crossing_tilt, planar_state
from contacts.planar.motion import fr_cr_modes
from contacts.planar.statics import static_hold
from contacts.spec import load_spec
from planner.feasibility.check.planar import damped_sliding, damping_metric
from planner.planar.thesis.strategy import goal_tilt

ROOT = Path(__file__).resolve().parents[1]
SPEC = load_spec(ROOT / "configs/planar-thesis.yaml")
ELL = SPEC.L + SPEC.d


def test_default_admittance_is_todays_metric():
    assert np.allclose(admittance_from_spec(SPEC).matrix(), damping_metric(SPEC))


@settings(max_examples=60, deadline=None)
@given(st.floats(0.11, 0.3), st.floats(-1.4, 1.4), st.floats(-12.0, 12.0))
def test_two_contact_mode_matches_check(tilt, alpha, m_in):
    """The vectorised mode solver and check's damped_sliding give the same sliding mode."""
    ps = planar_state("3", tilt, SPEC)
    m = m_in * SPEC.scale
    ref = damped_sliding(ps, SPEC, alpha, m, +1)
    res = solve_modes(state_from_planar(ps, SPEC), SPEC.mu, damping_metric(SPEC), wrench_rows(alpha, m))
    if ref["slides"]:
        assert res.found[0]
        assert np.allclose(res.forces[0], ref["forces"], atol=1e-9)
        assert np.allclose(res.twist[0], ref["twist"], atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(st.floats(0.01, 0.3), st.floats(0.01, 0.3), st.floats(-1.4, 1.4), st.floats(-12.0, 12.0))
def test_one_contact_modes_dissipate_and_match_batch(tilt, l_in, alpha, m_in):
    """Power balance W·V = Vᵀ C V + μ f |v_t| (sliding) or Vᵀ C V (sticking), and the batched
    FR/CR solver of the turn agrees with the general one."""
    l = l_in * SPEC.scale
    es = state_from_planar(planar_state("2", tilt, SPEC, l), SPEC)
    C = damping_metric(SPEC)
    W = wrench_rows(alpha, m_in * SPEC.scale)
    res = solve_modes(es, SPEC.mu, C, W)
    b = fr_cr_modes(np.array([l]), W, SPEC, admittance_from_spec(SPEC))
    assert res.found[0] == b.found[0]
    if not res.found[0]:
        return
    V = res.twist[0]
    assert np.allclose(V, b.V[0], atol=1e-9)
    c = es.contacts[0]
    vt = float(c.tangent @ (np.array([V[0] - V[2] * c.point[1], V[1] + V[2] * c.point[0]])))
    friction = SPEC.mu * res.forces[0, 0] * abs(vt) if res.kind[0] == 1 else 0.0
    assert W[0] @ V == pytest.approx(V @ C @ V + friction, rel=1e-7, abs=1e-12)


@settings(max_examples=80, deadline=None)
@given(st.floats(0.11, 0.3), st.floats(-1.4, 1.4), st.floats(-12.0, 12.0))
def test_hold_polytope_matches_the_lp(tilt, alpha, m_in):
    """hold_escape > 0 exactly when the LP with the bound per unit load cannot hold."""
    ps = planar_state("3", tilt, SPEC)
    m = m_in * SPEC.scale
    e = hold_escape(state_from_planar(ps, SPEC), SPEC.mu, wrench_rows(alpha, m), ELL)[0]
    if abs(e) < 1e-7:
        return  # on the boundary: either answer
    norm = math.hypot(1.0, m / ELL)
    held = static_hold(ps.contacts, SPEC.mu, alpha, m, force_bound=10.0 * norm)["holds"]
    assert (e > 0) == (not held)


def test_wedging_zone_of_configuration_5_holds_every_wrench():
    """In 5 with contact height below μ·d no wrench escapes the hold (thesis §2.2.2); above it
    (near the goal) some do."""
    tc = corner_crossing_tilt(SPEC)
    rng = np.random.default_rng(0)
    W = wrench_rows(rng.uniform(-1.45, 1.45, 4000), rng.uniform(-12, 12, 4000) * SPEC.scale)
    near = state_from_planar(planar_state("5", 0.9 * tc, SPEC), SPEC)
    assert near.contacts[1].point[1] + SPEC.L < SPEC.mu * SPEC.d  # contact height below μ d
    assert np.all(hold_escape(near, SPEC.mu, W, ELL) <= 1e-12)
    deep = state_from_planar(planar_state("5", goal_tilt(SPEC, 2 * SPEC.d), SPEC), SPEC)
    assert np.any(hold_escape(deep, SPEC.mu, W, ELL) > 0)


def test_check_sliding_accepts_turning_upright_in_2():
    """Configuration 2: a wrench that turns the peg upright about CR passes the progress test
    whatever the sliding sense at the corner (the thesis's fixed sense would refuse a
    pivot or the face sliding up)."""
    es = state_from_planar(planar_state("2", 0.05, SPEC, 0.08 * SPEC.scale), SPEC)
    W = wrench_rows(0.45, 8 * SPEC.scale)
    tot, det = state_margin(es, Motion("turn-upright"), SPEC, admittance_from_spec(SPEC), W, 0.02,
                            detail=True)
    assert det["mode"][0] in (1, 2) and tot[0] > 0
    # the opposite moment tips the peg over: refused
    assert state_margin(es, Motion("turn-upright"), SPEC, admittance_from_spec(SPEC),
                        wrench_rows(0.45, -8 * SPEC.scale), 0.02)[0] < 0


@pytest.fixture(scope="module")
def exact_plan():
    from planner.planar.exact.steps import plan_exact

    return plan_exact(SPEC)


def test_plan_avoids_the_wedging_zone_and_switches_on_tilt(exact_plan):
    p = exact_plan
    assert not p.segments["5 slide"].certifiable  # 3 -> 5 runs through the wedging zone
    # the branch for starts on the top surface (configuration 1) comes first
    assert p.chosen_path == ["1 slide", "2 drop", "3 slide", "2 turn", "upright push"]
    assert [s.segments for s in p.steps] == [["1 slide"], ["2 drop"], ["3 slide", "2 turn"],
                                             ["upright push"]]
    assert [s.branch for s in p.steps] == [True, True, False, False]
    ts = goal_tilt(SPEC, max(SPEC.mu * SPEC.d, SPEC.d))
    assert p.opts.switch_tilt == pytest.approx(ts)  # the turn is certified down to θg
    sw = p.steps[2].switch
    # the sensed switch leads θg so as to centre on upright the residual band of every robot of
    # the declared envelope (run-on over latency and response time, the sensing interval, noise)
    lo, hi = sw["residual_band"]
    assert sw["tilt_below"] > ts and sw["run_on"] > 0 and sw["speed"] in (1.0, 0.5, 0.25, 0.125)
    assert lo == pytest.approx(-hi)
    assert -sw["residual_bound"] < lo < 0 < hi < sw["residual_bound"]
    for s in p.steps:
        assert s.interval is not None and s.interval[0] <= s.m <= s.interval[1]
        assert abs(s.m) <= p.opts.m_limit


def test_step_figures_mark_where_the_cap_cuts_the_region(exact_plan, tmp_path):
    """planar-thesis: the turn's region reaches the robot's 12 in M/F cap and its figure says
    so; the others lie inside the grid and are small, so they get a zoom panel instead."""
    from planner.planar.exact.figures import all_figures, step_view

    views = [step_view(exact_plan, i) for i in range(len(exact_plan.steps))]
    assert [v.clipped for v in views] == [False, False, True, False]
    assert views[2].at_cap and views[2].m[-1] == pytest.approx(12.0)
    caps = [f["caption"] for f in all_figures(exact_plan, tmp_path)]
    assert "by the robot's M/F cap (max_moment_over_force), not by the mechanics" in caps[2]
    assert [("zooms in" in c) for c in caps] == [True, True, False, True]
    assert all((tmp_path / f"step{i}_region.png").stat().st_size > 1000 for i in range(1, 5))


def test_chosen_wrench_is_the_most_robust_sampled(exact_plan):
    """The chosen point's margin is at least that of every point on a coarse check grid."""
    from planner.planar.exact.steps import step_margin_fn

    s = exact_plan.steps[-1]
    f = step_margin_fn(s.segments, SPEC, exact_plan.opts, exact_plan.admittance)
    a = np.linspace(-1.4, 1.4, 15)
    m = np.linspace(-exact_plan.opts.m_limit, exact_plan.opts.m_limit, 15)
    A, M = np.meshgrid(a, m)
    assert f(A.ravel(), M.ravel()).max() <= s.margin + 1e-12
    assert f(s.alpha, s.m)[0] == pytest.approx(s.margin)


def test_cli_plan_exact_is_default_and_check_certifies(tmp_path):
    from planner.cli import main

    out = tmp_path / "p"
    # exit 3: certified at the nominal robot only, not over the default envelope (issue 20)
    assert main(["plan", str(ROOT / "configs/planar-thesis.yaml"), "--out", str(out), "--quiet"]) == 3
    rep = yaml.safe_load((out / "report.yaml").read_text())
    assert rep["formulation"] == "exact" and rep["strategy"]["kind"] == "multi-step"
    main_steps = [st for st in rep["strategy"]["steps"] if not st["branch"]]
    assert main_steps[0]["switch_condition"]["tilt_below"] > 0
    # one region figure per step, listed in report.yaml and embedded in report.md
    figs = [f["file"] for f in rep["figures"]]
    assert figs == [f"step{i + 1}_region.png" for i in range(len(rep["strategy"]["steps"]))]
    md = (out / "report.md").read_text()
    assert all((out / f).stat().st_size > 10_000 and f"]({f})" in md for f in figs)
    assert main(["check", str(out)]) == 0
    cert = yaml.safe_load((out / "certification.yaml").read_text())
    assert cert["verdict"] == "certified"
    # a wrench moved outside its admissible interval is refused by check
    rep["strategy"]["steps"][-1]["wrench"]["m_over_f"] = 3 * rep["strategy"]["steps"][-1][
        "admissible_m_over_f_at_alpha"][1]
    write_edited_report(out / "report.yaml", rep)
    assert main(["check", str(out)]) == 3  # not certified: exit 3
    assert yaml.safe_load((out / "certification.yaml").read_text())["verdict"] == "not certified"


def test_no_certified_path_exits_3(tmp_path):
    """A spec whose push cannot be certified (here: the moment limit below the push's band)
    gets a report that says why and exit code 3."""
    from planner.cli import main

    spec = yaml.safe_load((ROOT / "configs/planar-thesis.yaml").read_text())
    spec["robot"] = {"max_moment_over_force": 0.05}
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(spec))
    out = tmp_path / "o"
    assert main(["plan", str(f), "--out", str(out), "--quiet"]) == 3
    rep = yaml.safe_load((out / "report.yaml").read_text())
    assert rep["strategy"]["exists"] is False and "no wrench certifies" in rep["strategy"]["why"]


def test_bad_controller_input_is_exit_2(tmp_path, capsys):
    from planner.cli import main

    spec = yaml.safe_load((ROOT / "configs/planar-thesis.yaml").read_text())
    spec["controller"] = {"rotational_damping_length": -1}
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(spec))
    assert main(["plan", str(f), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("chamferless: error: controller.rotational_damping_length:") and "\n" not in err


def test_switch_latency_model():
    """τ_eff = τ when the inertia length equals the damping length; a pure translation
    relaxes with τ; a slower robot (longer response) switches earlier."""
    from planner.planar.exact.steps import ExactOptions, Latency, switch_rule

    adm = admittance_from_spec(SPEC)
    lat = Latency(0.2, 8e-3, adm.length)
    rate, tau, over = lat.overshoot(np.array([0.3, -0.2, 1.5]), adm)
    assert tau == pytest.approx(8e-3) and over == pytest.approx(rate * 8e-3)
    assert Latency(0.2, 8e-3, 0.01).overshoot(np.array([1.0, 0.0, 0.0]), adm)[1] == pytest.approx(8e-3)
    opts = ExactOptions.from_spec(SPEC)
    W = wrench_rows(np.array([-1.45, 0.45]), np.array([10.5, 8.0]) * SPEC.scale)
    fast = switch_rule(W, SPEC, opts, adm, Latency.from_spec(SPEC))
    slow = switch_rule(W, SPEC, opts, adm, Latency(0.2, 16e-3, (SPEC.L + SPEC.d) / 12 ** 0.5))
    assert np.all(fast["rate"] > 0) and np.all(slow["tilt_below"] > fast["tilt_below"])


def test_branch_for_starts_on_the_top_surface(exact_plan):
    """Starts the ε box puts in configuration 1 get two certified branch steps: VR slides on
    TR toward the hole (switch: the low corner has dropped below the rim), then the peg
    slides down FR over CR (switch: FB meets CL), landing in 3, whose slide is certified from
    the tilts the branch may land at."""
    from planner.planar.exact.segments import BRANCH_DRIFT, DROP_SWITCH_FRACTION, branch_tilts, slide_top

    p = exact_plan
    slide, drop = p.steps[0], p.steps[1]
    assert slide.alpha < 0  # the force pushes toward the hole (left of VR)
    assert slide.switch["low_corner_depth"] == pytest.approx(
        DROP_SWITCH_FRACTION * SPEC.D * math.sin(branch_tilts(SPEC, p.opts)[0]))
    assert drop.switch == {"contacts": ["FB/CL"], "or_tilt_below": corner_crossing_tilt(SPEC)}
    assert slide_top(p.opts) == pytest.approx(p.opts.initial_tilt
                                              + p.opts.eps_tilt * (1 + 2 * BRANCH_DRIFT))
    assert f"{slide_top(p.opts):.6g}" in p.segments["3 slide"].description
    # the slide's wrench, applied in configuration 2, would not be a drop (it pulls FR off CR)
    from planner.planar.exact.segments import evaluate_segment

    W = wrench_rows(slide.alpha, slide.m)
    assert evaluate_segment("2 drop", SPEC, p.opts, p.admittance, W).margin[0] < 0
    assert evaluate_segment("1 slide", SPEC, p.opts, p.admittance, W).margin[0] > 0


@pytest.mark.parametrize("mu, exists", [(1.0, True), (1.1, False)])
def test_no_certified_corner_crossing_at_high_friction(tmp_path, mu, exists):
    """Above μ ≈ 1.03 (planar-thesis; measured by bisection, docs/planar.md) no wrench slides
    the peg in configuration 3 down to the corner crossing: plan says so and exits 3.  Just
    below it (μ = 1.0) a certified strategy exists, so the refusal is the model's, not a
    blanket rule on μ."""
    from planner.cli import main

    spec = yaml.safe_load((ROOT / "configs/planar-thesis.yaml").read_text())
    spec["mu"] = mu
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(spec))
    out = tmp_path / "p"
    rc = main(["plan", str(f), "-o", str(out), "--quiet", "--no-figures"])
    rep = yaml.safe_load((out / "report.yaml").read_text())
    assert rep["strategy"]["exists"] is exists
    assert rc == 3  # certified at the nominal robot only (issue 20), or no strategy
    if not exists:
        assert "corner crossing" in rep["strategy"]["why"]
        assert rep["strategy"]["why"].count("no wrench certifies segment '3 slide'") == 1
        assert "No certified strategy" in (out / "report.md").read_text()


@settings(max_examples=30, deadline=None)
@given(st.floats(0.01, 0.3), st.floats(0.001, 0.06), st.floats(0.3, 3.0), st.floats(0.0, 1.0))
def test_fr_cr_closed_form_equals_the_general_mode_solver(tilt, l_in, ell_over, centre_over):
    """The turn's one-contact mode in closed form (contacts.planar.motion.fr_cr_modes) and
    the general damped Coulomb mode solver (contacts.planar.exact.solve_modes) agree."""
    from contacts.planar.exact import Admittance, Grid, solve_modes
    from contacts.planar.motion import fr_cr_modes

    L = SPEC.L
    adm = Admittance(ell_over * (L + SPEC.d), centre_over * L)
    W = Grid.make(0.3, 21, 21).wrenches()
    l = l_in * SPEC.scale
    es = state_from_planar(planar_state("2", tilt, SPEC, l), SPEC)
    r = solve_modes(es, SPEC.mu, adm.matrix(), W)
    b = fr_cr_modes(np.full(len(W), l), W, SPEC, adm)
    assert (r.kind == b.kind).all()
    assert np.allclose(r.twist[r.found], b.V[b.found], rtol=1e-9, atol=1e-12)
    assert np.allclose(r.forces[r.found, 0], b.f[b.found], rtol=1e-9, atol=1e-12)


def test_verify_falls_back_to_the_next_candidate(tmp_path, monkeypatch):
    """When plan --verify measures that the chosen strategy does not work, the next candidate
    (main-step forces at least AVOID_ALPHA away in α) is planned and verified; the report
    lists every candidate measured.  The measurement is stubbed (fails once, then works) so
    that the fallback itself is what is tested."""
    import planner.pipelines.planar_exact as pe
    from planner.cli import main
    from planner.feasibility.sim.report_io import add_to_report, load_report
    from planner.planar.exact.steps import AVOID_ALPHA

    calls = []
    seeds = []

    def fake_verify(out, request, say, seed=None):
        rep = load_report(str(out))
        ok = len(calls) >= 1
        seeds.append(seed)
        calls.append([st["wrench"]["alpha"] for st in rep.data["strategy"]["steps"]
                      if not st["branch"]])
        add_to_report(rep, "verification", {"check_verdict": "certified", "seed": seed or 1,
                                            "measured_success_rate": 1.0 if ok else 0.5,
                                            "predicted": "x", "verdict": "works" if ok else
                                            "does not work"}, "Verification", "stub")
        return 0 if ok else 3

    monkeypatch.setattr(pe, "verify", fake_verify)
    out = tmp_path / "p"
    # exit 3: certified at the nominal robot, not over the default envelope (issue 20)
    assert main(["plan", str(ROOT / "configs/planar-thesis.yaml"), "-o", str(out), "--quiet",
                 "--no-figures", "--verify", "5"]) == 3
    # candidate 1 fails, candidate 2 works on the verification starts, and is then accepted
    # on fresh ones (seed 2): the starts that chose it do not also accept it
    assert len(calls) == 3 and seeds == [None, None, 2] and calls[2] == calls[1]
    assert all(abs(a - b) >= AVOID_ALPHA for a, b in zip(calls[0], calls[1], strict=True))
    ver = yaml.safe_load((out / "report.yaml").read_text())["verification"]
    assert [c["verdict"] for c in ver["candidates"]] == ["does not work", "works"]
    assert ver["seed"] == 2
    assert "Candidates measured" in (out / "report.md").read_text()
