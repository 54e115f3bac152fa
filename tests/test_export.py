"""chamferless export: the MuJoCo model that simulate runs, and the searched graph
(issue 13)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import plan_shipped

from planner.cli import main

mujoco = pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def planar(tmp_path_factory):
    return plan_shipped(tmp_path_factory, "planar-thesis.yaml")


def test_mjcf_is_the_simulated_model_at_the_start_pose(planar, tmp_path):
    from planner.feasibility.sim.driver import Driver
    from planner.feasibility.sim.model import geometry
    from planner.feasibility.sim.report_io import load_report
    from planner.feasibility.sim.settings import settings_from_spec

    assert main(["export", str(planar), "--mjcf", "--out", str(tmp_path)]) == 0
    m = mujoco.MjModel.from_xml_path(str(tmp_path / "setup.xml"))
    rep = load_report(str(planar))
    dr = Driver(geometry(rep.spec, rep.goal_depth), settings_from_spec(rep.spec))
    dr.set_pose(*rep.start)
    assert m.nkey == 1 and np.allclose(m.key_qpos[0], dr.data.qpos, atol=1e-12)
    assert m.ngeom == dr.model.ngeom and np.allclose(m.geom_size, dr.model.geom_size)
    assert m.opt.timestep == dr.model.opt.timestep


def test_spatial_start_quaternion_matches_mujoco():
    from planner.feasibility.sim.export import quaternion_of

    rng = np.random.default_rng(0)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, q)
        got = quaternion_of(R.reshape(3, 3))
        assert np.allclose(got, q if q[0] >= 0 else -q, atol=1e-12)


def test_graphml_round_trips_with_the_chosen_path(planar, tmp_path):
    import networkx as nx
    import yaml

    assert main(["export", str(planar), "--graphml", "--out", str(tmp_path)]) == 0
    g = nx.read_graphml(tmp_path / "graph.graphml")
    data = yaml.safe_load((planar / "report.yaml").read_text())
    path = [str(c) for c in data["chosen_path"]["configurations"]]
    assert [n for n in path if g.nodes[n]["chosen"]] == path
    assert all(g.edges[a, b]["chosen"] for a, b in zip(path, path[1:], strict=False))
    assert g.number_of_edges() == len(data["graph"]["edges"])
    assert (tmp_path / "graph.png").stat().st_size > 5000


def test_export_needs_something_to_write(planar, capsys):
    assert main(["export", str(planar)]) == 2
    assert "--mjcf" in capsys.readouterr().err


def test_graphml_of_a_corner_first_plan_is_its_search(tmp_path):
    """A corner-first 3-D plan searched the configuration graph from its start: export
    writes what that search explored, with the found path's transitions marked."""
    import networkx as nx
    import yaml

    out = tmp_path / "c"
    assert main(["plan", "thesis-3d", "--out", str(out), "--quiet", "--no-figures", "--no-verify"]) == 0
    assert main(["export", str(out), "--graphml", "--out", str(tmp_path / "g")]) == 0
    g = nx.read_graphml(tmp_path / "g" / "graph.graphml")
    path = yaml.safe_load((out / "report.yaml").read_text())["path"]
    for t in path["transitions"]:
        assert g.edges[t["from"], t["to"]]["chosen"]
        assert g.edges[t["from"], t["to"]]["kind"] == t["kind"]
    assert "free" in g.nodes and g.nodes["free"]["chosen"]
    assert g.number_of_edges() >= len({(t["from"], t["to"]) for t in path["transitions"]})


@pytest.fixture(scope="module")
def exact_planar(tmp_path_factory):
    out = tmp_path_factory.mktemp("exact") / "r"
    # exit 3: certified at the nominal robot only, not over the default envelope (issue 20)
    assert main(["plan", "planar-thesis", "--out", str(out), "--no-figures", "--quiet"]) == 3
    return out


def test_a_refused_export_writes_nothing(exact_planar, tmp_path, capsys):
    """--mjcf --graphml on a report without a graph is refused before setup.xml is written."""
    out = tmp_path / "x"
    assert main(["export", str(exact_planar), "--mjcf", "--graphml", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("chamferless: error: --graphml:") and "\n" not in err and "None" not in err
    assert not out.exists()


def test_export_into_a_folder_that_cannot_be_made(exact_planar, capsys):
    assert main(["export", str(exact_planar), "--mjcf", "--out", "/proc/nope/x"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("chamferless: error: --out: '/proc/nope/x': cannot be written") and "\n" not in err


def test_export_on_a_full_disk_leaves_nothing(exact_planar, tmp_path, capsys, monkeypatch):
    """ENOSPC while writing: exit 2, one line, no new folder and no temporary file."""
    import errno
    from pathlib import Path

    def full(self, *a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_text", full)
    out = tmp_path / "new"
    assert main(["export", str(exact_planar), "--mjcf", "--out", str(out)]) == 2
    assert "No space left on device" in capsys.readouterr().err
    assert not out.exists()
    # into an existing folder: the old content stays, nothing is added
    monkeypatch.undo()
    out.mkdir()
    (out / "keep.txt").write_text("old")
    monkeypatch.setattr(Path, "write_text", full)
    assert main(["export", str(exact_planar), "--mjcf", "--out", str(out)]) == 2
    monkeypatch.undo()
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]


def test_graph_png_marks_the_start_and_numbers_the_path(tmp_path):
    """Issue 23 item 9: the drawing's labels come from the path's order (the GraphML keeps
    it as the graph attribute ``path``)."""
    import networkx as nx

    from planner.graph_export import _step_numbers, corner_graph

    path = {"explored": ["A -> B (contact made)", "B -> A (contact broken)", "A -> C (x)"],
            "transitions": [{"from": "A", "to": "B", "kind": "contact made"},
                            {"from": "B", "to": "A", "kind": "contact broken"},
                            {"from": "A", "to": "B", "kind": "contact made"}],
            "configurations": ["A", "B", "A", "B"]}
    G = corner_graph(path)
    assert G.graph["path"] == "A -> B -> A -> B"
    assert _step_numbers(["A", "B", "A", "B"], G) == {("A", "B"): "1,3: contact made",
                                                      ("B", "A"): "2: contact broken"}
    nx.write_graphml(G, tmp_path / "g.graphml")
    assert nx.read_graphml(tmp_path / "g.graphml").graph["path"] == "A -> B -> A -> B"
