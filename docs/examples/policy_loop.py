"""Run a plan's strategy in a 1 kHz loop against the MuJoCo model that `export --mjcf` wrote.

    chamferless plan thesis-3d -o out3d
    chamferless export out3d --mjcf
    python docs/examples/policy_loop.py out3d

Nothing of chamferless runs in the loop but ``planner.policy.Policy`` (numpy only): the
loop senses the peg's pose, asks the policy for the wrench and commands it, as a robot
controller would.  The model stands in for the robot and the parts: its actuator
``wrench`` applies a 6-D wrench at the force point in the peg frame (its ``gear``), and the
compliant controller's damping is in its joints.  Exit 0 when the peg reaches the goal
depth, 1 when it does not in 20 s, 2 when the folder is not a 3-D report with its model.

The loop senses the pose only.  A planar strategy also tests contacts at the start (is the
peg already in configuration 3?) and in its drop step; see docs/policy.md for passing
``contacts=`` from the robot's contact sensing.  This loop is written for 3-D reports.
"""

import sys
from pathlib import Path

import mujoco
import numpy as np
import yaml

from planner.policy import Policy

FORCE = 10.0  # N: the simulator's default force magnitude (the spec's simulation.force)
RAMP = 0.05  # s over which the load is brought in, as the simulator does
SENSING = 0.001  # s: the robot's sensing period (report.yaml robot.sensing_period)


def main(folder: str) -> int:
    out = Path(folder)
    for name, how in (("report.yaml", "chamferless plan SPEC -o DIR"),
                      ("setup.xml", f"chamferless export {folder} --mjcf")):
        if not (out / name).is_file():
            print(f"policy_loop: {out / name}: no such file (run `{how}` first)", file=sys.stderr)
            return 2
    report = yaml.safe_load((out / "report.yaml").read_text())
    if report.get("kind") != "spatial":
        print(f"policy_loop: {folder}: a {report.get('kind')} report; this loop senses the pose "
              "only and is written for 3-D reports (docs/policy.md)", file=sys.stderr)
        return 2
    metres = {"m": 1.0, "mm": 1e-3, "in": 0.0254}[report["units"]["length"]]
    goal = report["options"]["goal_depth"] * metres
    model = mujoco.MjModel.from_xml_path(str(out / "setup.xml"))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)  # the report's nominal start pose
    mujoco.mj_forward(model, data)
    peg = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "peg")
    act = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, "wrench")
    steps_per_tick = max(1, round(SENSING / model.opt.timestep))
    policy = Policy.from_report(out)

    def sense():  # the force point (m) and the peg axes (columns), world frame
        return data.xpos[peg].copy(), data.xmat[peg].reshape(3, 3).copy()

    def send(cmd):  # the command, per unit force in the tool frame, times the force
        model.actuator_gear[act] = np.concatenate([cmd.force, cmd.moment]) * FORCE * cmd.fraction

    send(policy.start(*sense()))
    for _ in range(20000):  # 20 s at 1 kHz
        data.ctrl[act] = min(1.0, data.time / RAMP)
        mujoco.mj_step(model, data, steps_per_tick)
        p, R = sense()
        # the time only once the load is in: a peg under a ramping load is still, not stopped
        cmd = policy.command(p, R, t=data.time if data.time > RAMP else None)
        if cmd is not None:
            if cmd.switched:
                print(f"t = {data.time:.3f} s: step {cmd.step} ({cmd.name})")
            send(cmd)
        corners = p + policy.loc @ R.T
        if -corners[:, 2].max() >= goal:
            print(f"inserted at t = {data.time:.3f} s (depth {-corners[:, 2].max() / metres:.4g} "
                  f"{report['units']['length']})")
            return 0
    print("not inserted in 20 s")
    return 1


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python docs/examples/policy_loop.py REPORT_FOLDER")
    sys.exit(main(sys.argv[1]))
