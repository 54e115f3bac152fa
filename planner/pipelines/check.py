"""``check``: dense quasi-static certification of a report's strategy.

Re-evaluates every wrench of the report's strategy at states sampled densely along each
path segment (:mod:`planner.feasibility.check.planar` for planar reports,
:mod:`planner.feasibility.check.exact` for the exact planar formulation,
:mod:`planner.feasibility.check.spatial` for 3-D reports with a searched path,
:mod:`planner.feasibility.check.pose` for pose-feedback strategies) and adds the verdict to the
report folder: ``certification.yaml`` and a ``certification`` section in report.yaml and
report.md, each written atomically.  Exit code 0 when every segment is certified (a
pose-feedback strategy: its pivot not refuted and its verification passed), 3 when not
(the verdict is in the report either way); bad input raises InputError.
"""

from __future__ import annotations

from collections.abc import Callable

from contacts.errors import InputError
from contacts.units import Display
from planner.output import dump_yaml
from planner.pipelines.types import CheckRequest, ExitCode, RunResult, whole

MARGIN_UNIT = "per unit force"  # every margin of check is a force divided by the applied one


def check(request: CheckRequest, echo: Callable[[str], None] | None = None) -> RunResult:
    """Certify the strategy of ``request.report`` and add the verdict to its folder."""
    from planner.feasibility.sim.report_io import add_to_report, load_report, write_atomic
    from planner.output import updated_folder
    from planner.pipelines.report_head import refresh_head

    if request.samples is not None:
        whole(request.samples, "--samples", 10, 100000)
    rep = load_report(str(request.report))
    result, md = _certify(rep, request)
    folder = rep.path.parent
    with updated_folder(folder, "REPORT") as stage:
        rep.path = stage / rep.path.name
        write_atomic(stage / "certification.yaml", dump_yaml(result, "certification"))
        add_to_report(rep, "certification", result, "Dense quasi-static certification", md)
        refresh_head(rep)  # the check's verdict beside the planner's at the top
    rep.path = folder / rep.path.name
    lines = _summary(result, rep.spec, request.verbose, folder)
    for line in lines if echo else ():
        echo(line)
    code = ExitCode.OK if result.get("working", result["verdict"] == "certified") \
        else ExitCode.NO_STRATEGY
    return RunResult(code, folder, rep.data, tuple(lines))


def _certify(rep, request: CheckRequest) -> tuple[dict, str]:
    """The certification of the report's strategy and its markdown section."""
    try:
        if (rep.data.get("strategy") or {}).get("kind") == "pose feedback":
            return _certify_pose(rep, request)
        if rep.kind == "planar" and rep.data.get("formulation") == "exact":
            from planner.feasibility.check.exact import certify_exact

            result = certify_exact(rep.spec, rep.data, request.samples or 400)
            return result, certification_markdown(result, rep.spec)
        if rep.kind == "planar":
            result = check_planar(rep, request.samples or 400)
            return result, certification_markdown(result, rep.spec)
        from planner.feasibility.check.spatial import certify_spatial

        result = _with_bar(request, certify_spatial, rep, "certifying", "segments")
        return result, spatial_markdown(result, rep.spec)
    except InputError:
        raise
    except (KeyError, TypeError, AttributeError, IndexError, ValueError) as exc:
        # a report edited by hand (its mark 'integrity: edited') can hold anything; a value
        # that is no number (ValueError) is damage as a missing key is
        raise InputError("REPORT", str(rep.path), f"is damaged: its content cannot be certified "
                         f"({type(exc).__name__}: {str(exc)[:60]})") from None


def _certify_pose(rep, request: CheckRequest) -> tuple[dict, str]:
    """A pose-feedback strategy: its pivot by the mechanics, the rest by the report's
    verification (:mod:`planner.feasibility.check.pose`)."""
    from planner.feasibility.check.pose import certify_pose, pose_markdown

    result = _with_bar(request, certify_pose, rep, "certifying the pivot", "poses")
    return result, pose_markdown(result, rep.spec)


def _with_bar(request: CheckRequest, certify, rep, label: str, unit: str) -> dict:
    """``certify(spec, data, samples, progress)`` (3-D: 100 samples by default) with its
    progress bar on stderr."""
    from planner.progress import Progress

    bar = Progress(request.progress)
    try:
        return certify(rep.spec, rep.data, request.samples or 100,
                       lambda done, n: bar.update(label, done, n, unit))
    finally:
        bar.close()


def _summary(result: dict, spec, verbose: bool, folder) -> list[str]:
    """The verdict line, then (verbose) one line per segment and where it was written."""
    disp = Display.of_spec(spec)
    if "verification" in result:
        return _pose_summary(result, disp, verbose, folder)
    lines = [f"verdict: {result['verdict']}"]
    for seg in result["segments"] if verbose else []:
        ff = seg["first_failure"]
        what = "certified" if ff is None else \
            f"first failure at {_where(ff, disp)} ({', '.join(ff['failed'])})"
        where = seg["configuration"] + (f" (states {seg['states'][0]}-{seg['states'][1]})"
                                        if "states" in seg else "")
        lines.append(f"  {where}: {seg['states_checked']} states, {what}")
    if verbose:
        lines.append(f"written to {folder / 'certification.yaml'} and the report")
    return lines


def _pose_summary(result: dict, disp, verbose: bool, folder) -> list[str]:
    """A pose-feedback strategy's verdict: the pivot's, then what the rest rests on."""
    from planner.spatial.corner.dense import pivot_sentence

    segs = result["segments"]
    pivot = next(s for s in segs if s["name"] == "pivot" or s.get("kind") != "slide")
    slide = [s for s in segs if s.get("kind") == "slide"]
    said = pivot_sentence(pivot, lambda v: disp.ang(v, 3))
    if slide and not slide[0]["certified"]:
        said = (f"the mechanics refutes the slide branch (step {slide[0]['step']}, margin "
                f"{slide[0]['margins']['margin']:.3g}); " + said)
    lines = [f"verdict: {result['verdict']}: {said}"]
    if verbose:
        if slide and slide[0]["certified"]:
            lines.append(f"  step {slide[0]['step']} (slide): certified by the mechanics at "
                         f"{slide[0]['states_checked']} poses of {slide[0]['configuration']}")
        rest = [s for s in segs if s["certified_by"] != "mechanics"]
        names = ", ".join(f"{s['step']} ({s['name']})" for s in rest)
        lines += [f"  steps {names}: simulation only; {result['verification']['why']}",
                  f"written to {folder / 'certification.yaml'} and the report"]
    return lines


def check_planar(rep, samples: int) -> dict:
    """The thesis-formulation planar report's strategy, certified along its chosen path."""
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


def _margin(mg: dict, k: str, key: str = "min") -> str:
    """One margin of a segment's table row."""
    v = mg[k][key]
    return "—" if v is None else (_word(v) if isinstance(v, str) else f"{v:.4g}")


def certification_markdown(result: dict, spec) -> str:
    """The planar certification's table."""
    disp = Display.of_spec(spec)
    lines = [f"Verdict: **{result['verdict']}**.  {result.get('method', '')}", "",
             f"| segment | states | certified | first failure | min contact ({MARGIN_UNIT}) | "
             f"min no_hold ({MARGIN_UNIT}) | min sliding ({MARGIN_UNIT}) | min delta (thesis, "
             f"{MARGIN_UNIT}) |", "|---|---|---|---|---|---|---|---|"]
    for s in result["segments"]:
        ff = s["first_failure"]
        mg = s["margins"]
        lines.append(f"| {s['configuration']} | {s['states_checked']} | {s['certified']} | "
                     + ("—" if ff is None else f"{_where(ff, disp)}: {', '.join(ff['failed'])}")
                     + f" | {_margin(mg, 'contact')} | {_margin(mg, 'no_hold')} | "
                     f"{_margin(mg, 'sliding')} | {_margin(mg, 'delta')} |")
    return "\n".join(lines) + "\n"


def spatial_markdown(result: dict, spec) -> str:
    """The 3-D certification's table."""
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
        v = mg["mode_angle"]["max"]
        ang = "—" if v is None else (v if isinstance(v, str) else disp.ang_num(v))
        fail = "—" if ff is None else f"{ff['state']}: {', '.join(ff['failed'])}"
        th = s.get("first_thesis_delta_failure")
        th = "—" if not th else th["state"]
        lines.append(f"| {s['configuration']} ({s['states'][0]}-{s['states'][1]}) | {s['step']} | "
                     f"{s['states_checked']} | {s['certified']} | {fail} | {_margin(mg, 'contact')} | "
                     f"{_margin(mg, 'no_hold')} | {_margin(mg, 'sliding')} | {_margin(mg, 'delta')} | "
                     f"{th} | {ang} |")
    lines += ["", "Sample `i+s`: fraction s of the way from planner state i to the next state "
              "of the same configuration."]
    return "\n".join(lines) + "\n"
