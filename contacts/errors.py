"""Errors raised for bad user input.

Every error that a user can cause by what they write in a spec or on the
command line is a :class:`InputError`.  Its ``str()`` is one line that names
the field, the offending value and the rule it broke, so that the CLI can
print it verbatim and exit with code 2.

Values are cut *before* they are formatted (:func:`short`): a message about a
huge list, string or integer never builds the full ``repr``.  The errors
survive pickling (a simulation worker may raise one).
"""

from __future__ import annotations

import math

SHOWN = 60  # characters of a value a message shows at most


def short(value: object, limit: int = SHOWN) -> str:
    """A ``repr``-like text of ``value`` of at most about ``limit`` characters, built
    without ever formatting more than ``limit`` characters of any part of it."""
    out: list[str] = []
    budget = [limit + 1]

    def put(text: str) -> bool:
        if budget[0] <= 0:
            return False
        out.append(text[: budget[0]])
        budget[0] -= len(text)
        return budget[0] > 0

    def walk(v: object, depth: int) -> bool:
        if isinstance(v, bool) or v is None:
            return put(repr(v))
        if isinstance(v, int):
            if v.bit_length() > 3 * limit:  # ~limit decimal digits: never str() it whole
                return put(f"<integer of about {int(v.bit_length() * math.log10(2)) + 1} digits>")
            return put(repr(v))
        if isinstance(v, float):
            return put(repr(float(v)))  # numpy's float64 repr is np.float64(...)
        if isinstance(v, str):
            return put(repr(v[: limit + 1]))
        if isinstance(v, (bytes, bytearray)):
            return put(repr(bytes(v[: limit + 1])))
        if depth > 4:
            return put("...")
        if isinstance(v, dict):
            if not put("{"):
                return False
            for i, (k, x) in enumerate(v.items()):
                if i and not put(", "):
                    return False
                if not (walk(k, depth + 1) and put(": ") and walk(x, depth + 1)):
                    return False
            return put("}")
        if isinstance(v, (list, tuple)):
            o, c = ("[", "]") if isinstance(v, list) else ("(", ")")
            if not put(o):
                return False
            for i, x in enumerate(v):
                if i and not put(", "):
                    return False
                if not walk(x, depth + 1):
                    return False
            return put(c)
        if hasattr(v, "shape") and hasattr(v, "tolist"):  # numpy array or scalar
            size = getattr(v, "size", 1)
            return walk(v.tolist(), depth + 1) if size <= 64 else put(f"<array {tuple(v.shape)}>")
        return put(repr(v)[: limit + 1])  # paths, sets, ...: their repr is short

    complete = walk(value, 0)
    text = "".join(out)
    if not complete or len(text) > limit:
        text = text[: limit - 3] + "..."
    return text.replace("\n", " ")


class InputError(ValueError):
    """Bad user input: one line naming field, value and rule."""

    def __init__(self, field: str, value: object, rule: str) -> None:
        self.field = field
        self.value = value
        self.rule = rule
        super().__init__(self.message)

    def __reduce__(self):
        return (type(self), (self.field, self.value, self.rule))

    @property
    def message(self) -> str:
        if self.value is None and self.rule.startswith(("is required", "top level")):
            # no value to show: "mu: is required", not "mu: None: is required"
            return f"{self.field}: {self.rule}".replace("\n", " ")
        return f"{self.field}: {short(self.value)}: {self.rule}".replace("\n", " ")


class SpecError(InputError):
    """A part spec (YAML) is malformed or physically impossible."""


def kind_of(data: object) -> str:
    """What a parsed YAML document is, in words (for "top level must be a mapping")."""
    if data is None:
        return "an empty document"
    return {list: "a list", str: "a string", int: "a number", float: "a number",
            bool: "a boolean"}.get(type(data), f"a {type(data).__name__}")


class MechanicsError(ValueError):
    """A mechanics query has no meaningful answer (singular Jacobian, no valid pose, ...).

    Raised instead of returning NaN.  The CLI reports it like an
    :class:`InputError` (one line, exit code 2) because it is always caused
    by the state the user asked for.
    """
