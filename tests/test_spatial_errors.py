"""Degenerate inputs give a clear MechanicsError/InputError, never NaN."""

import math

import pytest

from contacts.errors import InputError, MechanicsError
from contacts.spatial import thesis_cases as tc
from contacts.spatial.contact_frames import check_phi, motion
from contacts.spatial.kinematics import solve_pose
from contacts.spatial.statics import statics_state


def test_singular_jacobian_at_zero_roll():
    # case 1 with tx = 0: the closed forms divide by sin(tx); the Jacobian is singular
    with pytest.raises(MechanicsError, match="singular|no pose|no valid"):
        solve_pose(tc.configuration(1), independent={"tx": 0.0, "ty": 0.1, "tz": -0.1})


def test_no_valid_pose():
    s = tc.thesis_spec().scale
    with pytest.raises(MechanicsError, match="no valid pose|no pose"):
        solve_pose(tc.configuration(1), independent={"ap": 3.0 * s, "b": 0.2 * s, "cp": 0.1 * s})


@pytest.mark.parametrize("phi", [-0.1, math.pi / 2 + 0.01, 4.0])
def test_phi_outside_quarter_plane(phi):
    with pytest.raises(MechanicsError, match="outside"):
        check_phi(phi)
    pose = tc.state_pose("case2")
    s = pose.config.spec.scale
    with pytest.raises(MechanicsError, match="outside"):
        statics_state(pose, {"b": -0.5 * s, "bp": -1.0 * s}, {2: phi})


def test_wrong_number_of_independents_and_rates():
    cfg = tc.configuration(2)
    with pytest.raises(InputError, match="need exactly 2"):
        solve_pose(cfg, independent={"tx": -0.2})
    pose = tc.state_pose("case2")
    with pytest.raises(InputError, match="need exactly 2"):
        motion(pose, {"b": -1.0})
    with pytest.raises(InputError):
        motion(pose, {"b": float("nan"), "bp": -1.0})


def test_cli_exits_2_with_one_line(capsys):
    from planner.cli import main

    rc = main(["state", "--thesis-case", "2", "--phi", "3=2.0"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "\n" not in err and "outside" in err
