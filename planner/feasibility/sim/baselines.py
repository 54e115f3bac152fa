"""The two baselines every simulated run is compared with.

* ``thesis robot wrench`` - the wrench of the PUMA experiment, thesis §4.3:
  alpha = -0.98 rad, beta = 0.94 rad, Mx/F = -1.23 in, My/F = 1.07 in,
  Mz/F = -0.07 in (peg frame, Fig. 3.9; L = 2.0 in).  For a planar report it
  is projected onto the peg's x-z plane: the planar force direction keeps the
  x and z components of the 3-D one, alpha_p = atan2(fx, -fz), and the moment
  is the component about y, M/F = -My/F (a CCW moment in the x'-y' plane is a
  moment about -y).  The projection is a comparison, not a thesis result.
* ``straight push`` - alpha = 0 (along the peg axis), no moment.
"""

from __future__ import annotations

import math

from planner.feasibility.sim.driver import WrenchStep

INCH = 0.0254
ROBOT = {"alpha": -0.98, "beta": 0.94, "mx_over_f": -1.23, "my_over_f": 1.07, "mz_over_f": -0.07}


def robot_wrench(kind: str) -> WrenchStep:
    a, b = ROBOT["alpha"], ROBOT["beta"]
    mom = [ROBOT[k] * INCH for k in ("mx_over_f", "my_over_f", "mz_over_f")]
    if kind == "spatial":
        return WrenchStep.spatial(a, b, mom, label={**ROBOT, "units": "in"})
    fx, fz = math.sin(a) * math.cos(b), -math.cos(a)
    alpha_p = math.atan2(fx, -fz)
    return WrenchStep.planar(alpha_p, -mom[1],
                             label={"alpha": alpha_p, "m_over_f_in": -ROBOT["my_over_f"],
                                    "from": "x-z projection of the thesis robot wrench"})


def straight_push(kind: str) -> WrenchStep:
    if kind == "spatial":
        return WrenchStep.spatial(0.0, 0.0, [0.0, 0.0, 0.0], label={"alpha": 0.0, "moments": 0.0})
    return WrenchStep.planar(0.0, 0.0, label={"alpha": 0.0, "m_over_f": 0.0})


def baselines(kind: str) -> dict[str, list[WrenchStep]]:
    return {"thesis robot wrench": [robot_wrench(kind)], "straight push": [straight_push(kind)]}
