"""The hand-off of a configuration-graph start to the pose-feedback policy (issue 21: "from
the thesis's Case 1, a strategy that inserts"): the exact model certifies no strategy
along the graph from Case 1 (the hold LP holds the in-hole two-wall states), so the plan
gives the robot the corner-first policy, verified and simulated from Case 1 itself."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from contacts.errors import InputError
from planner.cli import main

ROOT = Path(__file__).resolve().parent.parent
CASE1 = ["SE--/TEy0", "BEy-/TExl", "BEx-/TEx0"]  # the thesis's Case 1 (Fig. 3.10)


def _spec(d: Path) -> Path:
    """thesis-3d with a cheaper graph search (one path, a coarse exact grid): the graph's
    verdict from Case 1 is the same (tests/test_spatial_exact.py asserts it)."""
    raw = yaml.safe_load((ROOT / "configs" / "thesis-3d.yaml").read_text())
    raw["planner"] = {"k_paths": 1, "exact_grid": 11}
    spec = d / "spec.yaml"
    spec.write_text(yaml.safe_dump(raw))
    return spec


@pytest.fixture(scope="module")
def handed(tmp_path_factory):
    d = tmp_path_factory.mktemp("handoff")
    out = d / "p"
    rc = main(["plan", str(_spec(d)), "--start", "thesis", "-o", str(out), "--quiet",
               "--no-figures", "--no-verify"])
    return rc, out, yaml.safe_load((out / "report.yaml").read_text())


def test_the_graph_report_is_kept_and_its_start_handed_over(handed):
    rc, out, rep = handed
    assert rc == 0  # not verified (--no-verify): the status says so
    graph = yaml.safe_load((out / "graph" / "report.yaml").read_text())
    assert graph["strategy"]["formulation"] == "exact" and graph["status"]["certified"] is False
    assert (out / "graph" / "report.md").is_file()
    ic = rep["initial_condition"]
    assert ic["given"] is True and ic["configuration"] == ",".join(CASE1)
    assert ic["start_contacts_accepted"] == CASE1
    assert ic["pose"] == graph["initial_condition"]["pose"]  # the trials draw around Case 1
    assert ic["thesis"].startswith("thesis Case 1")
    assert ic["pivot_start"]["configuration"] == "SE--/C00" and ic["family"]["corner"] == "C00"
    gs = rep["graph_search"]
    assert gs["why"] == graph["status"]["why"] and gs["chosen_path"][0] == ",".join(CASE1)
    assert "not verified" in rep["status"]["verdict"]


def test_the_pivot_from_a_given_start_is_certified_in_part_only(handed):
    _, out, rep = handed
    st = rep["status"]
    k = [s["name"] for s in rep["strategy"]["steps"]].index("pivot") + 1
    assert k not in st["certified_steps"] and k in st["partly_certified_steps"]
    assert "given start" in rep["strategy"]["steps"][k - 1]["certified_by"]
    assert "in part" in st["verdict"]
    md = (out / "report.md").read_text()
    assert "## Start (given)" in md and "graph/report.yaml" in md and "## Pivot start family" in md


def test_from_case_1_the_handed_over_policy_inserts(handed):
    """Outcome test (inserted: in the hole at the goal depth), on seed 5, which neither the
    plan's verification nor its refinement uses: every start is drawn around Case 1 and
    begins in its three contacts; the policy inserts from (nearly) all of them, and the
    thesis's robot wrench and the straight push from none."""
    _, out, _ = handed
    assert main(["simulate", str(out), "--trials", "8", "--seed", "5", "--quiet"]) == 0
    summary = yaml.safe_load((out / "simulation.yaml").read_text())["summary"]
    ours = summary["planner strategy"]
    assert ours["starts_in_planned_configuration"] == 8
    assert ours["inserted"] >= 7
    assert summary["straight push"]["inserted"] <= 1


def test_at_friction_x13_the_recovery_brings_back_a_peg_stopped_on_the_rim(handed):
    """Outcome test at the envelope corner friction x 1.3, seed 5 (not the plan's): from Case
    1 the pivot ends with the peg nearly upright on the far rim edges, where the re-aim's
    force is inside the rim's friction cone.  With the report's recovery (re-tilt, pivot
    again) the policy inserts; the same starts with the recovery taken out time out."""
    import dataclasses

    from contacts.robot import robot_from_spec
    from planner.feasibility.sim.envelope import CORNER_STREAM, on_robot
    from planner.feasibility.sim.report_io import load_report
    from planner.feasibility.sim.trials import run_trial
    from planner.pipelines.simulate import _trial_plan

    _, out, _ = handed
    rep = load_report(str(out))
    plan = _trial_plan(rep, 5)
    steps = plan.strategies[0][1]
    cond = dict(robot_from_spec(rep.spec).corners())["friction_factor 1.3"]
    runs = {}
    for name, st in (("with", steps), ("without", [dataclasses.replace(s, on_stall=None)
                                                    for s in steps])):
        p = on_robot(dataclasses.replace(plan, strategies=[("planner strategy", st)]), cond,
                     plan.geom.mu, CORNER_STREAM)
        runs[name] = [run_trial(p, i)["runs"]["planner strategy"] for i in range(8)]
    inserted = {k: sum(r["outcome"] == "inserted" for r in v) for k, v in runs.items()}
    assert inserted["with"] >= 7 and inserted["without"] <= 3
    assert any(r["recoveries"] > 0 and r["outcome"] == "inserted" for r in runs["with"])
    assert all(r["recoveries"] == 0 for r in runs["without"])


def test_graph_only_keeps_the_graph_verdict(tmp_path):
    out = tmp_path / "g"
    assert main(["plan", str(_spec(tmp_path)), "--start", "thesis", "-o", str(out), "--quiet",
                 "--no-figures", "--graph-only"]) == 3
    rep = yaml.safe_load((out / "report.yaml").read_text())
    assert rep["status"]["certified"] is False and "graph_search" not in rep
    assert not (out / "graph").exists()


def test_graph_only_is_refused_where_there_is_no_graph(tmp_path, capsys):
    assert main(["plan", "thesis-3d", "-o", str(tmp_path / "c"), "--graph-only"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--graph-only" in err and "graph pipeline" in err
    assert not (tmp_path / "c").exists()
    from planner.api import plan

    with pytest.raises(InputError, match="graph_only"):
        plan("thesis-3d", start="thesis", graph_only="no")
