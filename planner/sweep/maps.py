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


def _edges(values: np.ndarray) -> np.ndarray:
    if len(values) == 1:
        return np.array([values[0] - 0.5, values[0] + 0.5]) if values[0] == 0 else \
            np.array([values[0] * 0.95, values[0] * 1.05])
    mid = (values[1:] + values[:-1]) / 2
    return np.concatenate([[2 * values[0] - mid[0]], mid, [2 * values[-1] - mid[-1]]])


def pair_map(df: pd.DataFrame, a: str, b: str, base: dict, grid: bool, path: Path,
             title: str) -> None:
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
        mesh = ax.pcolormesh(_edges(xs), _edges(ys), np.ma.masked_invalid(Z), cmap="viridis",
                             vmin=0, vmax=1, shading="flat")
        for i, j in itertools.product(range(len(ys)), range(len(xs))):
            if np.isfinite(Z[i, j]):
                ax.text(xs[j], ys[i], f"{100 * Z[i, j]:.0f}", ha="center", va="center", fontsize=7,
                        color="white" if Z[i, j] < 0.6 else "black")
    else:
        ok = rate.notna()
        mesh = ax.scatter(df[a][ok], df[b][ok], c=rate[ok], cmap="viridis", vmin=0, vmax=1, s=30)
        ax.scatter(df[a][~ok], df[b][~ok], marker="x", color="#888888", s=20,
                   label="spec refused / not simulated")
    if base.get(a) is not None and base.get(b) is not None:
        ax.plot([base[a]], [base[b]], marker="*", markersize=16, color="red",
                markeredgecolor="white", linestyle="none", label="the base spec's point")
    fig.colorbar(mesh, ax=ax, label="planner strategy: success rate")
    ax.set_xlabel(a)
    ax.set_ylabel(b)
    ax.set_title("\n".join(textwrap.wrap(title, 80)), fontsize=8)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def line_map(df: pd.DataFrame, a: str, base: dict, path: Path, title: str) -> None:
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    x = df[a].astype("float64")
    order = np.argsort(x.to_numpy())
    for col, label in LABELS.items():
        y = df[col].astype("float64").to_numpy()[order]
        ax.plot(x.to_numpy()[order], y, marker="o", label=label)
    if base.get(a) is not None:
        ax.axvline(base[a], color="red", linestyle="--", label="the base spec's value")
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel(a)
    ax.set_ylabel("success rate")
    ax.set_title("\n".join(textwrap.wrap(title, 80)), fontsize=8)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def all_maps(df: pd.DataFrame, params: list[str], base: dict, grid: bool, folder: Path,
             spec_name: str) -> list[dict]:
    """Draw every map into ``folder``; returns ``[{file, caption}]``."""
    out = []
    if len(params) == 1:
        a = params[0]
        name = f"rates_vs_{a}.png"
        cap = (f"{spec_name}: success rate of the planner strategy and both baselines against "
               f"{a} (dashed: the base spec's value).")
        line_map(df, a, base, folder / name, cap)
        out.append({"file": name, "caption": cap})
    for a, b in itertools.combinations(params, 2):
        name = f"map_{a}_{b}.png"
        others = [p for p in params if p not in (a, b)]
        cap = (f"{spec_name}: planner strategy success rate over {a} and {b}"
               + (f", averaged over {', '.join(others)}" if others else "")
               + "; star: the base spec's point; grey: spec refused or not simulated.")
        pair_map(df, a, b, base, grid, folder / name, cap)
        out.append({"file": name, "caption": cap})
    return out
