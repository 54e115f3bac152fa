"""``chamferless enumerate`` end to end (argparse parser built locally so the
test does not depend on the other sub-commands)."""

from __future__ import annotations

import argparse
import csv
import io
import json

import pytest
import yaml

from contacts.errors import InputError
from planner.cli import enumerate as cmd_enumerate


def _run(capsys, *argv: str) -> str:
    parser = argparse.ArgumentParser()
    cmd_enumerate.register(parser.add_subparsers())
    args = parser.parse_args(["enumerate", *argv])
    assert args.func(args) == 0
    return capsys.readouterr().out


def test_json_spatial(capsys):
    data = json.loads(_run(capsys, "--dim", "3", "--format", "json"))
    assert len(data) == 2568
    assert len({d["type"] for d in data}) == 23
    assert all({"id", "type", "dof"} <= d.keys() for d in data)


def test_json_planar_grouped_ends_with_totals(capsys):
    data = json.loads(_run(capsys, "--dim", "2", "--format", "json", "--group-by", "dof"))
    *configs, last = data
    assert len(configs) == 14
    assert last["totals"]["1"] == 4 and last["totals"]["2"] == 10
    assert last["totals"]["configurations"] == 14


def test_csv_yaml_and_table(capsys):
    rows = list(csv.reader(io.StringIO(_run(capsys, "--format", "csv", "--group-by", "type"))))
    totals = {r[1]: int(r[2]) for r in rows if r[0] == "TOTAL"}
    assert totals["SE1:TE1"] == 16 and totals["types"] == 23
    data = yaml.safe_load(_run(capsys, "--dim", "2", "--format", "yaml"))
    assert [d["id"] for d in data][:2] == ["1", "1'"]
    table = _run(capsys, "--dim", "2", "--group-by", "contacts")
    assert "# contacts 2: 4" in table


def test_options_change_the_count(capsys):
    lit = json.loads(_run(capsys, "--format", "json", "--rules", "literal", "--max-contacts", "2"))
    thesis = json.loads(_run(capsys, "--format", "json", "--max-contacts", "2"))
    assert len(lit) > len(thesis)


@pytest.mark.parametrize("argv,field", [(["--rules", "loose"], "--rules"),
                                        (["--kinds", "glue"], "--kinds"),
                                        (["--max-contacts", "0"], "--max-contacts"),
                                        (["--dim", "2", "--columns", "all"], "--columns")])
def test_bad_options_are_input_errors(capsys, argv, field):
    parser = argparse.ArgumentParser()
    cmd_enumerate.register(parser.add_subparsers())
    args = parser.parse_args(["enumerate", *argv])
    with pytest.raises(InputError) as exc:
        args.func(args)
    assert exc.value.field == field and "\n" not in str(exc.value)


def test_main_exits_2_on_bad_option(capsys):
    from planner.cli import main
    try:
        rc = main(["enumerate", "--rules", "loose"])
    except ImportError:  # another sub-command not written yet
        pytest.skip("planner.cli cannot load all sub-commands yet")
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "rules" in err[0]
