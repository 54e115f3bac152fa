"""The command line for scripts (issue 13): documented exit codes, ``--format json``
summaries built from the written files, ``-o`` and ``--quiet``."""

from __future__ import annotations

import json

import yaml

from planner.cli import main


def test_plan_and_check_json_say_what_the_files_say(tmp_path, capsys):
    out = tmp_path / "o"
    rc = main(["plan", "tab-slot-mm", "-o", str(out), "--no-figures", "--quiet", "--format", "json"])
    s = json.loads(capsys.readouterr().out)
    rep = yaml.safe_load((out / "report.yaml").read_text())
    assert s["exit_code"] == rc == 0 and s["kind"] == "planar"
    assert [x["wrench"] for x in s["strategy"]["steps"]] == [x["wrench"] for x in rep["strategy"]["steps"]]
    rc = main(["check", str(out), "--samples", "20", "--format", "json"])
    c = json.loads(capsys.readouterr().out)
    cert = yaml.safe_load((out / "certification.yaml").read_text())
    assert c["verdict"] == cert["verdict"]
    assert c["exit_code"] == rc == (0 if cert["verdict"] == "certified" else 3)
    assert len(c["segments"]) == len(cert["segments"])


def test_3d_json_gives_each_pose_feedback_step_its_rule(tmp_path, capsys):
    """A 3-D pose-feedback step has no constant wrench: the JSON gives the rule it is computed
    from, as report.yaml has it."""
    out = tmp_path / "o"
    rc = main(["plan", "industreal", "-o", str(out), "--no-figures", "--quiet", "--format", "json",
               "--no-verify"])
    s = json.loads(capsys.readouterr().out)
    rep = yaml.safe_load((out / "report.yaml").read_text())
    assert s["exit_code"] == rc
    steps = rep["strategy"]["steps"]
    assert steps and [x["rule"] for x in s["strategy"]["steps"]] == [x["rule"] for x in steps]
    assert [x["name"] for x in s["strategy"]["steps"]] == [x["name"] for x in steps]


def test_not_certified_is_exit_3_and_quiet_prints_the_verdict_only(tmp_path, capsys):
    out = tmp_path / "o"
    # the thesis's single wrench: certified by the thesis's delta test only
    assert main(["plan", "planar-thesis", "-o", str(out), "--no-figures", "--quiet",
                 "--formulation", "thesis"]) == 0
    capsys.readouterr()
    assert main(["check", str(out), "--samples", "20", "--quiet"]) == 3
    assert capsys.readouterr().out == "verdict: not certified\n"


def test_no_certified_strategy_is_exit_3_with_a_report(tmp_path, capsys):
    spec = yaml.safe_load(open(__import__("contacts.shipped", fromlist=["x"]).shipped_path("planar-thesis")))
    spec["robot"] = {"max_moment_over_force": 0.05}
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(spec))
    rc = main(["plan", str(f), "-o", str(tmp_path / "o"), "--quiet", "--format", "json"])
    s = json.loads(capsys.readouterr().out)
    assert rc == s["exit_code"] == 3 and s["strategy"]["exists"] is False and s["strategy"]["why"]
    assert (tmp_path / "o" / "report.md").is_file()


def test_help_is_plain_text_and_every_quiet_has_its_short_form(capsys):
    """Issue 23 item 10: --help reads in a terminal (no reStructuredText) and names the exit
    codes; -q is --quiet on every command that has it."""
    import pytest

    with pytest.raises(SystemExit):
        main(["--help"])
    text = capsys.readouterr().out
    assert "``" not in text and "exit codes: 0" in text and "3 a complete run" in text
    for command in ("plan", "check", "simulate", "export", "study", "enumerate", "sweep"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        assert "-q, --quiet" in capsys.readouterr().out, command


def test_planar_report_steps_count_from_1_as_report_md_does(tmp_path):
    """Issue 23 item 10: report.yaml's (and the API's) steps[i]['step'] is the step number
    report.md shows: 1 for the first."""
    import yaml

    out = tmp_path / "p"
    main(["plan", "planar-mu05", "-o", str(out), "--no-figures", "--quiet"])
    steps = yaml.safe_load((out / "report.yaml").read_text())["strategy"]["steps"]
    assert [s["step"] for s in steps] == list(range(1, len(steps) + 1))
    assert "| 1 (branch) |" in (out / "report.md").read_text()


def test_export_format_json_lists_what_it_wrote(tmp_path, capsys):
    """Issue 23 item 10: export prints one JSON object with --format json."""
    out = tmp_path / "p"
    main(["plan", "planar-mu05", "-o", str(out), "--no-figures", "--quiet"])
    capsys.readouterr()
    assert main(["export", str(out), "--mjcf", "--policy", "-o", str(tmp_path / "x"),
                 "--format", "json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["command"] == "export" and s["exit_code"] == 0
    assert s["written"] == ["setup.xml", "policy.json"] and s["folder"] == str(tmp_path / "x")


def test_plan_json_says_why_it_exits_3(tmp_path, capsys):
    out = tmp_path / "p"
    assert main(["plan", "planar-thesis", "-o", str(out), "--quiet", "--no-figures",
                 "--format", "json"]) == 3
    doc = json.loads(capsys.readouterr().out)
    assert doc["exit_code"] == 3 and "declared envelope" in doc["why"]


def test_study_format_json_is_study_yaml(tmp_path, capsys):
    out = tmp_path / "s"
    assert main(["study", "planar-thesis", "--vary", "mu=0.3:0.5:0.1", "-o", str(out), "-q",
                 "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    on_disk = yaml.safe_load((out / "study.yaml").read_text())
    assert doc["command"] == "study" and doc["exit_code"] == 0 and doc["parameter"] == "mu"
    assert doc["values"] == on_disk["values"] and [v["mu"] for v in doc["values"]] == [0.3, 0.4, 0.5]


def test_check_json_names_the_pose_steps_that_have_no_configuration():
    # a 3-D pose plan's steps 2-3 (re-aim, free push) have no contact configuration: the
    # summary says which step each is and what certifies it, not a bare null
    from planner.cli.summary import _segment

    pose = {"step": 2, "name": "re-aim", "configuration": None, "certified_by": "simulation only",
            "certified": None, "verified_in_simulation": True, "samples": [1, 2, 3]}
    assert _segment(pose) == {"configuration": None, "certified": None, "step": 2, "name": "re-aim",
                              "certified_by": "simulation only", "verified_in_simulation": True}
    planar = {"configuration": "3", "certified": True, "states": [0, 399], "margins": {}}
    assert _segment(planar) == {"configuration": "3", "certified": True}
