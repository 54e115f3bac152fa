"""Shipped specs by name: ``chamferless configs`` and a name wherever a spec path
is taken (issue 13)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from contacts.shipped import resolve, shipped, shipped_path
from planner.cli import main

ROOT = Path(__file__).resolve().parent.parent


def test_every_file_in_configs_is_shipped_and_loads(capsys):
    names = sorted(p.stem for p in (ROOT / "configs").glob("*.yaml"))
    assert list(shipped()) == names and names
    assert main(["configs", "--format", "json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in rows] == names
    assert all("error" not in r for r in rows), rows


def test_a_name_resolves_only_when_no_such_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert resolve("thesis-3d").resolve() == (ROOT / "configs" / "thesis-3d.yaml").resolve()
    assert resolve("thesis-3d.yaml") == shipped_path("thesis-3d")
    (tmp_path / "thesis-3d").write_text("kind: planar\n")
    assert resolve("thesis-3d") == Path("thesis-3d")  # a file the user has wins
    assert resolve("no-such-spec") == Path("no-such-spec")
    (tmp_path / "planar-thesis").mkdir()  # an output folder named like the spec
    assert resolve("planar-thesis") == shipped_path("planar-thesis")
    assert resolve("sub/thesis-3d") == Path("sub/thesis-3d")


def test_plan_by_name_from_another_folder_equals_plan_by_path(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    # exit 3: certified at the nominal robot only, not over the default envelope (issue 20)
    assert main(["plan", "planar-thesis", "--out", "a", "--no-figures", "--quiet"]) == 3
    assert main(["plan", str(ROOT / "configs" / "planar-thesis.yaml"), "--out", "b",
                 "--no-figures", "--quiet"]) == 3
    assert (tmp_path / "a" / "report.yaml").read_bytes() == (tmp_path / "b" / "report.yaml").read_bytes()


def test_unknown_name_is_a_one_line_error(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["plan", "no-such-spec", "--out", "o"]) == 2
    err = capsys.readouterr().err
    assert "no-such-spec" in err and err.count("\n") == 1 and not (tmp_path / "o").exists()
    with pytest.raises(Exception, match="not a shipped spec"):
        shipped_path("no-such-spec")


@pytest.mark.parametrize("name", sorted(n for n, p in shipped().items()
                                        if "kind: planar" in p.read_text()))
def test_every_shipped_planar_spec_plans_as_shipped(name, tmp_path):
    rc = main(["plan", name, "--out", str(tmp_path / "o"), "--quiet", "--no-figures"])
    assert rc in (0, 3) and (tmp_path / "o" / "report.md").stat().st_size > 500
