"""The part specs shipped with chamferless (the repository's ``configs/``),
found the same way in a source checkout and after a wheel install: the package
carries them as data (``contacts/configs`` links to ``configs/``).

A spec argument on the command line is a path, or the name of a shipped spec
(``thesis-3d`` or ``thesis-3d.yaml``); a path that exists wins.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from contacts.errors import SpecError


def _folder() -> Path:
    return Path(str(resources.files("contacts") / "configs"))


def shipped() -> dict[str, Path]:
    """Name -> path of every shipped spec, sorted by name."""
    folder = _folder()
    if not folder.is_dir():
        return {}
    return {p.stem: p for p in sorted(folder.glob("*.yaml"), key=lambda p: p.stem)}


def shipped_path(name: str) -> Path:
    """The path of the shipped spec ``name`` (with or without ``.yaml``)."""
    found = shipped().get(name[:-5] if name.endswith(".yaml") else name)
    if found is None:
        raise SpecError("spec", name, "is not a shipped spec (chamferless configs lists them)")
    return found


def resolve(arg: str | Path) -> Path:
    """A spec argument: an existing file, else a shipped spec of that name, else the
    path unchanged (so that the loader says what is wrong with it).  A folder of that
    name (an earlier ``-o thesis-3d``, say) does not hide the shipped spec."""
    p = Path(arg)
    if p.is_file() or p.parent != Path("."):
        return p
    name = p.name[:-5] if p.name.endswith(".yaml") else p.name
    return shipped().get(name, p)
