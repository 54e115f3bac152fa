"""The strict, bounded YAML reader (contacts.yaml_strict), including a fuzz of >= 10^4 inputs."""

from __future__ import annotations

import math

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from contacts import yaml_strict
from contacts.errors import InputError, SpecError, short
from contacts.spec import spec_from_dict
from contacts.yaml_strict import loads

FUZZ = settings(max_examples=6000, deadline=None, derandomize=True, database=None,
                suppress_health_check=list(HealthCheck))


def test_c_loader_is_used_where_available():
    assert yaml_strict.Loader is getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@pytest.mark.parametrize("text,value", [
    ("1e-3", 0.001), ("1E3", 1000.0), ("-2.5e+2", -250.0), (".5", 0.5), ("1.", 1.0), ("7", 7),
    ("0x1F", 31), ("0o17", 15), ("1:30", "1:30"), ("0b11", "0b11"), ("yes", "yes"), ("on", "on"),
    ("true", True), ("False", False), ("~", None), ("null", None), (".inf", math.inf),
    ("-.Inf", -math.inf), ("1_000", "1_000"), ("'1.5'", "1.5"), ("!!float 3", 3.0), ("!!str 3", "3"),
])
def test_numbers_and_scalars_follow_yaml_1_2(text, value):
    assert loads(f"v: {text}\n") == {"v": value}


def test_nan_is_a_float():
    assert math.isnan(loads("v: .nan\n")["v"])


@pytest.mark.parametrize("text,field,words", [
    ("a: 1\nb: 2\na: 3\n", "a", "duplicate key (lines 1 and 3)"),
    ("p:\n  w: 1\n  w: 2\n", "p.w", "duplicate key (lines 2 and 3)"),
    ("a: &x 1\nb: *x\n", "a", "anchors are not accepted"),
    ("v: " + "9" * 400 + "\n", "v", "more than 30 digits"),
    ("v: " + "9" * 5000 + "\n", "v", "more than 30 digits"),
    ("v: !!python/name:os.system x\n", "v", "tag is not accepted"),
    ("v: " + "[" * 40 + "]" * 40 + "\n", "v[0]", "nesting deeper than 32"),
    ("a: 1\n---\nb: 2\n", "spec", "more than one YAML document"),
    ("a: [1\n", "spec", "is not valid YAML"),
    ("? [1]\n: 2\n", "spec", "key must be a scalar"),
])
def test_refusals_name_the_field(text, field, words):
    with pytest.raises(SpecError) as exc:
        loads(text)
    msg = str(exc.value)
    assert msg.startswith(field) and words in msg and "\n" not in msg, msg


def test_alias_bomb_refused_and_expanded_with_a_bound_when_allowed():
    bomb = "a: &a [1,1,1,1,1,1,1,1,1]\n" + "".join(
        f"{c}: &{c} [*{p},*{p},*{p},*{p},*{p},*{p},*{p},*{p},*{p}]\n"
        for p, c in zip("abcdefgh", "bcdefghi", strict=True))
    with pytest.raises(SpecError, match="anchors are not accepted"):
        loads(bomb)
    with pytest.raises(SpecError, match="aliases expand to more than"):
        loads(bomb, aliases=True, max_nodes=100_000)
    shared = loads("a: &x [1, 2]\nb: *x\n", aliases=True)
    assert shared == {"a": [1, 2], "b": [1, 2]}


def test_size_limit_checked_before_parsing(tmp_path):
    p = tmp_path / "big.yaml"
    with p.open("w") as fh:
        fh.write("kind: planar\n")
        for _ in range(50):
            fh.write("#" + "x" * 999_999 + "\n")
    with pytest.raises(SpecError, match="larger than 1000000 bytes"):
        yaml_strict.load_file(p)


def test_messages_cut_values_before_formatting():
    huge = list(range(10 ** 6))
    for v in (huge, "x" * 10 ** 7, 10 ** 5000, {i: i for i in range(10 ** 5)}, [[[[[[1]]]]]]):
        text = short(v)
        assert len(text) <= 60, text
        assert len(str(InputError("f", v, "r"))) < 80
    assert short(0.5) == "0.5" and short("ab") == "'ab'" and short(None) == "None"


def test_input_error_survives_pickling_and_a_pool():
    import pickle
    from concurrent.futures import ProcessPoolExecutor

    e = pickle.loads(pickle.dumps(SpecError("peg.width", [1, 2], "must be a number")))
    assert type(e) is SpecError and str(e) == "peg.width: [1, 2]: must be a number"
    with ProcessPoolExecutor(1) as pool:
        fut = pool.submit(_raise_input_error, 3)
        with pytest.raises(InputError, match="trial: 3: worker"):
            fut.result()
        assert pool.submit(pow, 2, 5).result() == 32  # the pool survived


def _raise_input_error(i):
    raise InputError("trial", i, "worker refused it")


# ----------------------------------------------------------------------------- fuzz
YAMLISH = st.text(alphabet=st.sampled_from(list("ab:-[]{},&*!?|>'\"#%@`~.019eE+ \n\t\\x_")),
                  max_size=60)


@FUZZ
@given(YAMLISH)
def test_fuzz_loader_on_yaml_like_text(text):
    try:
        loads(text)
    except SpecError as exc:
        assert "\n" not in str(exc) and len(str(exc)) < 400


SCALARS = st.one_of(st.none(), st.booleans(), st.integers(-10 ** 12, 10 ** 12),
                    st.floats(allow_nan=False, allow_infinity=False),
                    st.text(alphabet="abcdefghijklmnopqrstuvwxyz_", min_size=1, max_size=8)
                    .filter(lambda s: s not in ("null", "true", "false", "y", "n")))
DOCS = st.recursive(SCALARS, lambda kids: st.one_of(
    st.lists(kids, max_size=4),
    st.dictionaries(st.text(alphabet="abcdefghij", min_size=1, max_size=5), kids, max_size=4)),
    max_leaves=20)


@settings(max_examples=3000, deadline=None, derandomize=True, database=None,
          suppress_health_check=list(HealthCheck))
@given(DOCS)
def test_fuzz_round_trip_of_plain_data(doc):
    assert loads(yaml.safe_dump(doc)) == doc


BASE = {"kind": "planar", "units": "in", "peg": {"width": 0.995}, "hole": {"width": 1.0},
        "force_distance": 2.0, "mu": 0.9, "initial_tilt": 0.2}
FIELDS = ["units", "peg", "hole", "force_distance", "mu", "initial_tilt", "uncertainty",
          "angle_units", "planner", "passive", "simulation", "tool", "start", "name", "colour"]
VALUES = st.one_of(SCALARS, st.floats(), st.lists(st.floats(), max_size=3),
                   st.dictionaries(st.sampled_from(["width", "clearance", "l1", "mf_cap", "force",
                                                    "tol_alpha", "k_paths", "x"]),
                                   st.one_of(st.floats(), st.integers(), st.text(max_size=3)),
                                   max_size=3))


@settings(max_examples=1500, deadline=None, derandomize=True, database=None,
          suppress_health_check=list(HealthCheck))
@given(st.dictionaries(st.sampled_from(FIELDS), VALUES, max_size=3),
       st.sampled_from(["planar", "spatial"]))
def test_fuzz_schema_on_mutated_specs(changes, kind):
    data = {**BASE, "kind": kind, **changes}
    if kind == "spatial":
        data.setdefault("peg", {"length": 1.25, "width": 1.0})
    try:
        spec = spec_from_dict(data)
    except SpecError as exc:
        assert "\n" not in str(exc)
        return
    for v in (spec.d, spec.D, spec.L, spec.mu) if kind == "planar" else (spec.l, spec.w, spec.L):
        assert math.isfinite(v)
