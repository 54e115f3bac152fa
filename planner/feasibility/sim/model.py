"""MuJoCo model of the peg and hole, built from a spec (SI units).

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

import numpy as np

from contacts.spec import PlanarSpec, SpatialSpec
from planner.feasibility.sim.settings import SimSettings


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


def _v(a) -> str:
    return " ".join(f"{float(x):.12g}" for x in a)


def model_xml(geom: Geometry, settings: SimSettings) -> str:
    c_lin, c_ang = settings.damping(geom.length_scale)
    centre, half = geom.peg_box_local()
    # Small mass: relaxation time m / c (8 ms at the defaults) well below the motion's time scale;
    # MuJoCo scales contact stiffness by mass, so a lighter peg penetrates more (measured).
    mass = settings.tau * c_lin
    inertia = mass * geom.length_scale ** 2 / 12
    if geom.kind == "planar":
        joints = (f'<joint name="x" type="slide" axis="1 0 0" damping="{c_lin:.9g}"/>'
                  f'<joint name="z" type="slide" axis="0 0 1" damping="{c_lin:.9g}"/>'
                  f'<joint name="q" type="hinge" axis="0 1 0" pos="0 0 {settings.centre:.12g}" '
                  f'damping="{c_ang:.9g}"/>')
    else:
        joints = (f'<joint name="x" type="slide" axis="1 0 0" damping="{c_lin:.9g}"/>'
                  f'<joint name="y" type="slide" axis="0 1 0" damping="{c_lin:.9g}"/>'
                  f'<joint name="z" type="slide" axis="0 0 1" damping="{c_lin:.9g}"/>'
                  f'<joint name="r" type="ball" pos="0 0 {settings.centre:.12g}" damping="{c_ang:.9g}"/>')
    walls = "".join(f'<geom name="{n}" type="box" pos="{_v(c)}" size="{_v(h)}"/>'
                    for n, c, h in geom.hole_boxes())
    sr = settings.solref
    return f"""<mujoco model="chamferless-{geom.kind}">
  <option timestep="{settings.dt:.9g}" integrator="implicitfast" solver="Newton" cone="elliptic"
          impratio="{settings.impratio:.9g}" noslip_iterations="{settings.noslip}" gravity="0 0 0"
          iterations="100" tolerance="1e-10"/>
  <default>
    <geom condim="3" friction="{geom.mu:.9g} 0 0" solref="{sr[0]:.9g} {sr[1]:.9g}"
          solimp="{_v(settings.solimp)}" margin="{settings.margin:.9g}"/>
  </default>
  <worldbody>
    {walls}
    <body name="peg" pos="0 0 0">
      {joints}
      <inertial pos="0 0 0" mass="{mass:.9g}" diaginertia="{inertia:.9g} {inertia:.9g} {inertia:.9g}"/>
      <geom name="peg" type="box" pos="{_v(centre)}" size="{_v(half)}"/>
      <site name="force_point" pos="0 0 0"/>
    </body>
  </worldbody>
  <actuator>
    <general name="wrench" site="force_point" gear="0 0 -1 0 0 0"/>
  </actuator>
</mujoco>
"""


def build_model(geom: Geometry, settings: SimSettings):
    import mujoco

    return mujoco.MjModel.from_xml_string(model_xml(geom, settings))
