"""Figures of the planar report, in the style of thesis Figs 2.16–2.21 and 4.3.

Axes: α horizontally in the spec's ``angle_units``, M/F (spec length unit)
vertically.  Sliding (δ ≥ 0) boundaries are solid curves, breaking-contact
(f ≥ 0) limits dashed vertical lines.  Each admissible region is drawn with an
opaque outline and a hatch of its own direction, never a translucent fill: two
translucent fills blend into a colour no legend entry has, so the legend could
not be matched.  A region that is needed in grey (an overlap, a common region)
is an opaque grey patch under the hatches.  The report.md caption of each
figure is in :func:`planner.planar.thesis.report.figure_caption`.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from contacts.planar.statics import Region  # noqa: E402
from contacts.units import Display  # noqa: E402

ALPHA = np.linspace(-1.5, 1.5, 601)
COLORS = plt.rcParams["axes.prop_cycle"].by_key()["color"]
HATCHES = ["//", "\\\\", "||", "--", "xx", ".."]
GREY = "0.72"
EDGE_STYLES = ["-", "--", "-.", ":"]


def _save(fig, path: Path) -> str:
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
    return path.name


def _polys(region: Region):
    poly = region.polygon(per_segment=48)
    return [] if poly.is_empty else (list(poly.geoms) if poly.geom_type == "MultiPolygon" else [poly])


def _draw_region(ax, region: Region, to, disp: Display, color, label=None, hatch="//",
                 curves=True, ls="-", solid=False, edge_ls="-"):
    """One region: an outline in ``color`` with ``hatch`` (or, ``solid``, an opaque grey
    patch under everything).  Returns whether anything was drawn (an empty region is
    not, and gets no legend entry: the legend lists only what is on the plot)."""
    polys = _polys(region)
    for i, p in enumerate(polys):
        x, y = np.asarray(p.exterior.coords).T
        lab = label if i == 0 else None
        if solid:
            # a thick black edge: a sliver of a region still shows (and matches its legend)
            ax.fill(disp.angle_value(x), to(y), facecolor=GREY, edgecolor="k", lw=2.0,
                    zorder=4, label=lab)
        else:
            ax.fill(disp.angle_value(x), to(y), facecolor="none", edgecolor=color, hatch=hatch,
                    lw=1.4 if hatch else 2.0, ls=edge_ls, zorder=2, label=lab)
    if curves:
        for c in region.constraints:
            if c.on_moment:
                ax.plot(disp.angle_value(ALPHA), to(c.boundary(ALPHA)), color=color, lw=1.0,
                        ls=ls, zorder=3)
            else:
                lim = c.alpha_limit()
                if lim is not None:
                    ax.axvline(disp.angle_value(lim), color=color, lw=0.9, ls="--", zorder=3)
    return bool(polys)


def _axes(ax, spec, disp: Display, cap_disp, title):
    ax.set_xlim(disp.angle_value(-1.5), disp.angle_value(1.5))
    ax.set_ylim(-cap_disp, cap_disp)
    ax.axhline(0, color="0.6", lw=0.6)
    ax.axvline(0, color="0.6", lw=0.6)
    ax.set_xlabel(f"α, force angle from the peg axis ({disp.angle_label})")
    ax.set_ylabel(f"M/F, moment per unit force ({spec.units})")
    ax.set_title(title, fontsize=10)


def _empty_note(ax, what: str) -> None:
    ax.text(0.02, 0.97, f"{what}: empty", transform=ax.transAxes, va="top", fontsize=8,
            bbox={"facecolor": "white", "edgecolor": "0.5"})


def corner_crossing_figure(res, out: Path) -> str:
    sp = res.spec
    to = sp.to_display
    cap = to(res.options.mf_cap)
    cc = res.corner_crossing
    disp = Display.of_spec(sp)
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    if not _draw_region(ax, cc["overlap"], to, disp, "k", "overlap (slides through corner "
                        "crossing)", curves=False, solid=True):
        _empty_note(ax, "overlap")
    _draw_region(ax, cc["region_3"], to, disp, COLORS[0], "configuration 3 at θc", HATCHES[0])
    _draw_region(ax, cc["region_5"], to, disp, COLORS[1], "configuration 5 at θc", HATCHES[1])
    if res.chosen is not None:
        w = res.chosen.wrench
        ax.plot([disp.angle_value(w.alpha)], [to(w.m)], "r*", ms=12, zorder=5,
                label="chosen wrench")
    _axes(ax, sp, disp, cap, f"Corner crossing, θc = {disp.ang(cc['theta_c'], 4)} (cf. Fig. 2.21)")
    ax.legend(fontsize=8, loc="lower right")
    return _save(fig, out / "corner_crossing.png")


def configuration_figure(res, label: str, out: Path) -> str:
    sp = res.spec
    to = sp.to_display
    states = [es for es in res.chosen.states if es.state.label == label]
    pick = states if len(states) <= 4 else [states[i] for i in
                                            np.linspace(0, len(states) - 1, 4).astype(int)]
    disp = Display.of_spec(sp)
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    # Nested regions of one configuration: outlines only, one colour and line style per tilt
    # (four hatches on top of each other cannot be told apart).
    for i, es in enumerate(pick):
        _draw_region(ax, es.region, to, disp, COLORS[i % len(COLORS)],
                     f"tilt {disp.ang(es.state.tilt, 4)}", hatch="",
                     edge_ls=EDGE_STYLES[i % len(EDGE_STYLES)])
    w = res.chosen.wrench
    ax.plot([disp.angle_value(w.alpha)], [to(w.m)], "r*", ms=12, zorder=5, label="chosen wrench")
    _axes(ax, sp, disp, to(res.options.mf_cap), f"Configuration {label}: constraint curves "
          "(cf. Figs 2.17–2.20)")
    ax.legend(fontsize=8, loc="lower right")
    return _save(fig, out / f"configuration_{label.replace(chr(39), 'p')}.png")


def intersection_figure(res, out: Path) -> str:
    sp = res.spec
    to = sp.to_display
    ch = res.chosen
    disp = Display.of_spec(sp)
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    _draw_region(ax, ch.region, to, disp, "k", f"common region of all {len(ch.states)} states",
                 curves=False, solid=True)
    w = ch.wrench
    # The margin is a circle in axes where one radian of α weighs mf_scale of M/F; the axes
    # get that aspect (one display unit of α is as long on paper as its M/F equivalent), so
    # the circle is drawn round and its radius can be read off either axis.
    scale = to(res.options.mf_scale) / disp.angle_value(1.0)  # M/F per display unit of α
    t = np.linspace(0, 2 * np.pi, 200)
    ax.plot(disp.angle_value(w.alpha + w.radius * np.cos(t)),
            to(w.m + w.radius * res.options.mf_scale * np.sin(t)), "r-", lw=1.2, zorder=4,
            label="largest inscribed circle (the margin)")
    ax.plot([disp.angle_value(w.alpha)], [to(w.m)], "r*", ms=12, zorder=5, label="chosen wrench")
    (x0, y0), (x1, y1) = _bounds(ch.region)
    pad_a, pad_m = 0.15 * (x1 - x0) + 0.02, 0.15 * (to(y1) - to(y0)) + 0.02 * scale
    # No limit is fixed: the padded region sets the data limits and the aspect widens
    # one of them (fixing the limits would make matplotlib drop them with a warning).
    ax.update_datalim([(disp.angle_value(x0 - pad_a), to(y0) - pad_m),
                       (disp.angle_value(x1 + pad_a), to(y1) + pad_m)])
    ax.autoscale_view()
    ax.set_aspect(1.0 / scale, adjustable="datalim")
    ax.set_xlabel(f"α, force angle from the peg axis ({disp.angle_label})")
    ax.set_ylabel(f"M/F, moment per unit force ({sp.units})")
    ax.set_title(f"Path {' → '.join(ch.configurations)}: intersection and chosen wrench", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    return _save(fig, out / "path_intersection.png")


def _bounds(region: Region):
    """(α, M) lower-left and upper-right corners of a region's polygons (rad, metres)."""
    polys = _polys(region)
    xs = np.concatenate([np.asarray(p.exterior.coords)[:, 0] for p in polys])
    ys = np.concatenate([np.asarray(p.exterior.coords)[:, 1] for p in polys])
    return (xs.min(), ys.min()), (xs.max(), ys.max())


def opposite_tilts_figure(res, out: Path) -> str:
    from contacts.planar.model import planar_state
    from contacts.planar.statics import state_constraints

    sp = res.spec
    to = sp.to_display
    cap = res.options.mf_cap
    tc = res.corner_crossing["theta_c"]
    disp = Display.of_spec(sp)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    for ax, (lab, tilt, title) in zip(axes, [("3", min(2 * tc, tc + 0.2), "outside the hole (3 vs 3′)"),
                                              ("5", 0.5 * tc, "inside the hole (5 vs 5′)")], strict=True):
        r = Region(state_constraints(planar_state(lab, tilt, sp), sp.mu), cap)
        rp = Region(state_constraints(planar_state(lab + "'", tilt, sp), sp.mu), cap)
        both = r.intersect(rp)
        area = f"{disp.angle_value(to(both.area())):.2g} {disp.angle_label}·{sp.units}"
        if not _draw_region(ax, both, to, disp, "k", f"common region (both leans), area {area}",
                            curves=False, solid=True):
            _empty_note(ax, "common region (both leans)")
        _draw_region(ax, r, to, disp, COLORS[0], f"{lab}, tilt {disp.ang(tilt, 3)}", HATCHES[0])
        _draw_region(ax, rp, to, disp, COLORS[1], f"{lab}′, tilt {disp.ang(tilt, 3)}",
                     HATCHES[1])
        _axes(ax, sp, disp, to(cap), f"Opposite tilts {title}")
        ax.legend(fontsize=8, loc="lower right")
    return _save(fig, out / "opposite_tilts.png")


def passive_figure(res, out: Path) -> str:
    from contacts.linkage import linkage_envelope
    from planner.planar.thesis.passive import passive_params

    sp = res.spec
    to = sp.to_display
    p = passive_params(sp)
    a, m = linkage_envelope(p["l1"], p["l2"], p["theta2"], p["phi"], n=25)
    cc = res.corner_crossing
    disp = Display.of_spec(sp)
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    if not _draw_region(ax, cc["overlap"], to, disp, "k", "corner-crossing overlap",
                        curves=False, solid=True):
        _empty_note(ax, "corner-crossing overlap")
    _draw_region(ax, cc["region_3"], to, disp, COLORS[0], "configuration 3 at θc", HATCHES[0])
    _draw_region(ax, cc["region_5"], to, disp, COLORS[1], "configuration 5 at θc", HATCHES[1])
    inside = cc["overlap"].contains(a, m)
    ax.plot(disp.angle_value(a[~inside]), to(m[~inside]), ".", color="0.3", ms=3, zorder=5,
            label="linkage: outside")
    ax.plot(disp.angle_value(a[inside]), to(m[inside]), ".", color="g", ms=4, zorder=5,
            label="linkage: admissible")
    _axes(ax, sp, disp, to(res.options.mf_cap), "Passive linkage range, eq. 4.87 (cf. Fig. 4.3)")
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
