"""Figures of the planar report, in the style of thesis Figs 2.16–2.21 and 4.3.

Axes: α (rad) horizontally, M/F (spec length unit) vertically.  Sliding
(δ ≥ 0) boundaries are solid curves, breaking-contact (f ≥ 0) limits dashed
vertical lines, the admissible region is shaded.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from contacts.planar.statics import Region  # noqa: E402

ALPHA = np.linspace(-1.5, 1.5, 601)
COLORS = plt.rcParams["axes.prop_cycle"].by_key()["color"]


def _save(fig, path: Path) -> str:
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
    return path.name


def _draw_region(ax, region: Region, to, color, label=None, alpha=0.25, curves=True, ls="-"):
    poly = region.polygon(per_segment=48)
    polys = [] if poly.is_empty else (list(poly.geoms) if poly.geom_type == "MultiPolygon" else [poly])
    for i, p in enumerate(polys):
        x, y = np.asarray(p.exterior.coords).T
        ax.fill(x, to(y), color=color, alpha=alpha, lw=0, label=label if i == 0 else None)
    if curves:
        for c in region.constraints:
            if c.on_moment:
                ax.plot(ALPHA, to(c.boundary(ALPHA)), color=color, lw=1.2, ls=ls)
            else:
                lim = c.alpha_limit()
                if lim is not None:
                    ax.axvline(lim, color=color, lw=0.9, ls="--")


def _axes(ax, spec, cap_disp, title):
    ax.set_xlim(-1.5, 1.5)
    ax.set_ylim(-cap_disp, cap_disp)
    ax.axhline(0, color="0.6", lw=0.6)
    ax.axvline(0, color="0.6", lw=0.6)
    ax.set_xlabel("α (rad)")
    ax.set_ylabel(f"M/F ({spec.units})")
    ax.set_title(title, fontsize=10)


def corner_crossing_figure(res, out: Path) -> str:
    sp = res.spec
    to = sp.to_display
    cap = to(res.options.mf_cap)
    cc = res.corner_crossing
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    _draw_region(ax, cc["region_3"], to, COLORS[0], "configuration 3 at θc", alpha=0.12)
    _draw_region(ax, cc["region_5"], to, COLORS[1], "configuration 5 at θc", alpha=0.12)
    _draw_region(ax, cc["overlap"], to, "k", "overlap (slides through corner crossing)",
                 alpha=0.35, curves=False)
    if res.chosen is not None:
        w = res.chosen.wrench
        ax.plot([w.alpha], [to(w.m)], "r*", ms=12, label="chosen wrench")
    _axes(ax, sp, cap, f"Corner crossing, θc = {cc['theta_c']:.4f} rad (cf. Fig. 2.21)")
    ax.legend(fontsize=8, loc="lower right")
    return _save(fig, out / "corner_crossing.png")


def configuration_figure(res, label: str, out: Path) -> str:
    sp = res.spec
    to = sp.to_display
    states = [es for es in res.chosen.states if es.state.label == label]
    pick = states if len(states) <= 4 else [states[i] for i in
                                            np.linspace(0, len(states) - 1, 4).astype(int)]
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    for i, es in enumerate(pick):
        _draw_region(ax, es.region, to, COLORS[i % len(COLORS)],
                     f"tilt {es.state.tilt:.4f} rad", alpha=0.10)
    w = res.chosen.wrench
    ax.plot([w.alpha], [to(w.m)], "r*", ms=12, label="chosen wrench")
    _axes(ax, sp, to(res.options.mf_cap), f"Configuration {label}: constraint curves "
          "(cf. Figs 2.17–2.20)")
    ax.legend(fontsize=8, loc="lower right")
    return _save(fig, out / f"configuration_{label.replace(chr(39), 'p')}.png")


def intersection_figure(res, out: Path) -> str:
    sp = res.spec
    to = sp.to_display
    ch = res.chosen
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    _draw_region(ax, ch.region, to, "k", f"common region of all {len(ch.states)} states",
                 alpha=0.35, curves=False)
    w = ch.wrench
    # the circle is round in scaled axes, so it is an ellipse in display axes
    t = np.linspace(0, 2 * np.pi, 200)
    ax.plot(w.alpha + w.radius * np.cos(t),
            to(w.m + w.radius * res.options.mf_scale * np.sin(t)), "r-", lw=0.8,
            label="largest inscribed circle (scaled axes)")
    ax.plot([w.alpha], [to(w.m)], "r*", ms=12, label="chosen wrench")
    ext = ch.region.alpha_extent()
    ax.set_xlim(ext[0] - 0.1, ext[1] + 0.1)
    ax.set_ylim(-to(res.options.mf_cap) * 0.1, to(res.options.mf_cap) * 1.05)
    ax.set_xlabel("α (rad)")
    ax.set_ylabel(f"M/F ({sp.units})")
    ax.set_title(f"Path {' → '.join(ch.configurations)}: intersection and chosen wrench", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    return _save(fig, out / "path_intersection.png")


def opposite_tilts_figure(res, out: Path) -> str:
    from contacts.planar.model import planar_state
    from contacts.planar.statics import state_constraints

    sp = res.spec
    to = sp.to_display
    cap = res.options.mf_cap
    tc = res.corner_crossing["theta_c"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    for ax, (lab, tilt, title) in zip(axes, [("3", min(2 * tc, tc + 0.2), "outside the hole (3 vs 3′)"),
                                              ("5", 0.5 * tc, "inside the hole (5 vs 5′)")], strict=True):
        r = Region(state_constraints(planar_state(lab, tilt, sp), sp.mu), cap)
        rp = Region(state_constraints(planar_state(lab + "'", tilt, sp), sp.mu), cap)
        _draw_region(ax, r, to, COLORS[0], f"{lab}, tilt {tilt:.3f}", alpha=0.15)
        _draw_region(ax, rp, to, COLORS[1], f"{lab}′, tilt {tilt:.3f}", alpha=0.15)
        _draw_region(ax, r.intersect(rp), to, "k", "common region", alpha=0.4, curves=False)
        _axes(ax, sp, to(cap), f"Opposite tilts {title}")
        ax.legend(fontsize=8, loc="lower right")
    return _save(fig, out / "opposite_tilts.png")


def passive_figure(res, out: Path) -> str:
    from contacts.linkage import linkage_envelope
    from planner.planar.passive import passive_params

    sp = res.spec
    to = sp.to_display
    p = passive_params(sp)
    a, m = linkage_envelope(p["l1"], p["l2"], p["theta2"], p["phi"], n=25)
    cc = res.corner_crossing
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    _draw_region(ax, cc["region_3"], to, COLORS[0], "configuration 3 at θc", alpha=0.1)
    _draw_region(ax, cc["region_5"], to, COLORS[1], "configuration 5 at θc", alpha=0.1)
    _draw_region(ax, cc["overlap"], to, "k", "corner-crossing overlap", alpha=0.3, curves=False)
    inside = cc["overlap"].contains(a, m)
    ax.plot(a[~inside], to(m[~inside]), ".", color="0.5", ms=3, label="linkage: outside")
    ax.plot(a[inside], to(m[inside]), ".", color="g", ms=4, label="linkage: admissible")
    _axes(ax, sp, to(res.options.mf_cap), "Passive linkage range, eq. 4.87 (cf. Fig. 4.3)")
    ax.legend(fontsize=8, loc="lower right")
    return _save(fig, out / "passive_linkage.png")


def all_figures(res, out: Path) -> list[str]:
    names = [corner_crossing_figure(res, out), opposite_tilts_figure(res, out)]
    if res.chosen is not None:
        names.append(intersection_figure(res, out))
        for label in dict.fromkeys(es.state.label for es in res.chosen.states):
            names.append(configuration_figure(res, label, out))
    if "passive" in res.spec.extra:
        names.append(passive_figure(res, out))
    return names
