"""The sweep's maps (issue 23 item 9): units on the axes, a colour of its own for 100 %,
both baselines visible with their n and 95 % intervals."""

import numpy as np
import pandas as pd
import pytest

from planner.sweep import maps


def test_wilson_interval_holds_the_rate_and_matches_a_known_value():
    lo, hi = maps.wilson(np.array([0.0, 6.0, 3.0]), np.array([6.0, 6.0, 6.0]))
    assert lo[0] == pytest.approx(0.0, abs=1e-12) and hi[0] == pytest.approx(0.3903, abs=1e-4)  # 0 of 6
    assert hi[1] == 1.0 and lo[1] == pytest.approx(0.6097, abs=1e-4)  # 6 of 6
    assert lo[2] < 0.5 < hi[2]


def test_axis_labels_name_units_and_95_and_100_differ_in_colour():
    assert maps.axis_label("clearance", "in") == "clearance (in)"
    assert maps.axis_label("hole.width", "mm") == "hole.width (mm)"
    assert maps.axis_label("mu", "in").startswith("μ")
    assert maps.RATE_NORM(0.95) != maps.RATE_NORM(1.0)
    assert maps.RATE_NORM(0.91) == maps.RATE_NORM(0.95)


def test_the_line_map_draws_coincident_baselines_with_their_n(tmp_path):
    df = pd.DataFrame({"mu": [0.4, 0.5], "planner_rate": [1.0, 0.95], "robot_rate": [0.0, 0.0],
                       "push_rate": [0.0, 0.0], "trials": [20, 20]})
    maps.line_map(df, "mu", {"mu": 0.5}, tmp_path / "r.png", "t", "in")
    assert (tmp_path / "r.png").stat().st_size > 1000
    out = maps.all_maps(df.assign(L=[2.0, 3.0]), ["mu", "L"], {"mu": 0.5, "L": 2.0}, True,
                        tmp_path, "spec", "in")
    assert [f["file"] for f in out] == ["map_mu_L.png"]
