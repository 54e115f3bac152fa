"""3-D planner: graph realizability, thesis path, strategy claims recomputed from the mechanics."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from contacts import elements as E
from contacts.errors import InputError
from contacts.spatial.kinematics import check_validity
from contacts.spec import load_spec
from planner.output import dump_yaml
from planner.spatial.graph import bottom_vertex_heights, model, node_id, parse_id
from planner.spatial.graph.heuristics import validate_weights
from planner.spatial.graph.report import build_report, tool_wrench
from planner.spatial.graph.route import Options, plan
from planner.spatial.thesis.strategy import check_state

ROOT = Path(__file__).resolve().parent.parent
THESIS = {  # Appendix C contact sets of Cases 1-4
    1: (("BEy-", "TExl"), ("SE--", "TEy0"), ("BEx-", "TEx0")),
    2: (("BEy-", "TExl"), ("SE--", "TEy0"), ("BEx-", "C0w")),
    3: (("BEy-", "TExl"), ("SE--", "C00"), ("BEx-", "C0w")),
    4: (("SE--", "C00"), ("SE-+", "TEx0"), ("V++", "Syw")),
}


@pytest.fixture(scope="module")
def thesis_plan():
    spec = load_spec(ROOT / "configs" / "thesis-3d.yaml")
    opts = Options.from_spec(spec, {"formulation": "thesis"})  # the thesis pipeline
    builder, res, plans, start = plan(spec, opts)
    return spec, opts, builder, res, plans, start


def _images(contacts):
    """All placements of a contact set under the peg x hole symmetry group."""
    syms = E.rectangle_symmetries()
    out = set()
    for g in syms:
        for h in syms:
            if g.det == h.det:
                out.add(frozenset((g(E.element(p)).name, h(E.element(q)).name)
                                  for p, q in contacts))
    return out


def test_thesis_path_in_top_three(thesis_plan):
    _, opts, _, res, plans, _ = thesis_plan
    # k candidates (issue 4 item 3): as many as asked for, pairwise different moves
    assert len(plans) == opts.k_paths == 3
    moves = {tuple((node_id(t.target), t.kind) for t in p.path.transitions) for p in plans}
    assert len(moves) == len(plans)
    syms = E.rectangle_symmetries()
    found = False
    for p in plans[:3]:
        sets = [frozenset(c) for c in p.path.contacts]
        for g in syms:
            for h in syms:
                if g.det != h.det:
                    continue
                img = [frozenset((g(E.element(a)).name, h(E.element(b)).name)
                                 for a, b in THESIS[k]) for k in (1, 2, 3, 4)]
                pos = [sets.index(s) if s in sets else -1 for s in img]
                if min(pos) >= 0 and pos == sorted(pos):
                    found = True
    assert found


def test_every_node_has_a_valid_witness(thesis_plan):
    spec, _, builder, *_ = thesis_plan
    for _cid, data in builder.graph.nodes(data=True):
        cfg = model(data["contacts"], spec)
        x = data["witness"]
        assert np.linalg.norm(cfg.residual(x)) < 1e-9 * spec.l
        assert check_validity(cfg, x) == ()


def test_goal_really_inside(thesis_plan):
    spec, _, builder, _, plans, _ = thesis_plan
    for p in plans:
        last = p.path.transitions[-1].target_x
        assert all(z < 0 for z in bottom_vertex_heights(spec, last).values())
        kinds = {E.element(a).kind for a, _ in p.path.contacts[-1]}
        assert "BE" not in kinds


def test_path_scores_add_up(thesis_plan):
    _, _, _, _, plans, _ = thesis_plan
    costs = [p.path.cost for p in plans]
    assert costs == sorted(costs)
    for p in plans:
        assert math.isclose(sum(s["total"] for s in p.path.scores), p.path.cost, rel_tol=1e-9)


def test_strategy_steps_recomputed_from_mechanics(thesis_plan):
    """Every step's wrench lies inside the regions of its segment's states."""
    _, opts, _, _, plans, _ = thesis_plan
    for p in plans:
        for s in p.steps:
            for i in range(s.first, s.last + 1):
                assert check_state(p.regions[i], s.wrench, opts.formulation)["ok"]
        if p.single is None:
            assert p.reasons  # the report must say why


def test_report_deterministic_and_fields(thesis_plan):
    spec, opts, builder, res, plans, start = thesis_plan
    r1 = dump_yaml(build_report(spec, opts, builder, res, plans, start))
    r2 = dump_yaml(build_report(spec, opts, builder, res, plans, start))
    assert r1 == r2
    rep = yaml.safe_load(r1)
    assert rep["kind"] == "spatial"
    assert rep["strategy"]["formulation"] == "thesis"
    for st in rep["strategy"]["steps"]:
        assert set(st["wrench"]) == {"alpha", "beta", "mx_over_f", "my_over_f", "mz_over_f"}
    assert rep["initial_condition"]["configuration"] == node_id(start[0])


def test_parse_id_and_bad_weights():
    assert parse_id("BEx-/TEx0,SE--/TEy0")[0] == ("SE--", "TEy0")
    with pytest.raises(InputError):
        validate_weights({"dof": -1})
    with pytest.raises(InputError):
        validate_weights({"nonsense": 1})


def test_tool_wrench_puma_axes():
    """§4.2.2 axis map x_peg = -y_robot etc.: a pure -z peg force is +z at the wrist."""
    tool = {"offset": [0.0, 0.0, 0.0], "R": np.array([[0, -1, 0], [-1, 0, 0], [0, 0, -1.0]]),
            "axes": ["-y", "-x", "-z"], "force": 2.0}
    w = tool_wrench({"alpha": 0.0, "beta": 0.0, "mx_over_f": 1.0, "my_over_f": 0.0,
                     "mz_over_f": 0.0}, tool)
    assert w["fz"] == pytest.approx(2.0)
    assert w["my"] == pytest.approx(-2.0)


def test_cli_plans_square_and_loose_and_rejects_planar_options(tmp_path):
    import subprocess
    exe = str(ROOT / ".venv" / "bin" / "chamferless")
    import os
    for seed in ("1",):
        out = tmp_path / f"loose-{seed}"
        r = subprocess.run([exe, "plan", str(ROOT / "configs" / "loose-3d.yaml"), "--out",
                            str(out), "--quiet", "--no-figures", "--no-verify"], capture_output=True,
                           text=True, env={**os.environ, "PYTHONHASHSEED": seed})
        assert r.returncode == 0, r.stderr
        assert yaml.safe_load((out / "report.yaml").read_text())["kind"] == "spatial"
    r = subprocess.run([exe, "plan", str(ROOT / "configs" / "planar-thesis.yaml"), "--out",
                        str(tmp_path / "p"), "--weight", "dof=1"], capture_output=True, text=True)
    assert r.returncode == 2 and "spatial specs only" in r.stderr
    assert not (tmp_path / "p").exists()


def test_cli_plans_square_peg(tmp_path):
    """configs/square-peg.yaml plans (issue done-when), completely, and its reports are
    byte-identical whatever the string hash seed (its path has two-contact moves)."""
    import os
    import subprocess
    exe = str(ROOT / ".venv" / "bin" / "chamferless")
    outs = []
    for seed in ("1", "2"):
        out = tmp_path / f"sq{seed}"
        r = subprocess.run([exe, "plan", str(ROOT / "configs" / "square-peg.yaml"), "--out",
                            str(out), "--quiet", "--no-figures", "--start", "thesis",
                            "--formulation", "thesis"],
                           capture_output=True,
                           text=True, env={**os.environ, "PYTHONHASHSEED": seed})
        assert r.returncode == 0, r.stderr
        outs.append(out)
    rep = yaml.safe_load((outs[0] / "report.yaml").read_text())
    assert rep["strategy"]["complete"]
    for f in ("report.yaml", "report.md"):
        assert (outs[0] / f).read_bytes() == (outs[1] / f).read_bytes()
