"""chamferless mechanics layer: part specs, contact elements and configurations,
kinematics, normals and velocities, and quasi-static statics.

This package knows nothing of search or planning (that is :mod:`planner`).
"""

from .enumeration import configuration, enumerate_configurations
from .errors import InputError, MechanicsError, SpecError
from .spec import PlanarSpec, SpatialSpec, load_spec

__all__ = [
    "configuration", "enumerate_configurations",
    "InputError", "MechanicsError", "SpecError", "PlanarSpec", "SpatialSpec", "load_spec"]
