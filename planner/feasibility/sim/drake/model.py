"""The peg and hole in Drake: a ``MultibodyPlant`` built from the same :class:`Geometry`
and :class:`SimSettings` as the MuJoCo model (SI units, world = the hole frame).

Same set-up, different engine:

* the same boxes: the peg box on a body whose origin is the force point (peg frame axes),
  the hole's wall and base boxes welded to the world;
* the same compliant controller: viscous damping ``c`` on the translation of the
  compliance centre and ``c l^2`` on the rotation about it, as joint damping of the joint
  that carries the peg (planar: a ``PlanarJoint`` in the world x-z plane; spatial: a
  ``QuaternionFloatingJoint``), whose child frame sits at the compliance centre;
* the same inertia (mass ``tau c``, an isotropic inertia about the force point) and no
  gravity;
* the same Coulomb friction ``mu`` (static = dynamic) on every geometry;
* the commanded wrench is applied at the force point in the current peg frame, at every
  time step, by :class:`WrenchSource` (a Drake system reading the peg's pose).

The contact model is Drake's own, and different from MuJoCo's: compliant point contact
(penalty stiffness with Hunt-Crossley dissipation) solved by the convex SAP solver of
Castro et al. (2022), :data:`CONTACT` below.  The choice is justified in
docs/simulation.md ("Drake") and checked by the same geometric penetration test and the
same forced-jam test as the MuJoCo model (tests/test_drake_engine.py).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from planner.feasibility.sim.model import Geometry
from planner.feasibility.sim.settings import SimSettings


@dataclass(frozen=True)
class DrakeContact:
    """Drake's contact settings, as fractions of the parts so that one choice serves every
    spec.  ``stiffness_fraction``: the point-contact stiffness is set so that the full force
    on one contact penetrates this fraction of the clearance; ``dissipation``: the
    Hunt-Crossley dissipation (s/m); ``approximation``: the discrete solver."""

    stiffness_fraction: float = 0.005
    dissipation: float = 50.0
    approximation: str = "lagged"
    stiction_tolerance: float = 1e-6  # m/s

    def stiffness(self, geom: Geometry, settings: SimSettings) -> float:
        """Point-contact stiffness (N/m)."""
        return settings.force / (self.stiffness_fraction * geom.clearance)


CONTACT = DrakeContact()


def settings_section(geom: Geometry, settings: SimSettings, contact: DrakeContact = CONTACT) -> dict:
    """Drake's contact model as a report states it."""
    return {"contact_model": "point (compliant, Hunt-Crossley)",
            "discrete_contact_approximation": contact.approximation, "time_step_s": settings.dt,
            "point_contact_stiffness_N_per_m": contact.stiffness(geom, settings),
            "hunt_crossley_dissipation_s_per_m": contact.dissipation,
            "stiction_tolerance_m_per_s": contact.stiction_tolerance}

# The world x-z plane as a PlanarJoint's parent frame: its x is world x, its y world z, its
# z world -y (x cross y = z).  A turn by theta about its z is a turn by -theta about world y.
_PLANE = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


@dataclass
class DrakeModel:
    """A built diagram and the handles a trial needs."""

    diagram: object
    plant: object
    scene_graph: object
    wrench: object
    peg: object  # the peg's RigidBody
    joint: object
    planar: bool
    centre: float  # the compliance centre above the force point (m, peg z)
    hole_names: dict  # GeometryId -> hole box name


def build(geom: Geometry, settings: SimSettings, contact: DrakeContact = CONTACT) -> DrakeModel:
    """The Drake diagram of ``geom`` under ``settings`` (module docstring)."""
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from pydrake.systems.framework import DiagramBuilder

    builder = DiagramBuilder()
    # unsampled output ports: the contact results are those of the current state (the
    # sampled ones lag a step), as MuJoCo's are after mj_step
    config = MultibodyPlantConfig(time_step=settings.dt, contact_model="point",
                                  discrete_contact_approximation=contact.approximation,
                                  use_sampled_output_ports=False,
                                  stiction_tolerance=contact.stiction_tolerance)
    plant, scene_graph = AddMultibodyPlant(config, builder)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    k = contact.stiffness(geom, settings)
    peg = _add_peg(plant, geom, settings, k, contact.dissipation)
    hole_names = _add_hole(plant, geom, k, contact.dissipation)
    joint = _add_joint(plant, peg, geom, settings)
    plant.Finalize()
    wrench = builder.AddSystem(WrenchSource(peg.index()))
    builder.Connect(plant.get_body_poses_output_port(), wrench.get_input_port(0))
    builder.Connect(wrench.get_output_port(0), plant.get_applied_spatial_force_input_port())
    diagram = builder.Build()
    return DrakeModel(diagram, plant, scene_graph, wrench, peg, joint, geom.kind == "planar",
                      settings.centre, hole_names)


def _properties(mu: float, k: float, dissipation: float):
    from pydrake.geometry import ProximityProperties
    from pydrake.multibody.plant import CoulombFriction

    props = ProximityProperties()
    props.AddProperty("material", "coulomb_friction", CoulombFriction(mu, mu))
    props.AddProperty("material", "point_contact_stiffness", k)
    props.AddProperty("material", "hunt_crossley_dissipation", dissipation)
    return props


def _add_peg(plant, geom: Geometry, settings: SimSettings, k: float, dissipation: float):
    """The peg body (origin at the force point, inertia as the MuJoCo model's) and its box."""
    from pydrake.geometry import Box
    from pydrake.math import RigidTransform
    from pydrake.multibody.tree import RotationalInertia, SpatialInertia

    c_lin, _ = settings.damping(geom.length_scale)
    mass = settings.tau * c_lin  # kg, as in planner.feasibility.sim.model
    inertia = mass * geom.length_scale ** 2 / 12
    M = SpatialInertia.MakeFromCentralInertia(mass, np.zeros(3), RotationalInertia(inertia, inertia, inertia))
    peg = plant.AddRigidBody("peg", M)
    centre, half = geom.peg_box_local()
    plant.RegisterCollisionGeometry(peg, RigidTransform(centre), Box(*(2 * half)), "peg",
                                    _properties(geom.mu, k, dissipation))
    return peg


def _add_hole(plant, geom: Geometry, k: float, dissipation: float) -> dict:
    """The hole's boxes, welded to the world; their geometry ids by name."""
    from pydrake.geometry import Box
    from pydrake.math import RigidTransform

    world = plant.world_body()
    names = {}
    for name, centre, half in geom.hole_boxes():
        gid = plant.RegisterCollisionGeometry(world, RigidTransform(centre), Box(*(2 * half)), name,
                                              _properties(geom.mu, k, dissipation))
        names[gid] = name
    return names


def _add_joint(plant, peg, geom: Geometry, settings: SimSettings):
    """The damped joint from the world to the peg's compliance centre."""
    from pydrake.math import RigidTransform, RotationMatrix
    from pydrake.multibody.tree import FixedOffsetFrame, PlanarJoint, QuaternionFloatingJoint

    c_lin, c_ang = settings.damping(geom.length_scale)
    world = plant.world_frame()
    if geom.kind == "planar":
        plane = plant.AddFrame(FixedOffsetFrame("plane", world, RigidTransform(RotationMatrix(_PLANE),
                                                                                np.zeros(3))))
        centre = plant.AddFrame(FixedOffsetFrame("centre", peg.body_frame(), RigidTransform(
            RotationMatrix(_PLANE), [0.0, 0.0, settings.centre])))
        return plant.AddJoint(PlanarJoint("q", plane, centre, np.array([c_lin, c_lin, c_ang])))
    centre = plant.AddFrame(FixedOffsetFrame("centre", peg.body_frame(),
                                             RigidTransform([0.0, 0.0, settings.centre])))
    return plant.AddJoint(QuaternionFloatingJoint("r", world, centre, angular_damping=c_ang,
                                                  translational_damping=c_lin))


@functools.cache
def _wrench_source_class():
    """:class:`WrenchSource`, defined once pydrake is imported (it is an optional extra)."""
    from pydrake.common.value import AbstractValue
    from pydrake.math import RigidTransform
    from pydrake.multibody.math import SpatialForce
    from pydrake.multibody.plant import ExternallyAppliedSpatialForce
    from pydrake.systems.framework import BasicVector, LeafSystem

    class _WrenchSource(LeafSystem):
        """The commanded wrench at the force point: its parameter is the 6-D wrench in the
        peg frame (force N, moment N m about the force point), times the load ramp; its
        output, at every evaluation, that wrench turned into the world with the peg's
        current rotation (so it follows the peg within a time step, as MuJoCo's site
        actuator does)."""

        def __init__(self, body_index):
            super().__init__()
            self.body_index = body_index
            self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
            self.DeclareNumericParameter(BasicVector(np.zeros(6)))
            self.DeclareAbstractOutputPort(
                "forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._calc)

        def _calc(self, context, output):
            X = self.get_input_port(0).Eval(context)[int(self.body_index)]
            R = X.rotation().matrix()
            w = context.get_numeric_parameter(0).get_value()
            f = ExternallyAppliedSpatialForce()
            f.body_index = self.body_index
            f.p_BoBq_B = np.zeros(3)
            f.F_Bq_W = SpatialForce(R @ w[3:], R @ w[:3])
            output.set_value([f])

    return _WrenchSource


def WrenchSource(body_index):  # noqa: N802  (a class, made on first use)
    """A new :class:`_WrenchSource` for the peg body ``body_index``."""
    return _wrench_source_class()(body_index)
