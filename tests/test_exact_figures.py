"""The exact planar report's step figures (planner.planar.exact.figures), drawn from
made-up grids: a certified set of one grid cell is drawn as a visible cell (with a zoom
panel), and a region cut by the end of the M/F grid gets the dashed cap lines, their
legend entry and the caption's sentence; a region inside the grid gets none of them."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import PolyCollection
from matplotlib.colors import to_rgba

from planner.planar.exact.figures import FACE, RegionView, _edges, region_figure, step_caption

ALPHA = np.linspace(-1.45, 1.45, 121)
M = np.linspace(-12.0, 12.0, 161)


def _view(ok: np.ndarray, chosen: tuple[float, float], interval=None, cap: float = 12.0,
          m: np.ndarray = M) -> RegionView:
    return RegionView(alpha=ALPHA, m=m, ok=ok, chosen=chosen, interval=interval, cap=cap,
                      title="Step 9 (test)", chosen_text="α = 0 rad, M/F = 0 in", margin=0.01)


def _cell_collections(ax) -> list[PolyCollection]:
    return [c for c in ax.collections if isinstance(c, PolyCollection)
            and np.allclose(c.get_facecolor()[0], to_rgba(FACE))]


def _dashed_levels(ax) -> list[float]:
    """The heights of the dashed horizontal lines across the axes."""
    return sorted(float(ln.get_ydata()[0]) for ln in ax.get_lines()
                  if ln.get_linestyle() == "--" and len(set(ln.get_ydata())) == 1
                  and len(ln.get_xdata()) == 2 and ln.get_xdata()[0] != ln.get_xdata()[1])


def _legend_texts(fig) -> list[str]:
    return [t.get_text() for leg in fig.legends for t in leg.get_texts()]


def test_one_certified_cell_is_a_visible_cell_with_a_zoom():
    ok = np.zeros((len(ALPHA), len(M)), bool)
    ok[80, 90] = True
    v = _view(ok, (float(ALPHA[80]), float(M[90])))
    fig, axes = region_figure(v)
    try:
        assert len(axes) == 2  # a single cell is a speck on the full axes: zoomed in on
        ea, em = _edges(ALPHA), _edges(M)
        for ax in axes:
            (cells,) = _cell_collections(ax)
            (path,) = cells.get_paths()
            x, y = path.vertices[:, 0], path.vertices[:, 1]
            assert (x.min(), x.max(), y.min(), y.max()) == pytest.approx((ea[80], ea[81], em[90], em[91]))
        # and it is drawn: pixels of the cells' colour inside the full panel
        fig.canvas.draw()
        img = np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(int)
        face = np.array(to_rgba(FACE)[:3]) * 255
        x0, y0, x1, y1 = axes[0].get_window_extent().extents
        h = img.shape[0]
        panel = img[int(h - y1):int(h - y0), int(x0):int(x1)]
        assert (np.abs(panel - face).sum(axis=-1) < 30).sum() >= 4
        assert "zooms in" in step_caption(v)
    finally:
        plt.close(fig)


def test_region_cut_at_the_cap_gets_dashed_cap_lines_legend_and_caption():
    ok = np.zeros((len(ALPHA), len(M)), bool)
    ok[:, 120:] = True  # certified up to the last M/F row: the grid, not the mechanics, ends it
    v = _view(ok, (0.0, 10.0), interval=(6.0, 12.0))
    fig, axes = region_figure(v)
    try:
        assert len(axes) == 1
        assert _dashed_levels(axes[0]) == [-12.0, 12.0]
        assert "M/F cap ±12 in" in _legend_texts(fig)
        lo, hi = axes[0].get_ylim()
        assert lo < -12.0 and hi > 12.0  # the lines are inside the axes, not on their frame
    finally:
        plt.close(fig)
    text = step_caption(v)
    assert "cut at M/F = ±12 in (dashed lines) by the robot's M/F cap" in text
    assert "not by the mechanics" in text


def test_region_cut_at_a_finer_grid_below_the_cap_says_so():
    m = np.linspace(-3.0, 3.0, 161)
    ok = np.zeros((len(ALPHA), len(m)), bool)
    ok[40:60, 150:] = True
    v = _view(ok, (float(ALPHA[50]), 2.9), cap=12.0, m=m)
    fig, axes = region_figure(v)
    try:
        assert all(_dashed_levels(ax) == [-3.0, 3.0] for ax in axes)
        assert "end of this step's M/F grid ±3 in" in _legend_texts(fig)
        assert not any("cap" in t for t in _legend_texts(fig))
    finally:
        plt.close(fig)
    assert "finer M/F grid" in step_caption(v) and "M/F cap" not in step_caption(v)


def test_region_inside_the_grid_has_no_cap_line():
    ok = np.zeros((len(ALPHA), len(M)), bool)
    ok[20:100, 60:100] = True
    v = _view(ok, (0.0, 0.0), interval=(-3.0, 3.0))
    fig, axes = region_figure(v)
    try:
        assert len(axes) == 1 and _dashed_levels(axes[0]) == []
        texts = _legend_texts(fig)
        assert len(texts) == 3 and not any("cap" in t or "grid ±" in t for t in texts)
        (cells,) = _cell_collections(axes[0])
        assert len(cells.get_paths()) == 80  # one run of cells per α column
    finally:
        plt.close(fig)
    assert "cut at" not in step_caption(v) and "zooms" not in step_caption(v)
