"""The simulated model built with ``mujoco.MjSpec`` is the model the MJCF text built before.

Until the model was built with MjSpec it was an f-string of MJCF; that generator is kept
here, only as the reference (:func:`old_model_xml`, copied unchanged).  The text printed the
scalar parameters with ``%.9g`` and positions and sizes with ``%.12g``; the MjSpec model is
given the same rounded values (``model._g9``, ``model._g12``), so the compiled arrays are
expected to be *equal*, bit for bit, and are compared with ``==`` (no tolerance).  Without
the rounding they would differ at ~1e-9 relative (damping, inertia) and the trial records
would not stay identical.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import shipped_spec

mujoco = pytest.importorskip("mujoco")

from planner.feasibility.sim.model import Geometry, build_model, geometry, model_spec  # noqa: E402
from planner.feasibility.sim.settings import SimSettings, settings_from_spec  # noqa: E402


def _v(a) -> str:
    return " ".join(f"{float(x):.12g}" for x in a)


def old_model_xml(geom: Geometry, settings: SimSettings) -> str:
    """The MJCF text the model was built from before MjSpec (reference only)."""
    c_lin, c_ang = settings.damping(geom.length_scale)
    centre, half = geom.peg_box_local()
    mass = settings.tau * c_lin
    inertia = mass * geom.length_scale ** 2 / 12
    if geom.kind == "planar":
        joints = (f'<joint name="x" type="slide" axis="1 0 0" damping="{c_lin:.9g}"/>'
                  f'<joint name="z" type="slide" axis="0 0 1" damping="{c_lin:.9g}"/>'
                  f'<joint name="q" type="hinge" axis="0 1 0" pos="0 0 {settings.centre:.12g}" '
                  f'damping="{c_ang:.9g}"/>')
    else:
        joints = (f'<joint name="x" type="slide" axis="1 0 0" damping="{c_lin:.9g}"/>'
                  f'<joint name="y" type="slide" axis="0 1 0" damping="{c_lin:.9g}"/>'
                  f'<joint name="z" type="slide" axis="0 0 1" damping="{c_lin:.9g}"/>'
                  f'<joint name="r" type="ball" pos="0 0 {settings.centre:.12g}" damping="{c_ang:.9g}"/>')
    walls = "".join(f'<geom name="{n}" type="box" pos="{_v(c)}" size="{_v(h)}"/>'
                    for n, c, h in geom.hole_boxes())
    sr = settings.solref
    return f"""<mujoco model="chamferless-{geom.kind}">
  <option timestep="{settings.dt:.9g}" integrator="implicitfast" solver="Newton" cone="elliptic"
          impratio="{settings.impratio:.9g}" noslip_iterations="{settings.noslip}" gravity="0 0 0"
          iterations="100" tolerance="1e-10"/>
  <default>
    <geom condim="3" friction="{geom.mu:.9g} 0 0" solref="{sr[0]:.9g} {sr[1]:.9g}"
          solimp="{_v(settings.solimp)}" margin="{settings.margin:.9g}"/>
  </default>
  <worldbody>
    {walls}
    <body name="peg" pos="0 0 0">
      {joints}
      <inertial pos="0 0 0" mass="{mass:.9g}" diaginertia="{inertia:.9g} {inertia:.9g} {inertia:.9g}"/>
      <geom name="peg" type="box" pos="{_v(centre)}" size="{_v(half)}"/>
      <site name="force_point" pos="0 0 0"/>
    </body>
  </worldbody>
  <actuator>
    <general name="wrench" site="force_point" gear="0 0 -1 0 0 0"/>
  </actuator>
</mujoco>
"""


def _case(name: str) -> tuple[Geometry, SimSettings]:
    """The shipped spec's geometry and settings; ``-robot``: a robot off the nominal one (a
    compliance centre above the force point, a slower loop, a longer damping length, more
    friction), so that every rounded value is a non-round number."""
    spec = shipped_spec(name=name.removesuffix("-robot"))
    g, s = geometry(spec), settings_from_spec(spec)
    if name.endswith("-robot"):
        g = dataclasses.replace(g, mu=g.mu * 1.3)
        s = s.replace(centre=0.0123456789, response_time=0.00333333333333, rot_factor=1.7)
    return g, s


CASES = ["planar-thesis", "thesis-3d", "planar-thesis-robot", "thesis-3d-robot"]

MODEL_ARRAYS = ("geom_size", "geom_pos", "geom_quat", "geom_friction", "geom_solref", "geom_solimp",
                "geom_margin", "geom_condim", "geom_type", "body_mass", "body_inertia", "body_ipos",
                "jnt_type", "jnt_axis", "jnt_pos", "dof_damping", "actuator_gear", "actuator_trntype",
                "site_pos")
OPTIONS = ("timestep", "impratio", "noslip_iterations", "iterations", "tolerance", "integrator",
           "solver", "cone", "gravity")


def _mjb(m) -> bytes:
    """MuJoCo's binary model file (every size and array of the model)."""
    buf = np.zeros(mujoco.mj_sizeModel(m), np.uint8)
    mujoco.mj_saveModel(m, None, buf)
    return buf.tobytes()


@pytest.mark.parametrize("name", CASES)
def test_the_mjspec_model_equals_the_old_mjcf_model(name):
    g, s = _case(name)
    old = mujoco.MjModel.from_xml_string(old_model_xml(g, s))
    new = build_model(g, s)
    assert (new.nq, new.nv, new.ngeom) == (old.nq, old.nv, old.ngeom)
    for key in OPTIONS:
        assert np.array_equal(getattr(new.opt, key), getattr(old.opt, key)), key
    for key in MODEL_ARRAYS:
        a, b = getattr(new, key), getattr(old, key)
        assert a.shape == b.shape and np.array_equal(a, b), key
    # and everything else: the two models' MJB files are the same bytes
    assert _mjb(new) == _mjb(old)


@pytest.mark.parametrize("name", CASES)
def test_the_written_mjcf_loads_as_the_simulated_model(name):
    """``export --mjcf`` writes the spec's ``to_xml()``; MuJoCo's writer prints 6 digits by
    default, so the export raises them (spec_xml): the file must load as exactly the model
    ``simulate`` runs."""
    from planner.feasibility.sim.export import spec_xml

    g, s = _case(name)
    loaded = mujoco.MjModel.from_xml_string(spec_xml(model_spec(g, s)))
    assert _mjb(loaded) == _mjb(build_model(g, s))


def test_without_the_precision_setting_the_file_is_written_and_says_it_is_not_exact(monkeypatch):
    """A MuJoCo without the private precision function still gets a loadable file, whose
    first line says its numbers are MuJoCo's default precision (no error, no false claim)."""
    from planner.feasibility.sim import export

    g, s = _case(CASES[0])
    exact = export.spec_xml(model_spec(g, s))
    assert not exact.startswith("<!--")
    monkeypatch.setattr(export, "_libmujoco", lambda: None)
    rough = export.spec_xml(model_spec(g, s))
    assert rough.startswith("<!-- MuJoCo ") and "not exactly" in rough.splitlines()[0]
    loaded = mujoco.MjModel.from_xml_string(rough)
    assert _mjb(loaded) != _mjb(build_model(g, s))
    assert np.allclose(loaded.geom_size, build_model(g, s).geom_size, rtol=1e-5)
