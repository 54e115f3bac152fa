"""The edges of the 3-D graph as discovered from one entry state
(:class:`Transition`), and the events not yet computed (:class:`Pending`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planner.spatial.graph.nodes import Contacts


@dataclass(frozen=True)
class Transition:
    """One discovered edge of the graph, from one entry state."""

    source: Contacts
    target: Contacts
    kind: str
    event: str
    event_x: np.ndarray  # pose at the event, unknowns of the *source* configuration
    target_x: np.ndarray  # witness pose a little past the event, target's unknowns
    move: float  # metres of contact-parameter motion from the entry pose to the event
    bound: tuple | None = None  # (x index in source, bound value, sense) of a bound event
    new_contact: tuple | None = None  # the contact made (contact-made events)
    extra: dict = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class Pending:
    """An event not yet computed (the costly part of expanding a state): a bound event
    whose pose needs a continuation -- from state ``(source, x)``, unknown ``k``
    (parameter ``j`` of contact ``i``, ``side``) to ``bound`` -- or a ``contact made``
    candidate (``pair``).  ``min_move`` (a bound event's own travel; 0 for a contact
    made) is a lower bound on the move of every transition it can give, ``targets`` the
    contact sets it can lead to: the search uses both for a lower bound on the cost
    before resolving it (:meth:`GraphBuilder.resolve`)."""

    source: Contacts
    x: np.ndarray
    i: int
    side: str
    j: int
    k: int
    bound: float
    min_move: float
    targets: tuple
    kind: str = "bound"
    pair: tuple | None = None
    resolved: tuple | None = None
