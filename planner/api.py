"""The Python API: the same jobs as the command line, as calls that return typed
results.

>>> from planner.api import load_spec, plan, check, simulate
>>> spec = load_spec("planar-thesis")          # a path, or a shipped spec by name
>>> p = plan(spec)                             # Plan: the report, its verdict, its files
>>> c = check(p)                               # Certification
>>> s = simulate(p, trials=10, seed=0)         # Simulation (needs the 'sim' extra)

Every result has ``.to_dict()``: the content of the file the command line writes
for it (``report.yaml``, ``certification.yaml``, the ``simulation`` section).
Each call runs exactly the code path of the corresponding command, into the
plan's folder (a private temporary one unless ``out`` is given), so a result
obtained here and one obtained with ``chamferless`` are the same.  Bad input
raises :class:`contacts.errors.InputError` (or its subclass ``SpecError``) with
the same one-line message the command line prints.  Units are the spec's:
lengths in its ``units``, angles in radians, M/F in its length unit.
"""

from __future__ import annotations

import contextlib
import copy
import io
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from contacts import ids
from contacts.catalogue import ConfigurationSet
from contacts.configurations import enumerate_configurations as _enumerate
from contacts.errors import InputError
from contacts.shipped import resolve
from contacts.spec import PlanarSpec, SpatialSpec
from contacts.spec import load_spec as _load_spec
from contacts.thesis_labels import thesis_label

Spec = PlanarSpec | SpatialSpec
WORKING, NO_STRATEGY = 0, 3


def load_spec(path_or_name: str | Path) -> Spec:
    """A spec from a YAML file, or a shipped spec by name (``chamferless configs``)."""
    return _load_spec(resolve(path_or_name))


def _run(argv: list[str]) -> int:
    """One command in-process, its output swallowed; InputError raised, never printed."""
    from planner.cli.entry import build_parser

    args = build_parser().parse_args(argv)
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        return int(args.func(args) or 0)


def _load(path: Path) -> dict:
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    return yaml.load(path.read_text(encoding="utf-8"), Loader=loader)


@dataclass
class Plan:
    """The result of :func:`plan`: the report and where its files are."""

    spec: Spec
    folder: Path  # report.yaml, report.md and figures
    exit_code: int  # as ``chamferless plan``: 0 a working strategy, 3 none
    _report: dict = field(repr=False)
    _tmp: tempfile.TemporaryDirectory | None = field(default=None, repr=False)

    @property
    def kind(self) -> str:
        return self.spec.kind

    @property
    def has_strategy(self) -> bool:
        st = self._report.get("strategy") or {}
        return bool(st.get("exists", st.get("complete", False)))

    @property
    def steps(self) -> list[dict]:
        """The strategy's steps: each a ``wrench`` and its ``switch_condition``."""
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

    verdict: str  # "certified" | "not certified"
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

    def success_rate(self, strategy: str = "planner strategy") -> float:
        try:
            return float(self.summary[strategy]["success_rate"])
        except KeyError:
            raise InputError("strategy", strategy, f"must be one of {', '.join(self.summary)}") from None

    def to_dict(self) -> dict:
        """The ``simulation`` section the command adds to ``report.yaml`` (a copy)."""
        return copy.deepcopy(self._data)


def plan(spec: Spec | str | Path, out: str | Path | None = None, *, figures: bool = False,
         formulation: str | None = None) -> Plan:
    """Plan a strategy (``chamferless plan``).  ``spec``: a loaded spec, a path or a
    shipped name.  ``out``: keep the report there (default: a temporary folder that
    lives as long as the returned :class:`Plan`)."""
    if not isinstance(spec, PlanarSpec | SpatialSpec):
        spec = load_spec(spec)
    tmp = tempfile.TemporaryDirectory(prefix="chamferless-api-")
    spec_file = Path(tmp.name) / f"{spec.name or 'spec'}.yaml"
    spec_file.write_text(yaml.safe_dump(spec.echo(), sort_keys=False), encoding="utf-8")
    folder = Path(out) if out is not None else Path(tmp.name) / "plan"
    argv = ["plan", str(spec_file), "--out", str(folder), "--quiet"]
    argv += [] if figures else ["--no-figures"]
    argv += ["--formulation", formulation] if formulation else []
    rc = _run(argv)
    return Plan(spec, folder, rc, _load(folder / "report.yaml"), tmp)


def check(p: Plan, samples: int | None = None) -> Certification:
    """Certify the plan's strategy densely along its path (``chamferless check``)."""
    if not p.has_strategy:
        raise InputError("plan", p.spec.name, "has no strategy to check (the planner found none)")
    _run(["check", str(p.folder)] + ([] if samples is None else ["--samples", str(samples)]))
    data = _load(p.folder / "certification.yaml")
    p.refresh()
    return Certification(data["verdict"], data["segments"], data)


def simulate(p: Plan, trials: int = 20, seed: int = 0, workers: int = 1) -> Simulation:
    """MuJoCo trials of the strategy and both baselines (``chamferless simulate``)."""
    _run(["simulate", str(p.folder), "--trials", str(trials), "--seed", str(seed),
          "--workers", str(workers), "--quiet"])
    section = p.refresh().to_dict()["simulation"]
    return Simulation(section["summary"], section)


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

    if not isinstance(spec, (PlanarSpec, SpatialSpec)):
        spec = load_spec(spec)
    if not isinstance(spec, SpatialSpec):
        raise InputError("spec", spec.name, "must be a spatial spec (kind: spatial)")
    return realizable_counts(enumerate_configurations(3, catalogue, **options), spec,
                             workers=workers)


def parse_id(text: str):
    """A configuration id in any accepted form (:func:`contacts.ids.parse_id`): the
    canonical contact tuple (3-D) or label (planar)."""
    return ids.parse_id(text)


__all__ = ["load_spec", "plan", "check", "simulate", "enumerate_configurations", "realizable",
           "parse_id", "thesis_label", "Plan", "Certification", "Simulation", "InputError"]
