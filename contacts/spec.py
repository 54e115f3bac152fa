"""Part specs: YAML in, typed and validated objects out.

Frames and units
----------------
All lengths are converted once, on load, to metres (``*_m`` attributes are not
used: every length attribute of a spec object is in metres).  ``spec.units``
keeps the unit the user wrote so that reports can show lengths in it again
(:meth:`PlanarSpec.to_display`).  Angles in a spec are in radians unless the
spec says ``angle_units: deg``; internally they are always radians, and
``spec.angle_units`` keeps the unit the user wrote so that reports show angles
in it (:class:`contacts.units.Display`).  ``orientation_uncertainty`` and the
``start:`` angles are radians whatever ``angle_units`` says (their schema
entries say so).

A spec loaded from a mapping keeps that mapping (``spec.source``):
:meth:`PlanarSpec.echo` gives it back as written, so a report's spec echo is
the user's own file.  A spec changed with :meth:`replace` has no source and
echoes its values in its own ``units`` and ``angle_units``.

Planar spec (thesis Chapter 2, Fig. 2.11)::

    kind: planar
    units: in            # in | mm | m
    peg:  {width: 0.995} # d
    hole: {width: 1.000} # D   (or  hole: {clearance: 0.005}  meaning D = d + clearance)
    force_distance: 2.0  # L, tip of the peg to the point where the force acts
    mu: 0.9              # Coulomb friction coefficient (static)
    initial_tilt: 0.2    # optional, tilt of the two-point start (configuration 3)
    uncertainty: 0.01    # optional, position uncertainty epsilon (length)
    angle_units: rad     # optional, rad | deg

Spatial spec (thesis Chapter 3, Fig. 3.9)::

    kind: spatial
    units: in
    peg:  {length: 1.250, width: 1.000}           # l, w
    hole: {length: 1.255, width: 1.005}           # l', w'  (or clearance: {length:, width:})
    force_distance: 2.0                           # L
    mu: 0.5
    uncertainty: 0.02                             # optional epsilon (length)

Any other top-level section listed in ``EXTRA_SECTIONS`` is passed through
unvalidated here and validated by the component that owns it (for example
``planner:`` options).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from contacts import ids, schema, yaml_strict
from contacts.errors import InputError, SpecError, kind_of
from contacts.units import ANGLE_UNITS, TO_METRE

# Sections owned by other components (validated there, echoed here).
EXTRA_SECTIONS = ("planner", "passive", "tool", "simulation", "start", "controller", "robot")


# --------------------------------------------------------------------------- helpers
def _number(data: dict, key: str, path: str, *, positive: bool = False,
            nonnegative: bool = False, required: bool = True,
            default: float | None = None) -> float | None:
    name = f"{path}.{key}" if path else key
    if key not in data:
        if required:
            raise SpecError(name, None, "is required")
        return default
    v = data[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise SpecError(name, v, "must be a number")
    v = float(v)
    if not math.isfinite(v):
        raise SpecError(name, v, "must be finite")
    if positive and v <= 0:
        raise SpecError(name, v, "must be > 0")
    if nonnegative and v < 0:
        raise SpecError(name, v, "must be >= 0")
    return v


def _mapping(data: Any, name: str) -> dict:
    if not isinstance(data, dict):
        raise SpecError(name, data, "must be a mapping")
    return data


def _only_keys(data: dict, allowed: tuple[str, ...], path: str) -> None:
    for k in data:
        if k not in allowed:
            name = f"{path}.{k}" if path else str(k)
            raise SpecError(name, data[k], f"unknown key (allowed: {', '.join(allowed)})")


def _choice(data: dict, key: str, choices: tuple[str, ...], path: str, default: str | None):
    name = f"{path}.{key}" if path else key
    if key not in data:
        if default is None:
            raise SpecError(name, None, f"is required (one of {', '.join(choices)})")
        return default
    v = data[key]
    if v not in choices:
        raise SpecError(name, v, f"must be one of {', '.join(choices)}")
    return v


def _name_and_sections(data: dict, default_name: str) -> tuple[str, dict]:
    """The spec's name and the sections other components validate (each a mapping)."""
    spec_name = data.get("name", default_name)
    if not isinstance(spec_name, str):
        raise SpecError("name", spec_name, "must be a string")
    extra = {k: data[k] for k in EXTRA_SECTIONS if k in data}
    for k, v in extra.items():
        _mapping(v, k)
    return spec_name, extra


def load_yaml(path: str | Path) -> dict:
    """Read a YAML file into a mapping, turning every failure into a SpecError.

    The strict, bounded reader of :mod:`contacts.yaml_strict`: size limit before
    parsing, duplicate keys and aliases refused, depth limit, YAML 1.2 numbers."""
    data = yaml_strict.load_file(path, what="spec")
    if not isinstance(data, dict):
        raise SpecError("spec", None, f"top level must be a mapping (the file holds {kind_of(data)})")
    return data


class _Lengths:
    """Unit handling shared by both spec kinds: lengths are stored in metres."""

    units: str

    @property
    def scale(self) -> float:
        """Metres per display unit."""
        return TO_METRE[self.units]

    def to_display(self, metres: float) -> float:
        return metres / self.scale

    def replace(self, **changes):
        """A copy with ``changes``; it no longer echoes the file it was read from."""
        from dataclasses import replace

        return replace(self, **{"source": None, **changes})

    def _echo_source(self) -> dict | None:
        """The mapping the spec was read from, as written (plus its name, so that a
        report's echo reads back under the same name)."""
        if self.source is None:
            return None
        out = copy.deepcopy(self.source)
        if "kind" not in out:
            out = {"kind": self.kind, **out}
        if self.name and "name" not in out:
            out["name"] = self.name
        return out

    def _echo_tail(self, out: dict) -> dict:
        if self.name:
            out["name"] = self.name
        out.update(self.extra)
        return out


# --------------------------------------------------------------------------- planar
@dataclass(frozen=True)
class PlanarSpec(_Lengths):
    """Planar (tab-and-slot) peg and hole, thesis §2.4.3.  Lengths in metres."""

    d: float  # peg width
    D: float  # hole width
    L: float  # tip of peg to force point along the axis
    mu: float
    units: str = "in"
    initial_tilt: float | None = None  # rad
    uncertainty: float = 0.0  # epsilon, metres
    name: str = ""
    extra: dict = field(default_factory=dict, compare=False)
    angle_units: str = "rad"  # the unit angles were written in (and are reported in)
    source: dict | None = field(default=None, compare=False, repr=False)

    kind = "planar"

    @property
    def clearance(self) -> float:
        return self.D - self.d

    @property
    def theta_c(self) -> float:
        """Corner-crossing tilt, eq. 2.32: arccos(d/D)."""
        return math.acos(self.d / self.D)

    def echo(self) -> dict:
        """The spec as the user wrote it (:attr:`source`); without one, as the user would
        write it (display units and angle units)."""
        src = self._echo_source()
        if src is not None:
            return src
        out = {
            "kind": "planar",
            "units": self.units,
            "peg": {"width": _r(self.to_display(self.d))},
            "hole": {"width": _r(self.to_display(self.D))},
            "force_distance": _r(self.to_display(self.L)),
            "mu": _r(self.mu),
            "uncertainty": _r(self.to_display(self.uncertainty)),
        }
        if self.initial_tilt is not None:
            deg = self.angle_units == "deg"
            out["initial_tilt"] = _r(math.degrees(self.initial_tilt) if deg else self.initial_tilt)
            out["angle_units"] = self.angle_units
        return self._echo_tail(out)


def _r(x: float) -> float:
    return float(f"{x:.12g}")


def _plain(data):
    """A deep copy of a YAML mapping in plain dicts, lists and scalars (what the report
    writer dumps)."""
    if isinstance(data, dict):
        return {str(k): _plain(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [_plain(v) for v in data]
    return data


MIN_RELATIVE_CLEARANCE = 1e-6


def _clearance_rule(inner: float, outer: float, units: str, field: str, value, peg_field: str) -> None:
    """The hole is wider than the peg after the addition, after the relative floor below which
    the corner-crossing tilt arccos(d/D) is lost in rounding, and after the 12 digits a report
    echoes (so that the report's own spec still has D > d)."""
    to = TO_METRE[units]
    if not (outer - inner) >= MIN_RELATIVE_CLEARANCE * inner * (1 - 1e-9):  # 1e-9: rounding
        raise SpecError(field, value, f"clearance must be at least {MIN_RELATIVE_CLEARANCE:g} x "
                        f"{peg_field} (here {(outer - inner) / inner:.3g} x)")
    if not _r(outer / to) > _r(inner / to):
        raise SpecError(field, value, f"the hole equals {peg_field} after rounding to 12 digits")


PLANAR_KEYS = ("kind", "name", "units", "peg", "hole", "force_distance", "mu",
               "initial_tilt", "uncertainty", "angle_units") + EXTRA_SECTIONS


def planar_from_dict(data: dict, name: str = "") -> PlanarSpec:
    data = _mapping(data, "spec")
    schema.validate({"kind": "planar", **data})
    _only_keys(data, PLANAR_KEYS, "")
    units = _choice(data, "units", tuple(TO_METRE), "", None)
    s = TO_METRE[units]
    ang = _choice(data, "angle_units", ANGLE_UNITS, "", "rad")
    peg = _mapping(data.get("peg"), "peg") if "peg" in data else None
    if peg is None:
        raise SpecError("peg", None, "is required")
    _only_keys(peg, ("width",), "peg")
    d = _number(peg, "width", "peg", positive=True) * s
    hole = _mapping(data.get("hole"), "hole") if "hole" in data else None
    if hole is None:
        raise SpecError("hole", None, "is required")
    _only_keys(hole, ("width", "clearance"), "hole")
    if "width" in hole and "clearance" in hole:
        raise SpecError("hole", hole, "give width or clearance, not both")
    if "clearance" in hole:
        c = _number(hole, "clearance", "hole", positive=True) * s
        D = d + c
    else:
        D = _number(hole, "width", "hole", positive=True) * s
        if D <= d:
            raise SpecError("hole.width", hole["width"],
                            f"must be wider than peg.width ({peg['width']})")
    L = _number(data, "force_distance", "", nonnegative=True) * s
    mu = _number(data, "mu", "", nonnegative=True)
    tilt = _number(data, "initial_tilt", "", required=False)
    if tilt is not None:
        if ang == "deg":
            tilt = math.radians(tilt)
        if not 0 < tilt < math.pi / 2:
            rule = "must be in (0, 90) degrees" if ang == "deg" else \
                "must be in (0, pi/2) rad (about 1.5708; or write angle_units: deg)"
            raise SpecError("initial_tilt", data["initial_tilt"], rule)
    eps = _number(data, "uncertainty", "", nonnegative=True, required=False, default=0.0) * s
    _clearance_rule(d, D, units, "hole.clearance" if "clearance" in hole else "hole.width",
                    hole.get("clearance", hole.get("width")), "peg.width")
    spec_name, extra = _name_and_sections(data, name)
    return PlanarSpec(d=d, D=D, L=L, mu=mu, units=units, initial_tilt=tilt,
                      uncertainty=eps, name=spec_name, extra=extra, angle_units=ang,
                      source=_plain(data))


# --------------------------------------------------------------------------- spatial
@dataclass(frozen=True)
class SpatialSpec(_Lengths):
    """Rectangular peg l x w and hole l' x w', thesis §3.3.1, Fig. 3.9.  Metres."""

    l: float
    w: float
    lp: float
    wp: float
    L: float
    mu: float
    units: str = "in"
    uncertainty: float = 0.0
    name: str = ""
    extra: dict = field(default_factory=dict, compare=False)
    # rad; None: uncertainty / min(l, w) (planner.spatial.corner.strategy.orientation_uncertainty)
    orientation_uncertainty: float | None = None
    angle_units: str = "rad"  # the unit reports show angles in
    source: dict | None = field(default=None, compare=False, repr=False)

    kind = "spatial"

    @property
    def clearance(self) -> float:
        """The smaller of the two clearances, min(l' - l, w' - w) (metres): the scale of
        the tolerances and thresholds that must shrink with the fit."""
        return min(self.lp - self.l, self.wp - self.w)

    def echo(self) -> dict:
        """The spec as the user wrote it (:attr:`source`); without one, in display units."""
        src = self._echo_source()
        if src is not None:
            return src
        return self._echo_tail({
            "kind": "spatial",
            "units": self.units,
            "peg": {"length": _r(self.to_display(self.l)), "width": _r(self.to_display(self.w))},
            "hole": {"length": _r(self.to_display(self.lp)),
                     "width": _r(self.to_display(self.wp))},
            "force_distance": _r(self.to_display(self.L)),
            "mu": _r(self.mu),
            "uncertainty": _r(self.to_display(self.uncertainty)),
            **({} if self.orientation_uncertainty is None
               else {"orientation_uncertainty": _r(self.orientation_uncertainty)}),
            **({} if self.angle_units == "rad" else {"angle_units": self.angle_units}),
        })


SPATIAL_KEYS = ("kind", "name", "units", "peg", "hole", "force_distance", "mu",
                "uncertainty", "orientation_uncertainty", "angle_units") + EXTRA_SECTIONS


def _spatial_hole_size(hole: dict, peg: dict, l: float, w: float, s: float) -> tuple[float, float]:
    """The hole's length and width (metres), from its own or from the clearance over the peg."""
    _only_keys(hole, ("length", "width", "clearance"), "hole")
    if "clearance" in hole:
        if "length" in hole or "width" in hole:
            raise SpecError("hole", hole, "give length/width or clearance, not both")
        c = hole["clearance"]
        if isinstance(c, dict):
            _only_keys(c, ("length", "width"), "hole.clearance")
            cl = _number(c, "length", "hole.clearance", positive=True) * s
            cw = _number(c, "width", "hole.clearance", positive=True) * s
        else:
            cl = cw = _number(hole, "clearance", "hole", positive=True) * s
        return l + cl, w + cw
    lp = _number(hole, "length", "hole", positive=True) * s
    wp = _number(hole, "width", "hole", positive=True) * s
    if lp <= l:
        raise SpecError("hole.length", hole["length"],
                        f"must be longer than peg.length ({peg['length']})")
    if wp <= w:
        raise SpecError("hole.width", hole["width"],
                        f"must be wider than peg.width ({peg['width']})")
    return lp, wp


def _hole_size_fields(hole: dict) -> tuple[str, str, Any, Any]:
    """The fields (and their values) the clearance rule names for the hole's length and width."""
    if "clearance" in hole:
        c = hole["clearance"]
        fl, fw = ("hole.clearance.length", "hole.clearance.width") if isinstance(c, dict) \
            else ("hole.clearance", "hole.clearance")
        vl, vw = (c["length"], c["width"]) if isinstance(c, dict) else (c, c)
        return fl, fw, vl, vw
    return "hole.length", "hole.width", hole["length"], hole["width"]


def _check_start_id(extra: dict) -> None:
    """Refuse a bad ``start.configuration`` id when the spec is read."""
    cid = (extra.get("start") or {}).get("configuration")
    if cid is not None:
        # one parser for every id (contacts.ids)
        try:
            ids.parse_id(cid, "start.configuration", dim=3)
        except InputError as exc:
            raise SpecError(exc.field, exc.value, exc.rule) from None


def spatial_from_dict(data: dict, name: str = "") -> SpatialSpec:
    data = _mapping(data, "spec")
    schema.validate({"kind": "spatial", **data})
    _only_keys(data, SPATIAL_KEYS, "")
    units = _choice(data, "units", tuple(TO_METRE), "", None)
    ang = _choice(data, "angle_units", ANGLE_UNITS, "", "rad")
    s = TO_METRE[units]
    if "peg" not in data:
        raise SpecError("peg", None, "is required")
    peg = _mapping(data["peg"], "peg")
    _only_keys(peg, ("length", "width"), "peg")
    l = _number(peg, "length", "peg", positive=True) * s
    w = _number(peg, "width", "peg", positive=True) * s
    if "hole" not in data:
        raise SpecError("hole", None, "is required")
    hole = _mapping(data["hole"], "hole")
    lp, wp = _spatial_hole_size(hole, peg, l, w, s)
    L = _number(data, "force_distance", "", nonnegative=True) * s
    mu = _number(data, "mu", "", nonnegative=True)
    eps = _number(data, "uncertainty", "", nonnegative=True, required=False, default=0.0) * s
    fl, fw, vl, vw = _hole_size_fields(hole)
    _clearance_rule(l, lp, units, fl, vl, "peg.length")
    _clearance_rule(w, wp, units, fw, vw, "peg.width")
    ori = _number(data, "orientation_uncertainty", "", nonnegative=True, required=False,
                  default=None)
    spec_name, extra = _name_and_sections(data, name)
    _check_start_id(extra)
    # The plausibility of the thesis's Case 1 start (contacts.plausible) is checked where
    # that start is used (planner.spatial.graph.route.start_state): the default start is the
    # planner's own choice since issue 11, which exists for pegs Case 1 cannot hold.
    return SpatialSpec(l=l, w=w, lp=lp, wp=wp, L=L, mu=mu, units=units,
                       uncertainty=eps, name=spec_name, extra=extra, orientation_uncertainty=ori,
                       angle_units=ang, source=_plain(data))


def spec_from_dict(data: dict, name: str = "") -> PlanarSpec | SpatialSpec:
    data = _mapping(data, "spec")
    kind = _choice(data, "kind", ("planar", "spatial"), "", None)
    if kind == "planar":
        return planar_from_dict(data, name)
    return spatial_from_dict(data, name)


def load_spec(path: str | Path) -> PlanarSpec | SpatialSpec:
    """Load and validate a spec file.  Raises SpecError (one line) on any problem."""
    data = load_yaml(path)
    return spec_from_dict(data, name=Path(path).stem)
