"""The seeded spec generator (contacts/specgen.py): every draw is a valid spec inside the
declared ranges, a function of (seed, index) only; and the planner answers on one it
was never tuned on (exit 0 or 3 with a report, never a traceback)."""

from __future__ import annotations

import pytest
import yaml
from hypothesis import example, given, settings
from hypothesis import strategies as st

from contacts.spec import spec_from_dict
from contacts.specgen import WIDTHS, Ranges, clearance_fraction, generated_spec, generated_specs
from planner.cli import main

R = Ranges()


def _inside(x: float, lo_hi: tuple[float, float], rel: float = 1e-4) -> bool:
    lo, hi = lo_hi
    return lo * (1 - rel) <= x <= hi * (1 + rel)  # six-digit rounding of the written values


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(["planar", "spatial"]), st.integers(0, 2**31 - 1), st.integers(0, 10**6))
@example("spatial", 557, 187)  # a 261 mm long peg: its long-axis clearance is 1.5 % off
def test_every_draw_is_a_valid_spec_inside_the_ranges(kind, seed, index):
    d = generated_spec(kind, seed, index)
    spec = spec_from_dict(yaml.safe_load(yaml.safe_dump(d)), d["name"])  # as a file holds it
    assert spec.kind == kind and d["units"] in WIDTHS
    w = d["peg"]["width"]
    c = d["hole"]["width"] - w
    # every length is written to six significant digits: a difference of two of them (the
    # clearance) is exact to 1e-5 of the larger, not to a fraction of itself
    tol = lambda x: 1e-5 * x  # noqa: E731
    assert _inside(w, WIDTHS[d["units"]]) and _inside(d["mu"], R.mu)
    lo, hi = R.clearance_fraction
    assert lo - tol(w + c) / w <= clearance_fraction(d) <= hi + tol(w + c) / w
    assert _inside(d["force_distance"] / w, R.force_distance_widths)
    assert _inside(d["uncertainty"] / c, R.uncertainty_clearances, 1e-4 + tol(w + c) / c)
    if kind == "spatial":
        length = d["peg"]["length"]
        assert _inside(length / w, R.aspect)
        assert abs(d["hole"]["length"] - length - c) <= tol(length + c) + tol(w + c)
    else:
        import math

        crossing = math.acos(w / (w + c))
        assert d["initial_tilt"] >= crossing + 0.02 - 1e-5
        assert _inside(d["initial_tilt"], R.initial_tilt) or d["initial_tilt"] <= crossing + 0.12 + 1e-5


@given(st.integers(0, 10**6), st.integers(1, 8))
@settings(max_examples=20, deadline=None)
def test_spec_i_of_a_seed_does_not_depend_on_how_many_are_drawn(seed, n):
    many = generated_specs("spatial", n + 2, seed)
    assert generated_specs("spatial", n, seed) == many[:n]
    assert many[0] != generated_specs("spatial", 1, seed + 1)[0]


def test_the_ranges_are_spanned():
    """Over 200 draws each range is used from near its bottom to near its top (a generator
    stuck in a corner would test nothing new)."""
    ds = generated_specs("spatial", 200, 5)
    aspects = [d["peg"]["length"] / d["peg"]["width"] for d in ds]
    clear = [clearance_fraction(d) for d in ds]
    mus = [d["mu"] for d in ds]
    assert min(aspects) < 1.5 and max(aspects) > 6
    assert min(clear) < 0.0015 and max(clear) > 0.013
    assert min(mus) < 0.15 and max(mus) > 0.75
    assert {d["units"] for d in ds} == {"mm", "in"}


@pytest.mark.parametrize("index", [0, 7])  # 7 drew a start tilt below θc before the redraw
def test_the_planner_answers_on_a_generated_planar_spec(tmp_path, capsys, index):
    data = generated_spec("planar", 0, index)
    path = tmp_path / "gen.yaml"
    path.write_text(yaml.safe_dump(data))
    rc = main(["plan", str(path), "-o", str(tmp_path / "p"), "--quiet", "--no-figures"])
    err = capsys.readouterr().err
    assert rc in (0, 3) and "Traceback" not in err
    rep = yaml.safe_load((tmp_path / "p" / "report.yaml").read_text())
    assert rep["spec"]["name"] == data["name"] and "strategy" in rep


def test_a_step_on_the_region_boundary_is_not_a_certificate(tmp_path, capsys):
    """Generated planar spec 1 of seed 0 (μ 0.14, L 9 w, clearance 1.1 % of w): its best
    3 → 5 wrench clears the exact tests by ~1e-8 per unit load, and that strategy inserted 0 of
    30 fresh trials (benchmarks/generated.py, docs/generated.md).  Below the floor
    planner.min_step_margin it is refused, with why; a spec that sets the floor to 0 gets it."""
    data = generated_spec("planar", 0, 1)
    path = tmp_path / "gen.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["plan", str(path), "-o", str(tmp_path / "p"), "--quiet", "--no-figures"]) == 3
    rep = yaml.safe_load((tmp_path / "p" / "report.yaml").read_text())
    assert not rep["strategy"]["exists"] and "min_step_margin" in rep["strategy"]["why"]
    path.write_text(yaml.safe_dump({**data, "planner": {"min_step_margin": 0}}))
    assert main(["plan", str(path), "-o", str(tmp_path / "q"), "--quiet", "--no-figures"]) == 0
    rep = yaml.safe_load((tmp_path / "q" / "report.yaml").read_text())
    margins = [s["robust_margin_per_unit_load"] for s in rep["strategy"]["steps"]]
    assert 0 < min(margins) < 1e-6


def test_a_vertex_leaving_a_face_is_no_traceback(tmp_path, capsys):
    """Generated 3-D spec 3 of seed 0 (34 x 26 mm, μ 0.11): the corner path met a vertex on
    the top surface reaching the surface's bound, an event the graph search named as if the
    face were an edge, and plan ended in a ValueError traceback (exit 1)."""
    data = generated_spec("spatial", 0, 3)
    path = tmp_path / "gen.yaml"
    path.write_text(yaml.safe_dump(data))
    rc = main(["plan", str(path), "-o", str(tmp_path / "p"), "--quiet", "--no-figures",
               "--no-verify"])
    assert rc in (0, 3) and "Traceback" not in capsys.readouterr().err
