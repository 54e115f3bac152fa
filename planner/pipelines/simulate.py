"""``simulate``: physics-simulated trials of a report's strategy beside the two baselines.

The engine is MuJoCo (extra ``sim``) by default, Drake (extra ``drake``) with
``engine=drake``; ``engine=both`` runs every strategy in MuJoCo and the planner's strategy
in Drake too, from the same starts, and reports the two side by side with the trials on
which they disagree.

Runs the report's strategy and the two baselines (thesis robot wrench, straight push)
from the same N perturbed starts, and adds to the report folder: ``simulation.yaml``
(every trial), ``simulation.md`` (results table), ``depth_vs_time.png``, plus a
``simulation`` section in report.yaml and report.md.  Each file is written atomically.
Needs the optional extra ``sim`` (``pip install .[sim]``).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

from contacts.errors import InputError
from contacts.units import Display
from planner.feasibility.sim.engines import Engine
from planner.output import dump_yaml
from planner.pipelines.types import (
    EngineChoice,
    ExitCode,
    RunResult,
    SimulateRequest,
    enum_value,
    fraction,
    whole,
)
from planner.report_text import figure

PLANNER = "planner strategy"
DEPTH_CAPTION = ("Depth of the peg below the rim ({units}) against time (s) in every trial, one "
                 "panel per strategy, coloured by outcome; dashed: the goal depth.")
DEPTH_CAPTION_TWO = ("Depth of the peg below the rim ({units}) against time (s) in every trial, "
                     "one panel per strategy in {first}, and the last panel the planner's strategy "
                     "in {second} from the same starts; coloured by outcome; dashed: the goal depth.")


def validate(request: SimulateRequest) -> None:
    """Refuse a request the trials cannot run (InputError naming the option)."""
    whole(request.trials, "--trials", 1, 100000)
    if isinstance(request.seed, bool) or not isinstance(request.seed, int) or request.seed < 0:
        raise InputError("--seed", request.seed, "must be >= 0")
    most = (os.cpu_count() or 1) * 4
    if isinstance(request.workers, bool) or not isinstance(request.workers, int) \
            or not 1 <= request.workers <= most:
        raise InputError("--workers", request.workers, f"must be in 1..{most}")
    if request.min_rate is not None:
        fraction(request.min_rate, "--min-rate")
    if request.scheduler is not None and request.scheduler != "local":
        from planner.cluster import validate as validate_scheduler

        validate_scheduler(request.scheduler, None)
    enum_value(EngineChoice, request.engine, "--engine")
    if request.envelope is not None:
        whole(request.envelope, "--envelope", 1, 10000)
        if request.scheduler is not None:
            raise InputError("--envelope", request.envelope, "runs on local --workers, not with --scheduler")
    if request.joint is not None:
        whole(request.joint, "--joint", 0, 100000)
        if request.envelope is None:
            raise InputError("--joint", request.joint, "needs --envelope N")
    batch = request.batch
    if batch is not None and (request.scheduler is None or isinstance(batch, bool)
                              or not isinstance(batch, int) or not 1 <= batch <= 100000):
        raise InputError("--batch", batch, "must be an integer in 1..100000, with --scheduler")


def simulate(request: SimulateRequest, echo: Callable[[str], None] | None = None) -> RunResult:
    """Run the trials and add their results to the report's folder."""
    validate(request)
    choice = EngineChoice(request.engine)
    choice.require()
    from planner.feasibility.sim.report_io import add_to_report, load_report
    from planner.output import updated_folder
    from planner.pipelines.report_head import refresh_head

    rep = load_report(str(request.report))
    folder = rep.path.parent
    with updated_folder(folder, "REPORT") as stage:
        rep.path = stage / rep.path.name
        try:
            section, table_md, files = simulate_report(
                rep, request.trials, request.seed, request.workers, progress=request.progress,
                scheduler=request.scheduler, batch=request.batch, engine=choice)
        except (KeyError, TypeError, AttributeError, IndexError) as exc:
            raise InputError("REPORT", str(folder / rep.path.name),
                             f"is damaged: its content cannot be simulated "
                             f"({type(exc).__name__}: {str(exc)[:60]})") from None
        add_to_report(rep, "simulation", section, f"Simulated trials ({_titles(choice)})", table_md)
        env_section = _envelope(rep, request) if request.envelope is not None else None
        refresh_head(rep)  # the measured rate in the verdict at the top
    rep.path = folder / rep.path.name
    lines, code = _summary(section["summary"], rep.kind, folder, files, request.min_rate)
    if section.get("second_engine"):
        code = _second_line(section["second_engine"], lines, request.min_rate, code)
    if choice is EngineChoice.DRAKE:
        lines.insert(0, "engine: Drake (every strategy; MuJoCo did not run)")
    if env_section is not None:
        lines.insert(-1, _envelope_line(env_section))
        if not env_section["verified_over_declared_envelope"]:
            code = ExitCode.NO_STRATEGY
    for line in lines if echo else ():
        echo(line)
    return RunResult(code, folder, rep.data, tuple(lines))


def _envelope(rep, request: SimulateRequest) -> dict:
    """Run the envelope check into the staged folder and add its report section."""
    from contacts.robot import robot_from_spec
    from planner.feasibility.sim.report_io import add_to_report
    from planner.pipelines.envelope import envelope_report

    env = robot_from_spec(rep.spec)
    n = request.envelope
    joint = n if request.joint is None else request.joint
    engine = EngineChoice(request.engine).engines[0]  # the envelope runs on the first engine only
    section, md = envelope_report(rep, _trial_plan(rep, request.seed, EngineChoice(engine)), env,
                                  n, joint, request.workers, request.progress)
    add_to_report(rep, "envelope", section, f"Robustness over the robot envelope ({engine.title})", md)
    return section


def _envelope_line(sec: dict) -> str:
    """The envelope's verdict in one line, with the worst row's n and lower bound."""
    rows = sec["rows"]
    worst = min(rows, key=lambda r: r["success_rate"])
    head = ("verified over the declared robot envelope" if sec["verified_over_declared_envelope"]
            else "NOT verified over the declared robot envelope (" + ", ".join(sec["failing_conditions"])
            + " below the required rate)")
    return (f"envelope: {head}; {len(rows)} conditions, worst {worst['condition']}: "
            f"{worst['inserted']}/{worst['trials']} ({100 * worst['success_rate']:.0f} %, 95 % lower "
            f"bound {100 * worst['lower_bound_95']:.0f} %); envelope.md")


def _where(configuration: str) -> str:
    """A start configuration's key as words: planar keys are configuration numbers; 3-D
    trials name theirs ``start`` or say where the corner is (``corner on top surface``)."""
    key = str(configuration)
    if key[:1].isdigit():
        return f"configuration {key}"
    return {"start": "the planned start contacts", "unknown": "no classified configuration"}.get(
        key, f"'{key}'")


def _summary(s: dict, kind: str, folder, files, need: float | None) -> tuple[list[str], ExitCode]:
    """One line per strategy, where the files went, and the --min-rate verdict."""

    lines = []
    for name, row in s.items():
        ip = row.get("in_plan_start")
        other = "" if ip is None else (
            f"; starts in {_where(row['plan_start_configuration'])} (the plan's): "
            f"{ip['inserted']}/{ip['trials']}, other starts: "
            + (", ".join(f"in {_where(k)} {c['inserted']}/{c['trials']}" for k, c in
                         row["by_start_configuration"].items()
                         if k != row["plan_start_configuration"]) or "none"))
        lines.append(f"{name:>22}: {_inserted(row)}, {row['jammed']} jammed, "
                     f"{row['contact lost']} contact lost, {row['timeout']} timeout{other}"
                     + ("" if kind == "planar" else
                        f"; from the {row['starts_in_planned_configuration']} starts in the planned "
                        f"contacts: {row['inserted_from_planned_starts']} inserted"))
    lines.append(f"results written to {folder} ({', '.join(files)})")
    if need is not None and s[PLANNER]["success_rate"] < need:
        lines.append(f"the planner strategy inserted in {s[PLANNER]['inserted']} of "
                     f"{s[PLANNER]['trials']} trials ({100 * s[PLANNER]['success_rate']:.0f} %), "
                     f"below --min-rate {100 * need:.0f} %")
        return lines, ExitCode.NO_STRATEGY
    return lines, ExitCode.OK


def _trial_plan(rep, seed: int, choice: EngineChoice = EngineChoice.MUJOCO):
    """The trials' plan: geometry, settings, the three strategies and the start box."""
    from planner.feasibility.sim.baselines import baselines
    from planner.feasibility.sim.model import geometry
    from planner.feasibility.sim.settings import settings_from_spec
    from planner.feasibility.sim.trials import TrialPlan

    spec = rep.spec
    settings = settings_from_spec(spec)
    geom = geometry(spec, rep.goal_depth)
    width = spec.d if spec.kind == "planar" else min(spec.l, spec.w)
    eps_t = settings.tilt_uncertainty if settings.tilt_uncertainty is not None \
        else (getattr(spec, "orientation_uncertainty", None) or spec.uncertainty / width)
    strategies = ((PLANNER, tuple(rep.steps)),) + tuple((k, tuple(v)) for k, v in
                                                        baselines(spec.kind).items())
    accepted = (rep.data.get("initial_condition") or {}).get("start_contacts_accepted")
    engines = choice.engines
    return TrialPlan(geom, settings, strategies, rep.start, rep.goal_depth, spec.uncertainty,
                     eps_t, seed, start_configuration=",".join(accepted) if accepted else None,
                     engine=engines[0], also=engines[1] if len(engines) > 1 else None)


def _run(plan, trials: int, workers: int, progress: bool, scheduler, batch) -> tuple[list, float]:
    """The trials' records, on local processes or on Dask, and their wall time (s)."""
    from planner.feasibility.sim.trials import run_trials

    t0 = time.perf_counter()
    if scheduler is None:
        results = run_trials(plan, trials, workers, progress)
    else:
        from planner.feasibility.sim.distributed import DEFAULT_BATCH, run_trials_dask

        results = run_trials_dask(plan, trials, scheduler, workers, batch or DEFAULT_BATCH, progress)
    return results, time.perf_counter() - t0


def _summarise(rep, results: list, names: list[str]) -> tuple[dict, str]:
    """Counts per strategy, with the starts in the plan's own start counted apart."""
    from planner.feasibility.sim.trials import summarise

    spec = rep.spec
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
    return summary, plan_start


def _failures(rep, results: list) -> list[dict]:
    """Each failed trial of the planner's strategy with the assumption it points at."""
    spec = rep.spec
    failures = []
    if spec.kind == "planar":
        from planner.feasibility.sim.diagnose import diagnose_planar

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
    return failures


def _settings(spec, plan, eps_t: float) -> dict:
    """The simulation settings as the section states them (the MuJoCo solver's, and Drake's
    contact model where Drake runs)."""
    out = _mujoco_settings(spec, plan.settings, eps_t)
    if "drake" in (plan.engine, plan.also):
        from planner.feasibility.sim.drake.model import settings_section

        out["drake"] = settings_section(plan.geom, plan.settings)
    return out


def _mujoco_settings(spec, settings, eps_t: float) -> dict:
    return {"force_N": settings.force, "free_speed_m_per_s": settings.speed,
            "dt_s": settings.dt, "timeout_s": settings.timeout, "ramp_s": settings.ramp,
            "integrator": "implicitfast", "solver": "Newton", "cone": "elliptic",
            "impratio": settings.impratio, "solref": list(settings.solref),
            "solimp": list(settings.solimp), "margin_m": settings.margin,
            "noslip_iterations": settings.noslip,
            "robot": {"sensing_period_s": settings.sensing_period, "latency_s": settings.latency,
                      "response_time_s": settings.tau, "damping_length_factor": settings.rot_factor,
                      "friction_factor": 1.0, "tilt_noise_rad": settings.tilt_noise},
            "perturbation": {"position": spec.to_display(spec.uncertainty),
                             "tilt_rad": eps_t, "units": spec.units}}


def simulate_report(rep, trials: int, seed: int, workers: int, progress: bool = True,
                    scheduler: str | None = None, batch: int | None = None,
                    engine: EngineChoice = EngineChoice.MUJOCO):
    """The trials of ``rep`` on ``engine``: (the ``simulation`` section, its markdown, the
    files written into the report's folder)."""
    from planner.feasibility.sim.plots import depth_plot
    from planner.feasibility.sim.report_io import write_atomic
    from planner.feasibility.sim.trials import summarise_also

    spec = rep.spec
    plan = _trial_plan(rep, seed, engine)
    results, wall = _run(plan, trials, workers, progress, scheduler, batch)
    names = [n for n, _ in plan.strategies]
    summary, plan_start = _summarise(rep, results, names)
    failures = _failures(rep, results)
    attribution: dict[str, int] = {}
    for f in failures:
        attribution[f["assumption"]] = attribution.get(f["assumption"], 0) + 1
    section = {
        "command": f"simulate --trials {trials} --seed {seed} --workers {workers}"
        + ("" if engine == EngineChoice.MUJOCO else f" --engine {engine}"),
        "seed": seed, "trials": trials, "model": spec.kind,
        **({} if engine == EngineChoice.MUJOCO else {"engine": str(plan.engine)}),
        "settings": _settings(spec, plan, plan.eps_tilt),
        "goal_depth": spec.to_display(rep.goal_depth),
        "strategies": {n: [s.label for s in st] for n, st in plan.strategies},
        "summary": summary,
        "max_penetration_fraction_of_clearance": max(v["max_penetration"] for v in summary.values())
        / plan.geom.clearance,
        "failures_of_planner_strategy": {"count": len(failures), "by_assumption": attribution,
                                         "trials": failures[:50]},
        "wall_time_s": wall, "time_per_trial_s": wall / trials,
        "files": ["simulation.yaml", "simulation.md", "depth_vs_time.png"],
    }
    second = summarise_also(results, plan.geom.clearance)
    if second is not None:
        section["second_engine"] = second
    md = _markdown(rep, section, plan_start, failures, attribution)
    folder = rep.path.parent
    depth_png = folder / "depth_vs_time.png"
    tmp_png = folder / f".depth_vs_time.{os.getpid()}.png"
    try:
        depth_plot(*_panels(results, names, second), rep.goal_depth, spec.scale, spec.units, tmp_png)
        write_atomic(folder / "simulation.yaml", dump_yaml({**section, "all_failures": failures,
                                                            "trial_records": results}, "simulation"))
        write_atomic(folder / "simulation.md", "# Simulated trials\n\n" + md)
        os.replace(tmp_png, depth_png)
    finally:
        tmp_png.unlink(missing_ok=True)
    return section, md, section["files"]


def _markdown(rep, section: dict, plan_start: str, failures: list, attribution: dict) -> str:
    """simulation.md's body: the totals, the table by start configuration, the failures."""
    from planner.feasibility.sim.envelope import wilson_lower

    spec = rep.spec
    summary = section["summary"]
    disp = Display.of_spec(spec)
    eps_t = section["settings"]["perturbation"]["tilt_rad"]
    lines = [f"Seed {section['seed']}, {section['trials']} trials, each from the planner's initial "
             f"state perturbed within epsilon = {spec.to_display(spec.uncertainty):g} {spec.units} "
             f"and {disp.ang(eps_t, 4)} (the seed of trial i is [seed, i]).", "",
             "| strategy | inserted | jammed | contact lost | timeout | success rate (n) | 95 % lower "
             "bound | inserted / trials from starts in the planned configuration |",
             "|---|---|---|---|---|---|---|---|"]
    for n, row in summary.items():
        lines.append(f"| {n} | {row['inserted']} | {row['jammed']} | {row['contact lost']} | "
                     f"{row['timeout']} | {100 * row['success_rate']:.1f} % ({row['trials']}) | "
                     f"{100 * wilson_lower(row['inserted'], row['trials']):.1f} % | "
                     f"{row['inserted_from_planned_starts']}/{row['starts_in_planned_configuration']} |")
    lines += ["", "The success rate is over all trials; the last column counts only the trials whose "
              "perturbed start is in the configuration the plan starts from (the others are starts "
              "the plan's steps were not made for, counted in the rate all the same).  Lower bound: "
              "one-sided 95 % Wilson."]
    rec = {n: row for n, row in summary.items() if row.get("recovered")}
    lines += [f"{n}: the recovery (the report's strategy.recovery) began in {row['recovered']} "
              f"trials, and {row['inserted_after_recovery']} of them inserted." for n, row in rec.items()]
    lines += _by_start(rep, summary, plan_start)
    lines += ["", f"Largest penetration (geometric check): "
              f"{100 * section['max_penetration_fraction_of_clearance']:.2f} % of the clearance "
              "(the contact solver's overlap; docs/simulation.md explains when full runs exceed "
              "about 5 % and why the outcomes still stand).", ""]
    if failures:
        lines.append("Failures of the planner's strategy by the assumption they point at: "
                     + ", ".join(f"{k}: {v}" for k, v in attribution.items()) + ".")
        lines.append("")
        for f in failures[:5]:
            lines.append(f"- trial {f['trial']}: {f['outcome']} at depth {f['depth']:.4g} {spec.units}, "
                         f"contacts {f['contacts']}; {f['assumption']}: {f['evidence']}")
    second = section.get("second_engine")
    if second:
        lines += _second_markdown(section, spec)
    caption = DEPTH_CAPTION.format(units=spec.units) if not second else DEPTH_CAPTION_TWO.format(
        units=spec.units, first="MuJoCo", second=Engine(second["engine"]).title)
    lines += [""] + figure("depth_vs_time.png", caption)
    return "\n".join(lines)


def _panels(results: list, names: list[str], second: dict | None) -> tuple[list, list[str]]:
    """The depth plot's trials and panels: one panel per strategy, and with a second engine
    a last one of its runs of the planner's strategy from the same starts."""
    if second is None:
        return results, names
    panel = f"{second['strategy']} ({Engine(second['engine']).title})"
    return ([{**r, "runs": {**r["runs"], panel: r["also"]["run"]}} for r in results],
            [*names, panel])


def _titles(choice: EngineChoice) -> str:
    return " and ".join(e.title for e in choice.engines)


def _inserted(row: dict) -> str:
    """``k/n inserted (r %, 95 % lower bound b %)`` of a row of counts."""
    from planner.feasibility.sim.envelope import wilson_lower

    return (f"{row['inserted']}/{row['trials']} inserted ({100 * row['success_rate']:.0f} %, 95 % "
            f"lower bound {100 * wilson_lower(row['inserted'], row['trials']):.0f} %)")


def _second_line(sec: dict, lines: list[str], need: float | None, code: ExitCode) -> ExitCode:
    """The second engine's line (before the files line) and the --min-rate verdict on it."""
    title = Engine(sec["engine"]).title
    first = sec["first_engine_on_the_same_starts"]
    lines.insert(-1, f"{title:>22}: {_inserted(sec)} on the same starts "
                     f"(MuJoCo {first['inserted']}/{first['trials']}); the engines agree on "
                     f"{sec['same_outcome']} of {sec['trials']} trials")
    if need is not None and sec["success_rate"] < need:
        lines.append(f"in {title} the planner strategy inserted in {sec['inserted']} of {sec['trials']} "
                     f"trials ({100 * sec['success_rate']:.0f} %), below --min-rate {100 * need:.0f} %")
        return ExitCode.NO_STRATEGY
    return code


def _second_markdown(section: dict, spec) -> list[str]:
    """The two engines side by side on the planner's strategy, and where they disagree."""
    from planner.feasibility.sim.envelope import wilson_lower

    sec = section["second_engine"]
    title = Engine(sec["engine"]).title
    rows = [("MuJoCo", sec["first_engine_on_the_same_starts"]), (title, sec)]
    lines = ["", f"## The planner's strategy in two engines (MuJoCo and {title}), on the same starts",
             "", "| engine | inserted | jammed | contact lost | timeout | success rate (n) | 95 % lower "
             "bound |", "|---|---|---|---|---|---|---|"]
    for name, row in rows:
        lines.append(f"| {name} | {row['inserted']} | {row['jammed']} | {row['contact lost']} | "
                     f"{row['timeout']} | {100 * row['success_rate']:.1f} % ({row['trials']}) | "
                     f"{100 * wilson_lower(row['inserted'], row['trials']):.1f} % |")
    lines += ["", f"Same outcome in {sec['same_outcome']} of {sec['trials']} trials.  {title}'s "
              f"largest penetration (geometric check): "
              f"{100 * sec['max_penetration_fraction_of_clearance']:.2f} % of the clearance."]
    if sec["disagreements"]:
        lines += ["", "Trials on which the engines disagree (outcome, step, depth and the contacts "
                  "at the end; *holds*: the static-hold LP on those contacts held the wrench):", ""]
        for d in sec["disagreements"][:20]:
            a, b = d["first"], d["second"]
            lines.append(f"- trial {d['trial']} (start {d['start_configuration']}): MuJoCo "
                         f"{_end(a, spec)}; {title} {_end(b, spec)}")
    return lines


def _end(run: dict, spec) -> str:
    held = {True: ", holds", False: ", does not hold", None: ""}[run["hold_lp_holds"]]
    return (f"{run['outcome']} at {run['time']:.3f} s in step {run['step']}, depth "
            f"{spec.to_display(run['depth']):.4g} {spec.units}, contacts "
            f"{', '.join(run['contacts']) or 'none'}{held}")


def _by_start(rep, summary: dict, plan_start: str) -> list[str]:
    """The table of outcomes by start configuration."""
    branch = [c for c in (rep.data.get("start_coverage") or {}).get("covered_configurations", [])
              if c != plan_start] if rep.spec.kind == "planar" else []
    lines = ["", f"By start configuration (the plan starts in {plan_start}"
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
    return lines
