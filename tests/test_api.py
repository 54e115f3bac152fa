"""The Python API (docs/api.md): every example in the document runs, and the
results equal what the command line writes (issue 13)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from planner.api import check, load_spec, plan
from planner.cli import main

ROOT = Path(__file__).resolve().parent.parent
BLOCKS = re.findall(r"```python\n(.*?)```", (ROOT / "docs" / "api.md").read_text(), flags=re.S)


@pytest.mark.parametrize("code", BLOCKS, ids=[f"block{i}" for i in range(len(BLOCKS))])
def test_every_documented_example_runs(code, tmp_path, monkeypatch, capsys):
    pytest.importorskip("mujoco")
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "docs/api.md", "exec"), {})
    assert capsys.readouterr().out.strip()


def test_documents_a_five_line_example():
    first = [ln for ln in BLOCKS[0].splitlines() if ln.strip() and not ln.startswith(("from", "print"))]
    assert len(first) == 4 and len(BLOCKS) >= 3


def test_api_plan_equals_the_command(tmp_path):
    p = plan(load_spec("planar-thesis"), out=tmp_path / "api")
    assert main(["plan", "planar-thesis", "--out", str(tmp_path / "cli"), "--quiet",
                 "--no-figures"]) == p.exit_code == 0
    cli = yaml.safe_load((tmp_path / "cli" / "report.yaml").read_text())
    assert p.to_dict() == cli and p.has_strategy and len(p.steps) >= 1
    c = check(p)
    assert c.to_dict() == yaml.safe_load((tmp_path / "api" / "certification.yaml").read_text())
    assert p.to_dict()["certification"]["verdict"] == c.verdict


def test_api_errors_are_the_one_line_input_errors(tmp_path):
    from planner.api import InputError

    with pytest.raises(InputError, match="file does not exist"):
        load_spec(tmp_path / "none.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("kind: planar\nunits: in\npeg: {width: 1}\nhole: {width: 0.5}\n"
                   "force_distance: 2\nmu: 0.5\n")
    with pytest.raises(InputError) as e:
        plan(bad)
    assert "\n" not in str(e.value) and "hole" in str(e.value)
