"""The spec schema (contacts.schema): published JSON Schema, agreement with the components."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from contacts import plausible, schema
from contacts.errors import SpecError
from contacts.spec import load_spec, spec_from_dict

ROOT = Path(__file__).resolve().parent.parent


def test_published_json_schema_is_current():
    committed = (ROOT / "docs" / "spec.schema.json").read_text(encoding="utf-8")
    assert committed == schema.json_schema_text(), \
        "regenerate: python -c 'from contacts.schema import json_schema_text as t; " \
        "print(t(), end=\"\")' > docs/spec.schema.json"
    doc = json.loads(committed)
    kinds = {s["properties"]["kind"]["const"]: s for s in doc["oneOf"]}
    assert set(kinds) == {"planar", "spatial"}
    assert set(kinds["planar"]["properties"]) >= {"planner", "passive", "simulation"}
    assert set(kinds["spatial"]["properties"]) >= {"planner", "tool", "start", "simulation"}


def test_key_lists_agree_with_the_components():
    from planner.feasibility.sim.settings import USER_KEYS
    from planner.planar.thesis.graph import DEFAULT_COSTS
    from planner.spatial.graph.heuristics import DEFAULT_WEIGHTS
    from planner.spatial.graph.route import START_FRACTIONS, THESIS_START

    assert schema.PLANAR_COSTS == tuple(DEFAULT_COSTS)
    assert schema.SPATIAL_WEIGHTS == tuple(DEFAULT_WEIGHTS)
    assert schema.SIM_KEYS == USER_KEYS == tuple(schema.SIMULATION.keys)
    assert plausible.DEFAULT_START == THESIS_START
    assert plausible.START_FRACTIONS == START_FRACTIONS


def test_every_schema_key_of_the_planner_sections_is_one_the_planner_reads():
    from planner.planar.thesis.strategy import PlannerOptions
    from planner.spatial.graph.route import Options

    base = load_spec(ROOT / "configs" / "planar-thesis.yaml").echo()
    valid = {"mf_cap": 6.0, "mf_scale": 3.0, "goal_depth": 0.9, "tol_m": 0.03, "tol_alpha": 0.002,
             "k_paths": 3, "costs": {"contact made": 2.0}, "contact_margin": 0.05,
             "min_step_margin": 1e-5}
    assert set(valid) == set(schema.PLANAR.keys["planner"].keys)
    for k, v in valid.items():
        PlannerOptions.from_spec(spec_from_dict({**base, "planner": {k: v}}))
    base3 = load_spec(ROOT / "configs" / "thesis-3d.yaml").echo()
    valid3 = {"k_paths": 2, "weights": {"step": 2.0}, "formulation": "lp", "grid": 31, "exact_grid": 11,
              "max_expansions": 100, "goal_depth": 0.02}
    assert set(valid3) == set(schema.SPATIAL.keys["planner"].keys)
    for k, v in valid3.items():
        Options.from_spec(spec_from_dict({**base3, "planner": {k: v}}))


@pytest.mark.parametrize("section,kind", [("tool", "planar"), ("start", "planar"),
                                          ("passive", "spatial"), ("initial_tilt", "spatial")])
def test_sections_of_the_other_kind_are_refused(section, kind):
    base = load_spec(ROOT / "configs" / ("planar-thesis.yaml" if kind == "planar"
                                         else "thesis-3d.yaml")).echo()
    with pytest.raises(SpecError, match=f"^{section}: .*unknown key"):
        spec_from_dict({**base, section: {} if section != "initial_tilt" else 0.2})


@pytest.mark.parametrize("hole,field", [({"clearance": 1e-300}, "hole.clearance"),
                                        ({"width": 0.995 + 1e-13}, "hole.width"),
                                        ({"clearance": 1e-9}, "hole.clearance")])
def test_hole_wider_than_peg_after_units_and_rounding(hole, field):
    base = load_spec(ROOT / "configs" / "planar-thesis.yaml").echo()
    with pytest.raises(SpecError, match=f"^{field}: "):
        spec_from_dict({**base, "hole": hole})


def test_degenerate_spatial_pegs_are_refused_naming_the_field(tmp_path, capsys):
    """force_distance 0 is refused at load; proportions the thesis's Case 1 start cannot
    hold are refused, naming the field, when that start is used (plan --start thesis)."""
    from planner.cli import main

    base = load_spec(ROOT / "configs" / "thesis-3d.yaml").echo()
    with pytest.raises(SpecError, match="^force_distance:"):
        spec_from_dict({**base, "force_distance": 0})
    for change, field in (({"force_distance": 5.0}, "force_distance"),
                          ({"peg": {"length": 0.5, "width": 1.0},
                            "hole": {"clearance": 0.005}}, "peg.length")):
        spec_from_dict({**base, **change})  # a valid spec: the planner's own start may do
        f = tmp_path / "s.yaml"
        f.write_text(yaml.safe_dump({**base, **change}))
        assert main(["plan", str(f), "--out", str(tmp_path / "o"), "--start", "thesis"]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"chamferless: error: {field}:") and err.count("\n") == 1, err
    # a start the user wrote is the planner's to check, under its own name
    spec_from_dict({**base, "force_distance": 5.0, "start": {"configuration": plausible.DEFAULT_START,
                                                             "parameters": {"ap": 0.2}}})


def test_radian_tilt_message_speaks_radians():
    base = load_spec(ROOT / "configs" / "planar-thesis.yaml").echo()
    with pytest.raises(SpecError, match=r"^initial_tilt: 20: must be in \(0, pi/2\) rad"):
        spec_from_dict({**base, "initial_tilt": 20})


def test_shipped_configs_still_load_unchanged():
    for p in sorted((ROOT / "configs").glob("*.yaml")):
        spec = load_spec(p)
        assert spec_from_dict(spec.echo()) == spec
