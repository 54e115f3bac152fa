"""Spatial kinematics of the rectangular peg and hole (thesis §3.3.3, §3.5.1).

Frames and conventions
----------------------
*Peg frame* (Fig. 3.9): origin on the peg axis at ``L`` above the bottom face,
``z`` up the axis, ``x`` along ``l``, ``y`` along ``w``; bottom face ``z = -L``.
*Hole frame*: origin at the top corner ``C00``, ``z'`` up out of the hole,
opening ``[0, l'] x [0, w']`` at ``z' = 0``.

As in the thesis the *hole moves around the peg* and everything is expressed in
peg coordinates: a hole point ``R'`` is the peg point ``R = C R' + R0`` (3.35),
with ``C = ROT(z', tz) ROT(y', ty) ROT(x', tx)`` (3.36-3.41) and
``R0 = (Rx, Ry, Rz)``.  Angles in radians, lengths in metres (the spec's
lengths; :meth:`Pose.display` converts back to the spec's units).

A configuration is a tuple of contacts ``(peg element, hole element)`` using the
element names of :mod:`contacts.elements`.  Each contact point is written with
the linear *contact parameters* of the thesis: a point on an element is
``p0 + E s`` where ``p0`` is the element's reference end and ``s`` the distance
(s) from it (see :func:`element_frame` for the reference ends; they reproduce
the thesis's ``a, b, c, a', b', c', d', e'``).  A contact imposes
``C (q0 + G t) + R0 - (p0 + E s) = 0`` (three scalar equations).  For an
edge-edge contact this says that the two edge lines meet, for a vertex-face
contact that the vertex lies on the face's plane, for an edge-corner contact
that the corner lies on the edge.  The unknowns are
``x = (tx, ty, tz, Rx, Ry, Rz, s_1, t_1, s_2, t_2, ...)``; the number of
degrees of freedom is ``len(x) - 3 n`` and exactly that many unknowns must be
given as independent (angles or contact parameters); Newton iteration with
the exact (analytic) Jacobian solves for the rest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from contacts import ids
from contacts.errors import InputError, MechanicsError
from contacts.spatial.rotation import rpy_matrix, rpy_partials  # noqa: F401 (poses are RPY)

if TYPE_CHECKING:  # annotations only: the spec module itself uses kinematics (plausibility)
    from contacts.elements import Element, Geom
    from contacts.spec import SpatialSpec

ANGLE_NAMES = ("tx", "ty", "tz")
R0_NAMES = ("Rx", "Ry", "Rz")
POSE_NAMES = ANGLE_NAMES + R0_NAMES
# Letters given to the contacts, in order, for their parameters (thesis style:
# contact k has peg parameter ``k`` and hole parameter ``k'`` written ``kp``).
LETTERS = "abcdefghijk"


# --------------------------------------------------------------------------- rotation
@dataclass(frozen=True)
class ElementFrame:
    """An element as an affine set ``p0 + E s`` in its own body's frame.

    ``E`` has one column per parameter (unit vectors); ``lower``/``upper`` give
    the extent of each parameter (``inf`` for the unbounded side edges and the
    depth of the hole's faces).  ``material`` holds the outward normals of the
    faces of the solid that meet at the element (peg faces for peg elements;
    for hole elements, faces of the hole's material: ``+z'`` for the top and
    the inward normal of the wall, which points out of the material into the
    opening).  They fix the sense of the contact normals ("into the peg").
    """

    name: str
    body: str  # "peg" | "hole"
    kind: str  # "vertex" | "edge" | "face" | "corner"
    p0: np.ndarray
    E: np.ndarray  # 3 x dim
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    material: tuple[np.ndarray, ...]

    @property
    def dim(self) -> int:
        return self.E.shape[1]

    @property
    def direction(self) -> np.ndarray:
        """Unit direction of an edge (its single column)."""
        return self.E[:, 0]

    def point(self, s) -> np.ndarray:
        return self.p0 + self.E @ np.asarray(s, dtype=float).reshape(self.dim)


_X, _Y, _Z = np.eye(3)


def _peg_element_frame(name: str, e: Element, g: Geom) -> ElementFrame:
    """The frame of a peg element: a bottom vertex, a bottom or side edge, or a face."""
    sig = e.sig
    if e.kind == "V":
        mat = (sig[0] * _X, sig[1] * _Y, -_Z)
        return ElementFrame(name, "peg", "vertex", g.p.copy(), np.zeros((3, 0)), (), (), mat)
    if e.kind == "BE":
        side = _X * sig[0] + _Y * sig[1]
        p0 = g.at(g.s1)
        return ElementFrame(name, "peg", "edge", p0, (-g.u).reshape(3, 1), (0.0,),
                            (g.s1 - g.s0,), (side, -_Z))
    if e.kind == "SE":
        return ElementFrame(name, "peg", "edge", g.p.copy(), g.u.reshape(3, 1), (0.0,),
                            (g.s1 - g.s0,), (sig[0] * _X, sig[1] * _Y))
    # F or FB
    p0 = g.p + g.u_ext[0] * g.u + g.v_ext[0] * g.v
    return ElementFrame(name, "peg", "face", p0, np.column_stack([g.u, g.v]), (0.0, 0.0),
                        (g.u_ext[1] - g.u_ext[0], g.v_ext[1] - g.v_ext[0]), (g.n,))


def _hole_element_frame(name: str, e: Element, g: Geom, geom: dict[str, Geom]) -> ElementFrame:
    """The frame of a hole element: a top corner, a top edge, a side face or the top surface."""
    from contacts import elements as el

    sig = e.sig
    if e.kind == "C":
        walls = (_X if sig[0] < 0 else -_X, _Y if sig[1] < 0 else -_Y)
        return ElementFrame(name, "hole", "corner", g.p.copy(), np.zeros((3, 0)), (), (),
                            (_Z,) + walls)
    if e.kind in ("TE", "S"):
        wall = geom[el.face_of(name).name if e.kind == "TE" else name].n
        d = np.cross(wall, _Z)
        length = g.s1 - g.s0 if e.kind == "TE" else g.u_ext[1] - g.u_ext[0]
        a, b = (g.at(g.s0), g.at(g.s1)) if e.kind == "TE" else (
            g.p + g.u_ext[0] * g.u, g.p + g.u_ext[1] * g.u)
        p0 = a if float(d @ (b - a)) > 0 else b
        if e.kind == "TE":
            return ElementFrame(name, "hole", "edge", p0, d.reshape(3, 1), (0.0,), (length,),
                                (_Z, wall))
        return ElementFrame(name, "hole", "face", p0, np.column_stack([d, -_Z]), (0.0, 0.0),
                            (length, math.inf), (wall,))
    # T
    return ElementFrame(name, "hole", "face", np.zeros(3), np.column_stack([_X, _Y]),
                        (-math.inf, -math.inf), (math.inf, math.inf), (_Z,))


def element_frame(name: str, spec: SpatialSpec) -> ElementFrame:
    """Geometry (from :func:`contacts.elements.spatial_geometry`) and parameter convention.

    The geometry and names are the element model's; this adds the thesis's
    choice of reference end and sense for each contact parameter, so that the
    parameters come out with their printed meaning (Fig. 3.14, Appendix A):

    * peg bottom edges run from their end of larger coordinate towards the
      smaller: ``BEy-`` from ``V+-`` along ``-x`` (``x = l/2 - a``),
      ``BEx-`` from ``V-+`` along ``-y`` (``y = w/2 - c``); ``BEy+`` from
      ``V++`` along ``-x``; ``BEx+`` from ``V++`` along ``-y``;
    * peg side edges run up from the bottom vertex (``z = b - L``);
    * hole top edges run counter-clockwise seen from above from their first
      corner: ``TEy0`` from ``C00`` along ``+x'`` (``x' = b'``), ``TExl`` from
      ``Cl0`` along ``+y'`` (``y' = a'``), ``TEyw`` from ``Clw`` along
      ``-x'``, ``TEx0`` from ``C0w`` along ``-y'`` (``y' = w' - c'``);
    * hole side faces: first parameter along their top edge (same sense), the
      second the depth below the top (``-z'``): ``Syw`` is ``(l' - d', w', -e')``;
    * peg faces: from their corner of least coordinates along the element
      model's ``u``, ``v``; the hole's top surface ``T``: ``(x', y')``.
    """
    from contacts import elements as el

    geom = el.spatial_geometry(spec)
    if name not in geom:
        raise InputError("contact element", name, "is not a spatial element name "
                         f"({', '.join(sorted(geom))})")
    e = el.element(name)
    g = geom[name]
    if e.kind in ("V", "BE", "SE", "F", "FB"):
        return _peg_element_frame(name, e, g)
    if e.kind in ("C", "TE", "S", "T"):
        return _hole_element_frame(name, e, g, geom)
    raise InputError("contact element", name, f"kind {e.kind} has no kinematic model")


# --------------------------------------------------------------------------- contacts
@dataclass(frozen=True)
class ContactModel:
    """One contact: its two elements and the names of its parameters."""

    peg: ElementFrame
    hole: ElementFrame
    peg_names: tuple[str, ...]
    hole_names: tuple[str, ...]

    @property
    def kind(self) -> str:
        kinds = {self.peg.kind, self.hole.kind}
        if kinds == {"edge"}:
            return "edge-edge"
        if self.peg.kind == "vertex" and self.hole.kind == "face":
            return "vertex-face"
        if self.peg.kind == "edge" and self.hole.kind == "corner":
            return "edge-corner"
        if self.peg.kind == "face" and self.hole.kind == "corner":
            return "face-corner"
        return f"{self.peg.kind}-{self.hole.kind}"

    @property
    def constraints(self) -> int:
        """Degrees of constraint: 3 equations less the contact's own parameters."""
        return 3 - self.peg.dim - self.hole.dim


def _default_names(k: int, peg: ElementFrame, hole: ElementFrame):
    letter = LETTERS[k]
    if peg.dim + hole.dim <= 2 and peg.dim <= 1 and hole.dim <= 1:
        return ((letter,) if peg.dim else ()), ((letter + "p",) if hole.dim else ())
    pn = tuple(f"{letter}{i + 1}" for i in range(peg.dim))
    hn = tuple(f"{letter}p{i + 1}" for i in range(hole.dim))
    return pn, hn


@dataclass(frozen=True)
class Configuration3D:
    """A tuple of contacts plus the spec; knows its unknowns and equations."""

    spec: SpatialSpec
    contacts: tuple[ContactModel, ...]

    @property
    def param_names(self) -> tuple[str, ...]:
        out: list[str] = []
        for c in self.contacts:
            out += list(c.peg_names) + list(c.hole_names)
        return tuple(out)

    @property
    def unknowns(self) -> tuple[str, ...]:
        return POSE_NAMES + self.param_names

    @property
    def dof(self) -> int:
        return len(self.unknowns) - 3 * len(self.contacts)

    # The residual and its exact Jacobian: the constraint equations of 3.43-3.51
    # generalised to any contact list.
    def residual(self, x: np.ndarray) -> np.ndarray:
        C = rpy_matrix(*x[:3])
        r0 = x[3:6]
        out = np.empty(3 * len(self.contacts))
        k = 6
        for i, c in enumerate(self.contacts):
            s = x[k:k + c.peg.dim]
            k += c.peg.dim
            t = x[k:k + c.hole.dim]
            k += c.hole.dim
            out[3 * i:3 * i + 3] = C @ c.hole.point(t) + r0 - c.peg.point(s)
        return out

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        C = rpy_matrix(*x[:3])
        dC = rpy_partials(*x[:3])
        J = np.zeros((3 * len(self.contacts), len(x)))
        k = 6
        for i, c in enumerate(self.contacts):
            rows = slice(3 * i, 3 * i + 3)
            s = x[k:k + c.peg.dim]
            t = x[k + c.peg.dim:k + c.peg.dim + c.hole.dim]
            q = c.hole.point(t)
            for a in range(3):
                J[rows, a] = dC[a] @ q
            J[rows, 3:6] = np.eye(3)
            J[rows, k:k + c.peg.dim] = -c.peg.E
            k += c.peg.dim
            J[rows, k:k + c.hole.dim] = C @ c.hole.E
            k += c.hole.dim
            del s
        return J


def build_configuration(contacts, spec: SpatialSpec, names=None) -> Configuration3D:
    """Build the kinematic model of a contact list.

    ``contacts`` is a sequence of ``(peg element, hole element)`` name pairs,
    or an object with a ``contacts`` attribute holding them (the enumerator's
    configuration objects).  ``names`` optionally gives, per contact, the pair
    ``(peg parameter names, hole parameter names)`` (the thesis cases use it
    for ``nc``, ``d'``, ``e'``).
    """
    if hasattr(contacts, "contacts"):
        contacts = contacts.contacts
    contacts = tuple(contacts)
    if not 1 <= len(contacts) <= len(LETTERS):
        raise InputError("contacts", len(contacts), f"must hold 1..{len(LETTERS)} contacts")
    models = []
    for k, pair in enumerate(contacts):
        if len(pair) != 2:
            raise InputError("contacts", pair, "each contact is a (peg element, hole element) pair")
        peg, hole = element_frame(str(pair[0]), spec), element_frame(str(pair[1]), spec)
        if peg.body != "peg":
            raise InputError("contact peg element", pair[0], "must be an element of the peg")
        if hole.body != "hole":
            raise InputError("contact hole element", pair[1], "must be an element of the hole")
        if peg.dim + hole.dim > 2:
            raise InputError("contact", pair, "face-face and edge-face contacts are not modelled")
        if peg.dim + hole.dim == 0:
            raise InputError("contact", pair, "vertex-corner contacts are not modelled")
        pn, hn = _default_names(k, peg, hole)
        if names is not None and names[k] is not None:
            pn, hn = tuple(names[k][0]), tuple(names[k][1])
            if len(pn) != peg.dim or len(hn) != hole.dim:
                raise InputError("names", names[k], "must match the elements' parameter counts")
        models.append(ContactModel(peg, hole, pn, hn))
    cfg = Configuration3D(spec, tuple(models))
    if len(set(cfg.unknowns)) != len(cfg.unknowns):
        raise InputError("names", cfg.param_names, "parameter names must be distinct")
    if cfg.dof < 1:
        raise MechanicsError(f"contacts {contacts}: {cfg.dof} degrees of freedom; "
                             "the peg cannot move (at least one is needed)")
    return cfg


def qualified_names(cfg: Configuration3D) -> dict[str, str]:
    """Each contact parameter's name in ``cfg`` -> its name in every report,
    ``PEG/HOLE:NAME`` with NAME the default letter of the contact's position in the
    canonical id (:mod:`contacts.ids`).  ``cfg`` may be built in another order or
    with the thesis's names (Appendix C); the report's name is the same for all."""
    order = ids.canonical((c.peg.name, c.hole.name) for c in cfg.contacts)
    out = {}
    for c in cfg.contacts:
        k = order.index((c.peg.name, c.hole.name))
        pn, hn = _default_names(k, c.peg, c.hole)
        cid = ids.format_contact(c.peg.name, c.hole.name)
        for mine, std in zip(c.peg_names + c.hole_names, pn + hn, strict=True):
            out[mine] = f"{cid}:{std}"
    return out


# --------------------------------------------------------------------------- pose
@dataclass(frozen=True)
class Pose:
    """A solved pose of a configuration: all unknowns, in metres and radians."""

    config: Configuration3D
    x: np.ndarray
    independent: tuple[str, ...]
    residual_norm: float
    valid: bool = True
    violations: tuple[str, ...] = field(default=())

    @property
    def values(self) -> dict[str, float]:
        return {n: float(v) for n, v in zip(self.config.unknowns, self.x, strict=False)}

    def __getitem__(self, name: str) -> float:
        return self.values[name]

    @property
    def angles(self) -> np.ndarray:
        return self.x[:3].copy()

    @property
    def R0(self) -> np.ndarray:
        return self.x[3:6].copy()

    @property
    def C(self) -> np.ndarray:
        return rpy_matrix(*self.x[:3])

    def contact_params(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        k = 6
        for j, c in enumerate(self.config.contacts):
            s = self.x[k:k + c.peg.dim]
            t = self.x[k + c.peg.dim:k + c.peg.dim + c.hole.dim]
            if j == i:
                return s.copy(), t.copy()
            k += c.peg.dim + c.hole.dim
        raise IndexError(i)

    def points_peg(self) -> np.ndarray:
        """Contact points in peg coordinates (the peg element's point), n x 3."""
        return np.array([c.peg.point(self.contact_params(i)[0])
                         for i, c in enumerate(self.config.contacts)])

    def points_hole(self) -> np.ndarray:
        """Contact points in hole coordinates (the hole element's point), n x 3."""
        return np.array([c.hole.point(self.contact_params(i)[1])
                         for i, c in enumerate(self.config.contacts)])

    def display(self) -> dict[str, float]:
        """Values in the spec's units (angles stay radians)."""
        sc = self.config.spec.scale
        return {n: (v if n in ANGLE_NAMES else v / sc) for n, v in self.values.items()}


def check_validity(config: Configuration3D, x: np.ndarray, tol: float | None = None
                   ) -> tuple[str, ...]:
    """Why a pose is not physically valid (empty tuple if it is).

    Every contact point must lie within its elements' extents and the peg must
    not penetrate the hole's material (the solid ``z' <= 0`` outside the
    opening ``[0, l'] x [0, w']``; the hole is taken as infinitely deep).
    ``tol`` defaults to 1e-9 of the peg length.
    """
    spec = config.spec
    tol = 1e-9 * spec.l if tol is None else tol
    out: list[str] = []
    k = 6
    for i, c in enumerate(config.contacts):
        for el, names in ((c.peg, c.peg_names), (c.hole, c.hole_names)):
            for j, n in enumerate(names):
                v = x[k + j]
                if v < el.lower[j] - tol or v > el.upper[j] + tol:
                    out.append(f"contact {i + 1} ({c.peg.name}/{c.hole.name}): "
                               f"{n} = {v / spec.scale:.6g} {spec.units} outside its element")
            k += el.dim
    out += _penetration(spec, rpy_matrix(*x[:3]), x[3:6], tol)
    return tuple(out)


def _penetration(spec: SpatialSpec, C: np.ndarray, r0: np.ndarray, tol: float) -> list[str]:
    # Peg vertices and edge crossings of the plane z' = -tol, in hole coordinates.  The
    # part of the (convex) peg below it is convex, so it lies inside the (convex) opening
    # prism iff all of its vertices do.  The plane is tol below the rim, not at it: a
    # vertex *on* the top face (V/T, within tol of z' = 0) touches the material, it does
    # not penetrate it, wherever it is outside the opening.
    l, w, L = spec.l, spec.w, spec.L
    lev = -tol
    bottom = np.array([[sx * l / 2, sy * w / 2, -L] for sx in (1, -1) for sy in (1, -1)])
    to_hole = lambda p: C.T @ (p - r0)  # noqa: E731
    hb = np.array([to_hole(p) for p in bottom])
    up = C.T @ _Z  # peg axis in hole coordinates
    pts = [p for p in hb if p[2] < lev]
    if up[2] <= 1e-12:
        return ["the peg axis points down into the hole's top plane"]
    for p in hb:  # side edges going up from the bottom vertices
        if p[2] < lev:
            pts.append(p + up * ((lev - p[2]) / up[2]))
    order = [0, 1, 3, 2]  # around the bottom face
    for a, b in zip(order, order[1:] + order[:1], strict=False):
        pa, pb = hb[a], hb[b]
        if (pa[2] < lev) != (pb[2] < lev):
            u = (pa[2] - lev) / (pa[2] - pb[2])
            pts.append(pa + u * (pb - pa))
    for p in pts:
        if p[0] < -tol or p[0] > spec.lp + tol or p[1] < -tol or p[1] > spec.wp + tol:
            return ["the peg penetrates the hole's material"]
    return []


_SEED_ANGLES = (
    (0.0, 0.0, 0.0), (-0.2, 0.15, -0.1), (-0.1, 0.1, -0.05), (0.2, -0.15, 0.1),
    (-0.2, -0.15, 0.1), (0.2, 0.15, -0.1), (0.05, 0.05, 0.05), (-0.05, -0.05, -0.05),
    (-0.3, 0.1, -0.2), (0.1, -0.3, 0.2),
)


def _check_independent(config: Configuration3D, independent: dict) -> None:
    """Refuse independent unknowns that are not the configuration's, not finite, or too few or many."""
    unknowns = config.unknowns
    for k, v in independent.items():
        if k not in unknowns:
            raise InputError("independent", k, f"is not an unknown of this configuration "
                             f"({', '.join(unknowns)})")
        if not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"independent.{k}", v, "must be a finite number")
    if len(independent) != config.dof:
        raise InputError("independent", sorted(independent),
                         f"need exactly {config.dof} independent unknowns (the configuration's "
                         f"degrees of freedom) of {', '.join(unknowns)}")


def _no_pose(config: Configuration3D, independent: dict, best_invalid: Pose | None,
             singular: bool) -> MechanicsError:
    """Why no start gave a pose: the first invalid one's violation, a singular Jacobian, or none."""
    what = ", ".join(f"{k}={v:.6g}" for k, v in independent.items())
    names_ = ids.format_id([(c.peg.name, c.hole.name) for c in config.contacts])
    if best_invalid is not None:
        return MechanicsError(f"{names_} at {what}: no valid pose "
                              f"({best_invalid.violations[0]})")
    if singular:
        return MechanicsError(f"{names_} at {what}: the constraint Jacobian is singular; "
                              "these unknowns cannot be chosen independently here")
    return MechanicsError(f"{names_} at {what}: no pose satisfies the contact constraints")


def solve_pose(config, spec: SpatialSpec | None = None, independent: dict | None = None, *,
               guess: dict | None = None, names=None, tol: float = 1e-13,
               max_iter: int = 50, require_valid: bool = True) -> Pose:
    """Solve the dependent pose unknowns given ``dof`` independent ones.

    ``config`` is a :class:`Configuration3D` or a contact list (then ``spec``
    is required).  ``independent`` maps unknown names (``tx``/``ty``/``tz``
    and/or contact parameters such as ``ap``, ``b``, ``cp``) to values (metres,
    radians).  Newton iteration with the analytic Jacobian from several
    starting angles; the first converged *valid* pose is returned.

    Raises :class:`MechanicsError` if the Jacobian of the dependent unknowns is
    singular at the solution, if no start converges, or (``require_valid``) if
    no converged pose is physically valid.
    """
    if not isinstance(config, Configuration3D):
        if spec is None:
            raise InputError("spec", None, "is required with a contact list")
        config = build_configuration(config, spec, names)
    independent = dict(independent or {})
    unknowns = config.unknowns
    _check_independent(config, independent)
    fixed = np.array([unknowns.index(k) for k in independent], dtype=int)
    free = np.array([i for i in range(len(unknowns)) if i not in set(fixed)], dtype=int)
    seeds = []
    if guess:
        seeds.append(guess)
    seeds += [dict(zip(ANGLE_NAMES, a, strict=False)) for a in _SEED_ANGLES]
    best_invalid: Pose | None = None
    singular = False
    scale = max(config.spec.l, config.spec.w, config.spec.L)
    for seed in seeds:
        x = _initial(config, seed, independent)
        ok, x, sing = _newton(config, x, fixed, free, tol * scale, max_iter)
        singular |= sing
        if not ok:
            continue
        J = config.jacobian(x)[:, free]
        if np.linalg.cond(J) > 1e12:
            singular = True
            continue
        viol = check_validity(config, x)
        pose = Pose(config, x, tuple(independent), float(np.linalg.norm(config.residual(x))),
                    not viol, viol)
        if not viol:
            return pose
        if best_invalid is None:
            best_invalid = pose
    if best_invalid is not None and not require_valid:
        return best_invalid
    raise _no_pose(config, independent, best_invalid, singular)


def _initial(config: Configuration3D, seed: dict, independent: dict) -> np.ndarray:
    unknowns = config.unknowns
    x = np.zeros(len(unknowns))
    for i, n in enumerate(ANGLE_NAMES):
        x[i] = seed.get(n, 0.0)
    for k, v in seed.items():
        if k in unknowns:
            x[unknowns.index(k)] = v
    for k, v in independent.items():
        x[unknowns.index(k)] = v
    # Given the angles the equations are linear in the rest: least squares start.
    J = config.jacobian(x)
    lin = [i for i in range(3, len(x)) if unknowns[i] not in independent]
    r = config.residual(x)
    if lin:
        dx, *_ = np.linalg.lstsq(J[:, lin], -r, rcond=None)
        x[lin] += dx
    return x


def _newton(config, x, fixed, free, tol, max_iter):
    x = x.copy()
    for _ in range(max_iter):
        r = config.residual(x)
        if not np.all(np.isfinite(r)):
            return False, x, False
        if np.linalg.norm(r) < tol:
            return True, x, False
        J = config.jacobian(x)[:, free]
        try:
            dx = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            return False, x, True
        # Damp large angle steps: Newton from a poor start can jump by pi.
        ang = [i for i, f in enumerate(free) if f < 3]
        big = np.max(np.abs(dx[ang])) if ang else 0.0
        if big > 0.3:
            dx *= 0.3 / big
        x[free] += dx
        if np.any(np.abs(x[:3]) > math.pi):
            return False, x, False
    r = config.residual(x)
    return bool(np.linalg.norm(r) < tol * 10), x, False
