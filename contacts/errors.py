"""Errors raised for bad user input.

Every error that a user can cause by what they write in a spec or on the
command line is a :class:`InputError`.  Its ``str()`` is one line that names
the field, the offending value and the rule it broke, so that the CLI can
print it verbatim and exit with code 2.
"""

from __future__ import annotations


class InputError(ValueError):
    """Bad user input: one line naming field, value and rule."""

    def __init__(self, field: str, value: object, rule: str) -> None:
        self.field = field
        self.value = value
        self.rule = rule
        super().__init__(self.message)

    @property
    def message(self) -> str:
        shown = repr(self.value)
        if len(shown) > 60:
            shown = shown[:57] + "..."
        return f"{self.field}: {shown}: {self.rule}".replace("\n", " ")


class SpecError(InputError):
    """A part spec (YAML) is malformed or physically impossible."""


class MechanicsError(ValueError):
    """A mechanics query has no meaningful answer (singular Jacobian, no valid pose, ...).

    Raised instead of returning NaN.  The CLI reports it like an
    :class:`InputError` (one line, exit code 2) because it is always caused
    by the state the user asked for.
    """
