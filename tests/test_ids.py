"""One id syntax (issue 13): contacts.ids parses and formats every configuration id,
the legacy ``PEG:HOLE`` is read and normalised, and ``state --config`` takes the ids a
real plan writes, with the report's parameter letters."""

from __future__ import annotations

import json
import random

import pytest
import yaml
from conftest import ROOT, plan_shipped
from hypothesis import given, settings
from hypothesis import strategies as st

from contacts import ids
from contacts.configurations import enumerate_configurations
from contacts.errors import InputError
from contacts.thesis_labels import thesis_case, thesis_label
from planner.cli import main
from planner.spatial.graph.nodes import ENUM_KINDS, MAX_CONSTRAINTS, node_id, parse_id

SPEC = str(ROOT / "configs/thesis-3d.yaml")
PLANNER = enumerate_configurations(dim=3, kinds=ENUM_KINDS, max_contacts=MAX_CONSTRAINTS)
THESIS = enumerate_configurations(dim=3)
PLANAR = enumerate_configurations(dim=2)
CATALOGUE_IDS = sorted({c.id for c in PLANNER} | {c.id for c in THESIS})


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(CATALOGUE_IDS), st.randoms(use_true_random=False),
       st.booleans(), st.booleans())
def test_round_trip_over_catalogue_ids(cid, rnd, legacy, spaces):
    contacts = ids.parse_id(cid)
    assert ids.format_id(contacts) == cid  # the catalogue's ids are canonical
    assert ids.parse_id(ids.format_id(contacts)) == contacts
    assert node_id(parse_id(cid)) == cid
    # any order, the legacy separator and spaces all name the same configuration
    pairs = list(contacts)
    rnd.shuffle(pairs)
    sep, join = (":" if legacy else "/"), (" , " if spaces else ",")
    written = join.join(f"{p}{sep}{h}" for p, h in pairs)
    assert ids.normalise_id(written) == cid
    assert ids.parse_id(written, keep_order=True) == tuple(pairs)


def test_planar_ids_are_the_thesis_numbers():
    assert [c.id for c in PLANAR] == sorted(ids.PLANAR_IDS, key=lambda s: (int(s[0]), s))
    for c in PLANAR:
        assert ids.normalise_id(c.id) == c.id
        assert thesis_label(c.id).startswith(f"thesis Fig. 2.8, configuration {c.id}")
        assert "/" in c.type and ":" not in c.type  # contacts written as ids are
    assert ids.normalise_id("5\u2019") == "5'"
    assert "Fig. 2.14" in thesis_label("5") and "Fig. 2.13" in thesis_label("3'")


@pytest.mark.parametrize("bad, why", [
    ("SE1.BE2A:TE3", "contact type"), ("BE1:TE1", "contact type"),
    ("XX/C00", "not a peg element"), ("SE--/V++", "not a hole element"),
    ("SE--/C00,SE--/C00", "twice"), ("SE--/C00/C0w", "pairs"), ("8", "1..7"),
    ("SE--/C00,", "pairs")])
def test_bad_ids_name_field_value_and_rule(bad, why):
    with pytest.raises(InputError, match=why) as e:
        ids.parse_id(bad, "--config")
    assert str(e.value).startswith("--config: ")


def test_thesis_cases_are_labelled_in_any_order():
    from contacts.spatial.thesis_cases import CASES

    for n, case in CASES.items():
        written = ",".join(f"{p}:{h}" for p, h in reversed(case.contacts))
        assert thesis_case(written) == n
        assert thesis_label(ids.format_id(case.contacts)) == (
            f"thesis Case {n} (Fig. 3.1{n - 1})")
    assert thesis_label("SE--/C00") is None and thesis_label("inserted") is None


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    return yaml.safe_load((plan_shipped(tmp_path_factory, "thesis-3d.yaml")
                           / "report.yaml").read_text())


def test_state_takes_every_id_plan_writes(report, capsys):
    """Every state of the chosen path, given to ``state`` by its report id and its
    report position, is the pose the report gives (same letters, same contacts)."""
    states = report["chosen_path"]["states"]
    assert any("C" in s["configuration"] for s in states)  # edge-corner ids too
    for s in states:
        params = [f"{k}={v!r}" for k, v in s["position"].items()]
        assert main(["state", SPEC, "--config", s["configuration"], "--params", *params,
                     "--format", "json"]) == 0, capsys.readouterr().err
        got = json.loads(capsys.readouterr().out)
        assert got["configuration"] == s["configuration"]
        for k, v in s["angles"].items():
            assert abs(got["pose"][k] - v) < 1e-6, (s["index"], k)
    # without --params the pose is a witness of the configuration
    for cid in report["chosen_path"]["configurations"]:
        assert main(["state", SPEC, "--config", cid, "--format", "json"]) == 0, cid
        got = json.loads(capsys.readouterr().out)
        assert got["configuration"] == cid and "witness" in got["pose_note"]
    ic = report["initial_condition"]
    assert main(["state", SPEC, "--config", ic["configuration"].replace("/", ":"),
                 "--angles", *[repr(ic["pose"][k]) for k in ("tx", "ty", "tz")],
                 "--format", "json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["configuration"] == ic["configuration"]
    for k, v in ic["contact_parameters"].items():  # the report's letters, the same values
        assert abs(got["contact_parameters"][k] - v) < 1e-6, k


def test_state_qualified_parameter_names_and_thesis_names(capsys):
    """Qualified names (as in reports) work for --config and --thesis-case alike."""
    assert main(["state", SPEC, "--thesis-case", "1", "--format", "json"]) == 0
    case = json.loads(capsys.readouterr().out)
    assert case["thesis"] == "thesis Case 1 (Fig. 3.10)"
    # the thesis's b is the side edge's parameter, the report's SE--/TEy0:a
    assert case["thesis_parameters"]["b"] == "SE--/TEy0:a"
    qp = case["contact_parameters"]
    args = [f"{k}={qp[k]!r}" for k in ("SE--/TEy0:a", "BEy-/TExl:bp", "BEx-/TEx0:cp")]
    assert main(["state", SPEC, "--config", case["configuration"], "--params", *args,
                 "--format", "json"]) == 0
    got = json.loads(capsys.readouterr().out)
    for k, v in case["pose"].items():
        assert abs(got["pose"][k] - v) < 1e-9
    assert main(["state", SPEC, "--config", "SE--/C00,BEx-/C0w", "--params", "zz=1",
                 "tx=0"]) == 2
    assert capsys.readouterr().err.startswith("chamferless: error: --params.zz:")


def test_start_configuration_takes_the_legacy_separator():
    from contacts.spec import spec_from_dict
    from planner.spatial.graph.route import start_state

    raw = yaml.safe_load(open(SPEC).read())
    thesis_names = {"ap": 0.2666, "b": 0.239, "cp": 0.1478}  # letters by written position
    report_names = {"BEy-/TExl:bp": 0.2666, "SE--/TEy0:a": 0.239, "BEx-/TEx0:cp": 0.1478}
    for cid, params in (("BEy-:TExl, SE--:TEy0, BEx-:TEx0", thesis_names),
                        ("SE--/TEy0,BEy-/TExl,BEx-/TEx0", report_names),
                        ("BEy-/TExl,SE--/TEy0,BEx-/TEx0", report_names)):
        spec = spec_from_dict({**raw, "start": {"configuration": cid, "parameters": params}})
        contacts, _ = start_state(spec)
        assert node_id(contacts) == "SE--/TEy0,BEy-/TExl,BEx-/TEx0"
    with pytest.raises(InputError, match="^start.configuration: "):
        start_state(spec_from_dict({**raw, "start": {"configuration": "SE1:TE1"}}))


def test_random_permutations_of_a_long_id():
    rnd = random.Random(0)
    long = max(CATALOGUE_IDS, key=lambda c: c.count(","))
    for _ in range(20):
        parts = long.split(",")
        rnd.shuffle(parts)
        assert ids.normalise_id(",".join(parts)) == long


def test_3d_report_names_the_thesis_cases_beside_its_ids(report, tmp_path_factory):
    """The thesis pipeline's path runs through Cases 1, 2, 3 and 4; the report says so
    beside the ids (report.yaml and report.md)."""
    ch = report["chosen_path"]
    labels = dict(zip(ch["configurations"], ch["thesis"], strict=True))
    assert {thesis_case(c) for c in labels} >= {1, 2, 3, 4}
    for c, lab in labels.items():
        assert lab == thesis_label(c)
    assert report["initial_condition"]["thesis"] == "thesis Case 1 (Fig. 3.10)"
    assert all(s["thesis"] == thesis_label(s["configuration"]) for s in ch["states"])


def test_planar_exact_report_names_fig_2_8(tmp_path):
    out = tmp_path / "p"
    # exit 3: certified at the nominal robot only, not over the default envelope (issue 20)
    assert main(["plan", str(ROOT / "configs/planar-thesis.yaml"), "--out", str(out),
                 "--quiet", "--no-figures"]) == 3
    rep = yaml.safe_load((out / "report.yaml").read_text())
    ch = rep["chosen_path"]
    # the branch for starts on the top surface (configuration 1) comes first, then 3
    assert ch["configurations"][:3] == ["1", "2", "3"]
    assert ch["thesis"][0] == "thesis Fig. 2.8, configuration 1"
    assert ch["thesis"][2] == "thesis Fig. 2.8, configuration 3; equilibrium Fig. 2.13"
    assert ch["thesis"][-1] is None  # "inserted" is not a configuration
    assert rep["initial_condition"]["thesis"].startswith("thesis Fig. 2.8, configuration 3")
    assert "thesis Fig. 2.8" in (out / "report.md").read_text()


def test_a_bad_start_id_is_refused_when_the_spec_is_read():
    from contacts.errors import SpecError
    from contacts.spec import spec_from_dict

    raw = yaml.safe_load(open(SPEC).read())
    with pytest.raises(SpecError, match=r"^start.configuration: 'SE--/XX0': 'XX0' is not a "
                                        "hole element"):
        spec_from_dict({**raw, "start": {"configuration": "SE--/XX0"}})
