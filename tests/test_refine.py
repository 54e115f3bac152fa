"""``chamferless plan --refine-from REPORT`` (planner.feasibility.refine)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from contacts.planar.model import tilt_range
from contacts.spec import load_spec
from planner.cli import main
from planner.feasibility.refine import MAX_STATES, TILT_TOL, planar_states

ROOT = Path(__file__).resolve().parent.parent
SPEC = load_spec(str(ROOT / "configs/planar-thesis.yaml"))


def test_planar_states_merge_clip_and_cap():
    lo, hi = tilt_range("3", SPEC)
    fails = [{"configuration": "3", "tilt": -0.15}, {"configuration": "3", "tilt": 0.15 + TILT_TOL / 2},
             {"configuration": "3", "tilt": 10.0}, {"configuration": None, "tilt": 0.1},
             {"configuration": "3", "tilt": float("nan")}]
    out = planar_states(fails, SPEC)
    assert out == [{"configuration": "3", "tilt": 0.15}, {"configuration": "3", "tilt": hi}]
    many = [{"configuration": "3", "tilt": lo + (hi - lo) * k / 200} for k in range(1, 200)]
    got = planar_states(many, SPEC)
    assert len(got) <= MAX_STATES and got[0]["tilt"] == many[0]["tilt"]
    assert got[-1]["tilt"] == many[-1]["tilt"]


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    pytest.importorskip("mujoco")
    out = tmp_path_factory.mktemp("plan") / "p"
    assert main(["plan", str(ROOT / "configs/planar-thesis.yaml"), "--out", str(out),
                 "--no-figures", "--quiet", "--formulation", "thesis"]) == 0
    plain = tmp_path_factory.mktemp("plain") / "p"
    shutil.copytree(out, plain)
    assert main(["simulate", str(out), "--trials", "3", "--seed", "0", "--quiet"]) == 0
    return out, plain


def test_refine_from_planar_adds_failed_states(simulated, tmp_path):
    rep, _ = simulated
    sim = yaml.safe_load((rep / "report.yaml").read_text())["simulation"]
    fails = sim["failures_of_planner_strategy"]["trials"]
    expect = planar_states(fails, SPEC)
    new = tmp_path / "refined"
    assert main(["plan", "--refine-from", str(rep), "--out", str(new), "--no-figures",
                 "--quiet"]) == 0
    data = yaml.safe_load((new / "report.yaml").read_text())
    assert data["refined_from"]["source"] == str(rep / "report.yaml")
    got = data["refined_from"]["extra_states"]
    assert [(e["configuration"], pytest.approx(e["tilt"], abs=1e-9)) for e in expect] == \
        [(e["configuration"], e["tilt"]) for e in got]
    path = set(data["chosen_path"]["configurations"])
    listed = {(s["configuration"], round(float(s["tilt"]), 8)) for s in data["chosen_path"]["state_list"]}
    for e in got:
        if e["configuration"] in path and e["configuration"] in ("3", "5"):
            assert (e["configuration"], round(e["tilt"], 8)) in listed


def test_refine_from_bad_inputs_exit_2(simulated, tmp_path):
    rep, plain = simulated
    cases = [["plan", "--refine-from", str(plain), "--out", str(tmp_path / "a")],
             ["plan", str(ROOT / "configs/thesis-3d.yaml"), "--refine-from", str(rep), "--out",
              str(tmp_path / "b")],
             ["plan", "--out", str(tmp_path / "c")]]
    for argv in cases:
        r = subprocess.run([sys.executable, "-m", "planner.cli", *argv], capture_output=True,
                           text=True, cwd=ROOT)
        assert r.returncode == 2, argv
        assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
        assert not (tmp_path / argv[-1]).exists() or not any(Path(argv[-1]).iterdir())


def test_refine_from_on_a_planar_report_says_it_plans_with_the_thesis_formulation(tmp_path, capsys):
    """The default exact formulation takes no refinement data, so --refine-from switches to
    the thesis's δ model; the run says so instead of switching silently."""
    from planner.cli import main

    out = tmp_path / "p"
    assert main(["plan", "planar-thesis", "-o", str(out), "--quiet", "--no-figures",
                 "--formulation", "thesis"]) == 0
    assert main(["simulate", str(out), "--trials", "2", "-q"]) == 0
    capsys.readouterr()
    main(["plan", "--refine-from", str(out), "-o", str(tmp_path / "r"), "--quiet",
          "--no-figures"])
    said = capsys.readouterr().out
    assert "plans with the thesis formulation" in said and "--formulation" in said
