"""`chamferless state --angles TX TY TZ` (three bare numbers) and its errors."""

import json
from pathlib import Path

from planner.cli import main

ROOT = Path(__file__).resolve().parents[1]
SPEC = str(ROOT / "configs/thesis-3d.yaml")


def test_bare_angles_equal_named_angles(capsys):
    args = ["state", SPEC, "--thesis-case", "1", "--format", "json"]
    assert main(args) == 0
    ref = json.loads(capsys.readouterr().out)
    p = ref["pose"]
    tx, ty, tz = p["tx"], p["ty"], p["tz"]
    assert main(["state", SPEC, "--config", ref["configuration"], "--format", "json",
                 "--angles", repr(tx), repr(ty), repr(tz)]) == 0
    got = json.loads(capsys.readouterr().out)
    for k in ("Rx", "Ry", "Rz"):
        assert abs(got["pose"][k] - p[k]) < 1e-9
    assert main(["state", SPEC, "--config", ref["configuration"], "--format", "json",
                 "--angles", f"tx={tx!r}", f"ty={ty!r}", f"tz={tz!r}"]) == 0
    named = json.loads(capsys.readouterr().out)
    assert named["pose"] == got["pose"]


def test_bad_angle_name_and_phi(capsys):
    assert main(["state", SPEC, "--thesis-case", "1", "--angles", "qq=1"]) == 2
    assert capsys.readouterr().err.startswith("chamferless: error: --angles:")
    assert main(["state", SPEC, "--thesis-case", "1", "--phi", "x=1"]) == 2
    assert capsys.readouterr().err.startswith("chamferless: error: --phi:")


def test_state_text_says_what_its_numbers_are(capsys):
    """The pose line names its units, and the normal forces are a line of numbers per unit
    force that says which contact a negative one breaks (issue 23, item 8)."""
    from planner.cli import main

    assert main(["state", "--thesis-case", "1"]) == 0
    out = capsys.readouterr().out
    pose = next(ln for ln in out.splitlines() if ln.startswith("pose:"))
    assert "tx ty tz: roll-pitch-yaw, rad" in pose and "Rx Ry Rz: position, in" in pose
    forces = next(ln for ln in out.splitlines() if ln.startswith("normal forces"))
    assert "{" not in forces and "per unit force at alpha=0 rad, beta=0 rad" in forces
    contact2 = next(ln for ln in out.splitlines() if ln.startswith("contact 2 ")).split()[2]
    assert f"f2 < 0: contact 2 {contact2}: that contact breaks under this wrench" in forces
