"""The typed requests and results of the library's pipelines.

Every pipeline (:mod:`planner.pipelines`) takes one frozen request and returns one
frozen result; the command line (:mod:`planner.cli`) and the Python API
(:mod:`planner.api`) only build requests and show results.  Statuses, formulations and
start modes are enums, so a misspelt one is refused when the request is built, not deep
inside a pipeline.  Bad input raises :class:`contacts.errors.InputError` (one line:
field, value, rule), never ``SystemExit``.

Units: lengths and M/F in the spec's ``units``, angles in radians, rates as fractions.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from contacts.errors import InputError
from contacts.spec import PlanarSpec, SpatialSpec
from planner.feasibility.sim.engines import EngineChoice

Spec = PlanarSpec | SpatialSpec


class ExitCode(enum.IntEnum):
    """What a run's exit status says (the command line exits with it)."""

    OK = 0  # a working (or certified) strategy; a certified check; trials ran
    BAD_INPUT = 2  # InputError / MechanicsError: one line on stderr
    NO_STRATEGY = 3  # no working strategy, not certified, or below --min-rate


class Formulation(enum.StrEnum):
    """How wrenches are chosen: the exact damped Coulomb model, the thesis's δ model, or
    the δ model with the stricter LP (3-D graph pipeline only)."""

    EXACT = "exact"
    THESIS = "thesis"
    LP = "lp"


class StartMode(enum.StrEnum):
    """Where a 3-D plan starts: the planner's corner-first start search, or the thesis's
    Case 1 (the configuration-graph pipeline)."""

    CHOOSE = "choose"
    THESIS = "thesis"


class Pipeline(enum.StrEnum):
    """The four planning pipelines."""

    PLANAR_EXACT = "planar exact"
    PLANAR_THESIS = "planar thesis"
    SPATIAL_GRAPH = "3-D graph"
    SPATIAL_CORNER = "3-D corner-first"


def enum_value(kind: type[enum.Enum], value: object, field_name: str) -> Any:
    """``value`` as a member of ``kind`` (given as the member or its value), else an
    InputError naming ``field_name`` and the allowed values."""
    if value is None or isinstance(value, kind):
        return value
    try:
        return kind(value)
    except ValueError:
        allowed = ", ".join(str(m.value) for m in kind)
        raise InputError(field_name, value, f"must be one of {allowed}") from None


def whole(value: object, field_name: str, lo: int, hi: int) -> int:
    """``value`` as an int in [lo, hi] (bools and floats refused)."""
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise InputError(field_name, value, f"must be an integer in {lo}..{hi}")
    return int(value)


def fraction(value: object, field_name: str, rule: str = "must be a fraction in [0, 1]") -> float:
    """``value`` as a finite number in [0, 1]."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not (
            math.isfinite(value) and 0.0 <= value <= 1.0):
        raise InputError(field_name, value, rule)
    return float(value)


def strategy_exists(report: dict) -> bool:
    """Whether a report holds a working strategy, in either dimension's words (planar and
    corner-first reports say ``strategy.exists``, the 3-D graph pipeline ``complete``)."""
    st = report.get("strategy") or {}
    return bool(st.get("exists", st.get("complete", False)))


@dataclass(frozen=True)
class PlanRequest:
    """One ``plan``.  ``out`` is replaced whole; ``weights`` override the 3-D heuristic
    weights by name; ``verify`` simulates the strategy that many times (refining it in
    3-D): ``None`` is the pipeline's default (the 3-D corner-first pipeline, whose steps 2-3
    only simulation certifies, verifies 20 times when MuJoCo is installed; the others do
    not), 0 skips it; ``refine_from`` is a simulated report whose failures become constraints."""

    spec: Spec | None
    out: str | Path  # as given: messages quote it verbatim
    figures: bool = True
    progress: bool = True
    weights: tuple[tuple[str, float], ...] = ()
    formulation: Formulation | None = None
    start: StartMode | None = None
    verify: int | None = None
    verify_rate: float = 0.8
    workers: int = 1
    refine_from: str | Path | None = None
    avoid: tuple = ()  # planar fallback: main-step alphas already measured not to work
    envelope: int | None = None  # with verify: trials per corner of the robot envelope
    # with verify: "both" also runs the verified strategy in Drake on the same starts and
    # accepts it only if both engines reach the required rate
    verify_engine: EngineChoice | str = "mujoco"
    # 3-D graph pipeline: report the graph's own strategy only, with no hand-off of its start
    # to the pose-feedback policy when the exact model certifies none
    graph_only: bool = False


@dataclass(frozen=True)
class CheckRequest:
    """One ``check`` of the report in ``report`` (a folder or its report.yaml)."""

    report: str | Path  # as given: messages quote it verbatim
    samples: int | None = None  # states per segment (None: 400 planar, 100 3-D)
    progress: bool = True
    verbose: bool = True  # the summary lists every segment


@dataclass(frozen=True)
class SimulateRequest:
    """One ``simulate``: ``trials`` perturbed starts from ``seed`` on ``workers`` processes,
    or on Dask (``scheduler``: an address or ``"local"``, ``batch`` trials a task)."""

    report: str | Path  # as given: messages quote it verbatim
    trials: int = 20
    seed: int = 0
    workers: int = 1
    progress: bool = True
    scheduler: str | None = None
    batch: int | None = None
    min_rate: float | None = None
    envelope: int | None = None  # trials per corner of the robot envelope (None: not run)
    joint: int | None = None  # joint random robot draws (None: as many as ``envelope``)
    engine: EngineChoice | str = "mujoco"  # mujoco, drake, or both on the same starts


@dataclass(frozen=True)
class RunResult:
    """What a pipeline did: its exit code, the folder it wrote, the report (the content of
    report.yaml) and the human summary, one line each, that the command line prints."""

    exit_code: ExitCode
    folder: Path
    report: dict = field(repr=False)
    lines: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return self.exit_code == ExitCode.OK

    @property
    def has_strategy(self) -> bool:
        return strategy_exists(self.report)

    def to_dict(self) -> dict:
        """The content of report.yaml."""
        return self.report


class Transcript:
    """The human summary of a run, line by line: kept for the result and, when a sink is
    given (the command line's ``print``), shown as it is written."""

    def __init__(self, sink: Callable[[str], None] | None = None) -> None:
        self.lines: list[str] = []
        self._sink = sink

    def __call__(self, line: str) -> None:
        self.lines.append(line)
        if self._sink is not None:
            self._sink(line)
