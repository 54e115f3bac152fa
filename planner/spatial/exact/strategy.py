"""The exact formulation's strategy along a 3-D path: steps, and why not.

The states' regions and wrenches are :mod:`planner.spatial.exact.regions` (frames, units and
signs as stated there).  Here: the poses between consecutive planner states that
``chamferless check`` follows (:func:`samples_between`, rows of every step's LP and
confirmed by the full tests too), the greedy segmentation of
:func:`planner.spatial.thesis.strategy.segment_greedy` over configurations
(:func:`exact_strategy`), and plain reasons when no wrench exists (:func:`diagnose`,
:func:`why_not`: which state, which constraint or test).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from contacts.spatial.damped import damping_metric
from contacts.spatial.follow import PathFollower
from contacts.spatial.statics import wrench_from
from contacts.spec import SpatialSpec
from planner.spatial.exact.regions import (
    CANDIDATES,
    EXACT_GRID,
    FAMILIES,
    SAMPLES,
    ExactState,
    alone,
    best_exact,
    confirm,
    exact_grid,
    exact_state,
    margins,
    passes,
)


def why_not(st: ExactState, A, B, cap: float) -> str:
    """Which constraint family first makes the state's region empty (cumulatively, in the
    order normal forces, progress, slip direction), with its best margin on the grid."""
    s = st.state
    head = f"state ({s.config_id}, {s.role})"
    if st.K is None:
        return f"{head}: the exact model does not apply ({st.note})"
    for n in range(1, len(FAMILIES) + 1):
        keep = [q for q, (fam, _) in enumerate(st.labels) if fam in FAMILIES[:n]]
        sub = ExactState(s, st.K, st.c, [st.labels[q] for q in keep], st.G[keep], st.H[keep],
                         st.a[keep])
        T = margins([sub], A, B, cap)[0]
        if not (T > 0).any():
            best = float(T.max())
            if FAMILIES[n - 1] == "normal force":
                # the contact whose force alone cannot be kept
                worst = []
                for q in keep:
                    one = ExactState(s, st.K, st.c, [st.labels[q]], st.G[[q]], st.H[[q]],
                                     st.a[[q]])
                    if not (margins([one], A, B, cap)[0] > 0).any():
                        worst.append(st.labels[q][1])
                what = "; ".join(worst) or "the normal forces together"
                return (f"{head}: no wrench keeps every contact ({what}; best margin "
                        f"{best:.3g} per unit force)")
            return (f"{head}: no wrench meets the {FAMILIES[n - 1]} constraint with every "
                    f"contact kept (best margin {best:.3g} per unit force)")
    return f"{head}: the region is not empty; the full check tests refuse every candidate"


def blocks_of(states: list) -> list[tuple[int, int]]:
    """Runs of consecutive states of one configuration, as (first, last) indices."""
    out, i = [], 0
    while i < len(states):
        j = i
        while j + 1 < len(states) and states[j + 1].config_id == states[i].config_id:
            j += 1
        out.append((i, j))
        i = j + 1
    return out


def samples_between(sa, sb, n: int = SAMPLES, substeps: int = 15) -> list:
    """``n`` poses strictly between planner states ``sa`` and ``sb`` of one configuration,
    as ``chamferless check`` follows them: ``sa``'s independent parameters moved on the
    straight line to their values at ``sb``, the pose re-solved continuously (``substeps``
    projections per sample: steps of about 1 % of the way, as check's 100 samples), ``sa``'s
    planned rates and phi.  Fewer if a pose fails."""
    from planner.spatial.graph import project
    from planner.spatial.graph.states import make_pose

    cfg, ind = sa.pose.config, sa.independent
    path = PathFollower(cfg, sa.pose.x, sb.pose.x, ind, project)
    out = []
    ts = np.linspace(0.0, 1.0, (n + 1) * substeps + 1)[1:-1]
    for q, t in enumerate(ts, 1):
        x = path.advance(path.values(t))
        if x is None:
            break
        if q % substeps == 0:
            out.append(dataclasses.replace(sa, pose=make_pose(cfg, x, ind), role="sample"))
    return out


def _exact_states(states: list, spec: SpatialSpec, C: np.ndarray, cache: dict) -> list:
    """The exact state of every planner state (computed once per state key into ``cache``)."""
    from planner.spatial.graph.states import state_key

    ex = []
    for s in states:
        key = state_key(s)
        if key not in cache:
            cache[key] = exact_state(s, spec, C)
        ex.append(dataclasses.replace(cache[key], state=s))
    return ex


def _between_states(states: list, blocks: list[tuple[int, int]], spec: SpatialSpec, C: np.ndarray
                    ) -> dict[int, list]:
    """State index a -> the sample exact states between states a and a + 1 (same block)."""
    between = {}
    for f, last in blocks:
        for a in range(f, last):
            between[a] = [dataclasses.replace(exact_state(m, spec, C), sample=True)
                          for m in samples_between(states[a], states[a + 1])]
    return between


def _state_steps(bsteps: list, blocks: list[tuple[int, int]], between: dict[int, list]) -> list:
    """Steps over configuration blocks as steps over states, with each wrench's gaps."""
    from planner.spatial.thesis.strategy import Step

    steps = [Step(st.wrench, blocks[st.first][0], blocks[st.last][1],
                  None if st.switch_state is None else blocks[st.switch_state][0],
                  st.switch_keeps_contacts, st.switch_jams) for st in bsteps]
    for st in steps:
        # where the straight line between two states leaves the configuration, check cannot
        # follow the path either ("the contact equations have no solution here")
        st.wrench.gaps = [a for a in range(st.first, st.last) if a in between
                          and len(between[a]) < SAMPLES]
    return steps


def exact_strategy(states: list, spec, cap: float, n_grid: int = EXACT_GRID, C=None,
                   cache: dict | None = None):
    """(single wrench or None, steps, reasons, exact states) along ``states``.

    The greedy segmentation of :func:`planner.spatial.thesis.strategy.segment_greedy` over
    *configurations* (every state of a configuration in the same step): a switch is sensed
    as a contact event, so it can only happen where the configuration changes.  ``cache``
    (state key -> ExactState) is shared between candidate paths."""
    from planner.spatial.thesis.strategy import segment_greedy

    A, B = exact_grid(n_grid)
    C = damping_metric(spec) if C is None else C
    cache = {} if cache is None else cache
    ex = _exact_states(states, spec, C, cache)
    blocks = blocks_of(states)
    between = _between_states(states, blocks, spec, C)
    memo: dict = {}

    def labelled(i, j):
        out = []
        for a in range(blocks[i][0], blocks[j][1] + 1):
            out.append((f"state {a}", ex[a]))
            sm = between.get(a, [])
            out += [(f"the pose {q}/{len(sm) + 1} between states {a} and {a + 1}", e)
                    for q, e in enumerate(sm, 1)]
        return out

    def span(i, j):
        return [e for _, e in labelled(i, j)]

    def best(i, j, k=None):
        key = (i, j, k)
        if key not in memo:
            memo[key] = best_exact(span(i, j), A, B, cap, spec, C,
                                   extra=None if k is None else ex[blocks[k][0]])
        return memo[key]

    def jams(k, w):
        return not passes(confirm(ex[blocks[k][0]], w.W, spec, C))

    def why_block(i):
        return diagnose(labelled(i, i), A, B, cap, spec, C)

    def why_all():
        return [diagnose(labelled(0, len(blocks) - 1), A, B, cap, spec, C)]

    single, bsteps, reasons = segment_greedy(len(blocks), best, lambda i, j, k: best(i, j, k),
                                             jams, why_block, why_all)
    return single, _state_steps(bsteps, blocks, between), reasons, ex


def diagnose(items: list, A, B, cap, spec, C) -> str:
    """Plainly, why the labelled states ``items`` ((label, ExactState), e.g. "state 5" or
    "the pose 3/6 between states 5 and 6") have no common confirmed exact wrench: a state
    alone (which constraint), (alpha, beta) regions without common points, the moment
    polytopes, or the full check tests refusing the best candidate (which test, where)."""
    ends = [lab.removeprefix("state ") for lab, e in items if not e.sample]
    span = f"state {ends[0]}" if len(ends) == 1 else f"states {ends[0]}..{ends[-1]}"
    real = [(lab, e) for lab, e in items if not e.sample]
    for lab, e in real:
        if not (alone(e, A, B, cap) > 0).any():
            return f"{lab} " + why_not(e, A, B, cap).removeprefix("state ")
    run = np.ones(A.shape, bool)
    for k, (lab, e) in enumerate(real):
        if not (run & (e.margin > 0)).any():
            return (f"exact regions: states {ends[0]}..{ends[k - 1]} have no (alpha, beta) "
                    f"in common with {lab} ({e.state.config_id}, "
                    f"{e.state.role})")
        run &= e.margin > 0
    T, M = margins([e for _, e in items], A, B, cap, run)
    if not (T > 0).any():
        return (f"{span}: every state's moment polytope is non-empty on common (alpha, beta), "
                f"but never all of them (with the poses between them) at once (best common "
                f"margin {float(T.max()):.3g} per unit force)")
    i, j = np.unravel_index(int(np.argmax(T)), A.shape)
    W = wrench_from(float(A[i, j]), float(B[i, j]), M[i, j])
    for lab, e in items:
        ev = confirm(e, W, spec, C)
        if not passes(ev):
            bad = [t for t, f in (("contact", ev["contact"] < 0),
                                  ("no_hold", ev.get("hold") != "no"),
                                  ("sliding", ev["sliding"] <= 0)) if f]
            return (f"{span}: the exact region is not empty (margin {float(T[i, j]):.3g}), but "
                    f"the full check tests refuse its best wrench at {lab} "
                    f"({e.state.config_id}, {e.state.role}): {', '.join(bad)} fails (contact "
                    f"{ev['contact']:.3g}, hold {ev.get('hold')}, sliding "
                    f"{ev['sliding']:.3g}), and the next {CANDIDATES - 1} candidates too")
    return f"{span}: no candidate passes the full check tests"


__all__ = ["exact_strategy", "samples_between", "blocks_of", "diagnose", "why_not"]
