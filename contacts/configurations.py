"""The contact catalogue's public entry: every configuration of the planar
(``dim=2``, :mod:`contacts.planar.enumeration`) or spatial (``dim=3``,
:mod:`contacts.spatial.enumeration`) peg, cached per options.
"""

from __future__ import annotations

from functools import lru_cache

from contacts.catalogue import Configuration, ConfigurationSet, Options
from contacts.planar.enumeration import enumerate_planar
from contacts.spatial.enumeration import enumerate_spatial


def enumerate_configurations(dim: int = 3, **options) -> ConfigurationSet:
    """All configurations of the planar (``dim=2``) or spatial (``dim=3``) peg.

    Options (spatial): ``rules`` ("thesis" | "literal"), ``max_contacts``
    (default 4, counting constraints: an edge-corner or line-on-plane contact
    counts two), ``kinds`` (contact kinds allowed, default edge-edge and
    vertex-face; add "edge-corner", "line-plane", "vertex-top"), ``columns``
    ("thesis": the thesis's notation columns; "all": any group, e.g. SE2O,
    V3), ``shape`` ("rectangle" | "square": the symmetry group used for
    orbits).  The planar model takes ``rules`` and ``max_contacts`` (default
    2).  Results are cached per options; the objects are immutable.
    """
    opts = Options.make(dim=dim, **options)
    return _enumerate_cached(opts)


@lru_cache(maxsize=32)
def _enumerate_cached(opts: Options) -> ConfigurationSet:
    return enumerate_uncached(opts)


def enumerate_uncached(opts: Options) -> ConfigurationSet:
    """The enumeration without the cache (for benchmarks)."""
    return enumerate_planar(opts) if opts.dim == 2 else enumerate_spatial(opts)


def configuration(cid: str, dim: int | None = None, **options) -> Configuration:
    """The configuration with this id (a planar label such as ``"3"`` or
    ``"5'"``, or a spatial id such as ``"SE++/TEy0"``) under the options."""
    if dim is None:
        dim = 3 if "/" in cid else 2
    return enumerate_configurations(dim=dim, **options).get(cid)
