"""``chamferless simulate REPORT --trials N --seed S [--workers K]``: MuJoCo trials.

Runs the report's strategy and the two baselines (thesis robot wrench,
straight push) from the same N perturbed starts, and adds to the report
folder: ``simulation.yaml`` (every trial), ``simulation.md`` (results
table), ``depth_vs_time.png``, plus a ``simulation`` section in report.yaml
and report.md.  Each file is written atomically.  Needs the optional extra
``sim`` (``pip install .[sim]``).
"""

from __future__ import annotations

import os
import time

from contacts.errors import InputError
from contacts.units import Display
from planner.cli.summary import add_format
from planner.output import dump_yaml
from planner.report_text import figure

PLANNER = "planner strategy"


def register(sub) -> None:
    p = sub.add_parser("simulate", help="physics-simulated trials of a report's strategy (MuJoCo)")
    p.add_argument("report", help="report folder (or its report.yaml) from 'chamferless plan'")
    p.add_argument("--trials", type=int, default=20, help="number of perturbed trials (default 20)")
    p.add_argument("--seed", type=int, default=0, help="random seed (reported)")
    p.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT|local",
                   help="run the trials on Dask: an existing scheduler, or 'local' for an embedded "
                        "cluster of --workers processes (needs the extra 'sweep')")
    p.add_argument("--min-rate", type=float, default=None, metavar="R",
                   help="exit 3 when the planner strategy inserts in less than this fraction of "
                        "the trials (default: always exit 0 once the trials ran)")
    p.add_argument("--batch", type=int, default=None,
                   help="with --scheduler: trials per Dask task (default 10)")
    add_format(p)
    p.set_defaults(func=run)


def _check_args(args) -> None:
    if not 1 <= args.trials <= 100000:
        raise InputError("--trials", args.trials, "must be an integer in 1..100000")
    if args.seed < 0:
        raise InputError("--seed", args.seed, "must be >= 0")
    if not 1 <= args.workers <= (os.cpu_count() or 1) * 4:
        raise InputError("--workers", args.workers, f"must be in 1..{(os.cpu_count() or 1) * 4}")
    rate = getattr(args, "min_rate", None)
    if rate is not None and not (rate == rate and 0 <= rate <= 1):
        raise InputError("--min-rate", rate, "must be a fraction in [0, 1]")
    scheduler = getattr(args, "scheduler", None)
    batch = getattr(args, "batch", None)
    if scheduler is not None and scheduler != "local":
        from planner.cluster import validate

        validate(scheduler, None)
    if batch is not None and (scheduler is None or not 1 <= batch <= 100000):
        raise InputError("--batch", batch, "must be an integer in 1..100000, with --scheduler")


def run(args) -> int:
    _check_args(args)
    try:
        import mujoco  # noqa: F401
    except ImportError:
        raise InputError("simulate", "mujoco", "needs the optional extra: pip install .[sim]") from None
    from planner.feasibility.sim.report_io import load_report

    rep = load_report(args.report)
    from planner.cli.report_head import refresh_head
    from planner.feasibility.sim.report_io import add_to_report
    from planner.output import updated_folder

    folder = rep.path.parent
    with updated_folder(folder, "REPORT") as stage:
        rep.path = stage / rep.path.name
        try:
            section, table_md, files = simulate_report(rep, args.trials, args.seed, args.workers,
                                                       progress=not args.quiet,
                                                       scheduler=getattr(args, "scheduler", None),
                                                       batch=getattr(args, "batch", None))
        except (KeyError, TypeError, AttributeError, IndexError) as exc:
            raise InputError("REPORT", str(folder / rep.path.name),
                             f"is damaged: its content cannot be simulated "
                             f"({type(exc).__name__}: {str(exc)[:60]})") from None
        add_to_report(rep, "simulation", section, "Simulated trials (MuJoCo)", table_md)
        refresh_head(rep)  # the measured rate in the verdict at the top
    rep.path = folder / rep.path.name
    s = section["summary"]
    for name, row in s.items():
        ip = row.get("in_plan_start")
        other = "" if ip is None else (
            f"; starts in the plan's configuration {row['plan_start_configuration']}: "
            f"{ip['inserted']}/{ip['trials']}, other starts: "
            + (", ".join(f"{k} {c['inserted']}/{c['trials']}" for k, c in
                         row["by_start_configuration"].items()
                         if k != row["plan_start_configuration"]) or "none"))
        print(f"{name:>22}: {row['inserted']}/{row['trials']} inserted "
              f"({100 * row['success_rate']:.0f} %), {row['jammed']} jammed, "
              f"{row['contact lost']} contact lost, {row['timeout']} timeout{other}"
              + ("" if rep.kind == "planar" else
                 f"; from the {row['starts_in_planned_configuration']} starts in the planned "
                 f"contacts: {row['inserted_from_planned_starts']} inserted"))
    print(f"results written to {folder} ({', '.join(files)})")
    need = getattr(args, "min_rate", None)
    if need is not None and s[PLANNER]["success_rate"] < need:
        print(f"the planner strategy inserted in {100 * s[PLANNER]['success_rate']:.0f} % of the "
              f"trials, below --min-rate {100 * need:.0f} %")
        return 3
    return 0


DEPTH_CAPTION = ("Depth of the peg below the rim ({units}) against time (s) in every trial, one "
                 "panel per strategy, coloured by outcome; dashed: the goal depth.")


def simulate_report(rep, trials: int, seed: int, workers: int, progress: bool = True,
                    scheduler: str | None = None, batch: int | None = None):
    from planner.feasibility.sim.baselines import baselines
    from planner.feasibility.sim.diagnose import diagnose_planar
    from planner.feasibility.sim.model import geometry
    from planner.feasibility.sim.plots import depth_plot
    from planner.feasibility.sim.report_io import write_atomic
    from planner.feasibility.sim.settings import settings_from_spec
    from planner.feasibility.sim.trials import TrialPlan, run_trials, summarise

    spec = rep.spec
    settings = settings_from_spec(spec)
    geom = geometry(spec, rep.goal_depth)
    width = spec.d if spec.kind == "planar" else min(spec.l, spec.w)
    eps_t = settings.tilt_uncertainty if settings.tilt_uncertainty is not None \
        else (getattr(spec, "orientation_uncertainty", None) or spec.uncertainty / width)
    strategies = ((PLANNER, tuple(rep.steps)),) + tuple((k, tuple(v)) for k, v in
                                                        baselines(spec.kind).items())
    accepted = (rep.data.get("initial_condition") or {}).get("start_contacts_accepted")
    plan = TrialPlan(geom, settings, strategies, rep.start, rep.goal_depth, spec.uncertainty,
                     eps_t, seed, start_configuration=",".join(accepted) if accepted else None)
    t0 = time.perf_counter()
    if scheduler is None:
        results = run_trials(plan, trials, workers, progress)
    else:
        from planner.feasibility.sim.distributed import DEFAULT_BATCH, run_trials_dask

        results = run_trials_dask(plan, trials, scheduler, workers, batch or DEFAULT_BATCH, progress)
    wall = time.perf_counter() - t0
    names = [n for n, _ in strategies]
    plan_start = str(rep.start_info.get("configuration", "3")) if spec.kind == "planar" else "start"
    summary = summarise(results, names, plan_start)
    # starts in the plan's start: planar by the start's configuration, 3-D by its contacts
    planned = [r for r in results if (r.get("start_configuration") == plan_start
                                      if spec.kind == "planar" else r.get("start_in_plan", True))]
    for n in names:
        ins = sum(1 for r in planned if r["runs"][n]["outcome"] == "inserted")
        summary[n]["starts_in_planned_configuration"] = len(planned)
        summary[n]["inserted_from_planned_starts"] = ins
        summary[n]["success_rate_from_planned_starts"] = ins / len(planned) if planned else 0.0
    failures = []
    if spec.kind == "planar":
        configs = [str(c) for c in rep.data.get("chosen_path", {}).get("configurations", [])]
        w = rep.steps[0].planar_alpha_m()
        for r in results:
            run = r["runs"][PLANNER]
            if run["outcome"] != "inserted":
                failures.append({"trial": r["index"], **diagnose_planar(run, spec, configs, w)})
    else:
        from planner.feasibility.sim.spatial import diagnose_spatial

        for r in results:
            run = r["runs"][PLANNER]
            if run["outcome"] != "inserted":
                failures.append({"trial": r["index"], **diagnose_spatial(run, spec)})
    attribution: dict[str, int] = {}
    for f in failures:
        attribution[f["assumption"]] = attribution.get(f["assumption"], 0) + 1
    sc = spec.scale
    section = {
        "command": f"simulate --trials {trials} --seed {seed} --workers {workers}",
        "seed": seed, "trials": trials, "model": spec.kind,
        "settings": {"force_N": settings.force, "free_speed_m_per_s": settings.speed,
                     "dt_s": settings.dt, "timeout_s": settings.timeout, "ramp_s": settings.ramp,
                     "integrator": "implicitfast", "solver": "Newton", "cone": "elliptic",
                     "impratio": settings.impratio, "solref": list(settings.solref),
                     "solimp": list(settings.solimp), "margin_m": settings.margin,
                     "noslip_iterations": settings.noslip,
                     "perturbation": {"position": spec.to_display(spec.uncertainty),
                                      "tilt_rad": eps_t, "units": spec.units}},
        "goal_depth": spec.to_display(rep.goal_depth),
        "strategies": {n: [s.label for s in st] for n, st in strategies},
        "summary": summary,
        "max_penetration_fraction_of_clearance": max(v["max_penetration"] for v in summary.values())
        / geom.clearance,
        "failures_of_planner_strategy": {"count": len(failures), "by_assumption": attribution,
                                         "trials": failures[:50]},
        "wall_time_s": wall, "time_per_trial_s": wall / trials,
        "files": ["simulation.yaml", "simulation.md", "depth_vs_time.png"],
    }
    folder = rep.path.parent
    disp = Display.of_spec(spec)
    lines = [f"Seed {seed}, {trials} trials, each from the planner's initial state perturbed within "
             f"epsilon = {spec.to_display(spec.uncertainty):g} {spec.units} and "
             f"{disp.ang(eps_t, 4)} (the seed of trial i is [seed, i]).", "",
             "| strategy | inserted | jammed | contact lost | timeout | success rate | inserted from "
             "starts in the planned configuration |",
             "|---|---|---|---|---|---|---|"]
    for n, row in summary.items():
        lines.append(f"| {n} | {row['inserted']} | {row['jammed']} | {row['contact lost']} | "
                     f"{row['timeout']} | {100 * row['success_rate']:.1f} % | "
                     f"{row['inserted_from_planned_starts']}/{row['starts_in_planned_configuration']} |")
    branch = [c for c in (rep.data.get("start_coverage") or {}).get("covered_configurations", [])
              if c != plan_start] if spec.kind == "planar" else []
    lines += ["", f"By start configuration (the plan starts in {plan_start}"
              + (f", with branch steps for starts in {', '.join(branch)}" if branch else "")
              + "; starts the perturbation puts elsewhere are counted apart):", "",
              "| strategy | start configuration | trials | inserted | jammed | contact lost | "
              "timeout | success rate |", "|---|---|---|---|---|---|---|---|"]
    for n, row in summary.items():
        for cfg, c in row["by_start_configuration"].items():
            tag = " (plan)" if cfg == plan_start else (" (plan's branch)" if cfg in branch else "")
            lines.append(f"| {n} | {cfg}{tag} | {c['trials']} | "
                         f"{c['inserted']} | {c['jammed']} | {c['contact lost']} | {c['timeout']} | "
                         f"{100 * c['success_rate']:.1f} % |")
    lines += ["", f"Largest penetration (geometric check): "
              f"{100 * section['max_penetration_fraction_of_clearance']:.2f} % of the clearance.", ""]
    if failures:
        lines.append("Failures of the planner's strategy by the assumption they point at: "
                     + ", ".join(f"{k}: {v}" for k, v in attribution.items()) + ".")
        lines.append("")
        for f in failures[:5]:
            lines.append(f"- trial {f['trial']}: {f['outcome']} at depth {f['depth']:.4g} {spec.units}, "
                         f"contacts {f['contacts']}; {f['assumption']}: {f['evidence']}")
    lines += [""] + figure("depth_vs_time.png", DEPTH_CAPTION.format(units=spec.units))
    md = "\n".join(lines)
    depth_png = folder / "depth_vs_time.png"
    tmp_png = folder / f".depth_vs_time.{os.getpid()}.png"
    try:
        depth_plot(results, names, rep.goal_depth, sc, spec.units, tmp_png)
        write_atomic(folder / "simulation.yaml", dump_yaml({**section, "all_failures": failures,
                                                            "trial_records": results}, "simulation"))
        write_atomic(folder / "simulation.md", "# Simulated trials\n\n" + md)
        os.replace(tmp_png, depth_png)
    finally:
        tmp_png.unlink(missing_ok=True)
    return section, md, section["files"]
