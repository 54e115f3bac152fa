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
                 "--no-figures"]) == p.exit_code == 3
    cli = yaml.safe_load((tmp_path / "cli" / "report.yaml").read_text())
    # the file's integrity mark (its last line) is not part of the report's data
    assert cli.pop("integrity").startswith("sha256:")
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


# --------------------------------------------------------------------------- typed errors
# Every call of the API refuses bad input with the one-line InputError (issue 19), never
# SystemExit, AttributeError or a raw OSError; the argument is named in the message.


def _stub_plan(tmp_path):
    from planner.api import Plan

    return Plan(load_spec("planar-thesis"), tmp_path, 0, {"strategy": {"exists": True}})


def _one_line(exc_info, field: str) -> None:
    msg = str(exc_info.value)
    assert "\n" not in msg and msg.startswith(field + ":"), msg


@pytest.mark.parametrize("arg", ["x" * 5000, None, 3.5, "no/such/dir/spec.yaml"])
def test_load_spec_bad_input(arg):
    from planner.api import SpecError

    with pytest.raises(SpecError) as e:
        load_spec(arg)
    _one_line(e, "spec")


@pytest.mark.parametrize("kwargs, field", [
    ({"formulation": "bogus"}, "formulation"), ({"start": "middle"}, "start"),
    ({"verify": -1}, "verify"), ({"verify": 1.5}, "verify"), ({"verify": True}, "verify"),
    ({"verify_rate": float("nan")}, "verify_rate"), ({"verify_rate": 2}, "verify_rate"),
    ({"workers": 0}, "workers"), ({"workers": "2"}, "workers"),
    ({"weights": "step=1"}, "weights"), ({"weights": {"step": float("nan")}}, "weights.step"),
    ({"out": 3}, "out"), ({"out": ""}, "out"),
])
def test_plan_bad_arguments(kwargs, field):
    from planner.api import InputError

    with pytest.raises(InputError) as e:
        plan("planar-thesis", **kwargs)
    _one_line(e, field)


def test_plan_options_that_do_not_apply_to_the_spec():
    from planner.api import InputError

    with pytest.raises(InputError) as e:
        plan("planar-thesis", weights={"step": 1.0})
    _one_line(e, "--weight")
    with pytest.raises(InputError) as e:
        plan("planar-thesis", start="thesis")
    _one_line(e, "--start")
    with pytest.raises(InputError) as e:
        plan("planar-thesis", formulation="lp")
    _one_line(e, "--formulation")
    with pytest.raises(InputError) as e:
        plan("thesis-3d", weights={"speed": 1.0})
    _one_line(e, "--weight")


@pytest.mark.parametrize("samples", ["x", 2.5, float("nan"), 5, True])
def test_check_bad_samples(samples, tmp_path):
    from planner.api import InputError

    with pytest.raises(InputError) as e:
        check(_stub_plan(tmp_path), samples=samples)
    _one_line(e, "samples")


@pytest.mark.parametrize("p", [None, 3, ""])
def test_check_and_simulate_need_a_plan_or_a_report(p):
    from planner.api import InputError, simulate

    for call in (check, simulate):
        with pytest.raises(InputError) as e:
            call(p)
        _one_line(e, "plan")


def test_check_and_simulate_refuse_a_folder_without_a_report(tmp_path):
    from planner.api import InputError, simulate

    for call in (check, simulate):
        with pytest.raises(InputError) as e:
            call(tmp_path / "x")
        _one_line(e, "REPORT")


@pytest.mark.parametrize("kwargs, field", [
    ({"trials": 1.5}, "trials"), ({"trials": 0}, "trials"), ({"seed": "x"}, "seed"),
    ({"seed": -1}, "seed"), ({"workers": 0}, "workers"), ({"batch": 0}, "batch"),
    ({"scheduler": 5}, "scheduler"),
])
def test_simulate_bad_arguments(kwargs, field, tmp_path):
    from planner.api import InputError, simulate

    with pytest.raises(InputError) as e:
        simulate(_stub_plan(tmp_path), **kwargs)
    _one_line(e, field)


def test_realizable_and_enumerate_bad_arguments():
    from planner.api import InputError, enumerate_configurations, realizable

    with pytest.raises(InputError) as e:
        realizable("thesis-3d", workers=0)
    _one_line(e, "workers")
    with pytest.raises(InputError) as e:
        realizable("planar-thesis")
    _one_line(e, "spec")
    with pytest.raises(InputError) as e:
        enumerate_configurations(3, catalogue="nosuch")
    _one_line(e, "catalogue")


def test_parse_id_bad_input():
    from planner.api import InputError, parse_id

    with pytest.raises(InputError) as e:
        parse_id("not an id")
    assert "\n" not in str(e.value)

