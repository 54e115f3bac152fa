"""The simulated set-up as a MuJoCo MJCF file (``chamferless export --mjcf``):
exactly the model ``simulate`` runs, written by MuJoCo from the same ``MjSpec``
(:func:`planner.feasibility.sim.model.model_spec`, ``MjSpec.to_xml``), plus a
keyframe ``start`` that puts the peg at the report's nominal start pose, so that
MuJoCo's viewer opens on the start of the strategy.  SI units, world frame as in
the simulation (hole opening in the plane z = 0, the cavity below).
"""

from __future__ import annotations

import ctypes
import math
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from planner.feasibility.sim.model import geometry, model_spec
from planner.feasibility.sim.settings import settings_from_spec

if TYPE_CHECKING:  # mujoco is the optional extra ``sim``
    import mujoco


def quaternion_of(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix, w >= 0 (MuJoCo's order)."""
    from scipy.spatial.transform import Rotation

    q = Rotation.from_matrix(np.asarray(R, float)).as_quat(scalar_first=True)
    return q if q[0] >= 0 else -q


def start_qpos(kind: str, p: np.ndarray, R: np.ndarray) -> list[float]:
    """The joint positions of a peg pose, in the model's joint order (as the driver sets them)."""
    if kind == "planar":
        return [float(p[0]), float(p[2]), math.atan2(R[0, 2], R[0, 0])]
    return [*map(float, p), *map(float, quaternion_of(np.asarray(R)))]


def mjcf(rep) -> str:
    """The MJCF text of a loaded plan report (:func:`report_io.load_report`)."""
    geom = geometry(rep.spec, rep.goal_depth)
    spec = model_spec(geom, settings_from_spec(rep.spec))
    # 12 significant digits, as the pose was always written (the driver sets the exact pose)
    qpos = [float(f"{v:.12g}") for v in start_qpos(rep.kind, *rep.start)]
    spec.add_key(name="start", qpos=qpos)
    head = (f"<!-- chamferless: {rep.spec.name or rep.kind} set-up from {rep.path.name}; "
            "SI units; keyframe 'start' is the report's nominal start pose -->\n")
    return head + spec_xml(spec)


# Significant digits of the numbers in the written MJCF: every number the model spec holds has
# at most 12 (model.py rounds them so), so 12 digits write each one exactly.
XML_DIGITS = 12


def spec_xml(spec: mujoco.MjSpec) -> str:
    """``spec.to_xml()``, with its numbers written to :data:`XML_DIGITS` digits, checked to load
    back (``MjModel.from_xml_string``) as exactly the model ``spec.compile()`` gives.

    Why: MuJoCo's XML writer prints 6 significant digits by default, which would make the file
    differ from the simulated model at ~1e-6 relative (the damping, the inertia, the 3-D hole's
    sizes).  Its precision is set through ``_mjPRIVATE__set_xml_precision``, exported by
    libmujoco but not bound in Python.  Where a MuJoCo lacks it (the check finds the file is
    not the simulated model) the file is still written, at MuJoCo's own precision, and its
    first line says so: a model a user can load, and no silent claim that it is exact."""
    import mujoco

    model = spec.compile()  # MuJoCo 3.3 writes only a compiled spec
    with _xml_digits(XML_DIGITS):
        text = spec.to_xml()
    if _mjb(mujoco.MjModel.from_xml_string(text)) != _mjb(model):
        text = (f"<!-- MuJoCo {mujoco.__version__} wrote this file's numbers to its default "
                "precision: it matches the simulated model to about 6 significant digits, "
                "not exactly -->\n" + text)
    return text


def _mjb(model: mujoco.MjModel) -> bytes:
    """The model as MuJoCo's binary MJB (every array and size): equal bytes, equal models."""
    import mujoco

    buf = np.zeros(mujoco.mj_sizeModel(model), np.uint8)
    mujoco.mj_saveModel(model, None, buf)
    return buf.tobytes()


@contextmanager
def _xml_digits(digits: int) -> Iterator[None]:
    """MuJoCo's XML writer prints ``digits`` significant digits inside the block (the setting
    is thread-local in libmujoco, and ``to_xml`` runs in the calling thread)."""
    lib = _libmujoco()
    if lib is None:  # the check in spec_xml reports it if the default precision is not enough
        yield
        return
    before = lib._mjPRIVATE__get_xml_precision()
    lib._mjPRIVATE__set_xml_precision(digits)
    try:
        yield
    finally:
        lib._mjPRIVATE__set_xml_precision(before)


def _libmujoco() -> ctypes.CDLL | None:
    """The libmujoco the Python bindings load (the same file, so the same loaded library and
    its precision setting), with the precision functions typed; None where it is not found."""
    import mujoco

    folder = Path(mujoco.__file__).parent
    for path in sorted(folder.iterdir()):
        if path.name.startswith("libmujoco.") or path.name == "mujoco.dll":
            try:
                lib = ctypes.CDLL(str(path))
                get, put = lib._mjPRIVATE__get_xml_precision, lib._mjPRIVATE__set_xml_precision
            except (OSError, AttributeError):
                continue
            # int get(void), void set(int): so in libmujoco since 2.2.1 (xml_numeric_format.h)
            get.restype, get.argtypes = ctypes.c_int, []
            put.restype, put.argtypes = None, [ctypes.c_int]
            return lib
    return None
