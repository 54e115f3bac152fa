"""chamferless mechanics layer: part specs, contact elements and configurations,
kinematics, normals and velocities, and quasi-static statics.

This package knows nothing of search or planning (that is :mod:`planner`).
"""

from contacts.configurations import configuration, enumerate_configurations
from contacts.errors import InputError, MechanicsError, SpecError
from contacts.spec import PlanarSpec, SpatialSpec, load_spec

__all__ = [
    "configuration", "enumerate_configurations",
    "InputError", "MechanicsError", "SpecError", "PlanarSpec", "SpatialSpec", "load_spec"]
