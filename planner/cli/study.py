"""``chamferless study SPEC --vary mu=0:1:0.1 --out DIR``: a planar parameter study.

For each value of one parameter (mu, clearance or L) it computes the
corner-crossing regions of configurations 3 and 5 at θc and their overlap
(thesis Figs 2.22–2.27), writes ``study.yaml`` and ``study.md`` with the
α-limits and area per value, one figure with the overlaps, and a plot of
overlap area against the parameter.  Lengths are in the spec's unit.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from contacts.errors import InputError
from contacts.shipped import resolve
from contacts.spec import load_spec
from planner import __version__
from planner.cli.options import add_quiet_verbose
from planner.cli.summary import add_format
from planner.output import dump_yaml, out_path, staged_output

PARAMS = {"mu": "mu", "clearance": "clearance", "L": "force_distance"}


def register(sub) -> None:
    p = sub.add_parser("study", help="planar parameter study of the corner-crossing region")
    p.add_argument("spec", help="planar YAML spec")
    p.add_argument("--vary", required=True,
                   help="PARAM=START:STOP:STEP with PARAM one of mu, clearance, L (STOP included)")
    p.add_argument("-o", "--out", required=True, help="output directory")
    add_quiet_verbose(p)
    add_format(p)
    p.set_defaults(func=run)


def parse_vary(text: str) -> tuple[str, list[float]]:
    if "=" not in text:
        raise InputError("--vary", text, "must be PARAM=START:STOP:STEP")
    name, rng = text.split("=", 1)
    if name not in PARAMS:
        raise InputError("--vary", name, f"parameter must be one of {', '.join(PARAMS)}")
    parts = rng.split(":")
    if len(parts) != 3 or len(rng) > 200:
        raise InputError("--vary", rng, "range must be three numbers START:STOP:STEP")
    try:
        start, stop, step = (float(x) for x in parts)
    except ValueError:
        raise InputError("--vary", rng, "range must be three numbers START:STOP:STEP") from None
    if not all(math.isfinite(x) for x in (start, stop, step)) or step <= 0 or stop < start:
        raise InputError("--vary", rng, "needs finite START <= STOP and STEP > 0")
    count = (stop - start) / step  # may overflow to inf: compared before any int()
    if not count < 200:
        raise InputError("--vary", rng, "at most 200 values")
    n = int(math.floor(count + 1e-9)) + 1
    if n > 200:
        raise InputError("--vary", rng, "at most 200 values")
    values = [float(f"{start + i * step:.12g}") for i in range(n)]
    if name == "mu" and values[0] < 0:
        raise InputError("--vary", rng, "mu must be >= 0")
    if name in ("clearance",) and values[0] <= 0:
        raise InputError("--vary", rng, "clearance must be > 0")
    if name == "L" and values[0] < 0:
        raise InputError("--vary", rng, "L must be >= 0")
    return name, values


def _varied(spec, name: str, v: float):
    """The spec with ``name`` set to ``v``, validated as a spec written so would be."""
    from contacts.spec import spec_from_dict

    data = spec.echo()
    if name == "mu":
        data["mu"] = v
    elif name == "clearance":
        data["hole"] = {"clearance": v}
    else:
        data["force_distance"] = v
    return spec_from_dict(data, spec.name)


def run(args) -> int:
    from planner.planar.thesis.report import region_dict
    from planner.planar.thesis.single_wrench import corner_crossing_analysis
    from planner.planar.thesis.strategy import PlannerOptions

    spec = load_spec(resolve(args.spec))
    if spec.kind != "planar":
        raise InputError("kind", spec.kind, "study works on planar specs")
    name, values = parse_vary(args.vary)
    out_path(args.out)
    for v in values:  # every varied spec must be a valid spec (same schema and rules)
        try:
            _varied(spec, name, v)
        except InputError as exc:
            raise InputError("--vary", f"{name}={v:g}", f"gives an invalid spec: {exc}") from None
    base_opts = PlannerOptions.from_spec(spec)
    rows, regions = [], []
    for i, v in enumerate(values):
        if not args.quiet:
            print(f"[{i + 1}/{len(values)}] {name} = {v:g}", file=sys.stderr, flush=True)
        if name == "mu":
            sp = spec.replace(mu=v)
        elif name == "clearance":
            sp = spec.replace(D=spec.d + v * spec.scale)
        else:
            sp = spec.replace(L=v * spec.scale)
        cc = corner_crossing_analysis(sp, base_opts.mf_cap)
        regions.append((v, cc))
        ext = cc["alpha_limits"]
        rows.append({
            name: v,
            "theta_c": float(f"{cc['theta_c']:.10g}"),
            "alpha_limits": None if ext is None else [float(f"{x:.10g}") for x in ext],
            "area": float(f"{spec.to_display(cc['area']):.10g}"),
            "overlap": region_dict(cc["overlap"], spec.to_display),
        })
    out = Path(args.out)
    with staged_output(out) as stage:
        figs = _figures(spec, name, regions, base_opts.mf_cap, stage)
        doc = {"chamferless_version": __version__, "command": "study", "spec": spec.echo(),
               "parameter": name, "units": {"length": spec.units, "angle": "rad"},
               "m_over_f_cap": float(f"{spec.to_display(base_opts.mf_cap):.10g}"),
               "values": rows, "figures": figs}
        (stage / "study.yaml").write_text(dump_yaml(doc, "study"), encoding="utf-8")
        (stage / "study.md").write_text(_markdown(doc), encoding="utf-8")
    print(f"study written to {out / 'study.md'} (and study.yaml, {len(figs)} figures)")
    return 0


def _markdown(doc: dict) -> str:
    u = doc["units"]["length"]
    name = doc["parameter"]
    lines = [f"# Corner-crossing study: varying {name}\n",
             f"Overlap of the configuration-3 and configuration-5 regions at θc (|M/F| ≤ "
             f"{doc['m_over_f_cap']} {u}).\n",
             f"| {name} | θc (rad) | α-limits (rad) | area (rad·{u}) |", "|---|---|---|---|"]
    for r in doc["values"]:
        lim = "empty" if r["alpha_limits"] is None else \
            f"[{r['alpha_limits'][0]:.6f}, {r['alpha_limits'][1]:.6f}]"
        lines.append(f"| {r[name]:g} | {r['theta_c']:.6f} | {lim} | {r['area']:.6g} |")
    lines.append("")
    for f in doc["figures"]:
        lines.append(f"![{f}]({f})")
    return "\n".join(lines) + "\n"


def _figures(spec, name, regions, cap, stage: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    to = spec.to_display
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    cmap = plt.get_cmap("viridis")
    for i, (v, cc) in enumerate(regions):
        poly = cc["overlap"].polygon(per_segment=32)
        if poly.is_empty:
            continue
        geoms = list(poly.geoms) if poly.geom_type == "MultiPolygon" else [poly]
        color = cmap(i / max(1, len(regions) - 1))
        for j, g in enumerate(geoms):
            x, y = np.asarray(g.exterior.coords).T
            ax.fill(x, to(y), color=color, alpha=0.35, label=f"{name} = {v:g}" if j == 0 else None)
    ax.set_xlabel("α (rad)")
    ax.set_ylabel(f"M/F ({spec.units})")
    ax.set_title(f"Corner-crossing overlap for various {name} (cf. Figs 2.22–2.27)", fontsize=10)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(stage / "study_regions.png", dpi=110, metadata={"Software": None})
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    vals = [v for v, _ in regions]
    areas = [to(cc["area"]) for _, cc in regions]
    ax.plot(vals, areas, "o-")
    ax.set_xlabel(name if name != "clearance" else f"clearance D − d ({spec.units})")
    ax.set_ylabel(f"overlap area (rad·{spec.units})")
    ax.set_title("Corner-crossing region area", fontsize=10)
    fig.tight_layout()
    fig.savefig(stage / "study_area.png", dpi=110, metadata={"Software": None})
    plt.close(fig)
    return ["study_regions.png", "study_area.png"]
