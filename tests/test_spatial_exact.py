"""Exact-model regions of the 3-D graph pipeline (planner.spatial.exact.regions and
exact_strategy): the linear map against the damped mode, the confirmed wrench, the default
formulation, the side-by-side report and the exit code when nothing is certified."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import write_edited_report
from hypothesis import given, settings
from hypothesis import strategies as st

from contacts.spatial.contact_frames import contact_frames
from contacts.spatial.coulomb import damped_mode
from contacts.spatial.damped import damped_sliding, damping_metric, evaluate_state, rate_basis
from contacts.spec import load_spec
from planner.cli import main
from planner.spatial.exact import regions as X
from planner.spatial.exact.strategy import blocks_of, samples_between
from planner.spatial.graph.route import Options, plan

ROOT = Path(__file__).resolve().parent.parent
SPEC = load_spec(ROOT / "configs" / "thesis-3d.yaml")
CAP = 3 * SPEC.to_display(SPEC.L + max(SPEC.l, SPEC.w))


@pytest.fixture(scope="module")
def states():
    """The states of the thesis path from Case 1 (planned cheaply: thesis, one path)."""
    _, _, plans, _ = plan(SPEC, Options.from_spec(SPEC, {"formulation": "thesis", "k_paths": 1}))
    return plans[0].states


def _planned(state, g, s):
    """A wrench whose fixed-direction mode has normal forces g and rates s r_int."""
    K, c, r_int, _ = X.linear_map(state.pose, state.rates, SPEC)
    x = np.concatenate([np.asarray(g, float)[:c], s * r_int])
    return -np.linalg.solve(K, x), x, c, r_int


def _friction_dirs(state, r_int):
    _T, VEL = rate_basis(state.pose, tuple(state.rates), SPEC)
    vh = np.einsum("j,jnd->nd", r_int, VEL)
    return vh / np.linalg.norm(vh, axis=1, keepdims=True)


@pytest.mark.parametrize("k", [0, 2, 5])
def test_linear_map_is_the_damped_mode_where_every_contact_slides_as_planned(states, k):
    s = states[k]
    W, x, c, r_int = _planned(s, [0.3, 0.4, 0.5, 0.6, 0.7, 0.8], 0.2)
    # the fixed-point solver of the check (exact Coulomb directions) lands on the same mode
    fp = damped_sliding(s.pose, s.rates, SPEC, W)
    assert fp["converged"]
    assert np.allclose(fp["forces"], x[:c], atol=1e-9)
    assert np.allclose(list(fp["rates"].values()), x[c:], atol=1e-9)
    # the complementarity mode (Lemke), friction on the planned sliding lines, agrees to 1e-9:
    # every contact slides in the planned sense with the planned normal forces
    frames = contact_frames(s.pose)
    u = _friction_dirs(s, r_int)
    mode = damped_mode([fr.point / SPEC.scale for fr in frames],
                       [list(fr.normals) if fr.normals is not None else [fr.normal]
                        for fr in frames], SPEC.mu, damping_metric(SPEC), W, edges=list(u))
    assert mode.states == ["slide"] * len(frames)
    g = np.concatenate([m.normal_forces for m in mode.contacts])
    assert np.allclose(g, x[:c], atol=1e-9)
    T, _ = rate_basis(s.pose, tuple(s.rates), SPEC)
    assert np.allclose(mode.twist, -T @ x[c:], atol=1e-9)
    # the check's own test (16-facet friction cone): contacts kept, sliding forward
    ev = evaluate_state(s.pose, s.rates, s.phi, SPEC, W)
    assert ev["contact"] > 0 and ev["sliding"] > 0


@settings(max_examples=15, deadline=None)
@given(g=st.lists(st.floats(0.05, 2.0), min_size=6, max_size=6), s=st.floats(0.01, 1.0),
       scale=st.floats(0.1, 10.0))
def test_linear_map_consistent_and_homogeneous(states, g, s, scale):
    # the mode of W is (g, s r_int), and of scale W it is scale (g, s r_int): the force
    # magnitude is free, the map is linear in the wrench
    st0 = states[0]
    W, x, c, _ = _planned(st0, g, s)
    K, *_ = X.linear_map(st0.pose, st0.rates, SPEC)
    assert np.allclose(-K @ (scale * W), scale * x, atol=1e-9 * scale)
    fp = damped_sliding(st0.pose, st0.rates, SPEC, scale * W)
    assert np.allclose(fp["forces"], scale * x[:c], rtol=1e-8, atol=1e-9)


def test_region_constraints_are_the_linear_map(states):
    # a wrench's constraint values are g - t, progress - t, ... at t: G m + a t <= H f
    es = X.exact_state(states[0], SPEC)
    W, x, c, r_int = _planned(states[0], [0.3, 0.4, 0.5], 0.2)
    f = W[:3]
    n = np.linalg.norm(f)
    lhs = es.G @ (W[3:] / n)
    rhs = es.H @ (f / n)
    expr = rhs - lhs  # = every row's expression (g_q, progress, slip) per unit force
    assert np.allclose(expr[:c], x[:c] / n, atol=1e-9)
    assert expr[c] == pytest.approx(0.2 / n, abs=1e-9)
    assert np.all(expr[c + 1:] > 0)  # the rates are the planned ones: no slip deviation


def test_a_non_empty_region_gives_a_wrench_that_passes_the_check_tests(states):
    A, B = X.exact_grid(11)
    es = [X.exact_state(s, SPEC) for s in states[:2]]  # Case 1: start and event state
    assert (X.alone(es[0], A, B, CAP) > 0).any()
    w = X.best_exact(es, A, B, CAP, SPEC)
    assert w is not None and w.margin > 0
    for s in states[:2]:
        ev = evaluate_state(s.pose, s.rates, s.phi, SPEC, w.W)
        assert ev["contact"] >= 0 and ev["hold"] == "no" and ev["sliding"] > 0
        K, c, r_int, _ = X.linear_map(s.pose, s.rates, SPEC)
        x = -K @ w.W
        assert x[:c].min() >= w.margin - 1e-9 and x[c:] @ r_int >= w.margin - 1e-9


def test_samples_follow_the_straight_line_between_states(states):
    f, last = blocks_of(states)[0]
    assert last > f
    sm = samples_between(states[f], states[f + 1], 3)
    names = states[f].pose.config.unknowns
    ind = states[f].independent
    va = np.array([states[f].pose.x[names.index(n)] for n in ind])
    vb = np.array([states[f + 1].pose.x[names.index(n)] for n in ind])
    for q, m in enumerate(sm, 1):
        v = np.array([m.pose.x[names.index(n)] for n in ind])
        assert np.allclose(v, va + q / 4 * (vb - va), atol=1e-12)
        assert m.rates == states[f].rates and m.pose.residual_norm < 1e-9


def test_default_formulation_is_exact_and_thesis_stays_selectable():
    assert Options().formulation == "exact"
    assert Options.from_spec(SPEC).formulation == "exact"
    assert Options.from_spec(SPEC, {"formulation": "thesis"}).formulation == "thesis"
    assert Options.from_spec(SPEC, {"formulation": "lp"}).formulation == "lp"


@pytest.fixture(scope="module")
def exact_report(tmp_path_factory):
    d = tmp_path_factory.mktemp("exact3d")
    raw = yaml.safe_load((ROOT / "configs" / "thesis-3d.yaml").read_text())
    raw["planner"] = {"k_paths": 1, "exact_grid": 11}
    spec = d / "spec.yaml"
    spec.write_text(yaml.safe_dump(raw))
    rc = main(["plan", str(spec), "--start", "thesis", "-o", str(d / "p"), "--quiet",
               "--no-figures", "--graph-only"])  # the graph's own verdict, no hand-off
    return rc, d / "p", yaml.safe_load((d / "p" / "report.yaml").read_text())


def test_nothing_certified_exits_3_and_says_where(exact_report):
    rc, out, rep = exact_report
    st_ = rep["strategy"]
    assert st_["formulation"] == "exact" and not st_["complete"]
    assert rc == 3
    assert rep["status"]["certified"] is False
    why = rep["status"]["why"]
    assert why.startswith("state") and ("fails" in why or "constraint" in why or "keeps" in why)
    md = (out / "report.md").read_text()
    assert "not certified" in md and why in md


def test_report_shows_both_verdicts_side_by_side(exact_report):
    _, out, rep = exact_report
    sb = rep["verdicts_side_by_side"]
    assert "necessary" in sb["necessary_not_sufficient"]
    assert "not a sufficient" in sb["necessary_not_sufficient"]
    assert len(sb["states"]) == len(rep["chosen_path"]["states"])
    for s in sb["states"]:
        assert set(s) >= {"exact", "thesis"}
    for k, s in enumerate(sb["steps"]):
        assert s["exact"]["confirmed_at_states"] is True  # a step is written when confirmed
        assert s["exact"]["certified"] is s["followable"]
        assert s["thesis"]["verdict"] in ("passes", "fails", "undefined")
        assert s["segment"] == rep["strategy"]["steps"][k]["segment"]
    assert sb["thesis_formulation_alone"]["complete"] in (True, False)
    md = (out / "report.md").read_text()
    assert "## Verdicts side by side" in md and "necessary" in md


def test_check_certifies_what_the_exact_plan_certified(exact_report, tmp_path):
    # Every configuration the exact strategy covers, cut out as its own report: check's
    # dense certification (100 samples per segment in the CLI; 20 here) must agree, exit 0.
    _, out, rep = exact_report
    steps = rep["strategy"]["steps"]
    assert steps, "the exact plan certifies at least its first step"
    # keep the steps (whole configurations, all states confirmed) up to the first one whose
    # path between states check cannot follow (the report says which)
    keep = []
    for k, s in enumerate(steps):
        ok = rep["verdicts_side_by_side"]["steps"][k].get("followable", True)
        if not ok:
            break
        keep.append(s)
    assert keep
    last = keep[-1]["segment"][1]
    cut = dict(rep)
    cut["chosen_path"] = {**rep["chosen_path"], "states": rep["chosen_path"]["states"][:last + 1]}
    cut["strategy"] = {**rep["strategy"], "steps": keep}
    d = tmp_path / "cut"
    d.mkdir()
    write_edited_report(d / "report.yaml", cut)
    (d / "report.md").write_text("# cut\n")
    assert main(["check", str(d), "--samples", "20", "--quiet"]) == 0


def test_thesis_formulation_keeps_its_report(tmp_path):
    out = tmp_path / "t"
    assert main(["plan", "thesis-3d", "--start", "thesis", "--formulation", "thesis", "-o",
                 str(out), "--quiet", "--no-figures"]) == 0
    rep = yaml.safe_load((out / "report.yaml").read_text())
    assert rep["strategy"]["formulation"] == "thesis" and rep["strategy"]["complete"]
    assert "verdicts_side_by_side" not in rep
    assert rep["status"]["verdict"].startswith("certified by the thesis's sliding model only")
    assert math.isfinite(rep["strategy"]["steps"][0]["margin"])


def test_why_not_names_the_state_and_the_constraint(states):
    # a normal-force row made impossible (t <= 0): the reason says "keeps every contact" and
    # names the contact; the progress family is named when only it is impossible
    from planner.spatial.exact.strategy import why_not

    A, B = X.exact_grid(7)
    es = X.exact_state(states[0], SPEC)
    nf = [q for q, (fam, _) in enumerate(es.labels) if fam == "normal force"]
    bad = X.ExactState(es.state, es.K, es.c, es.labels, es.G.copy(), es.H.copy(), es.a)
    bad.G[nf[0]] = 0.0
    bad.H[nf[0]] = 0.0  # "t <= 0": contact 1 cannot keep a force >= a margin > 0
    msg = why_not(bad, A, B, CAP)
    assert "no wrench keeps every contact" in msg and "contact 1" in msg
    pr = [q for q, (fam, _) in enumerate(es.labels) if fam == "progress"]
    slow = X.ExactState(es.state, es.K, es.c, es.labels, es.G.copy(), es.H.copy(), es.a)
    slow.G[pr], slow.H[pr] = 0.0, 0.0
    assert "progress constraint" in why_not(slow, A, B, CAP)
