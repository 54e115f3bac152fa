"""Element model of the rectangular peg and hole (spatial) and of the planar peg.

This is the shared vocabulary of peg and hole geometry: the enumerator
(:mod:`contacts.configurations`) names contacts with these elements, and the
spatial mechanics builds constraint equations from :func:`spatial_geometry`.

Spatial frames (thesis Fig. 3.9), lengths in metres
----------------------------------------------------
Peg frame: origin on the peg axis at distance ``L`` above the bottom face;
``z`` up along the axis, ``x`` along the length ``l``, ``y`` along the
width ``w``.  The bottom face is the plane ``z = -L``; the bottom vertices are
at ``(±l/2, ±w/2, -L)``.

* Vertices ``V++ V+- V-+ V--`` (signs of x then y).
* Bottom edges, in the plane ``z = -L``: ``BEy-`` runs along x at
  ``y = -w/2`` (the thesis's BE "along the peg's x-axis on the -y side"),
  ``BEy+`` along x at ``y = +w/2``, ``BEx-`` along y at ``x = -l/2``,
  ``BEx+`` along y at ``x = +l/2``.
* Side edges ``SE++ SE+- SE-+ SE--``: vertical, from the bottom vertex of the
  same signs up (+z).
* Side faces ``Fx+ Fx- Fy+ Fy-`` (plane ``x = ±l/2`` / ``y = ±w/2``) and the
  bottom face ``Fb``.  The thesis's contact notation never names peg faces;
  they exist for the optional line-on-plane and plane contacts.

Hole frame: origin at the top corner ``C00``, in the plane of the top edges;
``z'`` up out of the hole, ``x'`` along ``l'``, ``y'`` along ``w'``.  The
opening is ``[0, l'] x [0, w'] x {0}``; the cavity is ``z' < 0``.

* Top edges: ``TEy0`` along x' at ``y' = 0`` (the thesis's "TE along x' at
  y' = 0"), ``TEyw`` along x' at ``y' = w'``, ``TEx0`` along y' at ``x' = 0``,
  ``TExl`` along y' at ``x' = l'``.
* Inner side faces ``Sy0 Syw Sx0 Sxl``: the planes ``y' = 0``, ``y' = w'``,
  ``x' = 0``, ``x' = l'``, from ``z' = 0`` down.
* Corners ``C00 Cl0 C0w Clw`` where two top edges meet (index: x' then y',
  ``0`` for the origin side, ``l``/``w`` for the far side).
* Top surface ``T``: the plane ``z' = 0`` outside the opening (the thesis's
  "surface surrounding the edge of the hole", §3.2.1.1 footnote 2).

Normals point away from the material of the part that owns the face: out of
the peg for peg faces, into the cavity for the hole's inner side faces (so
``Sy0`` has normal ``+y'``), up for the top surface.

Planar frames (thesis Fig. 2.11)
--------------------------------
Peg frame: ``x`` to the right, ``y`` up along the axis, origin on the axis at
``L`` above the tip.  Bottom corners ``VL = (-d/2, -L)`` and ``VR = (+d/2,
-L)``; faces ``FL`` (``x = -d/2``), ``FR`` (``x = +d/2``), ``FB`` (``y = -L``).
Hole frame: ``x'`` to the right, ``y'`` up, top surface ``y' = 0``, opening
``[0, D]``.  Top corners ``CL = (0, 0)`` and ``CR = (D, 0)``; walls ``WL``
(``x' = 0``) and ``WR`` (``x' = D``) below ``y' = 0``; top surfaces ``TL``
(``x' < 0``) and ``TR`` (``x' > D``).  Planar contacts are point on plane
(point on line in the plane): a peg corner on a hole wall/top surface, or a
hole corner on a peg face.

Signatures
----------
Every element carries ``sig``, the position of the element on its part's
rectangle as integer signs about the rectangle's centre: a vertex/corner/side
edge has two non-zero signs, a bottom/top edge or side face has one (the side
it lies on), a bottom face or top surface none.  Incidence, adjacency and the
action of the rectangle's symmetries all follow from ``sig``; nothing is
tabulated by hand.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from itertools import product
from typing import Literal

import numpy as np

Part = Literal["peg", "hole"]

# Element kinds.  Spatial peg: V (bottom vertex), BE, SE, F (side face),
# FB (bottom face).  Spatial hole: TE, S, C (corner), T (top surface).
# Planar peg: PV (corner), PF (face).  Planar hole: PC (corner), PW (wall),
# PT (top surface).
PEG_KINDS_3D = ("SE", "BE", "V", "F", "FB")
HOLE_KINDS_3D = ("TE", "S", "C", "T")
PEG_KINDS_2D = ("PV", "PF")
HOLE_KINDS_2D = ("PC", "PW", "PT")

Sig = tuple[int, ...]


@dataclass(frozen=True, order=True)
class Element:
    """One named geometric element of the peg or the hole.

    ``dim`` is 2 (planar model) or 3 (spatial).  ``sig`` is the element's
    sign signature on its part (see the module docstring).
    """

    name: str
    part: Part
    kind: str
    dim: int
    sig: Sig

    def __str__(self) -> str:
        return self.name


def _sgn(s: int) -> str:
    return "+" if s > 0 else "-"


def _build_spatial() -> dict[str, Element]:
    out: list[Element] = []
    corners = [(sx, sy) for sx in (1, -1) for sy in (1, -1)]
    for sx, sy in corners:
        out.append(Element(f"V{_sgn(sx)}{_sgn(sy)}", "peg", "V", 3, (sx, sy)))
    for axis, s in (("y", -1), ("y", 1), ("x", -1), ("x", 1)):
        sig = (0, s) if axis == "y" else (s, 0)
        out.append(Element(f"BE{axis}{_sgn(s)}", "peg", "BE", 3, sig))
    for sx, sy in corners:
        out.append(Element(f"SE{_sgn(sx)}{_sgn(sy)}", "peg", "SE", 3, (sx, sy)))
    for axis, s in (("x", 1), ("x", -1), ("y", 1), ("y", -1)):
        sig = (0, s) if axis == "y" else (s, 0)
        out.append(Element(f"F{axis}{_sgn(s)}", "peg", "F", 3, sig))
    out.append(Element("Fb", "peg", "FB", 3, (0, 0)))
    far = {"x": "l", "y": "w"}
    for axis, s in (("y", -1), ("y", 1), ("x", -1), ("x", 1)):
        sig = (0, s) if axis == "y" else (s, 0)
        tag = "0" if s < 0 else far[axis]
        out.append(Element(f"TE{axis}{tag}", "hole", "TE", 3, sig))
    for axis, s in (("y", -1), ("y", 1), ("x", -1), ("x", 1)):
        sig = (0, s) if axis == "y" else (s, 0)
        tag = "0" if s < 0 else far[axis]
        out.append(Element(f"S{axis}{tag}", "hole", "S", 3, sig))
    for sx, sy in ((-1, -1), (1, -1), (-1, 1), (1, 1)):
        name = f"C{'0' if sx < 0 else 'l'}{'0' if sy < 0 else 'w'}"
        out.append(Element(name, "hole", "C", 3, (sx, sy)))
    out.append(Element("T", "hole", "T", 3, (0, 0)))
    return {e.name: e for e in out}


def _build_planar() -> dict[str, Element]:
    out = [
        Element("VL", "peg", "PV", 2, (-1,)),
        Element("VR", "peg", "PV", 2, (1,)),
        Element("FL", "peg", "PF", 2, (-1,)),
        Element("FR", "peg", "PF", 2, (1,)),
        Element("FB", "peg", "PF", 2, (0,)),
        Element("CL", "hole", "PC", 2, (-1,)),
        Element("CR", "hole", "PC", 2, (1,)),
        Element("WL", "hole", "PW", 2, (-1,)),
        Element("WR", "hole", "PW", 2, (1,)),
        Element("TL", "hole", "PT", 2, (-1,)),
        Element("TR", "hole", "PT", 2, (1,)),
    ]
    return {e.name: e for e in out}


SPATIAL: dict[str, Element] = _build_spatial()
PLANAR: dict[str, Element] = _build_planar()

# Kinds whose signature names a point-like position (two non-zero signs in 3D).
_POINTLIKE = {"V", "SE", "C", "PV", "PC"}


def element(name: str, dim: int = 3) -> Element:
    """The element called ``name`` in the spatial (``dim=3``) or planar model."""
    table = SPATIAL if dim == 3 else PLANAR
    try:
        return table[name]
    except KeyError:
        raise KeyError(f"no {dim}D element named {name!r}") from None


def elements(kind: str | None = None, part: Part | None = None,
             dim: int = 3) -> tuple[Element, ...]:
    """All elements of a kind and/or part, in a stable order."""
    table = SPATIAL if dim == 3 else PLANAR
    return tuple(e for e in table.values()
                 if (kind is None or e.kind == kind) and (part is None or e.part == part))


# --------------------------------------------------------------------------- incidence
def _incident_sig(point_sig: Sig, line_sig: Sig) -> bool:
    """A point-like sig (all signs non-zero) lies on a side sig (one non-zero)."""
    return all(b == 0 or a == b for a, b in zip(point_sig, line_sig, strict=True))


def vertices_of(edge: Element | str) -> tuple[Element, ...]:
    """Bottom vertices bounding a peg bottom edge (two) or side edge (its bottom end)."""
    e = _el(edge)
    if e.kind == "SE":
        return (SPATIAL[f"V{e.name[2:]}"],)
    if e.kind in ("BE", "F"):
        return tuple(v for v in elements("V") if _incident_sig(v.sig, e.sig))
    if e.kind == "FB":
        return elements("V")
    raise ValueError(f"{e.name} is not a peg edge or face")


def _incident_pair(point: Element, kind: str) -> tuple[Element, Element]:
    """The two edges of ``kind`` meeting at a vertex or corner, the x-running one first."""
    a, b = (e for e in elements(kind) if _incident_sig(point.sig, e.sig))
    return (a, b) if a.sig[0] == 0 else (b, a)


def bottom_edges_at(vertex: Element | str) -> tuple[Element, Element]:
    """The two bottom edges meeting at a bottom vertex (the x-running one first)."""
    v = _el(vertex)
    _expect(v, "V")
    return _incident_pair(v, "BE")


def side_edge_at(vertex: Element | str) -> Element:
    v = _el(vertex)
    _expect(v, "V")
    return SPATIAL[f"SE{v.name[1:]}"]


def corners_of(top_edge: Element | str) -> tuple[Element, Element]:
    """The two hole corners at the ends of a top edge."""
    t = _el(top_edge)
    _expect(t, "TE", "S")
    a, b = (c for c in elements("C") if _incident_sig(c.sig, t.sig))
    return a, b


def top_edges_at(corner: Element | str) -> tuple[Element, Element]:
    """The two top edges meeting at a hole corner (the x'-running one first)."""
    c = _el(corner)
    _expect(c, "C")
    return _incident_pair(c, "TE")


def face_of(top_edge: Element | str) -> Element:
    """The inner side face whose upper boundary is this top edge."""
    t = _el(top_edge)
    _expect(t, "TE")
    return next(s for s in elements("S") if s.sig == t.sig)


def top_edge_of(face: Element | str) -> Element:
    s = _el(face)
    _expect(s, "S")
    return next(t for t in elements("TE") if t.sig == s.sig)


def corner_between(te_a: Element | str, te_b: Element | str) -> Element | None:
    """The corner where two top edges meet, or None if they are opposite/equal."""
    a, b = _el(te_a), _el(te_b)
    common = set(corners_of(a)) & set(corners_of(b))
    return common.pop() if len(common) == 1 else None


def planar_incident(corner: Element | str, face: Element | str) -> bool:
    """Planar: does this corner bound this face/wall/top surface (same part)?"""
    c, f = _el(corner, 2), _el(face, 2)
    if c.part != f.part or c.kind not in ("PV", "PC"):
        return False
    return f.sig == (0,) or f.sig == c.sig


# --------------------------------------------------------------------------- relations
def relation(a: Element | str, b: Element | str,
             dim: int | None = None) -> Literal["A", "O"] | None:
    """``"A"`` if two distinct elements of the same kind are adjacent, ``"O"`` if
    opposite, ``None`` otherwise.

    Point-like elements (vertices, side edges, corners) are adjacent when they
    share an edge of the rectangle, opposite when diagonal.  Side-like elements
    (bottom/top edges, side faces) are adjacent when perpendicular (they meet at
    a vertex/corner), opposite when parallel.
    """
    x, y = _el(a, dim), _el(b, dim)
    if x.kind != y.kind or x.part != y.part or x == y or not any(x.sig):
        return None
    if x.sig == tuple(-s for s in y.sig):
        return "O"
    return "A"


def adjacent(a: Element | str, b: Element | str) -> bool:
    return relation(a, b) == "A"


def opposite(a: Element | str, b: Element | str) -> bool:
    return relation(a, b) == "O"


def group_relation(items: Iterable[Element | str]) -> str:
    """The thesis's A/O suffix for a group of same-kind elements: ``""`` for one
    or for three/four (TE3, TE4 need none), ``"A"``/``"O"`` for a pair."""
    els = [_el(i) for i in items]
    if len(els) != 2:
        return ""
    r = relation(els[0], els[1])
    if r is None:
        raise ValueError(f"{els[0].name} and {els[1].name} are not a same-kind pair")
    return r


# --------------------------------------------------------------------------- symmetries
@dataclass(frozen=True)
class Symmetry:
    """A symmetry of a part's rectangle, as a 2x2 signed permutation matrix acting
    on signatures.  ``det`` is +1 for rotations, -1 for reflections."""

    name: str
    matrix: tuple[tuple[int, int], tuple[int, int]]

    @property
    def det(self) -> int:
        (a, b), (c, d) = self.matrix
        return a * d - b * c

    def apply_sig(self, sig: Sig) -> Sig:
        (a, b), (c, d) = self.matrix
        return (a * sig[0] + b * sig[1], c * sig[0] + d * sig[1])

    def __call__(self, e: Element | str) -> Element:
        x = _el(e)
        image = self.apply_sig(x.sig)
        return next(y for y in SPATIAL.values()
                    if y.kind == x.kind and y.part == x.part and y.sig == image)


def rectangle_symmetries(square: bool = False) -> tuple[Symmetry, ...]:
    """D2 (identity, half turn, the two mirrors) for a rectangle; D4 for a square.

    Only symmetries that map the part to itself *including its dimensions*:
    a quarter turn swaps x and y, so it is a symmetry only when l = w.
    """
    mats = []
    for a, d in product((1, -1), repeat=2):
        mats.append(((a, 0), (0, d)))
    if square:
        for b, c in product((1, -1), repeat=2):
            mats.append(((0, b), (c, 0)))
    names = {((1, 0), (0, 1)): "id", ((-1, 0), (0, -1)): "rot180",
             ((-1, 0), (0, 1)): "mirror_x", ((1, 0), (0, -1)): "mirror_y",
             ((0, -1), (1, 0)): "rot90", ((0, 1), (-1, 0)): "rot270",
             ((0, 1), (1, 0)): "mirror_diag", ((0, -1), (-1, 0)): "mirror_anti"}
    return tuple(Symmetry(names[m], m) for m in mats)


def planar_mirror(e: Element | str) -> Element:
    """Planar: the image of an element under the mirror x -> -x (swaps L and R)."""
    x = _el(e, 2)
    return next(y for y in PLANAR.values()
                if y.kind == x.kind and y.part == x.part and y.sig == tuple(-s for s in x.sig))


# --------------------------------------------------------------------------- geometry
@dataclass(frozen=True, eq=False)
class PointGeom:
    """A point (vertex or corner): ``p`` in its part's frame."""

    name: str
    p: np.ndarray


@dataclass(frozen=True, eq=False)
class EdgeGeom:
    """A straight edge: points ``p + s * u`` for ``s`` in ``[s0, s1]``.

    ``u`` is a unit vector.  Peg bottom edges use the edge midpoint as ``p``
    (so ``s`` is the thesis's offset from the midpoint; for ``BEy-`` the
    thesis's ``a`` is ``l/2 - s``); side edges start at their bottom vertex
    and run up (``s1`` is the peg height, ``inf`` when unknown); top edges
    start at their corner nearer the origin (``s`` in ``[0, l']`` or
    ``[0, w']``).  Planar faces/walls/top surfaces are also edges, and carry
    ``normal`` (unit, away from the owning part's material); spatial edges
    have ``normal=None``.
    """

    name: str
    p: np.ndarray
    u: np.ndarray
    s0: float
    s1: float
    normal: np.ndarray | None = None

    def at(self, s: float) -> np.ndarray:
        return self.p + s * self.u


@dataclass(frozen=True, eq=False)
class FaceGeom:
    """A plane patch: points ``p + a * u + b * v`` with ``a`` in ``u_ext``,
    ``b`` in ``v_ext``; ``n`` is the unit normal pointing away from the owning
    part's material (into the cavity for the hole's side faces).  ``u``, ``v``,
    ``n`` are orthonormal.  The hole's faces run down to ``b = -inf`` (hole
    depth is not modelled, thesis §3.3.1); the top surface ``T`` is the whole
    plane ``z' = 0`` minus the opening, reported with infinite extents."""

    name: str
    p: np.ndarray
    n: np.ndarray
    u: np.ndarray
    v: np.ndarray
    u_ext: tuple[float, float]
    v_ext: tuple[float, float]

    def signed_distance(self, x: np.ndarray) -> float:
        """Distance of ``x`` from the plane, positive on the side ``n`` points to."""
        return float(np.dot(np.asarray(x, float) - self.p, self.n))


Geom = PointGeom | EdgeGeom | FaceGeom

_X, _Y, _Z = np.eye(3)


def _dims(spec, l, w, L, lp, wp):
    if spec is not None:
        return spec.l, spec.w, spec.L, spec.lp, spec.wp
    vals = dict(l=l, w=w, L=L, lp=lp, wp=wp)
    missing = [k for k, v in vals.items() if v is None]
    if missing:
        raise TypeError("spatial_geometry needs a spec or all of l, w, L, lp, wp "
                        f"(missing {missing})")
    return float(l), float(w), float(L), float(lp), float(wp)


def spatial_geometry(spec=None, *, l: float | None = None, w: float | None = None,
                     L: float | None = None, lp: float | None = None,
                     wp: float | None = None, h: float = math.inf) -> dict[str, Geom]:
    """Geometry of every spatial element, keyed by name.

    Peg elements are in the peg frame, hole elements in the hole frame (module
    docstring).  Pass a :class:`contacts.spec.SpatialSpec` or the five lengths
    (metres).  ``h`` is the peg height (extent of the side edges), infinite by
    default because the thesis never needs it.
    """
    l, w, L, lp, wp = _dims(spec, l, w, L, lp, wp)
    g: dict[str, Geom] = {}
    half = np.array([l / 2, w / 2])
    for e in SPATIAL.values():
        sx, sy = e.sig
        if e.kind in ("V", "SE"):
            vertex = np.array([*(np.array(e.sig) * half), -L])
            g[e.name] = (PointGeom(e.name, vertex) if e.kind == "V"
                         else EdgeGeom(e.name, vertex, _Z.copy(), 0.0, h))
        elif e.kind in ("BE", "F"):
            if sx == 0:  # runs along x, on the y = sy*w/2 side
                p, u, ext, n = np.array([0.0, sy * w / 2, -L]), _X.copy(), (-l / 2, l / 2), sy * _Y
            else:
                p, u, ext, n = np.array([sx * l / 2, 0.0, -L]), _Y.copy(), (-w / 2, w / 2), sx * _X
            g[e.name] = (EdgeGeom(e.name, p, u, *ext) if e.kind == "BE"
                         else FaceGeom(e.name, p, n + 0.0, u, _Z.copy(), ext, (0.0, h)))
        elif e.kind == "FB":
            g[e.name] = FaceGeom(e.name, np.array([0.0, 0.0, -L]), -_Z + 0.0, _X.copy(), _Y.copy(),
                                 (-l / 2, l / 2), (-w / 2, w / 2))
        elif e.kind == "C":
            g[e.name] = PointGeom(e.name, np.array([(1 + sx) / 2 * lp, (1 + sy) / 2 * wp, 0.0]))
        elif e.kind in ("TE", "S"):
            if sx == 0:  # along x' at y' = 0 or w'
                p = np.array([0.0, (1 + sy) / 2 * wp, 0.0])
                u, ext, n = _X.copy(), (0.0, lp), -sy * _Y
            else:
                p = np.array([(1 + sx) / 2 * lp, 0.0, 0.0])
                u, ext, n = _Y.copy(), (0.0, wp), -sx * _X
            if e.kind == "TE":
                g[e.name] = EdgeGeom(e.name, p, u, *ext)
            else:
                g[e.name] = FaceGeom(e.name, p, n + 0.0, u, _Z.copy(), ext, (-math.inf, 0.0))
        elif e.kind == "T":
            g[e.name] = FaceGeom(e.name, np.zeros(3), _Z.copy(), _X.copy(), _Y.copy(),
                                 (-math.inf, math.inf), (-math.inf, math.inf))
    return g


def planar_geometry(spec=None, *, d: float | None = None, D: float | None = None,
                    L: float | None = None, h: float = math.inf) -> dict[str, Geom]:
    """Geometry of the planar elements (2-vectors), keyed by name.

    Corners are :class:`PointGeom`; faces, walls and top surfaces are
    :class:`EdgeGeom` with ``normal`` set (away from the owning part's
    material).  Pass a :class:`contacts.spec.PlanarSpec` or ``d, D, L``.
    """
    if spec is not None:
        d, D, L = spec.d, spec.D, spec.L
    if d is None or D is None or L is None:
        raise TypeError("planar_geometry needs a spec or all of d, D, L")
    ex, ey = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    inf = math.inf
    return {
        "VL": PointGeom("VL", np.array([-d / 2, -L])),
        "VR": PointGeom("VR", np.array([d / 2, -L])),
        "FL": EdgeGeom("FL", np.array([-d / 2, -L]), ey.copy(), 0.0, h, -ex + 0.0),
        "FR": EdgeGeom("FR", np.array([d / 2, -L]), ey, 0.0, h, ex.copy()),
        "FB": EdgeGeom("FB", np.array([0.0, -L]), ex.copy(), -d / 2, d / 2, -ey + 0.0),
        "CL": PointGeom("CL", np.array([0.0, 0.0])),
        "CR": PointGeom("CR", np.array([D, 0.0])),
        "WL": EdgeGeom("WL", np.array([0.0, 0.0]), ey.copy(), -inf, 0.0, ex.copy()),
        "WR": EdgeGeom("WR", np.array([D, 0.0]), ey.copy(), -inf, 0.0, -ex + 0.0),
        "TL": EdgeGeom("TL", np.array([0.0, 0.0]), ex.copy(), -inf, 0.0, ey.copy()),
        "TR": EdgeGeom("TR", np.array([D, 0.0]), ex.copy(), 0.0, inf, ey.copy()),
    }


# --------------------------------------------------------------------------- helpers
def _el(x: Element | str, dim: int | None = None) -> Element:
    if isinstance(x, Element):
        return x
    if dim is None:
        dim = 3 if x in SPATIAL else 2
    return element(x, dim)


def _expect(e: Element, *kinds: str) -> None:
    if e.kind not in kinds:
        raise ValueError(f"{e.name} is a {e.kind}, expected {'/'.join(kinds)}")


__all__ = [
    "Element", "EdgeGeom", "FaceGeom", "PointGeom", "Symmetry", "SPATIAL", "PLANAR",
    "element", "elements", "vertices_of", "bottom_edges_at", "side_edge_at", "corners_of",
    "top_edges_at", "face_of", "top_edge_of", "corner_between", "planar_incident",
    "relation", "adjacent", "opposite", "group_relation", "rectangle_symmetries",
    "planar_mirror", "spatial_geometry", "planar_geometry",
]
