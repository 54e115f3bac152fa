"""chamferless mechanics layer: part specs, contact elements and configurations,
kinematics, normals and velocities, and quasi-static statics.

This package knows nothing of search or planning (that is :mod:`planner`).
"""

from .errors import InputError, MechanicsError, SpecError
from .spec import PlanarSpec, SpatialSpec, load_spec

__all__ = ["InputError", "MechanicsError", "SpecError", "PlanarSpec", "SpatialSpec", "load_spec"]
