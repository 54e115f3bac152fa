"""The 3-D configuration graph (:class:`GraphBuilder`, module docstring of
:mod:`planner.spatial.graph.builder`): nodes and ids (:mod:`.nodes`), poses and
projection (:mod:`.poses`), transitions (:mod:`.transition`), and the three
kinds of event the builder discovers: bound events (:mod:`.events`), their
continuation (:mod:`.continuation`) and contacts made (:mod:`.contact_made`).
"""

from planner.spatial.graph.builder import GraphBuilder
from planner.spatial.graph.nodes import (
    GOAL_DEFINITION,
    Contacts,
    bottom_vertex_heights,
    canonical,
    catalog,
    is_goal,
    model,
    node_id,
    param_index,
    parse_id,
)
from planner.spatial.graph.poses import (
    MIN_EDGE_ANGLE,
    contact_params,
    fast,
    map_pose,
    move_distance,
    project,
    valid_pose,
)
from planner.spatial.graph.transition import Pending, Transition

__all__ = ["GraphBuilder", "Transition", "Pending", "Contacts", "canonical", "node_id", "parse_id",
           "model", "project", "move_distance", "contact_params", "is_goal", "GOAL_DEFINITION",
           "bottom_vertex_heights", "param_index", "map_pose", "catalog", "fast", "valid_pose",
           "MIN_EDGE_ANGLE"]
