"""Length, angle and force units.

Everything is converted once, on load, to metres and radians; reports show
numbers again in the spec's own ``units`` (lengths) and ``angle_units``
(angles).  :class:`Display` is what every report and figure uses for that, so
that a number and its unit are always written together.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

TO_METRE: dict[str, float] = {"in": 0.0254, "mm": 0.001, "m": 1.0}
ANGLE_UNITS = ("rad", "deg")
# The force unit a spec's length unit goes with: inch specs are written by people who
# think in pounds; the metric ones in newtons.  Moments are then in·lbf or N·m (a
# moment in N·mm is unusual on a robot's data sheet, so mm specs get N·m too).
FORCE_UNIT: dict[str, str] = {"in": "lbf", "mm": "N", "m": "N"}
MOMENT_UNIT: dict[str, str] = {"in": "in·lbf", "mm": "N·m", "m": "N·m"}
# Moment unit per (force unit x spec length unit).
_MOMENT_PER_FORCE_LENGTH: dict[str, float] = {"in": 1.0, "mm": 0.001, "m": 1.0}


def convert(value: float, from_unit: str, to_unit: str) -> float:
    return value * TO_METRE[from_unit] / TO_METRE[to_unit]


@dataclass(frozen=True)
class Display:
    """How a report shows numbers: ``length`` is the spec's ``units``, ``angle`` its
    ``angle_units`` (``rad`` or ``deg``).  Values handed in are in display lengths
    (already divided by the spec's scale) and in radians."""

    length: str = "in"
    angle: str = "rad"

    @classmethod
    def of_spec_echo(cls, echo: dict) -> Display:
        """The display units of a report whose ``spec`` echo (the user's spec) is ``echo``."""
        ang = echo.get("angle_units", "rad")
        return cls(length=str(echo.get("units", "in")), angle=ang if ang in ANGLE_UNITS else "rad")

    @classmethod
    def of_spec(cls, spec) -> Display:
        return cls(length=spec.units, angle=getattr(spec, "angle_units", "rad"))

    # ------------------------------------------------------------------ angles
    @property
    def angle_symbol(self) -> str:
        """The unit after an angle: ``rad`` or ``°``."""
        return "°" if self.angle == "deg" else "rad"

    @property
    def angle_label(self) -> str:
        """The unit as an axis label or table header shows it: ``rad`` or ``deg``."""
        return self.angle

    def angle_value(self, rad):
        """An angle (a float or a numpy array, rad) in display units."""
        return rad * (180.0 / math.pi) if self.angle == "deg" else rad

    def ang(self, rad: float, digits: int = 6) -> str:
        """An angle with its unit, ``digits`` significant digits (``0.2 rad``, ``11.46°``)."""
        v = self.angle_value(rad)
        return f"{v:.{digits}g}°" if self.angle == "deg" else f"{v:.{digits}g} rad"

    def ang_f(self, rad: float, decimals: int = 4) -> str:
        """An angle with a fixed number of decimals and its unit."""
        v = self.angle_value(rad)
        return f"{v:.{decimals}f}°" if self.angle == "deg" else f"{v:.{decimals}f} rad"

    def ang_num(self, rad: float, digits: int = 4) -> str:
        """The number only (for a table whose header carries the unit)."""
        return f"{self.angle_value(rad):.{digits}g}"

    # ------------------------------------------------------------------ lengths
    def len(self, value: float, digits: int = 6) -> str:
        """A length already in display units, with its unit (``0.005 in``)."""
        return f"{value:.{digits}g} {self.length}"

    # ------------------------------------------------------------------ forces
    @property
    def force_unit(self) -> str:
        return FORCE_UNIT[self.length]

    @property
    def moment_unit(self) -> str:
        return MOMENT_UNIT[self.length]

    def moment_value(self, force_times_length: float) -> float:
        """A moment given as (force unit) x (display length) in :attr:`moment_unit`."""
        return force_times_length * _MOMENT_PER_FORCE_LENGTH[self.length]
