"""``chamferless check`` / ``simulate`` end to end on the planar thesis spec (few trials)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import plan_shipped, write_edited_report

from planner.cli import main

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    return plan_shipped(tmp_path_factory, "planar-thesis.yaml")


def test_check_writes_verdict(report, tmp_path, capsys):
    rep = tmp_path / "r"
    shutil.copytree(report, rep)
    rc = main(["check", str(rep), "--samples", "50"])
    data = yaml.safe_load((rep / "report.yaml").read_text())
    assert data["certification"]["verdict"] in ("certified", "not certified")
    assert rc == (0 if data["certification"]["verdict"] == "certified" else 3)
    assert (rep / "certification.yaml").exists()
    assert "Dense quasi-static certification" in (rep / "report.md").read_text()


def test_bad_input_one_line_exit_2(report, tmp_path):
    for argv in (["simulate", str(report), "--trials", "0"],
                 ["check", str(tmp_path / "missing")]):
        r = subprocess.run([sys.executable, "-m", "planner.cli", *argv], capture_output=True,
                           text=True, cwd=ROOT)
        assert r.returncode == 2
        assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr


def test_simulate_small(report, tmp_path):
    pytest.importorskip("mujoco")
    rep = tmp_path / "r"
    shutil.copytree(report, rep)
    before = set(p.name for p in rep.iterdir())
    assert main(["simulate", str(rep), "--trials", "2", "--seed", "3", "--quiet"]) == 0
    sim = yaml.safe_load((rep / "report.yaml").read_text())["simulation"]
    assert set(sim["summary"]) == {"planner strategy", "thesis robot wrench", "straight push"}
    assert all(row["trials"] == 2 for row in sim["summary"].values())
    assert sim["seed"] == 3
    new = set(p.name for p in rep.iterdir()) - before
    assert new == {"simulation.yaml", "simulation.md", "depth_vs_time.png"}


def test_same_results_whatever_the_workers(report):
    pytest.importorskip("mujoco")
    from planner.feasibility.sim.model import geometry
    from planner.feasibility.sim.report_io import load_report
    from planner.feasibility.sim.settings import SimSettings
    from planner.feasibility.sim.trials import TrialPlan, run_trials
    from planner.pipelines.simulate import PLANNER

    rep = load_report(str(report))
    plan = TrialPlan(geometry(rep.spec, rep.goal_depth), SimSettings(timeout=0.2),
                     ((PLANNER, tuple(rep.steps)),), rep.start, rep.goal_depth,
                     rep.spec.uncertainty, 0.02, 7)
    a = run_trials(plan, 2, workers=1, progress=False)
    b = run_trials(plan, 2, workers=2, progress=False)
    assert a == b


@pytest.mark.parametrize("edit, field", [
    (lambda st: st[0].update(switch_condition={"low_corner_depth": -1.0}), "low_corner_depth"),
    (lambda st: st[0].update(switch_condition=None), "switch_condition"),
    (lambda st: st[0].update(branch="yes"), "branch"),
])
def test_damaged_branch_step_is_refused_in_one_line(tmp_path, edit, field):
    """A report whose branch step has no switch, or a negative low-corner depth, is bad
    input for simulate: exit 2, one line naming the field."""
    out = tmp_path / "p"
    # exit 3: certified at the nominal robot only, not over the default envelope (issue 20)
    assert main(["plan", str(ROOT / "configs/planar-thesis.yaml"), "-o", str(out), "--quiet",
                 "--no-figures"]) == 3
    data = yaml.safe_load((out / "report.yaml").read_text())
    assert data["strategy"]["steps"][0]["branch"] is True
    edit(data["strategy"]["steps"])
    write_edited_report(out / "report.yaml", data)
    r = subprocess.run([sys.executable, "-m", "planner.cli", "simulate", str(out), "--trials", "1"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and field in r.stderr


def test_damaged_continuous_rule_is_refused(tmp_path):
    """A 3-D pose rule whose ``continuous`` is not a boolean is bad input (exit 2)."""
    out = tmp_path / "c"
    assert main(["plan", "loose-3d", "-o", str(out), "--quiet", "--no-verify"]) == 0
    data = yaml.safe_load((out / "report.yaml").read_text())
    rule = data["strategy"]["steps"][1]["rule"]
    assert rule["continuous"] is True and rule["k_lean"] > 0
    rule["continuous"] = "yes"
    write_edited_report(out / "report.yaml", data)
    r = subprocess.run([sys.executable, "-m", "planner.cli", "simulate", str(out), "--trials", "1"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and "continuous" in r.stderr and "Traceback" not in r.stderr
