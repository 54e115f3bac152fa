"""``check`` on a pose-feedback (3-D corner-first) plan, issue 23 item 2: it certifies the
pivot with the exact model, names the other steps simulation only, and exits 0 or 3 --
never 2 for a valid report."""

import math
import shutil

import numpy as np
import pytest
import yaml
from conftest import ROOT, write_edited_report

from planner.cli import main


@pytest.fixture(scope="module")
def plans(tmp_path_factory):
    """Plans of a spec whose pivot stays in one contact (industreal, --no-verify) and one
    where the peg turning about its corner meets the far wall (thesis-3d, the default:
    verified in simulation)."""
    out = {}
    for name, extra in (("industreal", ["--no-verify"]), ("thesis-3d", [])):
        folder = tmp_path_factory.mktemp("pose") / name
        assert main(["plan", str(ROOT / "configs" / f"{name}.yaml"), "-o", str(folder),
                     "--quiet", "--no-figures", *extra]) == 0
        out[name] = folder
    return out


def _copy(src, tmp_path):
    dst = tmp_path / src.name
    shutil.copytree(src, dst)
    return dst


def _read(folder):
    return yaml.safe_load((folder / "report.yaml").read_text(encoding="utf-8"))


def _step(report: dict, name: str) -> dict:
    """The report's step called ``name``."""
    return next(s for s in report["strategy"]["steps"] if s["name"] == name)


def _edit(folder, change):
    data = _read(folder)
    change(data)
    write_edited_report(folder / "report.yaml", data)


def test_an_unverified_plan_checks_as_partly_certified_with_exit_3(plans, tmp_path, capsys):
    folder = _copy(plans["industreal"], tmp_path)
    assert main(["check", str(folder), "--samples", "20"]) == 3
    line = capsys.readouterr().out.splitlines()[0]
    assert line.startswith("verdict: partly certified: the pivot is certified by the mechanics at all")
    cert = yaml.safe_load((folder / "certification.yaml").read_text())
    by = [(s["name"], s["certified_by"]) for s in cert["segments"]]
    # industreal's start box reaches past its start's offset: the slide branch comes first,
    # and the check re-certifies it at V/T as it does the pivot
    assert by == [("slide", "mechanics"), ("pivot", "mechanics"), ("re-aim", "simulation only"),
                  ("free push", "simulation only")]
    for seg in cert["segments"][:2]:
        assert seg["certified"] is True and seg["refuted"] is False
    assert cert["verification"]["why"].startswith("not verified in simulation")
    md = (folder / "report.md").read_text()
    assert "| 3 re-aim | simulation only |" in md and "| 1 slide (V--/T) | mechanics |" in md
    assert _read(folder)["certification"]["verdict"] == "partly certified"


def test_a_passing_verification_makes_the_check_exit_0_and_a_failing_one_3(plans, tmp_path):
    folder = _copy(plans["industreal"], tmp_path)

    def verified(rate):
        def change(d):
            d["status"].update(success_rate=rate, trials=20)
        return change

    _edit(folder, verified(0.95))
    assert main(["check", str(folder), "--samples", "10", "--quiet"]) == 0
    _edit(folder, verified(0.5))
    assert main(["check", str(folder), "--samples", "10", "--quiet"]) == 3

    # issue 20: a verification that passed at the nominal robot but not on the robot
    # envelope's corners has not passed
    def on_corners(rate):
        def change(d):
            d["status"].update(success_rate=0.95, trials=20,
                               on_envelope_corners={"trials": 40, "inserted": round(40 * rate),
                                                    "success_rate": rate})
        return change

    _edit(folder, on_corners(0.95))
    assert main(["check", str(folder), "--samples", "10", "--quiet"]) == 0
    _edit(folder, on_corners(0.8))
    assert main(["check", str(folder), "--samples", "10", "--quiet"]) == 3
    why = _read(folder)["certification"]["verification"]["why"]
    assert "80 % of 40 on the robot envelope's corners" in why


def test_a_pivot_the_mechanics_refutes_is_not_certified_even_when_verified(plans, tmp_path, capsys):
    folder = _copy(plans["industreal"], tmp_path)

    def bad(d):
        d["status"].update(success_rate=1.0, trials=20)
        # pushing the peg away from the corner: the corner contact breaks
        _step(d, "pivot")["rule"].update(alpha=-1.2, m_right=0.0)

    _edit(folder, bad)
    assert main(["check", str(folder), "--samples", "10"]) == 3
    assert capsys.readouterr().out.startswith("verdict: not certified: the mechanics refutes the pivot")


def test_where_the_pivot_meets_the_far_wall_the_plan_and_check_say_so(plans, tmp_path):
    """thesis-3d: turning about its sticking corner, the peg's far bottom corner would pass
    the far wall between about 0.07 and 0.21 rad.  Cross-checked here by plain geometry
    (the peg's vertices, not the kinematics solver that found it)."""
    from contacts.shipped import resolve
    from contacts.spec import load_spec
    from planner.spatial.corner.starts import CornerStart

    rep = _read(plans["thesis-3d"])
    pc = rep["pivot_check"]
    assert not pc["certified"] and not pc["refuted"]
    lo, hi = pc["other_contact_tilts"]
    # step 1 is the slide branch (certified), step 2 the pivot
    assert rep["status"]["certified_steps"] == [1] and rep["status"]["partly_certified_steps"] == [2]
    assert _step(rep, "pivot")["certified_by"].startswith("mechanics in part")
    assert "in part" in rep["status"]["verdict"]
    spec = load_spec(resolve("thesis-3d"))
    fam = rep["initial_condition"]["family"]
    start = CornerStart(fam["corner"], fam["tilt"], fam["offset"] * spec.scale)
    _, _, t = start.pose(spec)

    def deepest_overlap(tilt):
        """How far the peg's bottom corners below the rim reach past the walls (m)."""
        p, R, _ = CornerStart(start.corner, tilt, t * math.sin(tilt) / math.sqrt(2)).pose(spec)
        worst = -math.inf
        for sx in (-1, 1):
            for sy in (-1, 1):
                v = p + R @ np.array([sx * spec.l / 2, sy * spec.w / 2, -spec.L])
                if v[2] < 0:
                    worst = max(worst, -v[0], v[0] - spec.lp, -v[1], v[1] - spec.wp)
        return worst

    assert deepest_overlap((lo + hi) / 2) > 0  # a corner inside the hole's material
    assert deepest_overlap(start.tilt) < 0 and deepest_overlap(0.05) < 0
    folder = _copy(plans["thesis-3d"], tmp_path)
    # plan && check: the default plan was verified, so the check exits 0 although only part
    # of the pivot is certified by the mechanics (the rest is simulation only)
    assert main(["check", str(folder), "--samples", "30", "--quiet"]) == 0
    seg = next(s for s in yaml.safe_load((folder / "certification.yaml").read_text())["segments"]
               if s["name"] == "pivot")
    assert seg["other_contact_tilts"][0] < (lo + hi) / 2 < seg["other_contact_tilts"][1]


def test_a_default_3d_plan_is_verified_in_simulation(plans):
    """Issue 23 item 1: the corner-first plan's steps 2-3 only simulation certifies, so the
    plan verifies by default (20 trials, seed 1) and its exit code says how that went."""
    from planner.feasibility.sim.refinement import REQUIRED, VERIFY_SEED

    rep = _read(plans["thesis-3d"])
    st = rep["status"]
    assert st["trials"] == 20 and st["success_rate"] >= REQUIRED
    assert rep["verification"]["seed"] == VERIFY_SEED
    assert st["verdict"].startswith("works:")
    assert "on the robot envelope's corners" in st["verdict"]
    # issue 20: over the declared envelope, twice as many trials cycle over its corners,
    # and the parameters are chosen by the refinement over the envelope, then accepted on
    # fresh starts (seed 2), both rates at least REQUIRED
    from planner.feasibility.sim.refinement import ACCEPT_SEED, CORNER_TRIALS

    ver = rep["verification"]
    assert ver["first_on_envelope_corners"]["trials"] == CORNER_TRIALS * 20
    assert ver["refined"]["accepted_on_seed"] == ACCEPT_SEED
    corners = ver["refined"]["result_on_envelope_corners"]
    assert st["on_envelope_corners"]["trials"] == corners["trials"] == CORNER_TRIALS * 20
    assert corners["success_rate"] >= REQUIRED and st["verified_at_nominal"]
    assert "on the robot envelope's single-factor corners (cycled)" in ver["summary"]
    assert _step(rep, "re-aim")["rule"]["k_yaw"] == _step(rep, "re-aim")["rule"]["k_lean"] > 0
    skipped = _read(plans["industreal"])["status"]
    assert skipped["trials"] == 0 and skipped["not_verified_because"] == "--no-verify"
    assert "not verified in simulation (--no-verify)" in skipped["verdict"]


def test_no_verify_and_verify_together_are_refused(tmp_path, capsys):
    assert main(["plan", "thesis-3d", "-o", str(tmp_path / "o"), "--no-verify", "--verify",
                 "3"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--no-verify" in err and not (tmp_path / "o").exists()


def test_without_mujoco_the_default_verification_is_skipped_and_said(monkeypatch):
    import importlib.util

    from planner.pipelines import spatial_corner

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "mujoco" else real(name, *a))
    n, why = spatial_corner.default_verify(None)
    assert n == 0 and "pip install 'chamferless[sim]'" in why
    assert spatial_corner.default_verify(0) == (0, "--no-verify")
    assert spatial_corner.default_verify(7) == (7, "")


def test_the_api_checks_a_pose_feedback_plan(plans, tmp_path):
    from planner import api

    folder = _copy(plans["industreal"], tmp_path)
    cert = api.check(str(folder), samples=10)
    assert cert.verdict == "partly certified" and not cert.certified
    assert [s["certified_by"] for s in cert.segments if s["name"] in ("re-aim", "free push")] \
        == ["simulation only"] * 2


def test_the_verification_names_both_denominators(plans, capsys):
    """Issue 23 item 5: the rate over all the verification's trials first, then the one
    from starts in the planned configuration, each with its n."""
    from planner.report_text import rates_sentence

    st = _read(plans["thesis-3d"])["status"]
    said = rates_sentence(st)
    assert said.startswith(f"inserted {st['inserted']} of {st['trials']} trials")
    assert f"{st['inserted_from_planned_starts']} of {st['starts_in_planned_configuration']}" in said
    assert said in (plans["thesis-3d"] / "report.md").read_text()


@pytest.mark.parametrize("field, value, named", [
    ("tilt", "x", "is damaged"), ("corner", "Z", "initial_condition.family.corner")])
def test_a_damaged_pose_report_is_one_line_and_exit_2(plans, tmp_path, capsys, field, value, named):
    """A report edited by hand with a start family that is no number or no corner: one line,
    exit 2, no traceback, the report unchanged."""
    folder = _copy(plans["industreal"], tmp_path)

    def damage(d):
        d["initial_condition"]["family"][field] = value

    _edit(folder, damage)
    before = (folder / "report.yaml").read_bytes()
    assert main(["check", str(folder), "--samples", "10", "-q"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and named in err and "Traceback" not in err
    assert (folder / "report.yaml").read_bytes() == before
    assert not (folder / "certification.yaml").exists()
