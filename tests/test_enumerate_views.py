"""``enumerate --catalogue planner`` and ``--realizable SPEC`` (issue 13), and the
progress lines every long run writes on stderr (never stdout)."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
from conftest import ROOT

from contacts import ids
from contacts.configurations import enumerate_configurations
from contacts.spatial import thesis_cases as tc
from planner.cli import main
from planner.progress import Progress
from planner.spatial.graph.nodes import CATALOGUES, model
from planner.spatial.graph.poses import fast, valid_pose
from planner.spatial.graph.witness import joint_orbit, realizable_counts, witness

SPEC = str(ROOT / "configs/thesis-3d.yaml")


def _json(capsys, *argv) -> object:
    assert main(["enumerate", *argv, "--format", "json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_planner_catalogue_is_the_searched_set_with_cases_2_to_4(capsys):
    planner = _json(capsys, "--catalogue", "planner")
    thesis = _json(capsys)
    sets = {frozenset(tuple(c) for c in d["contacts"]) for d in planner}
    assert len(planner) == len(enumerate_configurations(dim=3, **CATALOGUES["planner"]))
    for n, case in tc.CASES.items():
        assert frozenset(case.contacts) in sets, n
    thesis_sets = {frozenset(tuple(c) for c in d["contacts"]) for d in thesis}
    assert frozenset(tc.CASES[1].contacts) in thesis_sets  # Case 1 only: no corners there
    assert not any(frozenset(tc.CASES[n].contacts) in thesis_sets for n in (2, 3, 4))
    assert thesis_sets < sets
    assert len(thesis) == 2568 and len({d["type"] for d in thesis}) == 23


def test_catalogue_conflicts_are_input_errors(capsys):
    assert main(["enumerate", "--catalogue", "planner", "--max-contacts", "3"]) == 2
    assert capsys.readouterr().err.startswith("chamferless: error: --max-contacts: 3: is fixed")
    assert main(["enumerate", "--dim", "2", "--catalogue", "planner"]) == 2
    assert main(["enumerate", "--dim", "2", "--realizable", SPEC]) == 2
    assert main(["enumerate", "--realizable", str(ROOT / "configs/planar-thesis.yaml")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all(e.startswith("chamferless: error: ") for e in err)


def test_witnesses_of_the_thesis_cases_are_valid_poses():
    spec = tc.thesis_spec()
    for n, case in tc.CASES.items():
        contacts = ids.canonical(case.contacts)
        x = witness(contacts, spec)
        assert x is not None, n
        cfg = model(contacts, spec)
        assert valid_pose(cfg, x) == ()
        assert np.linalg.norm(fast(cfg).residual(x)) < 1e-9 * spec.L
    # a vertex on the far wall needs the peg turned half a turn: no witness
    assert witness((("V++", "Sx0"),), spec) is None
    assert witness((("V--", "Sx0"),), spec) is not None


def test_realizable_counts_are_bounded_and_hold_the_cases():
    spec = tc.thesis_spec()
    planner = enumerate_configurations(dim=3, **CATALOGUES["planner"])
    orbits = {joint_orbit(c.contacts) for c in tc.CASES.values()}
    subset = [c for c in planner if joint_orbit(c.contacts) in orbits]
    res = realizable_counts(subset, spec)
    assert res["orbits"] == len(orbits) == 4
    for n, case in tc.CASES.items():
        assert ids.format_id(case.contacts) in res["realizable_ids"], n
    for t in res["types"].values():
        assert 0 <= t["realizable"] <= t["configurations"]


def test_cli_realizable_by_type_and_progress_on_stderr(capsys):
    assert main(["enumerate", "--max-contacts", "1", "--realizable", "thesis-3d",
                 "--format", "json"]) == 0
    cap = capsys.readouterr()
    res = json.loads(cap.out)  # stdout is the answer only
    assert "searching witness poses" in cap.err
    types = res["types"]
    assert set(types) == {"BE1:TE1", "SE1:TE1", "V1:S1"}
    assert all(0 < t["realizable"] <= t["configurations"] == 16 for t in types.values())
    # a vertex touches only the two walls beside it (yaw bounded): 8 of 16
    assert types["V1:S1"]["realizable"] == 8
    assert res["realizable"] == sum(t["realizable"] for t in types.values())
    assert main(["enumerate", "--max-contacts", "1", "--realizable", "thesis-3d",
                 "--quiet"]) == 0
    cap = capsys.readouterr()
    assert cap.err == "" and "V1:S1" in cap.out and "realizable" in cap.out
    assert main(["enumerate", "--max-contacts", "1", "--realizable", "thesis-3d",
                 "--format", "json", "--quiet", "--workers", "2"]) == 0
    assert json.loads(capsys.readouterr().out)["types"] == types  # the same in parallel


class _Stream(io.StringIO):
    def __init__(self, tty: bool):
        super().__init__()
        self._tty = tty

    def isatty(self) -> bool:
        return self._tty


@pytest.mark.parametrize("tty", [True, False])
def test_progress_redraws_on_a_terminal_and_logs_plainly_elsewhere(tty):
    s = _Stream(tty)
    p = Progress(stream=s)
    p.phase("phase one")
    for i in range(11):
        p.update("work", i, 10, "items")
        p.update("work", i, 10, "items")  # a repeated count writes nothing
    p.close()
    out = s.getvalue()
    assert out.startswith("phase one\n") and out.endswith("10/10 items\n")
    if tty:
        assert out.count("\r") == 11
    else:
        assert "\r" not in out and out.count("\n") == 3  # the phase, 0/10 and 10/10
    quiet = _Stream(tty)
    Progress(False, stream=quiet).update("work", 1, 2)
    assert quiet.getvalue() == ""


def test_3d_plan_json_stdout_with_progress_on_stderr(tmp_path, capsys):
    out = tmp_path / "p"
    assert main(["plan", SPEC, "-o", str(out), "--no-figures", "--format", "json", "--no-verify"]) == 0
    cap = capsys.readouterr()
    assert json.loads(cap.out)["command"] == "plan"
    assert "pivot rules of the best families" in cap.err
    assert main(["plan", SPEC, "-o", str(out), "--no-figures", "--quiet", "--no-verify"]) == 0
    assert capsys.readouterr().err == ""


def test_api_catalogues_and_realizable_equal_the_command(capsys):
    from planner import api

    assert len(api.enumerate_configurations(catalogue="planner")) == len(
        enumerate_configurations(dim=3, **CATALOGUES["planner"]))
    with pytest.raises(api.InputError, match="^max_contacts: 3: is fixed"):
        api.enumerate_configurations(catalogue="planner", max_contacts=3)
    res = api.realizable("thesis-3d", max_contacts=1)
    assert main(["enumerate", "--max-contacts", "1", "--realizable", "thesis-3d",
                 "--format", "json", "--quiet"]) == 0
    assert json.loads(capsys.readouterr().out)["types"] == res["types"]
    assert api.parse_id("BEx-:C0w, SE--:C00") == (("SE--", "C00"), ("BEx-", "C0w"))


def test_batched_equations_equal_the_graphs_own():
    from planner.spatial.graph.witness import _batch

    spec = tc.thesis_spec()
    rng = np.random.default_rng(1)
    for case in tc.CASES.values():
        cfg = model(ids.canonical(case.contacts), spec)
        x = rng.normal(size=(6, len(cfg.unknowns))) * 0.3
        r, J, _ = _batch(fast(cfg), x, jac=True)
        for k in range(len(x)):
            r0, J0 = fast(cfg).both(x[k])
            assert np.allclose(r[k], r0, atol=1e-14) and np.allclose(J[k], J0, atol=1e-14)


def test_progress_gives_the_time_left_on_a_terminal_and_a_line_every_10_s_on_a_pipe(monkeypatch):
    """Issue 23 item 4: a bar with the time left on a terminal; on a pipe a line at least
    every PIPE_EVERY seconds while the count moves (a fake clock, 4 s per item)."""
    import planner.progress as pr

    now = [0.0]
    monkeypatch.setattr(pr.time, "monotonic", lambda: now[0])
    s = _Stream(True)
    p = Progress(stream=s)
    p.update("work", 0, 10, "items")
    now[0] = 4.0
    p.update("work", 1, 10, "items")
    assert s.getvalue().endswith("1/10 items ~36 s left")  # 4 s an item, 9 to go
    now[0] = 0.0
    piped = _Stream(False)
    p = Progress(stream=piped)
    for i in range(11):
        now[0] = 4.0 * i
        p.update("work", i, 10, "items")
    lines = piped.getvalue().splitlines()
    # 0/10, then every third item (12 s >= 10 s since the last line: 3/10, 6/10, 9/10), 10/10
    assert [ln.split("] ")[1] for ln in lines] == \
        ["0/10 items", "3/10 items", "6/10 items", "9/10 items", "10/10 items"]
