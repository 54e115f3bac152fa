"""MuJoCo model of the peg and hole, built from a spec (SI units).

The model is a ``mujoco.MjSpec`` (:func:`model_spec`): :func:`build_model` compiles it
for the trials and ``export --mjcf`` writes its ``to_xml()``, so both are the one spec.

World frame = the thesis's hole frame.  Planar: origin at the left top corner
CL, x right, z up (the planar hole frame's x', y' are world x, z); the
opening is 0 < x < D below z = 0, and the peg is a slab (thickness d in y)
constrained to the x-z plane by two slide joints (x, z) and a hinge about y.
Spatial: origin at the top corner C00, opening [0, l'] x [0, w'] at z = 0
(Fig. 3.9); the peg has three slide joints and a ball joint (so linear and
angular damping can differ).

The hole is wall boxes on a base box; friction on every geom is mu (MuJoCo
takes the larger of the two geoms' coefficients, so both are mu).  condim 3:
point Coulomb contacts, as the thesis models them.

Peg body: its origin is the force point, on the axis at L above the tip,
with the peg axes as in the thesis's peg frame (planar: x right, axis up =
body z; spatial: x along l, y along w, z up the axis).  The inertial frame is
placed at that same point, so ``xfrc_applied`` (which MuJoCo applies at the
centre of mass) acts exactly at the force point.  Gravity is off: the thesis's
peg is massless, the applied wrench is everything.  Mass and inertia are
small so that inertia is negligible against the heavy joint damping
(quasi-static motion); the damping is set by :class:`SimSettings`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from contacts.spec import PlanarSpec, SpatialSpec
from planner.feasibility.sim.settings import SimSettings

if TYPE_CHECKING:  # mujoco is the optional extra ``sim``: imported where a model is built
    import mujoco


@dataclass(frozen=True)
class Geometry:
    """Everything the simulation needs about the parts, in metres."""

    kind: str  # "planar" | "spatial"
    peg_half: tuple[float, float]  # half extents along peg x and y
    L: float  # force point above the tip
    peg_length: float
    opening: tuple[float, float]  # hole opening along world x and y (planar: y is unbounded)
    depth: float  # hole depth (the base is this far below the rim)
    wall: float  # wall thickness (top surfaces this wide around the opening)
    mu: float

    @property
    def clearance(self) -> float:
        return min(self.opening[0] - 2 * self.peg_half[0],
                   self.opening[1] - 2 * self.peg_half[1]) if self.kind == "spatial" \
            else self.opening[0] - 2 * self.peg_half[0]

    @property
    def length_scale(self) -> float:
        return self.L + 2 * max(self.peg_half)

    def peg_box_local(self) -> tuple[np.ndarray, np.ndarray]:
        """(centre, half sizes) of the peg box in the peg frame."""
        return (np.array([0.0, 0.0, -self.L + self.peg_length / 2]),
                np.array([self.peg_half[0], self.peg_half[1], self.peg_length / 2]))

    def hole_boxes(self) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """(name, centre, half sizes) of the solid boxes of the hole, world frame."""
        ox, oy = self.opening
        W, H = self.wall, self.depth
        if self.kind == "planar":
            ty = 2 * self.peg_half[1] + W  # out of plane: far wider than the slab
            walls = [("wall_left", (-W, 0.0), (-ty, ty)), ("wall_right", (ox, ox + W), (-ty, ty))]
            base_y = (-ty, ty)
        else:
            walls = [("wall_x0", (-W, 0.0), (-W, oy + W)), ("wall_xl", (ox, ox + W), (-W, oy + W)),
                     ("wall_y0", (0.0, ox), (-W, 0.0)), ("wall_yw", (0.0, ox), (oy, oy + W))]
            base_y = (-W, oy + W)
        out = []
        for name, (x0, x1), (y0, y1) in walls:
            out.append((name, np.array([(x0 + x1) / 2, (y0 + y1) / 2, -H / 2]),
                        np.array([(x1 - x0) / 2, (y1 - y0) / 2, H / 2])))
        out.append(("base", np.array([ox / 2, (base_y[0] + base_y[1]) / 2, -H - W / 2]),
                    np.array([ox / 2 + W, (base_y[1] - base_y[0]) / 2, W / 2])))
        return out


def geometry(spec: PlanarSpec | SpatialSpec, goal_depth: float | None = None) -> Geometry:
    if spec.kind == "planar":
        half = (spec.d / 2, spec.d / 2)
        opening = (spec.D, 0.0)
        width = spec.d
    else:
        half = (spec.l / 2, spec.w / 2)
        opening = (spec.lp, spec.wp)
        width = max(spec.l, spec.w)
    goal = goal_depth if goal_depth is not None else width
    # Deep enough that the goal is reached before the base, long enough to stay above the rim.
    depth = goal + width
    return Geometry(spec.kind, half, spec.L, 2 * (spec.L + depth), opening, depth,
                    2 * (spec.L + width), spec.mu)


def _g9(x: float) -> float:
    """``x`` rounded to 9 significant digits.

    Why: until the model was built with ``mujoco.MjSpec`` it was MJCF text, with the scalar
    parameters (damping, mass, inertia, friction, solver settings) printed with ``%.9g`` and
    positions and sizes with ``%.12g`` (:func:`_g12`).  Giving MjSpec the same rounded values
    keeps every compiled array, and so every trial record, bit-identical to those models.
    """
    return float(f"{float(x):.9g}")


def _g12(a) -> list[float]:
    """The entries of ``a`` rounded to 12 significant digits (positions and sizes; see _g9)."""
    return [float(f"{float(x):.12g}") for x in a]


def model_spec(geom: Geometry, settings: SimSettings) -> mujoco.MjSpec:
    """The peg-and-hole model as a ``mujoco.MjSpec`` (SI units, world = hole frame as in the
    module docstring).  :func:`build_model` compiles it; ``export --mjcf`` writes its
    ``to_xml()``, so the simulated model and the exported file come from this one spec."""
    import mujoco

    spec = mujoco.MjSpec()
    spec.modelname = f"chamferless-{geom.kind}"
    _set_options(spec, settings)
    _set_geom_defaults(spec.default.geom, geom, settings)
    # The hole is static: its boxes are world geoms.
    for name, centre, half in geom.hole_boxes():
        spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=_g12(centre),
                                size=_g12(half))
    _add_peg(spec.worldbody, geom, settings)
    # The applied wrench: a site actuator at the force point whose gear is the 6-D wrench in
    # the peg frame (the driver writes each step's wrench there; ctrl is the load ramp).  The
    # placeholder is a unit push down the peg axis.
    spec.add_actuator(name="wrench", trntype=mujoco.mjtTrn.mjTRN_SITE, target="force_point",
                      gear=[0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
    return spec


def _set_options(spec: mujoco.MjSpec, settings: SimSettings) -> None:
    """The solver settings that resolve the clearance (values: :mod:`.settings`)."""
    import mujoco

    opt = spec.option
    opt.timestep = _g9(settings.dt)  # s
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.solver = mujoco.mjtSolver.mjSOL_NEWTON
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.impratio = _g9(settings.impratio)
    opt.noslip_iterations = int(settings.noslip)
    opt.gravity = [0.0, 0.0, 0.0]  # the thesis's peg is massless: the wrench is everything
    opt.iterations = 100
    opt.tolerance = 1e-10


def _set_geom_defaults(g: mujoco.MjsGeom, geom: Geometry, settings: SimSettings) -> None:
    """The contact model of every geom (the spec's main default class, set before any geom
    is added, as each new geom copies it): point Coulomb contacts (condim 3) with friction mu
    on both sides, no torsional or rolling friction."""
    g.condim = 3
    g.friction = [_g9(geom.mu), 0.0, 0.0]
    g.solref = [_g9(v) for v in settings.solref]  # (s, dimensionless)
    # (dmin, dmax, width m); MuJoCo's midpoint and power (the last two of five) stay default
    g.solimp = [*_g12(settings.solimp), *list(g.solimp)[len(settings.solimp):]]
    g.margin = _g9(settings.margin)  # m


def _add_peg(world: mujoco.MjsBody, geom: Geometry, settings: SimSettings) -> None:
    """The peg body: origin at the force point, peg frame axes (module docstring); the
    inertial frame at the origin, so ``xfrc_applied`` acts at the force point."""
    import mujoco

    c_lin, c_ang = settings.damping(geom.length_scale)  # N s/m, N m s/rad
    centre, half = geom.peg_box_local()
    # Small mass: relaxation time m / c (8 ms at the defaults) well below the motion's time scale;
    # MuJoCo scales contact stiffness by mass, so a lighter peg penetrates more (measured).
    mass = settings.tau * c_lin  # kg
    inertia = mass * geom.length_scale ** 2 / 12  # kg m^2
    peg = world.add_body(name="peg", pos=[0.0, 0.0, 0.0])
    slide, axes = mujoco.mjtJoint.mjJNT_SLIDE, {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}
    # Planar: slides x, z and a hinge about y; spatial: three slides and a ball (so linear and
    # angular damping can differ).  The rotation joint sits at the compliance centre (m above
    # the force point, body z).
    for name in ("x", "z") if geom.kind == "planar" else ("x", "y", "z"):
        _damped(peg.add_joint(name=name, type=slide, axis=[float(a) for a in axes[name]]), c_lin)
    if geom.kind == "planar":
        rot = peg.add_joint(name="q", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0.0, 1.0, 0.0])
    else:
        rot = peg.add_joint(name="r", type=mujoco.mjtJoint.mjJNT_BALL)
    rot.pos = [0.0, 0.0, _g12([settings.centre])[0]]
    _damped(rot, c_ang)
    peg.explicitinertial = True
    peg.ipos = [0.0, 0.0, 0.0]
    peg.mass = _g9(mass)
    peg.inertia = [_g9(inertia)] * 3
    peg.add_geom(name="peg", type=mujoco.mjtGeom.mjGEOM_BOX, pos=_g12(centre), size=_g12(half))
    peg.add_site(name="force_point", pos=[0.0, 0.0, 0.0])


def _damped(joint: mujoco.MjsJoint, c: float) -> None:
    """Set ``joint``'s viscous damping coefficient to ``c`` (N s/m or N m s/rad), rounded
    as :func:`_g9` says.

    MuJoCo 4 holds a joint's damping as an array of coefficients whose first entry is the one
    MJCF's ``damping=`` sets (the viscous one), MuJoCo 3 as one number; only that one is set."""
    if hasattr(joint.damping, "__len__"):
        d = list(joint.damping)
        d[0] = _g9(c)
        joint.damping = d
    else:
        joint.damping = _g9(c)


def build_model(geom: Geometry, settings: SimSettings) -> mujoco.MjModel:
    """The compiled ``mujoco.MjModel`` of :func:`model_spec`."""
    return model_spec(geom, settings).compile()
