"""The 3-D configuration-graph plan (the pipeline :mod:`planner.pipelines.spatial_graph`
runs it and writes the report).

spec -> start state -> lazy configuration graph + k-best search
(:mod:`planner.spatial.graph.search`) -> states and error cones
(:mod:`planner.spatial.graph.states`) -> regions and wrench strategy
(:mod:`planner.spatial.exact.regions` for the default ``formulation: exact``, the damped
Coulomb model ``check`` tests with; :mod:`planner.spatial.thesis.strategy` for ``thesis`` and
``lp``, the thesis's δ model) -> a list of path plans.  The thesis δ regions are
computed in every formulation: they place the states (bisection where they change fast),
choose the corner normals phi, and give the thesis's verdict beside the exact one.

Spec options (all optional)::

    planner:
      k_paths: 3            # candidate paths
      weights: {step: 1, dof: 2, corner: 1, move: 1, break: 3}
      formulation: exact    # exact (default) | thesis | lp
      grid: 61              # (alpha, beta) grid points per axis (thesis regions)
      exact_grid: 21        # (alpha, beta) grid points per axis of the exact regions
      max_expansions: 400
      goal_depth: 0.02      # length: how far the goal state slides deeper
    start:
      configuration: "SE--/TEy0,BEy-/TExl,BEx-/TEx0"   # any realizable id
      parameters: {ap: 0.2666, b: 0.239, cp: 0.1478}    # lengths, or
      angles: {tx: -0.3, ty: 0.14, tz: -0.23}           # roll-pitch-yaw (rad)
    tool:
      offset: [0, 0, 4.5]   # tool-frame origin from the peg-frame origin (peg frame, length)
      axes: [-y, -x, -z]    # tool x, y, z axes as signed peg axes
      force: 1.0            # N (or the spec's force unit)
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from contacts.errors import InputError, MechanicsError
from contacts.spatial.kinematics import solve_pose
from contacts.spec import SpatialSpec
from planner.progress import Progress
from planner.spatial.exact.strategy import exact_strategy
from planner.spatial.graph import (
    GraphBuilder,
    canonical,
    map_pose,
    model,
    node_id,
    parse_id,
    project,
)
from planner.spatial.graph.heuristics import DEFAULT_WEIGHTS, validate_weights
from planner.spatial.graph.search import SearchResult, k_best_paths
from planner.spatial.graph.states import (
    max_eps,
    refine_states,
    state_key,
    states_for_path,
)
from planner.spatial.thesis.strategy import alpha_beta_grid, plan_strategy, state_region

# Written in the thesis's contact order (Fig. 3.10), so that the parameters are
# the thesis's: a, a' on BEy-/TExl, b, b' on SE--/TEy0, c, c' on BEx-/TEx0.
THESIS_START = "BEy-/TExl,SE--/TEy0,BEx-/TEx0"
# Appendix C Case 1 position (a', b, c') as fractions of w', L, w' (thesis inches:
# 0.2666/1.005, 0.2390/2.0, 0.1478/1.005), so that other specs get a comparable start.
START_FRACTIONS = {"ap": 0.2666 / 1.005, "b": 0.2390 / 2.0, "cp": 0.1478 / 1.005}


FORMULATIONS = ("exact", "thesis", "lp")


@dataclass
class Options:
    k_paths: int = 3
    weights: dict = None
    formulation: str = "exact"
    grid: int = 61
    exact_grid: int = 21
    max_expansions: int = 400
    goal_depth: float = 0.0
    tool: dict = None

    @staticmethod
    def from_spec(spec: SpatialSpec, overrides: dict | None = None) -> Options:
        raw = dict(spec.extra.get("planner") or {})
        allowed = ("k_paths", "weights", "formulation", "grid", "exact_grid", "max_expansions",
                   "goal_depth")
        for k in raw:
            if k not in allowed:
                raise InputError(f"planner.{k}", raw[k], f"unknown key (allowed: {', '.join(allowed)})")
        o = Options()
        o.k_paths = _int(raw, "k_paths", 3, 1, 10)
        o.grid = _int(raw, "grid", 61, 11, 301)
        o.exact_grid = _int(raw, "exact_grid", 21, 5, 101)
        o.max_expansions = _int(raw, "max_expansions", 400, 10, 100000)
        o.weights = validate_weights(raw.get("weights"))
        o.formulation = raw.get("formulation", "exact")
        if o.formulation not in FORMULATIONS:
            raise InputError("planner.formulation", o.formulation, "must be exact, thesis or lp")
        gd = raw.get("goal_depth", 0.02 * spec.l / spec.scale / 1.25)
        if isinstance(gd, bool) or not isinstance(gd, (int, float)) or not gd > 0:
            raise InputError("planner.goal_depth", gd, "must be a number > 0")
        o.goal_depth = float(gd) * spec.scale
        for k, v in (overrides or {}).items():
            if k == "weights":
                o.weights = validate_weights({**{kk: vv for kk, vv in o.weights.items()
                                                 if kk in DEFAULT_WEIGHTS}, **v}, "--weight")
            elif k == "formulation":
                if v not in FORMULATIONS:
                    raise InputError("--formulation", v, "must be exact, thesis or lp")
                o.formulation = v
            elif k == "k_paths":
                o.k_paths = v
        o.tool = _tool(spec)
        return o


def _int(raw, key, default, lo, hi):
    v = raw.get(key, default)
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise InputError(f"planner.{key}", v, f"must be an integer in [{lo}, {hi}]")
    return v


AXES = {"x": 0, "y": 1, "z": 2}


def _tool(spec: SpatialSpec) -> dict | None:
    raw = spec.extra.get("tool")
    if raw is None:
        return None
    for k in raw:
        if k not in ("offset", "axes", "force"):
            raise InputError(f"tool.{k}", raw[k], "unknown key (allowed: offset, axes, force)")
    off = raw.get("offset", [0, 0, 0])
    if not isinstance(off, list) or len(off) != 3 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in off):
        raise InputError("tool.offset", off, "must be a list of three lengths")
    axes = raw.get("axes", ["x", "y", "z"])
    R = np.zeros((3, 3))
    if not isinstance(axes, list) or len(axes) != 3:
        raise InputError("tool.axes", axes, "must be three signed peg axes, e.g. [-y, -x, -z]")
    for i, a in enumerate(axes):
        if not isinstance(a, str) or a.lstrip("+-") not in AXES:
            raise InputError("tool.axes", axes, "each axis must be x, y or z with optional sign")
        R[i, AXES[a.lstrip("+-")]] = -1.0 if a.startswith("-") else 1.0
    if abs(abs(np.linalg.det(R)) - 1) > 1e-9:
        raise InputError("tool.axes", axes, "must name each peg axis once")
    force = raw.get("force", 1.0)
    if isinstance(force, bool) or not isinstance(force, (int, float)) or not force > 0:
        raise InputError("tool.force", force, "must be a number > 0")
    return {"offset": [float(v) for v in off], "R": R, "axes": axes, "force": float(force)}


def start_state(spec: SpatialSpec):
    raw = spec.extra.get("start") or {}
    for k in raw:
        if k not in ("configuration", "parameters", "angles"):
            raise InputError(f"start.{k}", raw[k], "unknown key (allowed: configuration, "
                             "parameters, angles)")
    if not raw:
        # the thesis's Case 1 at the thesis's fractions: a peg it cannot hold is refused
        # naming the field to change, not with a message about a start: section
        from contacts.plausible import check_spatial

        check_spatial(spec)
    cid = raw.get("configuration", THESIS_START)
    from contacts import ids
    from contacts.spatial.kinematics import build_configuration, qualified_names

    # one parser for every id (contacts.ids; the legacy PEG:HOLE is normalised); the
    # parameters are named by the contacts' order as written (contact k: letter k)
    written = ids.parse_id(cid, "start.configuration", dim=3, keep_order=True)
    contacts = ids.canonical(written)
    try:
        cfg = build_configuration(written, spec)
    except (InputError, KeyError, ValueError, TypeError) as exc:
        raise InputError("start.configuration", raw.get("configuration"),
                         "is not a configuration of contacts PEG/HOLE joined by commas, e.g. "
                         f"{THESIS_START} ({type(exc).__name__}: {str(exc)[:60]})") from None
    ind: dict[str, float] = {}
    if "parameters" in raw and "angles" in raw:
        raise InputError("start", raw, "give parameters or angles, not both")
    if "parameters" in raw:
        # a report's name (SE--/TEy0:a, contacts.ids) names one parameter in any order
        mine = {q: n for n, q in qualified_names(cfg).items()}
        given = _mapping(raw["parameters"], "start.parameters")
        lengths = [u for u in cfg.unknowns if u not in ("tx", "ty", "tz")]
        for k, v in given.items():
            if mine.get(k, k) not in lengths:
                raise InputError(f"start.parameters.{k}", v, "is not a length parameter of this "
                                 f"configuration ({', '.join(lengths) or 'none'}; angles go in "
                                 "start.angles)")
        ind = {mine.get(k, k): float(v) * spec.scale for k, v in given.items()}
    elif "angles" in raw:
        ind = {k: float(v) for k, v in _mapping(raw["angles"], "start.angles").items()}
    elif canonical(written) == canonical(parse_id(THESIS_START)):
        ind = {"ap": START_FRACTIONS["ap"] * spec.wp, "b": START_FRACTIONS["b"] * spec.L,
               "cp": START_FRACTIONS["cp"] * spec.wp}
    else:
        raise InputError("start.parameters", None, f"a start configuration other than the "
                         f"default {THESIS_START} needs parameters or angles")
    try:
        pose = solve_pose(cfg, independent=ind)
    except MechanicsError as exc:
        raise InputError("start", ind, f"no valid start pose ({exc})") from None
    ccfg = model(contacts, spec)
    x = project(ccfg, map_pose(cfg, pose.x, ccfg))
    return canonical(contacts), x


def _mapping(v, field):
    if not isinstance(v, dict) or not all(isinstance(x, (int, float)) and
                                          not isinstance(x, bool) for x in v.values()):
        raise InputError(field, v, "must map names to numbers")
    return v


@dataclass
class PathPlan:
    rank: int
    path: object
    states: list
    cones: list
    regions: list
    single: object
    steps: list
    reasons: list
    max_eps: float = 0.0  # largest uncertainty with every bound event's cone non-empty
    exact: list | None = None  # formulation exact: the states' ExactState (linear maps)
    thesis: tuple | None = None  # formulation exact: the thesis's (single, steps, reasons)


def plan(spec: SpatialSpec, opts: Options, progress: Progress | None = None):
    bar = progress or Progress(False)
    start, x0 = start_state(spec)
    bar.phase(f"searching the configuration graph from {node_id(start)} (at most "
              f"{opts.max_expansions} expansions)")
    builder = GraphBuilder(spec)
    # Transitions with an empty velocity error cone for the spec's uncertainty are
    # rejected in the search (issue 4 item 4).  If that leaves no path, the search is run
    # again without the rejection (same lazily built graph) so that the report can still
    # show the candidates -- marked as not guaranteed under the uncertainty -- and the
    # largest uncertainty each survives (max_eps).
    res = k_best_paths(builder, start, x0, opts.k_paths, opts.weights,
                       max_expansions=opts.max_expansions, eps=spec.uncertainty)
    if not res.paths:
        strict = res
        res = k_best_paths(builder, start, x0, opts.k_paths, opts.weights,
                           max_expansions=opts.max_expansions)
        res = SearchResult(res.paths, res.expansions, res.exhausted, strict.rejected,
                           spec.uncertainty, True, strict.expansions)
    if not res.paths:
        raise MechanicsError(f"no path from {node_id(start)} to the goal found within "
                             f"{opts.max_expansions} expansions")
    A, B = alpha_beta_grid(opts.grid)
    L_disp = spec.to_display(spec.L)
    cap = 3 * spec.to_display(spec.L + max(spec.l, spec.w))
    plans = []
    cache: dict = {}
    xcache: dict = {}  # exact linear maps and margins, shared by the candidate paths

    def region(s):  # candidate paths share their first states: compute each region once
        key = state_key(s)
        if key not in cache:
            cache[key] = state_region(s, A, B, cap)
        reg = cache[key]
        s.phi = reg.phi
        return dataclasses.replace(reg, state=s)

    bar.update("states, regions and wrenches of the paths", 0, len(res.paths), "paths")
    for rank, p in enumerate(res.paths, 1):
        states, cones = states_for_path(p, spec, spec.uncertainty, opts.goal_depth)
        regions = [region(s) for s in states]
        states, regions = refine_states(states, regions, region)
        if opts.formulation == "exact":
            # the thesis's own strategy on the same states, for its verdict beside the exact one
            thesis = plan_strategy(regions, A, B, L_disp, "thesis")
            single, steps, reasons, ex = exact_strategy(states, spec, cap, opts.exact_grid,
                                                        cache=xcache)
        else:
            thesis, ex = None, None
            single, steps, reasons = plan_strategy(regions, A, B, L_disp, opts.formulation)
        plans.append(PathPlan(rank, p, states, cones, regions, single, steps, reasons,
                              max_eps(p, spec), ex, thesis))
        bar.update("states, regions and wrenches of the paths", rank, len(res.paths), "paths")
    return builder, res, plans, (start, x0)


__all__ = ["plan", "Options", "start_state", "THESIS_START"]
