"""End to end: `chamferless plan` and `chamferless study` on the shipped planar specs.

The report's claims are recomputed here from the mechanics (not read back
from the report): the wrench is re-checked against freshly built states.
"""

import math
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from contacts.planar.model import planar_state, tilt_range
from contacts.planar.statics import Region, state_constraints
from contacts.spec import load_spec, spec_from_dict
from planner.cli import main

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def thesis_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("plan") / "out"
    assert main(["plan", str(ROOT / "configs/planar-thesis.yaml"), "--out", str(out), "--quiet",
                 "--formulation", "thesis"]) == 0
    return out


def test_writes_three_kinds_of_artefact(thesis_run):
    names = {p.name for p in thesis_run.iterdir()}
    assert {"report.yaml", "report.md", "corner_crossing.png", "path_intersection.png"} <= names
    rep = yaml.safe_load((thesis_run / "report.yaml").read_text())
    for f in rep["figures"]:
        assert (thesis_run / f).stat().st_size > 1000


def test_rerun_is_byte_identical(thesis_run, tmp_path):
    out = tmp_path / "again"
    assert main(["plan", str(ROOT / "configs/planar-thesis.yaml"), "--out", str(out), "--quiet",
                 "--no-figures", "--formulation", "thesis"]) == 0
    # without figures the figure list differs; compare everything else byte for byte
    a = (out / "report.yaml").read_text().split("figures:")[0]
    b = (thesis_run / "report.yaml").read_text().split("figures:")[0]
    assert a == b
    out = tmp_path / "again2"
    assert main(["plan", str(ROOT / "configs/planar-thesis.yaml"), "--out", str(out), "--quiet",
                 "--formulation", "thesis"]) == 0
    for name in ("report.yaml", "report.md"):
        assert (out / name).read_bytes() == (thesis_run / name).read_bytes()


def test_corner_crossing_alpha_limits_match_analysis(thesis_run):
    """μ = 0.9: α-limits [arctan μ, arctan 1/μ]; 1e-6 covers the report's 10 digits."""
    rep = yaml.safe_load((thesis_run / "report.yaml").read_text())
    lo, hi = rep["corner_crossing"]["alpha_limits"]
    assert lo == pytest.approx(math.atan(0.9), abs=1e-6)
    assert hi == pytest.approx(math.atan(1 / 0.9), abs=1e-6)
    assert rep["corner_crossing"]["theta_c"] == pytest.approx(math.acos(0.995), abs=1e-9)


def test_wrench_inside_every_state_recomputed(thesis_run):
    rep = yaml.safe_load((thesis_run / "report.yaml").read_text())
    spec = spec_from_dict(rep["spec"])
    assert rep["strategy"]["exists"] is True
    w = rep["strategy"]["steps"][0]["wrench"]
    alpha, m = w["alpha"], w["m_over_f"] * spec.scale
    states = rep["chosen_path"]["state_list"]
    assert states[0]["configuration"] == "3" and states[-1]["configuration"] == "5"
    tc = spec.theta_c
    tilts3 = [s["tilt"] for s in states if s["configuration"] == "3"]
    tilts5 = [s["tilt"] for s in states if s["configuration"] == "5"]
    assert min(tilts3) == pytest.approx(tc, abs=1e-9) and max(tilts5) == pytest.approx(tc, abs=1e-9)
    for s in states:
        lo, hi = tilt_range(s["configuration"], spec)  # the report rounds θc to 10 digits
        st = planar_state(s["configuration"], min(max(s["tilt"], lo), hi), spec)
        r = Region(state_constraints(st, spec.mu), math.inf)
        assert bool(r.contains(alpha, m)), s["configuration"]
    # and it is not a trivially safe wrench: a straight push fails the first state
    st = planar_state("3", states[0]["tilt"], spec)
    assert not bool(Region(state_constraints(st, spec.mu), math.inf).contains(0.0, 0.0))


def test_passive_spec_plans_and_maps_linkage(tmp_path):
    out = tmp_path / "p"
    assert main(["plan", str(ROOT / "configs/planar-passive.yaml"), "--out", str(out), "--quiet",
                 "--formulation", "thesis"]) == 0
    rep = yaml.safe_load((out / "report.yaml").read_text())
    pm = rep["passive_mechanism"]
    assert 0 < pm["fraction_in_corner_crossing_region"] < 1
    assert "passive_linkage.png" in rep["figures"]
    spec = load_spec(ROOT / "configs/planar-passive.yaml")
    assert spec.D - spec.d == pytest.approx(0.002 * 0.0254, rel=1e-9)


def test_study_mu(tmp_path):
    out = tmp_path / "s"
    assert main(["study", str(ROOT / "configs/planar-thesis.yaml"), "--vary", "mu=0.1:1.0:0.3",
                 "--out", str(out), "--quiet"]) == 0
    doc = yaml.safe_load((out / "study.yaml").read_text())
    areas = [r["area"] for r in doc["values"]]
    assert [r["mu"] for r in doc["values"]] == [0.1, 0.4, 0.7, 1.0]
    assert all(a > b for a, b in zip(areas, areas[1:], strict=False)) and areas[-1] == 0
    assert {"study_regions.png", "study_area.png"} <= {p.name for p in out.iterdir()}


@pytest.mark.parametrize("vary", ["speed=1:2:1", "mu=1:0:0.1", "mu=0:1", "mu=0:1:0", "L=a:b:c"])
def test_study_bad_vary(vary, tmp_path, capsys):
    rc = main(["study", str(ROOT / "configs/planar-thesis.yaml"), "--vary", vary,
               "--out", str(tmp_path / "s")])
    assert rc == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert not (tmp_path / "s").exists()


def test_console_script_no_traceback(tmp_path):
    bad = ROOT / "tests/specs/planar_bad/hole_narrower.yaml"
    r = subprocess.run([sys.executable, "-m", "planner.cli", "plan", str(bad), "--out",
                        str(tmp_path / "o")], capture_output=True, text=True)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and r.stderr.count("\n") == 1
    assert r.stderr.startswith("chamferless: error: hole.width:")


def test_refinement_adds_states_and_is_reported():
    from planner.planar.thesis.report import build_report
    from planner.planar.thesis.single_wrench import plan_planar

    spec = load_spec(ROOT / "configs/planar-thesis.yaml")
    extra = [{"configuration": "3", "tilt": 0.123456}, {"configuration": "5", "tilt": 0.0654321}]
    res = plan_planar(spec, refinement={"source": "x/report.yaml", "extra_states": extra})
    tilts = {(es.state.label, round(es.state.tilt, 7)) for es in res.chosen.states}
    assert ("3", 0.123456) in tilts and ("5", 0.0654321) in tilts
    order = [es.state.tilt for es in res.chosen.states if es.state.label == "3"]
    assert order == sorted(order, reverse=True)
    rep = build_report(res, [])
    assert rep["refined_from"]["extra_states"][0] == {"configuration": "3", "tilt": 0.123456}


def test_report_states_the_stricter_hold_check(thesis_run):
    from contacts.planar.statics import hold_cone

    rep = yaml.safe_load((thesis_run / "report.yaml").read_text())
    spec = spec_from_dict(rep["spec"])
    hs = rep["strategy"]["static_hold_check"]
    w = rep["strategy"]["steps"][0]["wrench"]
    n = 0
    for s in rep["chosen_path"]["state_list"]:
        lo, hi = tilt_range(s["configuration"], spec)
        st = planar_state(s["configuration"], min(max(s["tilt"], lo), hi), spec)
        n += bool(hold_cone(st, spec.mu).holds(w["alpha"], w["m_over_f"] * spec.scale))
    assert hs["states_where_the_peg_can_stick"] == n


def test_thesis_report_names_fig_2_8_beside_the_configurations(thesis_run):
    from contacts.thesis_labels import thesis_label

    rep = yaml.safe_load((thesis_run / "report.yaml").read_text())
    for p in rep["candidate_paths"]:
        assert p["thesis"] == [thesis_label(c) for c in p["configurations"]]
    assert rep["configurations"]["5'"]["thesis"] == (
        "thesis Fig. 2.8, configuration 5'; equilibrium Fig. 2.14 mirrored")
    assert rep["configurations"]["3"]["contacts"] == ["FB/CL", "FR/CR"]
