"""``--engine`` on the command line, the API and the sweep: the two engines' results side by
side in the report, the options refused in one line, and the verdict over both engines."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
import yaml
from conftest import ROOT, plan_shipped

from planner.cli import main

pytest.importorskip("pydrake")
pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def planar_report(tmp_path_factory) -> Path:
    return plan_shipped(tmp_path_factory, "planar-thesis.yaml")


def _copy(report: Path, tmp_path: Path) -> Path:
    import shutil

    out = tmp_path / "r"
    shutil.copytree(report, out)
    return out


def test_simulate_engine_both_reports_the_engines_side_by_side(planar_report, tmp_path, capsys):
    out = _copy(planar_report, tmp_path)
    assert main(["simulate", str(out), "--trials", "2", "--seed", "5", "--engine", "both",
                 "--quiet", "--workers", "1"]) == 0
    said = capsys.readouterr().out
    assert "Drake: " in said and "on the same starts" in said and "agree on" in said
    sim = yaml.safe_load((out / "report.yaml").read_text())["simulation"]
    second = sim["second_engine"]
    assert second["engine"] == "drake" and second["trials"] == 2
    mujoco_row = sim["summary"]["planner strategy"]
    assert second["first_engine_on_the_same_starts"]["inserted"] == mujoco_row["inserted"]
    assert second["same_outcome"] + len(second["disagreements"]) == 2
    assert sim["settings"]["drake"]["discrete_contact_approximation"] == "lagged"
    assert "--engine both" in sim["command"]
    md = (out / "simulation.md").read_text()
    assert "two engines (MuJoCo and Drake)" in md and "| Drake |" in md
    assert "the last panel the planner's strategy in Drake" in md  # the depth plot's Drake panel
    assert "## Simulated trials (MuJoCo and Drake)" in (out / "report.md").read_text()
    # every trial record carries Drake's run of the planner's strategy from its start
    recs = yaml.safe_load((out / "simulation.yaml").read_text())["trial_records"]
    assert all(r["also"]["engine"] == "drake" and r["also"]["run"]["outcome"] for r in recs)


def test_a_second_engine_below_min_rate_exits_3_naming_it():
    from planner.pipelines.simulate import _second_line
    from planner.pipelines.types import ExitCode

    sec = {"engine": "drake", "inserted": 1, "trials": 4, "success_rate": 0.25, "same_outcome": 1,
           "first_engine_on_the_same_starts": {"inserted": 4, "trials": 4}}
    lines = ["files line"]
    assert _second_line(sec, lines, 0.9, ExitCode.OK) == ExitCode.NO_STRATEGY
    assert lines[0].strip().startswith("Drake: 1/4 inserted") and "(MuJoCo 4/4)" in lines[0]
    assert lines[-1].startswith("in Drake the planner strategy inserted in 1 of 4")
    lines = ["files line"]
    assert _second_line(sec, lines, None, ExitCode.OK) == ExitCode.OK  # no --min-rate: a measurement


@pytest.mark.parametrize("argv, field", [
    (["--verify-engine", "both"], "--verify-engine"),          # needs --verify N
    (["--verify", "2", "--verify-engine", "drake"], "--verify-engine"),  # argparse: not a choice
])
def test_plan_refuses_a_verify_engine_it_cannot_use(argv, field, tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        sys.exit(main(["plan", str(ROOT / "configs/planar-thesis.yaml"), "--out", str(tmp_path / "o"),
                       "--no-figures", "--quiet", *argv]))
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) <= 2 and field in err[-1] and "Traceback" not in "".join(err)
    assert not (tmp_path / "o").exists()


def test_simulate_refuses_an_engine_whose_extra_is_missing(planar_report, tmp_path, capsys, monkeypatch):
    out = _copy(planar_report, tmp_path)
    before = (out / "report.yaml").read_bytes()
    monkeypatch.setitem(sys.modules, "pydrake", None)
    assert main(["simulate", str(out), "--trials", "1", "--engine", "drake"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "pip install .[drake]" in err and "--engine" in err
    assert (out / "report.yaml").read_bytes() == before  # nothing written


def test_api_simulate_engine_both_gives_the_second_engine(planar_report, tmp_path):
    from planner import api

    out = _copy(planar_report, tmp_path)
    s = api.simulate(out, trials=1, seed=2, engine="both")
    second = s.second_engine()
    assert second["engine"] == "drake" and second["trials"] == 1
    assert api.simulate(out, trials=1, seed=2).second_engine() is None
    with pytest.raises(Exception) as e:
        api.simulate(out, trials=1, engine="bullet")
    assert "engine" in str(e.value) and "mujoco, drake, both" in str(e.value)


def test_sweep_engine_both_fills_the_drake_columns(tmp_path, capsys):
    import pandas as pd

    out = tmp_path / "sw"
    assert main(["sweep", str(ROOT / "configs/planar-thesis.yaml"), "--vary", "mu=0.9", "--trials", "1",
                 "--engine", "both", "--out", str(out), "--quiet", "--workers", "1"]) == 0
    df = pd.read_csv(out / "table.csv")
    row = df.iloc[0]
    assert row["engine"] == "mujoco" and row["drake_inserted"] in (0, 1)
    assert row["drake_rate"] == row["drake_inserted"] / row["trials"]
    assert yaml.safe_load((out / "sweep.yaml").read_text())["engine"] == "both"
    said = capsys.readouterr().out
    assert f"planner in Drake {100 * row['drake_rate']:.1f} %" in said


def test_simulate_format_json_gives_the_second_engine(planar_report, tmp_path, capsys):
    import json

    out = _copy(planar_report, tmp_path)
    assert main(["simulate", str(out), "--trials", "1", "--engine", "both", "--quiet", "--workers", "1",
                 "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["engine"] == "mujoco"
    second = data["second_engine"]
    assert second["engine"] == "drake" and second["trials"] == 1
    assert second["same_outcome"] + len(second["disagreeing_trials"]) == 1
