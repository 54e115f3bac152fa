"""Hard input, round 3 (issue 22): each reproducer gives exit 2 and one line naming the field."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from contacts.errors import InputError
from planner.cli import main

ROOT = Path(__file__).resolve().parents[1]


def _one_line(capsys, prefix: str) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("chamferless: error: " + prefix), err
    assert "\n" not in err and "Traceback" not in err
    return err


def test_an_empty_list_element_in_vary_is_refused(tmp_path, capsys):
    out = tmp_path / "sw"
    assert main(["sweep", "planar-thesis", "--vary", "mu=0.3,,0.5", "--trials", "0", "-o", str(out),
                 "--quiet"]) == 2
    _one_line(capsys, "--vary: '0.3,,0.5': list has an empty value")
    assert not out.exists() and not Path(str(out) + ".partial").exists()


def _spatial(tmp_path, extra: dict) -> Path:
    raw = yaml.safe_load((ROOT / "configs" / "thesis-3d.yaml").read_text())
    raw.update(extra)
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(raw))
    return p


def test_a_planar_only_controller_field_is_refused_in_a_spatial_spec(tmp_path, capsys):
    spec = _spatial(tmp_path, {"controller": {"rotational_damping_length_range": [1, 2]}})
    assert main(["plan", str(spec), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    _one_line(capsys, "controller.rotational_damping_length_range:")
    assert not (tmp_path / "o").exists()


def test_the_controller_reader_refuses_it_too():
    """Specs built in Python (planner.api) are read by the same reader."""
    from contacts.controller import controller_values
    from contacts.shipped import resolve
    from contacts.spec import load_spec

    spec = load_spec(resolve("thesis-3d"))
    spec.extra["controller"] = {"rotational_damping_length_range": [1, 2]}
    with pytest.raises(InputError, match="^controller.rotational_damping_length_range: "):
        controller_values(spec)


def test_an_unknown_start_parameter_names_the_spec_field(tmp_path, capsys):
    spec = _spatial(tmp_path, {"start": {"configuration": "SE--/C00", "parameters": {"nosuch": 1}}})
    assert main(["plan", str(spec), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = _one_line(capsys, "start.parameters.nosuch: 1: is not a length parameter")
    assert "independent" not in err
