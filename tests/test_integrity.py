"""The integrity mark of report.yaml (planner/integrity.py, issue 22 item 14): a report cut
short anywhere, or changed anywhere after it was written, is refused in one line; a report
marked 'integrity: edited' is read and validated field by field."""

from __future__ import annotations

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from contacts.errors import InputError
from planner.integrity import check_mark, digest, marked
from planner.output import dump_report

BODY = dump_report({"command": "plan", "spec": {"kind": "planar", "mu": 0.9},
                    "strategy": {"steps": [{"wrench": {"alpha": 0.6, "m_over_f": 0.78}}]}})


def test_a_written_report_carries_its_mark_last_and_stays_valid_yaml():
    last = BODY.rstrip("\n").rsplit("\n", 1)[1]
    body = BODY[: BODY.rindex("integrity:")]
    assert last == f"integrity: {digest(body)}" and last.startswith("integrity: sha256:")
    assert yaml.safe_load(BODY)["integrity"] == digest(body)
    check_mark(BODY, "r")
    # re-dumping data read back (mark included) marks it afresh, not twice
    assert dump_report(yaml.safe_load(BODY)) == BODY


@settings(max_examples=200, deadline=None)
@given(st.data())
def test_any_cut_is_refused(data):
    k = data.draw(st.integers(0, len(BODY) - 2))  # [:len-1] drops only the final newline: whole
    with pytest.raises(InputError, match="^REPORT: "):
        check_mark(BODY[:k], "r")


@settings(max_examples=200, deadline=None)
@given(st.data())
def test_any_change_of_one_character_is_refused(data):
    i = data.draw(st.integers(0, len(BODY) - 2))
    c = data.draw(st.characters(codec="utf-8").filter(lambda c: c != BODY[i]))
    with pytest.raises(InputError, match="^REPORT: "):
        check_mark(BODY[:i] + c + BODY[i + 1:], "r")


def test_edited_on_purpose_is_accepted_and_an_unmarked_report_says_why():
    body = BODY[: BODY.rindex("integrity:")]
    check_mark(body + "integrity: edited\n", "r")
    with pytest.raises(InputError, match="no integrity mark"):
        check_mark(body, "r")
    with pytest.raises(InputError, match="integrity: edited"):
        check_mark(body.replace("0.9", "0.8") + BODY[len(body):], "r")
    assert marked("a: 1") == marked("a: 1\n")


def test_reports_written_by_plan_and_rewritten_by_check_carry_a_matching_mark(tmp_path):
    from planner.cli import main
    from planner.feasibility.report_check import read_report

    out = tmp_path / "p"
    assert main(["plan", "tab-slot-mm", "-o", str(out), "--quiet", "--no-figures"]) == 0
    check_mark((out / "report.yaml").read_text(encoding="utf-8"), out)
    assert main(["check", str(out), "--samples", "10", "--quiet"]) == 0
    data = read_report(out / "report.yaml")  # rewritten with the certification: marked afresh
    assert "certification" in data and "integrity" not in data
