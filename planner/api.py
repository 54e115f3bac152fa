"""The Python API: the command line's jobs as typed calls on the library's pipelines
(:mod:`planner.pipelines`), with results you can read.

>>> from planner.api import load_spec, plan, check, simulate
>>> spec = load_spec("planar-thesis")          # a path, or a shipped spec by name
>>> p = plan(spec)                             # Plan: the report, its verdict, its files
>>> c = check(p)                               # Certification
>>> s = simulate(p, trials=10, seed=0)         # Simulation (needs the 'sim' extra)

Every result has ``.to_dict()``: the content of the file the command line writes
for it (``report.yaml``, ``certification.yaml``, the ``simulation`` section).
The calls run the same library pipelines as the command line, so a result obtained
here and one obtained with ``chamferless`` are the same.  Every argument is checked
before any work: bad input raises :class:`contacts.errors.InputError` (or its
subclass ``SpecError``) with a one-line message that names the argument, the value
and the rule; nothing here ever raises ``SystemExit``.  Units are the spec's:
lengths in its ``units``, angles in radians, M/F in its length unit.
"""

from __future__ import annotations

import copy
import math
import shutil
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from contacts import ids
from contacts.catalogue import ConfigurationSet
from contacts.configurations import enumerate_configurations as _enumerate
from contacts.errors import InputError, MechanicsError, SpecError
from contacts.shipped import resolve
from contacts.spec import PlanarSpec, SpatialSpec
from contacts.spec import load_spec as _load_spec
from contacts.thesis_labels import thesis_label
from planner.pipelines.types import (
    CheckRequest,
    EngineChoice,
    ExitCode,
    Formulation,
    PlanRequest,
    SimulateRequest,
    StartMode,
    enum_value,
    fraction,
    strategy_exists,
    whole,
)

Spec = PlanarSpec | SpatialSpec
WORKING, NO_STRATEGY = int(ExitCode.OK), int(ExitCode.NO_STRATEGY)
MAX_WORKERS = 4096


def load_spec(path_or_name: str | Path) -> Spec:
    """A spec from a YAML file, or a shipped spec by name (``chamferless configs``).

    Raises:
        SpecError: the file cannot be read, or the spec is malformed or impossible.
    """
    if not isinstance(path_or_name, str | Path):
        raise SpecError("spec", path_or_name, "must be a path or a shipped spec's name")
    try:
        return _load_spec(resolve(path_or_name))
    except OSError as exc:
        raise SpecError("spec", str(path_or_name), f"cannot be read ({exc.strerror or exc})") from None


def _load(path: Path) -> dict:
    import yaml

    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    return yaml.load(path.read_text(encoding="utf-8"), Loader=loader)


@dataclass
class Plan:
    """The result of :func:`plan`: the report and where its files are."""

    spec: Spec
    folder: Path  # report.yaml, report.md and figures
    # as ``chamferless plan``: 0 a working strategy, 3 none (or, planar, one certified at the
    # nominal robot but not over the spec's declared robot envelope)
    exit_code: int
    _report: dict = field(repr=False)
    _tmp: tempfile.TemporaryDirectory | None = field(default=None, repr=False)
    lines: tuple[str, ...] = ()  # the summary ``chamferless plan`` prints

    @property
    def kind(self) -> str:
        return self.spec.kind

    @property
    def has_strategy(self) -> bool:
        return strategy_exists(self._report)

    @property
    def steps(self) -> list[dict]:
        """The strategy's steps: each a ``wrench`` and its ``switch_condition`` (a 3-D
        pose-feedback step: a ``rule``, the wrench computed from the sensed pose)."""
        return copy.deepcopy((self._report.get("strategy") or {}).get("steps") or [])

    def to_dict(self) -> dict:
        """The content of ``report.yaml`` (a copy)."""
        return copy.deepcopy(self._report)

    def refresh(self) -> Plan:
        """Re-read the report after ``check`` or ``simulate`` added their sections."""
        self._report = _load(self.folder / "report.yaml")
        return self

    def save(self, out: str | Path) -> Path:
        """Copy the plan's folder to ``out`` (replaced whole) and use it from now on."""
        from planner.output import staged_output

        out = Path(out)
        with staged_output(out) as stage:
            for f in self.folder.iterdir():
                if f.is_file():
                    shutil.copy2(f, stage / f.name)
        self.folder = out
        return out


@dataclass(frozen=True)
class Certification:
    """The result of :func:`check`: the dense quasi-static verdict per segment."""

    verdict: str  # "certified" | "not certified" | "partly certified" (pose feedback)
    segments: list[dict]
    _data: dict = field(repr=False)

    @property
    def certified(self) -> bool:
        return self.verdict == "certified"

    def to_dict(self) -> dict:
        """The content of ``certification.yaml`` (a copy)."""
        return copy.deepcopy(self._data)


@dataclass(frozen=True)
class Simulation:
    """The result of :func:`simulate`: outcome counts per strategy."""

    summary: dict  # strategy name -> counts, success_rate, ...
    _data: dict = field(repr=False)
    _envelope: dict | None = field(default=None, repr=False)

    def envelope(self) -> dict | None:
        """The robot-envelope table (``simulate --envelope``): rows with n, rate and the
        95 % lower bound, and the verdict; None when it was not run (a copy)."""
        return copy.deepcopy(self._envelope)

    def second_engine(self) -> dict | None:
        """With ``engine="both"``: Drake's counts of the planner's strategy on the same
        starts, MuJoCo's beside them and the trials they disagree on; else None (a copy)."""
        return copy.deepcopy(self._data.get("second_engine"))

    def success_rate(self, strategy: str = "planner strategy") -> float:
        try:
            return float(self.summary[strategy]["success_rate"])
        except (KeyError, TypeError):
            raise InputError("strategy", strategy, f"must be one of {', '.join(self.summary)}") from None

    def to_dict(self) -> dict:
        """The ``simulation`` section the command adds to ``report.yaml`` (a copy)."""
        return copy.deepcopy(self._data)


def _spec(spec: object) -> Spec:
    return spec if isinstance(spec, PlanarSpec | SpatialSpec) else load_spec(spec)  # type: ignore


def _weights(weights: object) -> tuple[tuple[str, float], ...]:
    if weights is None:
        return ()
    if not isinstance(weights, Mapping):
        raise InputError("weights", weights, "must be a mapping of weight names to numbers")
    for k, v in weights.items():
        if not isinstance(k, str):
            raise InputError("weights", k, "names must be strings")
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise InputError(f"weights.{k}", v, "must be a finite number")
    return tuple((k, float(v)) for k, v in weights.items())


def _optional_int(value: object, name: str, lo: int, hi: int) -> int | None:
    return None if value is None else whole(value, name, lo, hi)


def plan(spec: Spec | str | Path, out: str | Path | None = None, *, figures: bool = False,
         formulation: Formulation | str | None = None, start: StartMode | str | None = None,
         verify: int | None = None, verify_rate: float = 0.8,
         weights: Mapping[str, float] | None = None, workers: int = 1,
         refine_from: str | Path | None = None, envelope: int | None = None,
         verify_engine: str = "mujoco", graph_only: bool = False,
         progress: bool = False) -> Plan:
    """Plan a strategy (``chamferless plan``).

    Args:
        spec: a loaded spec, a path or a shipped spec's name.
        out: keep the report there (replaced whole); default a temporary folder that lives
            as long as the returned :class:`Plan`.
        figures: draw the PNG figures.
        formulation: ``"exact"`` (default), ``"thesis"`` or ``"lp"`` (3-D graph pipeline).
        start: 3-D only: ``"choose"`` (the corner-first start search, default) or
            ``"thesis"`` (the thesis's Case 1, the configuration-graph pipeline).
        verify: simulate the strategy this many times (3-D: refine it when it falls short);
            0 skips it; None (default) verifies a 3-D plan of the planner's own start 20
            times when MuJoCo is installed, and nothing else.
        verify_rate: planar, with ``verify``: the success rate the strategy must reach.
        weights: 3-D only: heuristic weights by name (step, dof, corner, move, break, margin).
        workers: worker processes for ``verify``.
        refine_from: a simulated report whose failed trials become constraints.
        envelope: with ``verify``: also this many trials on every corner of the spec's robot
            envelope (``plan --envelope``); exit code 3 unless it passes.
        verify_engine: with ``verify``: ``"both"`` also runs the verified strategy in Drake
            on the same starts and accepts it only if both engines reach the required rate
            (``plan --verify-engine both``; needs the 'drake' extra).
        graph_only: 3-D graph pipeline: where the exact model certifies no strategy along
            the graph, report that (exit code 3) rather than hand the start to the
            pose-feedback policy (``plan --graph-only``).
        progress: show progress on stderr.

    Returns:
        The :class:`Plan`; ``exit_code`` 0 for a working strategy, 3 for none or (planar) for
        one certified at the nominal robot only, not over the declared robot envelope.

    Raises:
        InputError: a bad argument or spec, or an option the spec's pipeline does not take.
        MechanicsError: the start has no valid pose or no path exists.
    """
    from planner.pipelines.plan import plan as run_plan

    request = _plan_request(spec, out, figures, formulation, start, verify, verify_rate,
                            weights, workers, refine_from, progress, envelope, verify_engine,
                            graph_only)
    tmp = None
    if request.out == "":
        tmp = tempfile.TemporaryDirectory(prefix="chamferless-api-")
        request = _with_out(request, Path(tmp.name) / "plan")
    result = run_plan(request)
    return Plan(request.spec or _load_spec_of(result.report), result.folder, int(result.exit_code),
                result.report, tmp, result.lines)


def _plan_request(spec, out, figures, formulation, start, verify, verify_rate, weights, workers,
                  refine_from, progress, envelope=None, verify_engine="mujoco",
                  graph_only=False) -> PlanRequest:
    """The arguments of :func:`plan`, checked, as a request ("" for a temporary out)."""
    if out is not None and (not isinstance(out, str | Path) or out == ""):
        raise InputError("out", out, "must be a folder path")
    if refine_from is not None and not isinstance(refine_from, str | Path):
        raise InputError("refine_from", refine_from, "must be a report folder")
    loaded = None if spec is None and refine_from is not None else _spec(spec)
    return PlanRequest(
        loaded, "" if out is None else out, figures=bool(figures), progress=bool(progress),
        weights=_weights(weights), formulation=enum_value(Formulation, formulation, "formulation"),
        start=enum_value(StartMode, start, "start"),
        verify=_optional_int(verify, "verify", 0, 10000),
        verify_rate=fraction(verify_rate, "verify_rate"),
        workers=whole(workers, "workers", 1, MAX_WORKERS), refine_from=refine_from,
        envelope=_optional_int(envelope, "envelope", 1, 10000),
        verify_engine=enum_value(EngineChoice, verify_engine, "verify_engine"),
        graph_only=_flag(graph_only, "graph_only"))


def _with_out(request: PlanRequest, out: Path) -> PlanRequest:
    import dataclasses

    return dataclasses.replace(request, out=out)


def _load_spec_of(report: dict) -> Spec:
    from contacts.spec import spec_from_dict

    return spec_from_dict(report["spec"], (report["spec"] or {}).get("name", ""))


def _report_folder(p: object, what: str) -> tuple[Path, Plan | None]:
    """The folder of a :class:`Plan` or of a report path."""
    if isinstance(p, Plan):
        return p.folder, p
    if isinstance(p, str | Path) and str(p):
        from planner.feasibility.sim.report_io import report_file

        return report_file(str(p)).parent, None
    raise InputError(what, p, "must be a Plan from planner.api.plan or a report folder")


def check(p: Plan | str | Path, samples: int | None = None) -> Certification:
    """Certify the plan's strategy densely along its path (``chamferless check``).

    Args:
        p: a :class:`Plan`, or a report folder (or its report.yaml).
        samples: states per path segment (default 400 planar, 100 3-D), 10..100000.

    Returns:
        The :class:`Certification`; the plan's report has its ``certification`` section.

    Raises:
        InputError: not a plan or report, a plan without a strategy, a bad ``samples``
            or a damaged report.  A pose-feedback (3-D corner-first) strategy is checked too:
            its pivot by the mechanics, its other steps named simulation only
            (``verdict`` "partly certified" or "not certified").
    """
    from planner.pipelines.check import check as run_check

    folder, plan_ = _report_folder(p, "plan")
    samples = _optional_int(samples, "samples", 10, 100000)
    if plan_ is not None and not plan_.has_strategy:
        raise InputError("plan", plan_.spec.name, "has no strategy to check (the planner found none)")
    run_check(CheckRequest(str(folder), samples, progress=False, verbose=False))
    data = _load(folder / "certification.yaml")
    if plan_ is not None:
        plan_.refresh()
    return Certification(data["verdict"], data["segments"], data)


def simulate(p: Plan | str | Path, trials: int = 20, seed: int = 0, workers: int = 1, *,
             scheduler: str | None = None, batch: int | None = None,
             envelope: int | None = None, joint: int | None = None, engine: str = "mujoco",
             progress: bool = False) -> Simulation:
    """Simulated trials of the strategy and both baselines (``chamferless simulate``).

    Args:
        p: a :class:`Plan`, or a report folder (or its report.yaml).
        trials: perturbed starts, 1..100000.
        seed: the random seed (trial i uses [seed, i]), >= 0.
        workers: worker processes (or the local Dask cluster's size).
        scheduler: run on Dask: ``"local"`` or ``tcp://HOST:PORT``.
        batch: with ``scheduler``: trials per Dask task.
        envelope: also run this many trials on every single-factor corner of the spec's
            robot envelope (``simulate --envelope``).
        joint: with ``envelope``: joint random robot draws (default ``envelope``).
        engine: ``"mujoco"`` (default), ``"drake"``, or ``"both"``: the planner's strategy
            in Drake too, on the same starts (:meth:`Simulation.second_engine`).
        progress: show progress on stderr.

    Returns:
        The :class:`Simulation`; the report has its ``simulation`` section (and its
        ``envelope`` section: :meth:`Simulation.envelope`).

    Raises:
        InputError: a bad argument, a damaged report, or the engine's extra ('sim',
        'drake') not installed.
    """
    from planner.pipelines.simulate import simulate as run_simulate

    folder, plan_ = _report_folder(p, "plan")
    whole(trials, "trials", 1, 100000)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError("seed", seed, "must be an integer >= 0")
    whole(workers, "workers", 1, MAX_WORKERS)
    if scheduler is not None and not isinstance(scheduler, str):
        raise InputError("scheduler", scheduler, "must be 'local' or tcp://HOST:PORT")
    _optional_int(batch, "batch", 1, 100000)
    _optional_int(envelope, "envelope", 1, 10000)
    _optional_int(joint, "joint", 0, 100000)
    result = run_simulate(SimulateRequest(str(folder), trials, seed, workers, progress=bool(progress),
                                          scheduler=scheduler, batch=batch, envelope=envelope,
                                          joint=joint,
                                          engine=enum_value(EngineChoice, engine, "engine")))
    if plan_ is not None:
        plan_.refresh()
    section = result.report["simulation"]
    return Simulation(section["summary"], section, result.report.get("envelope") if envelope else None)


def enumerate_configurations(dim: int = 3, catalogue: str = "thesis", **options
                             ) -> ConfigurationSet:
    """The contact configurations (``chamferless enumerate``): ``catalogue="thesis"``
    is the thesis's view (§3.2.2.2; the options of
    :func:`contacts.configurations.enumerate_configurations` apply), ``"planner"``
    the set the 3-D planner searches (edge-corner contacts too, at most five
    constraints)."""
    from planner.spatial.graph.nodes import CATALOGUES

    if catalogue not in CATALOGUES:
        raise InputError("catalogue", catalogue, f"must be one of {', '.join(CATALOGUES)}")
    fixed = CATALOGUES[catalogue]
    for k in fixed:
        if k in options:
            raise InputError(k, options[k], f"is fixed by catalogue {catalogue}")
    if fixed and dim != 3:
        raise InputError("catalogue", catalogue, "is a 3-D catalogue (dim=3)")
    return _enumerate(dim=dim, **fixed, **options)


def realizable(spec: Spec | str | Path, catalogue: str = "thesis", workers: int = 1,
               **options) -> dict:
    """Per type, the configurations of the catalogue with a witness pose for the spec's
    dimensions (``chamferless enumerate --realizable``): ``{"types": {type:
    {"configurations": n, "realizable": m}}, "configurations", "realizable", ...,
    "realizable_ids"}``.  A lower bound: a set counts when a pose is found."""
    from planner.spatial.graph.witness import realizable_counts

    whole(workers, "workers", 1, MAX_WORKERS)
    spec = _spec(spec)
    if not isinstance(spec, SpatialSpec):
        raise InputError("spec", spec.name, "must be a spatial spec (kind: spatial)")
    return realizable_counts(enumerate_configurations(3, catalogue, **options), spec,
                             workers=workers)


def parse_id(text: str):
    """A configuration id in any accepted form (:func:`contacts.ids.parse_id`): the
    canonical contact tuple (3-D) or label (planar)."""
    return ids.parse_id(text)


__all__ = ["load_spec", "plan", "check", "simulate", "enumerate_configurations", "realizable",
           "parse_id", "thesis_label", "Plan", "Certification", "Simulation", "InputError", "SpecError",
           "MechanicsError", "Formulation", "StartMode"]


def _flag(value, field: str) -> bool:
    """A yes/no argument: a bool, nothing else (a string "false" would read as true)."""
    if not isinstance(value, bool):
        raise InputError(field, value, "must be true or false")
    return value
