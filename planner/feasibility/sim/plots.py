"""Depth-versus-time plot of the simulated trials (matplotlib, Agg): depth in the
spec's length unit, time in seconds; its report.md caption is
:data:`planner.pipelines.simulate.DEPTH_CAPTION`."""

from __future__ import annotations

from pathlib import Path


def depth_plot(results: list[dict], names: list[str], goal_depth: float, scale: float, units: str,
               dest: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 3.4), sharey=True,
                             squeeze=False)
    colours = {"inserted": "tab:green", "jammed": "tab:red", "contact lost": "tab:orange",
               "timeout": "tab:gray"}
    for ax, name in zip(axes[0], names, strict=True):
        for r in results:
            run = r["runs"][name]
            t, dep = run["trace"]
            # opaque lines: the legend's colours are exactly the drawn ones
            ax.plot(t, [x / scale for x in dep], lw=0.7, color=colours[run["outcome"]])
        ax.axhline(goal_depth / scale, color="k", ls="--", lw=0.8)
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("time (s)")
    axes[0][0].set_ylabel(f"depth below rim ({units})")
    handles = [plt.Line2D([], [], color=c, label=k) for k, c in colours.items()]
    handles.append(plt.Line2D([], [], color="k", ls="--", lw=0.8, label="goal depth"))
    fig.legend(handles=handles, loc="lower center", ncol=5, fontsize=8)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    fig.savefig(dest, dpi=110)
    plt.close(fig)
