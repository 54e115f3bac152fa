"""Malformed specs: every one gives a one-line error naming the field, exit code 2,
and no output.  The expected field of each file is listed here so a message that
names the wrong field fails the test."""

from pathlib import Path

import pytest

from contacts.errors import SpecError
from contacts.spec import load_spec
from planner.cli import main

HERE = Path(__file__).parent
BAD_LOAD = {
    "missing_units": "units", "bad_units": "units", "missing_peg": "peg",
    "peg_not_mapping": "peg", "peg_width_string": "peg.width", "peg_width_zero": "peg.width",
    "peg_width_negative": "peg.width", "peg_width_nan": "peg.width", "peg_width_inf": "peg.width",
    "hole_narrower": "hole.width", "hole_equal": "hole.width", "mu_negative": "mu",
    "mu_bool": "mu", "mu_missing": "mu", "unknown_top_key": "colour",
    "unknown_peg_key": "peg.length", "top_level_list": "spec", "top_level_scalar": "spec",
    "malformed_yaml": "spec", "empty_file": "spec", "missing_kind": "kind", "bad_kind": "kind",
    "force_distance_negative": "force_distance", "force_distance_missing": "force_distance",
    "initial_tilt_too_large": "initial_tilt", "initial_tilt_deg_zero": "initial_tilt",
    "width_and_clearance": "hole", "clearance_zero": "hole.clearance",
    "angle_units_grad": "angle_units", "uncertainty_negative": "uncertainty",
    "planner_not_mapping": "planner", "name_not_string": "name", "hole_width_list": "hole.width",
}
BAD_PLAN = {
    "planner_unknown_key": "planner.speed",
    "initial_tilt_below_corner_crossing": "initial_tilt",
    "planner_cap_negative": "planner.mf_cap",
    "planner_k_zero": "planner.k_paths",
    "planner_cost_unknown": "planner.costs.teleport",
    "passive_linkage_cannot_close": "passive.l1",
    "passive_phi_reversed": "passive.phi_deg",
}


def test_every_bad_file_is_listed():
    assert {p.stem for p in (HERE / "specs" / "planar_bad").glob("*.yaml")} == set(BAD_LOAD)
    assert {p.stem for p in (HERE / "specs" / "planar_bad_plan").glob("*.yaml")} == set(BAD_PLAN)
    assert len(BAD_LOAD) + len(BAD_PLAN) >= 20


@pytest.mark.parametrize("name", sorted(BAD_LOAD))
def test_load_rejects(name):
    with pytest.raises(SpecError) as exc:
        load_spec(HERE / "specs" / "planar_bad" / f"{name}.yaml")
    msg = str(exc.value)
    assert "\n" not in msg
    assert msg.startswith(BAD_LOAD[name] + ":"), msg


@pytest.mark.parametrize("folder,name,field", [("planar_bad", n, f) for n, f in sorted(BAD_LOAD.items())]
                         + [("planar_bad_plan", n, f) for n, f in sorted(BAD_PLAN.items())])
def test_cli_exit_2_one_line_no_output(folder, name, field, tmp_path, capsys):
    out = tmp_path / "out"
    rc = main(["plan", str(HERE / "specs" / folder / f"{name}.yaml"), "--out", str(out), "--quiet",
               "--no-figures"])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1, err
    assert err.startswith(f"chamferless: error: {field}:"), err
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # no staging leftovers either


def test_missing_file(tmp_path, capsys):
    rc = main(["plan", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "o")])
    assert rc == 2
    assert "does not exist" in capsys.readouterr().err


def test_good_spec_round_trip():
    from contacts.spec import spec_from_dict

    spec = load_spec(HERE.parent / "configs" / "planar-thesis.yaml")
    again = spec_from_dict(spec.echo())
    assert again.units == spec.units
    for attr in ("d", "D", "L", "mu", "initial_tilt", "uncertainty"):
        assert getattr(again, attr) == pytest.approx(getattr(spec, attr), rel=1e-12)


def test_units_converted_once():
    """The same peg in mm and in inches gives the same metres."""
    import yaml

    from contacts.spec import spec_from_dict

    a = spec_from_dict({"kind": "planar", "units": "in", "peg": {"width": 0.995},
                        "hole": {"width": 1.0}, "force_distance": 2.0, "mu": 0.9})
    b = spec_from_dict(yaml.safe_load("kind: planar\nunits: mm\npeg: {width: 25.273}\n"
                                      "hole: {width: 25.4}\nforce_distance: 50.8\nmu: 0.9\n"))
    assert a.d == pytest.approx(b.d, rel=1e-12)
    assert a.D == pytest.approx(b.D, rel=1e-12)
    assert a.L == pytest.approx(b.L, rel=1e-12)
