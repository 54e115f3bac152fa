"""``chamferless plan SPEC --out DIR``: plan a strategy and write the report."""

from __future__ import annotations

import sys
from pathlib import Path

from contacts.errors import InputError
from contacts.spec import load_spec

from .options import weights
from .output import dump_yaml, out_path, staged_output


def register(sub) -> None:
    p = sub.add_parser("plan", help="plan an insertion strategy for a part spec and write a report")
    p.add_argument("spec", nargs="?", help="YAML part spec (see configs/); with --refine-from "
                   "it defaults to the report's own spec")
    p.add_argument("--out", required=True, help="output directory (created; files replaced)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--weight", action="append", metavar="NAME=VALUE",
                   help="3-D only: override a heuristic weight (step, dof, corner, move, break); "
                        "rejected for planar specs")
    p.add_argument("--formulation", choices=("thesis", "lp"),
                   help="3-D only: sliding model, the thesis's (default) or the stricter LP")
    p.add_argument("--refine-from", metavar="REPORT",
                   help="a simulated report: take its failed trials back as constraints")
    p.set_defaults(func=run)


def _progress(quiet: bool):
    if quiet:
        return None

    def show(i, n, what):
        print(f"[{i}/{n}] evaluating path {what}", file=sys.stderr, flush=True)

    return show


def run(args) -> int:
    refinement = None
    if args.spec is None and not getattr(args, "refine_from", None):
        raise InputError("spec", None, "is required (or give --refine-from REPORT)")
    spec = load_spec(args.spec) if args.spec is not None else None
    if getattr(args, "refine_from", None):
        from .refine import load_refinement

        spec, refinement = load_refinement(args.refine_from, spec)
    out_path(args.out)
    out = Path(args.out)
    if spec.kind == "planar":
        for opt in ("weight", "formulation"):
            if getattr(args, opt, None):
                raise InputError(f"--{opt}", getattr(args, opt), "applies to spatial specs only")
        return _plan_planar(spec, out, args, refinement)
    if getattr(args, "weight", None):
        from .spatial_heuristics import DEFAULT_WEIGHTS

        weights(args.weight, tuple(DEFAULT_WEIGHTS))  # refused here, before any planning
    from .spatial_plan import run as run_spatial

    rc = run_spatial(spec, out, args)
    if rc == 0 and refinement is not None:
        from .refine import record_spatial

        record_spatial(out, refinement)
    return rc


def _plan_planar(spec, out: Path, args, refinement=None) -> int:
    from .planar_plan import plan_planar
    from .planar_report import build_markdown, build_report

    res = plan_planar(spec, progress=_progress(args.quiet), refinement=refinement)
    with staged_output(out) as stage:
        figures = []
        if not args.no_figures:
            from .planar_figures import all_figures

            figures = all_figures(res, stage)
        report = build_report(res, figures)
        (stage / "report.yaml").write_text(dump_yaml(report), encoding="utf-8")
        (stage / "report.md").write_text(build_markdown(report), encoding="utf-8")
    st = report["strategy"]
    if st["exists"]:
        w = st["steps"][0]["wrench"]
        print(f"strategy: single wrench alpha = {w['alpha']:.6f} rad, M/F = {w['m_over_f']:.6g} "
              f"{spec.units} along {' -> '.join(report['chosen_path']['configurations'])}")
    else:
        print("strategy: no single wrench exists (see report.md for why)")
    print(f"report written to {out / 'report.md'} (and report.yaml, {len(figures)} figures)")
    return 0
