"""Heuristic scores of a 3-D transition (thesis §3.2.1, §3.3.2).

Each score is a separate function of one :class:`planner.spatial.graph.Transition`
and returns a non-negative *cost* (lower is better), so that path costs add up
and a best-first search stays exact.  The weights multiply them; defaults are
in :data:`DEFAULT_WEIGHTS` and a spec's ``planner: {weights: {...}}`` section or
the CLI option ``--weight NAME=VALUE`` overrides them.

* :func:`step_cost` -- every transition is one more event to plan and to
  survive (a flat 1): prefers short paths.
* :func:`dof_cost` -- §3.2.1.3 and §3.2.3: the number of uncertainties left
  after the transition, ``2 DOF - 1`` (3.33), divided by its largest value 11.
  A transition that removes a degree of freedom removes two uncertainties;
  summed along a path this rewards reaching low-DOF configurations early
  (unlike the DOF change itself, which telescopes to the same sum for every
  path between two configurations).
* :func:`corner_cost` -- §3.2.1.4: an edge-corner contact constrains two
  degrees of freedom and its corner friction cone is larger than an
  edge-edge cone, so it tolerates a wider range of wrenches without breaking
  contact: ``1 / (1 + number of corner contacts after the transition)``.
* :func:`move_cost` -- §3.3.2: small moves, measured by the kinematics as the
  distance in contact parameters between the entry state and the event state
  (:func:`planner.spatial.graph.move_distance`), in units of the peg width ``w``.
* :func:`break_cost` -- breaking a contact (``contact broken``) or releasing
  it when a bottom edge clears the rim (``rim cleared``) raises the degrees of
  freedom and the uncertainty (§3.2.5): 1 for those moves, else 0.
* :func:`margin_cost` -- certified margin: ``1 / (1 + max(m, 0) / MARGIN_UNIT)``, ``m``
  the exact-model margin of the transition's target state under the wrench of the
  strategy step active there (damped Coulomb complementarity mode,
  :func:`planner.spatial.corner.path.state_margin`: the smallest of the contacts'
  normal forces, a corner edge's friction slack or upward slide speed and the
  upright-turning rate times the damping length, per unit force).  It falls from 1
  (not certified: ``m <= 0``, a contact breaks or the peg tips over) toward 0 as the
  margin grows; a free peg (no contact to keep) costs 0.  Only a search that knows
  the step's wrench computes ``m`` (the corner search,
  :mod:`planner.spatial.corner.path`, stores it in ``Transition.extra["margin"]``);
  the thesis's search chooses its wrenches after the path, so there the term is 0
  and its ranking is unchanged.
"""

from __future__ import annotations

from contacts import elements as E
from contacts.errors import InputError
from contacts.spec import SpatialSpec
from planner.spatial.graph import Transition, catalog, model

DEFAULT_WEIGHTS = {"step": 1.0, "dof": 2.0, "corner": 1.0, "move": 1.0, "break": 3.0,
                   "margin": 1.0}
# margin (per unit force) at which margin_cost is halved
MARGIN_UNIT = 0.25
BREAKING_KINDS = ("contact broken", "rim cleared")


def step_cost(t: Transition, spec: SpatialSpec) -> float:
    return 1.0


def dof_cost(t: Transition, spec: SpatialSpec) -> float:
    if not t.target:  # the free peg (the corner search's last configuration)
        return 1.0
    info = catalog().get(frozenset(t.target))  # the enumerator's DOF (= the model's)
    dof = info.dof if info is not None else model(t.target, spec).dof
    return (2 * dof - 1) / 11.0


def corner_cost(t: Transition, spec: SpatialSpec) -> float:
    corners = sum(1 for _, h in t.target if E.element(h).kind == "C")
    return 1.0 / (1.0 + corners)


def move_cost(t: Transition, spec: SpatialSpec) -> float:
    return t.move / spec.w


def break_cost(t: Transition, spec: SpatialSpec) -> float:
    return 1.0 if t.kind in BREAKING_KINDS else 0.0


def margin_cost(t: Transition, spec: SpatialSpec) -> float:
    m = t.extra.get("margin")
    if m is None:  # no wrench known when the transition was found (the thesis search)
        return 0.0
    return 1.0 / (1.0 + max(float(m), 0.0) / MARGIN_UNIT)


SCORES = {"step": step_cost, "dof": dof_cost, "corner": corner_cost, "move": move_cost,
          "break": break_cost, "margin": margin_cost}


def validate_weights(raw, field: str = "planner.weights") -> dict[str, float]:
    """Defaults updated by ``raw`` (a mapping); every weight a finite number >= 0."""
    out = dict(DEFAULT_WEIGHTS)
    if raw is None:
        return out
    if not isinstance(raw, dict):
        raise InputError(field, raw, "must be a mapping of weight names to numbers")
    for k, v in raw.items():
        if k not in out:
            raise InputError(f"{field}.{k}", v, f"unknown weight (allowed: {', '.join(out)})")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v == v or v < 0 \
                or v == float("inf"):
            raise InputError(f"{field}.{k}", v, "must be a finite number >= 0")
        out[k] = float(v)
    return out


def score(t: Transition, spec: SpatialSpec, weights: dict[str, float]) -> dict[str, float]:
    """Each weighted term and their ``total`` for one transition."""
    terms = {k: weights[k] * f(t, spec) for k, f in SCORES.items()}
    terms["total"] = sum(terms.values())
    return terms


__all__ = ["DEFAULT_WEIGHTS", "SCORES", "score", "validate_weights", "step_cost", "dof_cost",
           "corner_cost", "move_cost", "break_cost", "margin_cost", "MARGIN_UNIT"]
