"""3-D report figures: written, non-trivial, one per state, listed and embedded; --no-figures;
reports byte-identical; candidate listing follows rank_key."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from contacts.spec import load_spec
from planner.pipelines.spatial_graph import plan_spatial_graph
from planner.pipelines.types import PlanRequest, Transcript
from planner.spatial.graph import route as spatial_plan
from planner.spatial.thesis.sensitivity import rank_key

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def planned():
    spec = load_spec(ROOT / "configs" / "thesis-3d.yaml")
    opts = spatial_plan.Options.from_spec(spec, {"formulation": "thesis"})
    return spec, spatial_plan.plan(spec, opts)


def _run(planned, out: Path, monkeypatch, no_figures: bool):
    spec, result = planned
    monkeypatch.setattr(spatial_plan, "plan", lambda s, o, progress=None: result)  # plan once per module
    request = PlanRequest(spec, out, figures=not no_figures, progress=False, formulation="thesis")
    assert plan_spatial_graph(spec, request, Transcript()) == 0
    return yaml.safe_load((out / "report.yaml").read_text(encoding="utf-8"))


def test_figures_written_listed_and_embedded(planned, tmp_path, monkeypatch):
    rep = _run(planned, tmp_path, monkeypatch, no_figures=False)
    _, (_, _, plans, _) = planned
    chosen = next(p for p in plans if p.rank == rep["chosen_path"]["rank"])
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert sorted(rep["figures"]) == pngs
    states = [n for n in pngs if n.startswith("state_")]
    assert len(states) == len(chosen.states) == len(rep["chosen_path"]["states"])
    steps = [n for n in pngs if n.startswith("strategy_step")]
    assert len(steps) == len(chosen.steps) == len(rep["strategy"]["steps"])
    assert "config_space_paths.png" in pngs
    for n in pngs:
        data = (tmp_path / n).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        assert len(data) > 30_000, n  # a drawing, not an empty canvas
    md = (tmp_path / "report.md").read_text(encoding="utf-8")
    for n in pngs:
        assert f"]({n})" in md
    # the drawings come with the answer, before the details
    assert md.index("](strategy_step1.png)") < md.index("## Candidate paths")
    assert md.index("## Result") < md.index("](strategy_step1.png)")


def test_no_figures_and_byte_identical_reports(planned, tmp_path, monkeypatch):
    a, b = tmp_path / "a", tmp_path / "b"
    rep = _run(planned, a, monkeypatch, no_figures=True)
    _run(planned, b, monkeypatch, no_figures=True)
    assert rep["figures"] == []
    assert not list(a.glob("*.png"))
    for f in ("report.yaml", "report.md"):
        assert (a / f).read_bytes() == (b / f).read_bytes()


def test_report_sensitivity_and_candidate_order(planned, tmp_path, monkeypatch):
    rep = _run(planned, tmp_path, monkeypatch, no_figures=True)
    cands = rep["candidate_paths"]
    keys = [rank_key(c["cost"], c["mean_sensitivity"]["position"]) for c in cands]
    assert keys == sorted(keys)
    st = rep["chosen_path"]["states"]
    vals = [s["sensitivity"]["position"] for s in st if s["sensitivity"]["position"] is not None]
    assert vals and all(v >= 0 for v in vals)
    mean = rep["sensitivity"]["chosen_path_mean"]["position"]
    assert mean == pytest.approx(sum(vals) / len(vals), rel=1e-8)
    # a state without statics has no factor and says why
    for s in st:
        if s["note"] and "parallel" in s["note"]:
            assert s["sensitivity"]["position"] is None and s["sensitivity"]["note"]
    md = (tmp_path / "report.md").read_text(encoding="utf-8")
    assert "## Sensitivity" in md


def test_report_md_tool_frame_wrench_and_degrees(planned, tmp_path, monkeypatch):
    """With a tool: section report.md gives the tool-frame wrench in lbf and in·lbf (an inch
    spec); with angle_units: deg the wrench table is in degrees; captions under figures."""
    import math

    spec, result = planned
    tool = {"offset": [0, 0, 4.5], "axes": ["-y", "-x", "-z"], "force": 2.0}
    deg = spec.replace(extra={**spec.extra, "tool": tool}, angle_units="deg")
    rep = _run((deg, result), tmp_path, monkeypatch, no_figures=False)
    md = (tmp_path / "report.md").read_text(encoding="utf-8")
    head = md[:md.index("## Evidence")]
    assert "| Fx (lbf) | Fy (lbf) | Fz (lbf) | Mx (in·lbf) |" in head
    tw = rep["strategy"]["steps"][0]["tool_wrench"]
    assert tw["units"] == {"force": "lbf", "moment": "lbf·in", "offset": "in"}
    assert f"| 1 | {tw['fx']:.4g} | {tw['fy']:.4g} | {tw['fz']:.4g} | {tw['mx']:.4g} |" in head
    w = rep["strategy"]["steps"][0]["wrench"]
    assert "| α (deg) | β (deg) |" in head
    assert f"| {math.degrees(w['alpha']):.4g} | {math.degrees(w['beta']):.4g} |" in head
    assert rep["spec"]["angle_units"] == "deg" and rep["units"]["angle"] == "rad"
    order = ["**Verdict:**", "## The wrench to command", "## What to sense", "## Evidence"]
    assert [md.index(s) for s in order] == sorted(md.index(s) for s in order)
    lines = md.splitlines()
    for f in rep["figures"]:
        i = next(k for k, x in enumerate(lines) if x.endswith(f"]({f})"))
        assert lines[i + 2].startswith("*") and lines[i + 2].endswith("*"), f
