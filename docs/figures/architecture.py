"""Draws docs/figures/architecture.png: the rooms of the package and the imports
between them (read from the source, as tests/test_layering.py reads them).

Run from the repository root: ``python docs/figures/architecture.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import networkx as nx  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))
from test_layering import _imports, _loaded_by_name, _modules  # noqa: E402

# Rooms, left to right in the order data flows through them.
ROOMS = [
    ("contacts (spec, elements,\ncatalogue, configurations)", (
        "contacts.spec", "contacts.errors", "contacts.units", "contacts.elements",
        "contacts.catalogue", "contacts.configurations", "contacts.linkage", "contacts")),
    ("contacts.planar", ("contacts.planar",)),
    ("contacts.spatial", ("contacts.spatial",)),
    ("planar.thesis", ("planner.planar.thesis", "planner.planar")),
    ("planar.exact", ("planner.planar.exact",)),
    ("spatial.graph", ("planner.spatial.graph", "planner.spatial")),
    ("spatial.thesis", ("planner.spatial.thesis",)),
    ("spatial.exact", ("planner.spatial.exact",)),
    ("spatial.corner", ("planner.spatial.corner",)),
    ("feasibility.check", ("planner.feasibility.check",)),
    ("feasibility.sim", ("planner.feasibility.sim", "planner.feasibility")),
    ("pipelines", ("planner.pipelines",)),
    ("api", ("planner.api",)),
    ("sweep", ("planner.sweep",)),
    ("cli", ("planner.cli",)),
    ("planner (output,\ncluster, progress)", ("planner",)),
]
POS = {
    "contacts (spec, elements,\ncatalogue, configurations)": (0.0, 0.0),
    "contacts.planar": (1.0, 1.2), "contacts.spatial": (1.0, -1.2),
    "planar.thesis": (2.2, 2.0), "planar.exact": (2.2, 0.8),
    "spatial.graph": (2.2, -0.4), "spatial.thesis": (3.0, -1.2),
    "spatial.exact": (2.2, -2.0), "spatial.corner": (3.0, -2.8),
    "feasibility.check": (4.0, 0.8), "feasibility.sim": (4.0, -1.2),
    "pipelines": (5.2, 0.0), "api": (6.4, 0.9), "sweep": (6.4, -0.9),
    "cli": (7.6, 0.0), "planner (output,\ncluster, progress)": (4.6, 2.6),
}


def room_of(mod: str) -> str:
    best = None
    for name, prefixes in ROOMS:
        for p in prefixes:
            if (mod == p or mod.startswith(p + ".")) and (best is None or len(p) > best[1]):
                best = (name, len(p))
    return best[0]


def main() -> None:
    modules = _modules()
    g = nx.DiGraph()
    g.add_nodes_from(name for name, _ in ROOMS)
    for mod, path in modules.items():
        for dep in _imports(mod, path, modules) | _loaded_by_name(path):
            a, b = room_of(mod), room_of(dep)
            if a != b:
                g.add_edge(a, b)
    fig, ax = plt.subplots(figsize=(13, 7))
    nx.draw_networkx_edges(g, POS, ax=ax, arrows=True, arrowsize=14, edge_color="#777777",
                           node_size=3800, connectionstyle="arc3,rad=0.06")
    nx.draw_networkx_nodes(g, POS, ax=ax, node_color="#dde8f5", edgecolors="#2b5d8a",
                           node_size=3800, node_shape="s")
    nx.draw_networkx_labels(g, POS, ax=ax, labels={n: n.replace(" (", "\n(").replace(".", ".\n", 1)
                                                   for n in g}, font_size=8)
    ax.set_title("chamferless: rooms and their imports (an arrow points from importer to imported)",
                 fontsize=10)
    ax.axis("off")
    ax.margins(0.12)
    fig.tight_layout()
    fig.savefig(ROOT / "docs" / "figures" / "architecture.png", dpi=110)


if __name__ == "__main__":
    main()
