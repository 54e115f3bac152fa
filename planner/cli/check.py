"""``chamferless check REPORT``: dense quasi-static certification of a strategy.

Exit code 0 when every segment is certified, 3 when not (the verdict is in the
report either way), 2 for bad input.

Re-evaluates every wrench of the report's strategy at states sampled densely
along each path segment (:mod:`planner.feasibility.check.planar` for planar reports,
:mod:`planner.feasibility.check.spatial` for 3-D reports) and adds the verdict to the
report folder: ``certification.yaml`` and a ``certification`` section in
report.yaml and report.md, each written atomically.
"""

from __future__ import annotations

from contacts.errors import InputError
from contacts.units import Display
from planner.cli.summary import add_format
from planner.output import dump_yaml

NOT_CERTIFIED = 3


def register(sub) -> None:
    p = sub.add_parser("check", help="densely certify a report's strategy (quasi-static)")
    p.add_argument("report", help="report folder (or its report.yaml) from 'chamferless plan'")
    p.add_argument("--samples", type=int, default=None,
                   help="states per path segment (default 400 planar, 100 3-D)")
    p.add_argument("--quiet", action="store_true", help="print the verdict line only")
    add_format(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from planner.cli.report_head import refresh_head
    from planner.feasibility.sim.report_io import add_to_report, load_report, write_atomic
    from planner.output import updated_folder

    if args.samples is not None and not 10 <= args.samples <= 100000:
        raise InputError("--samples", args.samples, "must be an integer in 10..100000")
    rep = load_report(args.report)
    if (rep.data.get("strategy") or {}).get("kind") == "pose feedback":
        raise InputError("REPORT", str(rep.path), "holds a pose-feedback strategy (the 3-D planner's "
                         "corner-first start): its pivot is certified when it is planned (see the "
                         "report's status) and the rest by 'plan --verify N'; check follows the "
                         "states of a searched path (plan --start thesis)")
    try:
        if rep.kind == "planar" and rep.data.get("formulation") == "exact":
            from planner.feasibility.check.exact import certify_exact

            result = certify_exact(rep.spec, rep.data, args.samples or 400)
            md = certification_markdown(result, rep.spec)
        elif rep.kind == "planar":
            result = check_planar(rep, args.samples or 400)
            md = certification_markdown(result, rep.spec)
        else:
            from planner.feasibility.check.spatial import certify_spatial
            from planner.progress import Progress

            bar = Progress(not getattr(args, "quiet", False))
            try:
                result = certify_spatial(rep.spec, rep.data, args.samples or 100, lambda done, n:
                                         bar.update("certifying", done, n, "segments"))
            finally:
                bar.close()
            md = spatial_markdown(result, rep.spec)
    except (KeyError, TypeError, AttributeError, IndexError) as exc:
        raise InputError("REPORT", str(rep.path), f"is damaged: its content cannot be certified "
                         f"({type(exc).__name__}: {str(exc)[:60]})") from None
    folder = rep.path.parent
    with updated_folder(folder, "REPORT") as stage:
        rep.path = stage / rep.path.name
        write_atomic(stage / "certification.yaml", dump_yaml(result, "certification"))
        add_to_report(rep, "certification", result, "Dense quasi-static certification", md)
        refresh_head(rep)  # the check's verdict beside the planner's at the top
    rep.path = folder / rep.path.name
    disp = Display.of_spec(rep.spec)
    print(f"verdict: {result['verdict']}")
    for seg in [] if getattr(args, "quiet", False) else result["segments"]:
        ff = seg["first_failure"]
        what = "certified" if ff is None else \
            f"first failure at {_where(ff, disp)} ({', '.join(ff['failed'])})"
        where = seg["configuration"] + (f" (states {seg['states'][0]}-{seg['states'][1]})"
                                        if "states" in seg else "")
        print(f"  {where}: {seg['states_checked']} states, {what}")
    if not getattr(args, "quiet", False):
        print(f"written to {folder / 'certification.yaml'} and the report")
    # 3: the strategy is not certified (scripts can tell without parsing the report)
    return 0 if result["verdict"] == "certified" else NOT_CERTIFIED


def check_planar(rep, samples: int) -> dict:
    from planner.feasibility.check.planar import certify_planar

    data = rep.data
    configs = [str(c) for c in data["chosen_path"]["configurations"]]
    t0 = float(data["initial_condition"]["tilt"])
    t_goal = float(data["options"]["goal_tilt"])
    planner_tilts: dict[str, list[float]] = {}
    for st in data["chosen_path"].get("state_list", []):
        planner_tilts.setdefault(str(st["configuration"]), []).append(float(st["tilt"]))
    wrenches = [s.planar_alpha_m() for s in rep.steps]
    res = certify_planar(rep.spec, configs, wrenches, t0, t_goal, samples, planner_tilts)
    res["method"] = ("planar: tilt integrated along each 1-DOF segment, "
                     f"{samples} samples per segment plus the planner's states; tests contact "
                     "(normal forces >= 0), no_hold (friction-cone LP finds no holding forces), "
                     "sliding (damped quasi-static sliding in the intended sense); margins per unit force")
    return res


def _where(ff: dict, disp) -> str:
    """A first failure: the state, with its tilt in the spec's angle unit when known."""
    tilt = ff.get("tilt")
    if not isinstance(tilt, (int, float)):
        return str(ff["state"])
    # a planar label "C@tilt[,parameter]" carries the tilt in rad: shown once, with its unit
    return f"{str(ff['state']).split('@')[0]} at tilt {disp.ang(float(tilt), 4)}"


def _word(v: str) -> str:
    """A margin report.yaml writes as ``.inf`` (no contact force can hold the wrench: the
    margin is unbounded) or ``-.inf`` (the state could not be solved), in words."""
    return {".inf": "unbounded", "-.inf": "fails (not solved)"}.get(v, v)


MARGIN_UNIT = "per unit force"  # every margin of check is a force divided by the applied one


def certification_markdown(result: dict, spec) -> str:
    disp = Display.of_spec(spec)
    lines = [f"Verdict: **{result['verdict']}**.  {result.get('method', '')}", "",
             f"| segment | states | certified | first failure | min contact ({MARGIN_UNIT}) | "
             f"min no_hold ({MARGIN_UNIT}) | min sliding ({MARGIN_UNIT}) | min delta (thesis, "
             f"{MARGIN_UNIT}) |", "|---|---|---|---|---|---|---|---|"]
    for s in result["segments"]:
        ff = s["first_failure"]
        mg = s["margins"]

        def f(k, mg=mg):
            v = mg[k]["min"]
            return "—" if v is None else (_word(v) if isinstance(v, str) else f"{v:.4g}")

        lines.append(f"| {s['configuration']} | {s['states_checked']} | {s['certified']} | "
                     + ("—" if ff is None else f"{_where(ff, disp)}: {', '.join(ff['failed'])}")
                     + f" | {f('contact')} | {f('no_hold')} | {f('sliding')} | {f('delta')} |")
    return "\n".join(lines) + "\n"


def spatial_markdown(result: dict, spec) -> str:
    disp = Display.of_spec(spec)
    lines = [f"Verdict: **{result['verdict']}**.  {result.get('method', '')}", "",
             "| segment (states) | step | samples | certified | first failure | "
             f"min contact ({MARGIN_UNIT}) | min no_hold ({MARGIN_UNIT}) | min sliding "
             f"({MARGIN_UNIT}) | min delta (thesis, {MARGIN_UNIT}) | first delta < 0 | max mode "
             f"angle ({disp.angle_label}) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in result["segments"]:
        ff = s["first_failure"]
        mg = s["margins"]

        def f(k, key="min", mg=mg):
            v = mg[k][key]
            return "—" if v is None else (_word(v) if isinstance(v, str) else f"{v:.4g}")

        def ang(k, key="max", mg=mg):
            v = mg[k][key]
            return "—" if v is None else (v if isinstance(v, str) else disp.ang_num(v))

        fail = "—" if ff is None else f"{ff['state']}: {', '.join(ff['failed'])}"
        th = s.get("first_thesis_delta_failure")
        th = "—" if not th else th["state"]
        lines.append(f"| {s['configuration']} ({s['states'][0]}-{s['states'][1]}) | {s['step']} | "
                     f"{s['states_checked']} | {s['certified']} | {fail} | {f('contact')} | "
                     f"{f('no_hold')} | {f('sliding')} | {f('delta')} | {th} | {ang('mode_angle')} |")
    lines += ["", "Sample `i+s`: fraction s of the way from planner state i to the next state "
              "of the same configuration."]
    return "\n".join(lines) + "\n"
