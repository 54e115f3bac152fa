"""``plan``: one request in, the pipeline it names run, one result out.

Which pipeline runs (:class:`planner.pipelines.types.Pipeline`):

* planar spec: the exact damped Coulomb steps (default) or, with
  ``formulation=THESIS`` (implied by ``refine_from``), the thesis's single δ wrench;
* spatial spec: the corner-first start search (default), or the configuration-graph
  search from the thesis's Case 1 (``start=THESIS``) or from the spec's ``start:`` section.

Every option is checked against the pipeline before any planning, so that bad input
is refused in one line before the output folder is touched.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from contacts.errors import InputError
from planner.output import replaceable_out
from planner.pipelines.types import (
    EngineChoice,
    ExitCode,
    Formulation,
    Pipeline,
    PlanRequest,
    RunResult,
    StartMode,
    Transcript,
    enum_value,
    fraction,
    strategy_exists,
    whole,
)

MAX_WEIGHT = 1e9  # as contacts.schema.MAX_NUMBER: a weight this large already dominates


def pipeline_of(spec, request: PlanRequest, refinement: dict | None = None) -> Pipeline:
    """The pipeline that ``request`` asks for on ``spec`` (InputError where an option does
    not apply to it)."""
    formulation = enum_value(Formulation, request.formulation, "--formulation")
    start = enum_value(StartMode, request.start, "--start")
    if spec.kind == "planar":
        if request.weights:
            raise InputError("--weight", _weight_items(request.weights), "applies to spatial specs only")
        if start:
            raise InputError("--start", str(start), "applies to spatial specs only")
        # refine_from feeds failed states back into the thesis's discrete states: it implies
        # the thesis formulation unless another is asked for.
        form = formulation or (Formulation.THESIS if refinement is not None else Formulation.EXACT)
        if form == Formulation.LP:
            raise InputError("--formulation", str(form), "planar specs take exact or thesis")
        if form == Formulation.EXACT and refinement is not None:
            raise InputError("--refine-from", str(request.refine_from),
                             "applies to --formulation thesis for planar specs")
        return Pipeline.PLANAR_EXACT if form == Formulation.EXACT else Pipeline.PLANAR_THESIS
    if request.weights:
        from planner.spatial.graph.heuristics import DEFAULT_WEIGHTS

        validate_weights(request.weights, tuple(DEFAULT_WEIGHTS))
    if start != StartMode.THESIS and "start" not in spec.extra:
        if formulation:
            raise InputError("--formulation", str(formulation),
                             "applies to the 3-D graph pipeline (--start thesis or a start: "
                             "section); the corner-first start is certified by its own pivot "
                             "model")
        return Pipeline.SPATIAL_CORNER
    return Pipeline.SPATIAL_GRAPH


def _weight_items(weights) -> list[str]:
    """The weights as the command line wrote them (NAME=VALUE), for a message."""
    return [f"{k}={v:g}" if isinstance(v, int | float) else f"{k}={v}" for k, v in weights]


def validate_weights(weights, names: tuple[str, ...]) -> None:
    """Known heuristic weight names with finite values in [0, MAX_WEIGHT]."""
    import math

    for k, v in weights:
        if k not in names:
            raise InputError("--weight", k, f"unknown weight (allowed: {', '.join(names)})")
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise InputError(f"--weight {k}", v, "must be a number")
        if not math.isfinite(v):
            raise InputError(f"--weight {k}", v, "must be finite")
        if v < 0.0:
            raise InputError(f"--weight {k}", v, "must be >= 0")
        if v > MAX_WEIGHT:
            raise InputError(f"--weight {k}", v, f"must be <= {MAX_WEIGHT:g}")


def _validate(request: PlanRequest) -> None:
    """The request's own fields (before the spec is looked at)."""
    if request.verify is not None:
        whole(request.verify, "--verify", 0, 10000)
    if request.envelope is not None:
        whole(request.envelope, "--envelope", 1, 10000)
        if not request.verify:
            raise InputError("--envelope", request.envelope, "needs --verify N")
    fraction(request.verify_rate, "--verify-rate", "must be a success rate from 0 to 1")
    whole(request.workers, "--workers", 1, 4096)
    engine = enum_value(EngineChoice, request.verify_engine, "--verify-engine")
    if engine is EngineChoice.DRAKE:
        raise InputError("--verify-engine", str(engine), "must be mujoco or both (the strategy is "
                         "chosen and refined in MuJoCo; both also verifies it in Drake)")
    if engine is EngineChoice.BOTH:
        if not request.verify:
            raise InputError("--verify-engine", str(engine), "needs --verify N")
        from planner.feasibility.sim.engines import Engine, require

        require(Engine.DRAKE, "--verify-engine")


def plan(request: PlanRequest, echo: Callable[[str], None] | None = None) -> RunResult:
    """Run the pipeline ``request`` names and write its report into ``request.out``."""
    spec, refinement = request.spec, None
    if spec is None and request.refine_from is None:
        raise InputError("spec", None, "is required (or give --refine-from REPORT)")
    if request.refine_from is not None:
        from planner.feasibility.refine import load_refinement

        spec, refinement = load_refinement(str(request.refine_from), spec)
    replaceable_out(request.out)  # before any work: a refusal after minutes of planning wastes them
    _validate(request)
    say = Transcript(echo)
    kind = pipeline_of(spec, request, refinement)
    if request.graph_only and kind != Pipeline.SPATIAL_GRAPH:
        raise InputError("--graph-only", True, "applies to the 3-D graph pipeline (--start "
                         "thesis or a start: section)")
    if kind == Pipeline.PLANAR_THESIS and refinement is not None and request.formulation is None:
        # said, not silent: the refined plan is the thesis's δ wrench, not the default exact one
        say("--refine-from on a planar spec plans with the thesis formulation (--formulation "
            "thesis: the δ model, which check may refuse); the default exact formulation "
            "takes no refinement data")
    code = _run(kind, spec, request, say, refinement)
    from planner.feasibility.sim.report_io import report_file

    report = _read(report_file(str(request.out)))
    both = EngineChoice(request.verify_engine) is EngineChoice.BOTH
    if (request.envelope is not None or both) and (code == ExitCode.OK or _verified(report)):
        # measured even where the mechanics does not certify the declared envelope (exit 3
        # then stays): the measurement is what the option asks for
        env_code = _verify_again(request, say, kind)
        code = code if code != ExitCode.OK else env_code
        report = _read(report_file(str(request.out)))
    return RunResult(code, Path(request.out), report, tuple(say.lines))


def _verified(report: dict) -> bool:
    """Whether a planar report has a strategy whose ``--verify`` trials passed (its exit code
    may still be 3: certified at the nominal robot only)."""
    ver = report.get("verification") or {}
    return strategy_exists(report) and ver.get("verdict") == "works"


def _verify_again(request: PlanRequest, say: Transcript, kind: Pipeline) -> ExitCode:
    """``--verify N --envelope M``: the verified strategy on every corner of the declared robot
    envelope (M trials each, M joint draws) on starts its selection never saw; exit 3 unless
    it passes (``simulate --envelope``).  The nominal trials are the verification's own seed,
    so that the report's simulation section repeats them rather than mixing in others.
    ``--verify-engine both``: those nominal trials run in Drake too, and the strategy is
    accepted only if Drake also reaches the required rate (``simulate --engine both
    --min-rate``)."""
    from planner.feasibility.sim.refinement import REQUIRED, VERIFY_SEED
    from planner.pipelines.simulate import simulate
    from planner.pipelines.types import SimulateRequest

    choice = EngineChoice(request.verify_engine)
    need = None
    if choice is EngineChoice.BOTH:
        need = request.verify_rate if kind in (Pipeline.PLANAR_EXACT, Pipeline.PLANAR_THESIS) else REQUIRED
    said = set(say.lines)

    def say_new(line: str) -> None:
        # the nominal trials repeat the verification's own (same seed, same records): their
        # lines were said already; only what is new (Drake's line, the envelope's) is said
        if line not in said:
            say(line)

    res = simulate(SimulateRequest(str(request.out), request.verify, VERIFY_SEED, request.workers,
                                   progress=request.progress, envelope=request.envelope,
                                   engine=choice, min_rate=need), echo=say_new)
    return res.exit_code


def _run(kind: Pipeline, spec, request: PlanRequest, say: Transcript, refinement) -> ExitCode:
    """The pipeline itself, with ``verify`` and the refinement record where they apply."""
    if kind == Pipeline.PLANAR_EXACT:
        from planner.pipelines.planar_exact import plan_planar_exact

        return plan_planar_exact(spec, request, say)
    if kind == Pipeline.PLANAR_THESIS:
        from planner.pipelines.planar_thesis import plan_planar_thesis

        return plan_planar_thesis(spec, request, say, refinement)
    if kind == Pipeline.SPATIAL_CORNER:
        from planner.pipelines.spatial_corner import plan_spatial_corner

        return plan_spatial_corner(spec, request, say)
    from planner.pipelines.spatial_graph import plan_spatial_graph

    code = plan_spatial_graph(spec, request, say)
    if code == ExitCode.OK and refinement is not None:
        from planner.feasibility.refine import record_spatial

        record_spatial(Path(request.out), refinement)
    return code


def _read(path: Path) -> dict:
    """report.yaml as this run wrote it, less its integrity mark."""
    import yaml

    from planner.integrity import KEY

    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    data = yaml.load(path.read_text(encoding="utf-8"), Loader=loader)
    data.pop(KEY, None)
    return data
