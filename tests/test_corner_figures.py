"""The default 3-D plan draws its figures (issue 23 item 9): the corner pivot, the lean
the switches read over time, and the verification's depth over time."""

import yaml

from planner.cli import main


def test_a_default_3d_plan_writes_its_three_figures_and_shows_them(tmp_path):
    out = tmp_path / "p"
    assert main(["plan", "loose-3d", "-o", str(out), "--quiet"]) == 0
    files = yaml.safe_load((out / "report.yaml").read_text())["figures"]
    assert files == ["pivot.png", "lean_vs_time.png", "verification_depth.png"]
    md = (out / "report.md").read_text()
    for f in files:
        assert (out / f).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f"]({f})" in md


def test_no_figures_and_no_verification_leave_them_out(tmp_path):
    out = tmp_path / "p"
    assert main(["plan", "loose-3d", "-o", str(out), "--quiet", "--no-figures"]) == 0
    assert not list(out.glob("*.png")) and "figures" not in yaml.safe_load(
        (out / "report.yaml").read_text())
    out2 = tmp_path / "q"
    assert main(["plan", "loose-3d", "-o", str(out2), "--quiet", "--no-verify"]) == 0
    assert sorted(p.name for p in out2.glob("*.png")) == ["lean_vs_time.png", "pivot.png"]
