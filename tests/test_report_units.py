"""Reports follow the spec's units (issue 13): the spec echo is the user's file, report.md
gives angles in ``angle_units`` and every number its unit, the verdict comes first, every
figure has a caption, the figures' legends match what is drawn and the inscribed circle is
round."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib.figure
import pytest
import yaml

from contacts import yaml_strict
from contacts.spec import load_spec
from contacts.units import Display
from planner.cli import main
from planner.output import dump_yaml

ROOT = Path(__file__).resolve().parent.parent

DEG_SPEC = """\
# planar-thesis written in degrees, with the hole given by its clearance
kind: planar
name: pt-deg
units: in
peg: {width: 0.995}
hole: {clearance: 0.005}
force_distance: 2.0
mu: 0.9
initial_tilt: 11.459155902616464   # 0.2 rad
angle_units: deg
uncertainty: 0.02
"""


def _section(md: str, title: str) -> str:
    """The text of the ``## title`` section of a report.md."""
    start = md.index(f"## {title}\n")
    nxt = md.find("\n## ", start + 1)
    return md[start:] if nxt < 0 else md[start:nxt]


@pytest.fixture(scope="module")
def deg_plans(tmp_path_factory):
    """The same planar peg planned from a degree spec and from the shipped radian spec."""
    d = tmp_path_factory.mktemp("deg")
    (d / "pt-deg.yaml").write_text(DEG_SPEC, encoding="utf-8")
    # both certified at the nominal robot, not over the default envelope: exit 3 (issue 20)
    assert main(["plan", str(d / "pt-deg.yaml"), "-o", str(d / "deg"), "--no-figures",
                 "--quiet"]) == 3
    assert main(["plan", "planar-thesis", "-o", str(d / "rad"), "--no-figures", "--quiet"]) == 3
    return d


def test_spec_echo_is_the_users_file(deg_plans):
    rep = yaml.safe_load((deg_plans / "deg" / "report.yaml").read_text(encoding="utf-8"))
    written = yaml_strict.load_file(deg_plans / "pt-deg.yaml", what="spec")
    assert rep["spec"] == written  # values, units, the clearance form and the degree tilt
    assert rep["spec"]["initial_tilt"] == 11.459155902616464  # every digit, not 10
    # the machine fields say their units
    assert rep["units"] == {"length": "in", "angle": "rad", "m_over_f": "in"}
    assert rep["initial_condition"]["tilt"] == pytest.approx(0.2, abs=1e-9)


def test_degree_spec_plans_the_same_strategy(deg_plans):
    deg = yaml.safe_load((deg_plans / "deg" / "report.yaml").read_text(encoding="utf-8"))
    rad = yaml.safe_load((deg_plans / "rad" / "report.yaml").read_text(encoding="utf-8"))
    assert deg["strategy"] == rad["strategy"]


def test_degree_spec_gives_degrees_in_report_md(deg_plans):
    md = (deg_plans / "deg" / "report.md").read_text(encoding="utf-8")
    head = _section(md, "The wrench to command") + _section(md, "What to sense")
    assert "α (deg)" in head and "°" in head
    assert not re.search(r"\brad\b", head), head
    md_rad = (deg_plans / "rad" / "report.md").read_text(encoding="utf-8")
    head_rad = _section(md_rad, "The wrench to command") + _section(md_rad, "What to sense")
    assert "α (rad)" in head_rad and "°" not in head_rad


def test_verdict_first_then_wrench_sensing_evidence(deg_plans):
    md = (deg_plans / "deg" / "report.md").read_text(encoding="utf-8")
    order = ["**Verdict:**", "## The wrench to command", "## What to sense", "## Evidence"]
    assert [md.index(s) for s in order] == sorted(md.index(s) for s in order)
    assert "certified by the exact damped Coulomb model" in _section(md, "Result")


def test_check_and_simulate_read_the_echo_back_and_the_verdict_says_so(deg_plans):
    pytest.importorskip("mujoco")
    out = deg_plans / "deg"
    assert main(["check", str(out), "--quiet"]) == 0
    assert main(["simulate", str(out), "--trials", "2", "--quiet"]) == 0
    md = (out / "report.md").read_text(encoding="utf-8")
    result = _section(md, "Result")
    assert "`chamferless check`: **certified**" in result
    assert re.search(r"\*\*Measured: \d+\.\d % of 2 simulated trials inserted\*\*", result)
    # the sections check and simulate added stay, once each
    assert md.count("<!-- certification: begin -->") == 1 and md.count("<!-- simulation: begin -->") == 1
    sim = _section(md, "Simulated trials (MuJoCo)")
    assert "°" in sim and "*Depth of the peg below the rim (in)" in sim


@pytest.fixture(scope="module")
def thesis_plan(tmp_path_factory):
    """planar-thesis, thesis formulation, with figures; the figures drawn are kept."""
    d = tmp_path_factory.mktemp("thesis")
    drawn: list = []
    real = matplotlib.figure.Figure.savefig

    def keep(fig, *a, **k):
        drawn.append(fig)
        return real(fig, *a, **k)

    mp = pytest.MonkeyPatch()
    mp.setattr(matplotlib.figure.Figure, "savefig", keep)
    try:
        assert main(["plan", "planar-thesis", "--formulation", "thesis", "-o", str(d / "p"),
                     "--quiet"]) == 0
    finally:
        mp.undo()
    return d / "p", drawn


def test_every_figure_has_a_caption(thesis_plan):
    out, _ = thesis_plan
    md = (out / "report.md").read_text(encoding="utf-8")
    rep = yaml.safe_load((out / "report.yaml").read_text(encoding="utf-8"))
    assert rep["figures"]
    lines = md.splitlines()
    for f in rep["figures"]:
        i = next(k for k, x in enumerate(lines) if x.endswith(f"]({f})"))
        caption = lines[i + 2]
        assert caption.startswith("*") and caption.endswith("*") and len(caption) > 40, f
    order = ["**Verdict:**", "## The wrench to command", "## What to sense", "## Evidence"]
    assert [md.index(s) for s in order] == sorted(md.index(s) for s in order)
    assert "thesis's sliding test" in _section(md, "Result")


def test_inscribed_circle_is_round_and_legends_match(thesis_plan):
    _, drawn = thesis_plan
    circles = [ln for fig in drawn for ax in fig.axes for ln in ax.get_lines()
               if ln.get_label().startswith("largest inscribed circle")]
    assert len(circles) == 1
    ln = circles[0]
    ax = ln.axes
    ax.figure.canvas.draw()
    xy = ax.transData.transform(ln.get_xydata())
    w, h = xy[:, 0].max() - xy[:, 0].min(), xy[:, 1].max() - xy[:, 1].min()
    assert w == pytest.approx(h, rel=0.02)  # round on the page
    for fig in drawn:
        for ax in fig.axes:
            # no translucent fill: overlapping ones blend into colours no legend entry has
            for p in ax.patches:
                assert p.get_alpha() in (None, 1.0), (ax.get_title(), p)
            leg = ax.get_legend()
            if leg is None:
                continue
            drawn_labels = {a.get_label() for a in ax.patches + ax.lines + ax.collections}
            for t in leg.get_texts():
                assert t.get_text() in drawn_labels, (ax.get_title(), t.get_text())


def test_state_plot_alpha_across_beta_up_with_units(tmp_path, monkeypatch):
    drawn: list = []
    real = matplotlib.figure.Figure.savefig
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig",
                        lambda fig, *a, **k: (drawn.append(fig), real(fig, *a, **k))[1])
    assert main(["state", "--thesis-case", "1", "--plot", str(tmp_path / "s")]) == 0
    axes = [ax for fig in drawn for ax in fig.axes]
    assert len(axes) >= 2
    for ax in axes:
        assert ax.get_xlabel().startswith("α") and ax.get_xlabel().endswith("(rad)")
        assert ax.get_ylabel().startswith("β") and ax.get_ylabel().endswith("(rad)")
    assert any("(in;" in ax.get_title() for ax in axes)  # the M/F surfaces in the spec's unit


def test_display_units():
    d = Display("in", "deg")
    assert d.ang(0.2, 4) == "11.46°" and Display("mm", "rad").ang(0.2) == "0.2 rad"
    assert (d.force_unit, d.moment_unit, d.moment_value(3.0)) == ("lbf", "in·lbf", 3.0)
    mm = Display("mm")
    assert (mm.force_unit, mm.moment_unit) == ("N", "N·m")
    assert mm.moment_value(1500.0) == pytest.approx(1.5)  # N·mm -> N·m
    assert Display.of_spec(load_spec(ROOT / "configs" / "tab-slot-mm.yaml")).length == "mm"


def test_spec_numbers_are_written_as_read():
    text = dump_yaml({"spec": {"a": 11.459155902616464, "b": [1e-05, 0.995]},
                      "x": 11.459155902616464})
    back = yaml.safe_load(text)
    assert back["spec"] == {"a": 11.459155902616464, "b": [1e-05, 0.995]}
    assert back["x"] == 11.4591559  # computed numbers keep their 10 digits
