"""Validation of the spatial spec (issue 3, item 1)."""

from pathlib import Path

import pytest

from contacts.errors import SpecError
from contacts.spec import SpatialSpec, load_spec

HERE = Path(__file__).parent
BAD = sorted((HERE / "specs" / "spatial_bad").glob("*.yaml"))


def test_thesis_spec_loads_in_metres():
    spec = load_spec(HERE.parent / "configs" / "thesis-3d.yaml")
    assert isinstance(spec, SpatialSpec)
    assert spec.units == "in"
    assert spec.to_display(spec.l) == pytest.approx(1.250)
    assert spec.to_display(spec.wp) == pytest.approx(1.005)
    assert spec.l == pytest.approx(1.25 * 0.0254)
    assert spec.mu == 0.5


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_bad_spatial_specs_raise_one_line(path):
    with pytest.raises(SpecError) as exc:
        load_spec(path)
    msg = str(exc.value)
    assert "\n" not in msg and ":" in msg


def test_there_are_bad_specs():
    assert len(BAD) >= 6
