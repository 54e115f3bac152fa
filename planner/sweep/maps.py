"""Success-rate maps of a sweep (matplotlib, Agg).

For every pair of varied parameters: the planner strategy's measured success
rate over the pair, averaged over any other varied parameters (a grid is drawn
as cells, a random sample as points), with the base spec's own point marked by
a star.  With one varied parameter: the success rates of the planner and both
baselines against it.  Points whose spec was refused are drawn hatched/grey.
"""

from __future__ import annotations

import itertools
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

LABELS = {"planner_rate": "planner strategy", "robot_rate": "thesis robot wrench",
          "push_rate": "straight push"}
# the baselines often coincide (both 0 %): each its own marker, line and offset so that
# neither hides the other; the planner is drawn last, on top
STYLES = {"planner_rate": dict(marker="o", ls="-", lw=1.6, zorder=3),
          "robot_rate": dict(marker="s", ls="--", lw=1.0, mfc="none", zorder=2),
          "push_rate": dict(marker="^", ls=":", lw=1.0, mfc="none", zorder=2)}
# 10-point bands, and 100 % a colour of its own: 95 and 100 % are told apart at a glance
RATE_BOUNDS = np.r_[np.arange(0.0, 1.0, 0.1), 0.995, 1.0]
RATE_CMAP = plt.get_cmap("viridis", len(RATE_BOUNDS) - 1)
RATE_NORM = matplotlib.colors.BoundaryNorm(RATE_BOUNDS, len(RATE_BOUNDS) - 1, clip=True)
LENGTHS = ("clearance", "L", "eps", "force_distance", "uncertainty")
Z95 = 1.959963984540054  # two-sided 95 %


def axis_label(name: str, units: str) -> str:
    """A varied parameter with its unit: lengths in the spec's unit, μ unitless."""
    if name in LENGTHS or name.startswith(("peg.", "hole.")):
        return f"{name} ({units})"
    return "μ (friction coefficient)" if name == "mu" else name


def wilson(k: np.ndarray, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The two-sided 95 % Wilson interval of k successes in n trials (n > 0)."""
    p = k / n
    centre = (p + Z95 ** 2 / (2 * n)) / (1 + Z95 ** 2 / n)
    half = Z95 * np.sqrt(p * (1 - p) / n + Z95 ** 2 / (4 * n ** 2)) / (1 + Z95 ** 2 / n)
    return np.clip(centre - half, 0, 1), np.clip(centre + half, 0, 1)


def _edges(values: np.ndarray) -> np.ndarray:
    if len(values) == 1:
        return np.array([values[0] - 0.5, values[0] + 0.5]) if values[0] == 0 else \
            np.array([values[0] * 0.95, values[0] * 1.05])
    mid = (values[1:] + values[:-1]) / 2
    return np.concatenate([[2 * values[0] - mid[0]], mid, [2 * values[-1] - mid[-1]]])


def pair_map(df: pd.DataFrame, a: str, b: str, base: dict, grid: bool, path: Path,
             title: str, units: str = "") -> None:
    rate = df["planner_rate"].astype("float64")
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    if grid:
        xs = np.array(sorted(df[a].astype("float64").unique()))
        ys = np.array(sorted(df[b].astype("float64").unique()))
        Z = np.full((len(ys), len(xs)), np.nan)
        g = pd.DataFrame({"x": df[a].astype("float64"), "y": df[b].astype("float64"), "r": rate})
        for (x, y), grp in g.groupby(["x", "y"]):
            vals = grp["r"].dropna()
            if len(vals):
                Z[np.searchsorted(ys, y), np.searchsorted(xs, x)] = vals.mean()
        ax.set_facecolor("#d0d0d0")  # refused points: no cell drawn
        mesh = ax.pcolormesh(_edges(xs), _edges(ys), np.ma.masked_invalid(Z), cmap=RATE_CMAP,
                             norm=RATE_NORM, shading="flat")
        for i, j in itertools.product(range(len(ys)), range(len(xs))):
            if np.isfinite(Z[i, j]):
                ax.text(xs[j], ys[i], f"{100 * Z[i, j]:.0f}", ha="center", va="center", fontsize=7,
                        color="white" if Z[i, j] < 0.6 else "black")
    else:
        ok = rate.notna()
        mesh = ax.scatter(df[a][ok], df[b][ok], c=rate[ok], cmap=RATE_CMAP, norm=RATE_NORM, s=30)
        ax.scatter(df[a][~ok], df[b][~ok], marker="x", color="#888888", s=20,
                   label="spec refused / not simulated")
    if base.get(a) is not None and base.get(b) is not None:
        # a hollow star: the cell's rate stays readable under it
        ax.plot([base[a]], [base[b]], marker="*", markersize=18, markerfacecolor="none",
                markeredgecolor="red", markeredgewidth=1.4, linestyle="none",
                label="the base spec's point")
    fig.colorbar(mesh, ax=ax, label="planner strategy: success rate")
    ax.set_xlabel(axis_label(a, units))
    ax.set_ylabel(axis_label(b, units))
    ax.set_title("\n".join(textwrap.wrap(title, 80)), fontsize=8)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def line_map(df: pd.DataFrame, a: str, base: dict, path: Path, title: str,
             units: str = "") -> None:
    """Each strategy's rate against ``a``, with its 95 % Wilson interval over the point's
    trials (the n is in the legend)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    x = df[a].astype("float64").to_numpy()
    order = np.argsort(x)
    n = df["trials"].astype("float64").to_numpy()[order] if "trials" in df else None
    span = float(np.ptp(x)) or 1.0
    for k, (col, label) in enumerate(LABELS.items()):
        y = df[col].astype("float64").to_numpy()[order]
        xs = x[order] + (k - 1) * 0.008 * span  # side by side where they coincide
        ok = np.isfinite(y) & (n > 0) if n is not None else np.isfinite(y)
        if n is not None and ok.any():
            lo, hi = wilson(y[ok] * n[ok], n[ok])
            # the interval holds the rate; the clip takes off rounding's 1e-17 below zero
            err = np.maximum(0.0, [y[ok] - lo, hi - y[ok]])
            ax.errorbar(xs[ok], y[ok], yerr=err, capsize=2, elinewidth=0.7, label=label,
                        **STYLES[col])
        else:
            ax.plot(xs, y, label=label, **STYLES[col])
    if base.get(a) is not None:
        ax.axvline(base[a], color="red", linestyle="--", label="the base spec's value")
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel(axis_label(a, units))
    trials = "" if n is None or not len(n) else f" (n = {int(np.nanmin(n))}" + (
        f"–{int(np.nanmax(n))}" if np.nanmax(n) != np.nanmin(n) else "") + " trials a point)"
    ax.set_ylabel("success rate, 95 % interval" + trials)
    ax.set_title("\n".join(textwrap.wrap(title, 80)), fontsize=8)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def all_maps(df: pd.DataFrame, params: list[str], base: dict, grid: bool, folder: Path,
             spec_name: str, units: str = "") -> list[dict]:
    """Draw every map into ``folder``; returns ``[{file, caption}]``."""
    out = []
    if len(params) == 1:
        a = params[0]
        name = f"rates_vs_{a}.png"
        cap = (f"{spec_name}: success rate of the planner strategy and both baselines against "
               f"{a} (dashed: the base spec's value).")
        line_map(df, a, base, folder / name, cap, units)
        out.append({"file": name, "caption": cap})
    for a, b in itertools.combinations(params, 2):
        name = f"map_{a}_{b}.png"
        others = [p for p in params if p not in (a, b)]
        cap = (f"{spec_name}: planner strategy success rate over {a} and {b}"
               + (f", averaged over {', '.join(others)}" if others else "")
               + "; star: the base spec's point; grey: spec refused or not simulated.")
        pair_map(df, a, b, base, grid, folder / name, cap, units)
        out.append({"file": name, "caption": cap})
    return out
