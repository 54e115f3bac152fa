"""The configuration graph of a plan report as GraphML and as a figure.

Nodes are configuration ids as the report writes them; each carries
``chosen`` (on the chosen path) and, where the report gives them, ``type`` and
``dof``.  Edges carry ``kind`` (the transition's event), ``cost`` where known and
``chosen``.  Both dimensions write the same attributes, so one script reads
either graph.
"""

from __future__ import annotations

from pathlib import Path

import networkx as nx

from contacts.errors import InputError
from planner.output import write_file_atomically


def corner_graph(path: dict) -> nx.DiGraph:
    """The graph a corner-first plan's search explored (report ``path``): its ``explored``
    edges (``"A -> B (kind)"``) and the found path's transitions, which carry their cost
    (score total) and exact margin.  A path may re-enter a configuration, so the chosen
    edges can form a cycle."""
    G = nx.DiGraph()
    for e in path.get("explored") or []:
        a, _, rest = str(e).partition(" -> ")
        b, _, kind = rest.rpartition(" (")
        if a and b:
            G.add_edge(a, b, kind=kind.rstrip(")"), chosen=False)
    for t in path.get("transitions") or []:
        a, b = str(t["from"]), str(t["to"])
        attrs = {"kind": t.get("kind"), "chosen": True}
        cost = (t.get("scores") or {}).get("total")
        if cost is not None:
            attrs["cost"] = float(cost)
        if isinstance(t.get("margin"), (int, float)):
            attrs["margin"] = float(t["margin"])
        G.add_edge(a, b, **attrs)
    order = [str(c) for c in path.get("configurations") or []]
    for n in G.nodes:
        G.nodes[n]["chosen"] = n in set(order)
    G.graph["path"] = " -> ".join(order)  # the order the drawing numbers (a string: GraphML)
    return G


def report_graph(data: dict) -> nx.DiGraph:
    g = data.get("graph")
    corner = data.get("path")
    if (not isinstance(g, dict) and isinstance(corner, dict) and corner.get("found")
            and isinstance(corner.get("transitions"), list)):
        return corner_graph(corner)
    if not isinstance(g, dict) or not isinstance(g.get("edges"), list):
        kind = data.get("kind") or (data.get("spec") or {}).get("kind")
        if kind == "planar":
            why = ("a planar plan does not search the 3-D configuration graph; --graphml applies "
                   "to 3-D plans (the corner-first path, or the graph searched with --start thesis "
                   "or a start: section)")
        elif kind == "spatial":
            why = ("its corner-first search found no path (report path.why); plan with "
                   "--start thesis for the thesis's searched graph")
        else:
            why = "plan it again with this version of chamferless"
        raise InputError("--graphml", data.get("kind") or "report",
                         f"the report has no graph to export: {why}")
    path = [str(c) for c in (data.get("chosen_path") or {}).get("configurations") or []]
    on_path = set(zip(path, path[1:], strict=False))
    G = nx.DiGraph()
    for n in g.get("node_list") or []:
        G.add_node(str(n["id"]), **{k: v for k, v in n.items() if k != "id" and v is not None})
    for e in g["edges"]:
        a, b = str(e["from"]), str(e["to"])
        attrs = {k: v for k, v in e.items() if k not in ("from", "to") and v is not None}
        G.add_edge(a, b, **attrs, chosen=(a, b) in on_path)
    for n in G.nodes:
        G.nodes[n]["chosen"] = n in path
    G.graph["path"] = " -> ".join(path)
    return G


def _draw(G: nx.DiGraph, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 7))
    pos = nx.spring_layout(G, seed=0, k=1.5 / max(len(G), 1) ** 0.5)
    chosen_e = [e for e in G.edges if G.edges[e]["chosen"]]
    other_e = [e for e in G.edges if not G.edges[e]["chosen"]]
    nx.draw_networkx_edges(G, pos, edgelist=other_e, ax=ax, edge_color="#bbbbbb", arrowsize=8)
    nx.draw_networkx_edges(G, pos, edgelist=chosen_e, ax=ax, edge_color="#c0392b", width=2.5,
                           arrowsize=14)
    colors = ["#c0392b" if G.nodes[n]["chosen"] else "#9ab8d8" for n in G.nodes]
    size = 120 if len(G) > 40 else 400
    nx.draw_networkx_nodes(G, pos, ax=ax, node_color=colors, node_size=size)
    order = [c for c in str(G.graph.get("path", "")).split(" -> ") if c in G]
    if order:  # the start: a green ring around its node
        nx.draw_networkx_nodes(G, pos, nodelist=order[:1], ax=ax, node_color="none",
                               edgecolors="#1e8449", linewidths=3, node_size=size * 2.2)
    labels = {n: n for n in G.nodes if len(G) <= 40 or G.nodes[n]["chosen"]}
    if order:
        labels[order[0]] = f"start: {order[0]}"
    nx.draw_networkx_labels(G, pos, labels=labels, ax=ax, font_size=7)
    nx.draw_networkx_edge_labels(G, pos, edge_labels=_step_numbers(order, G), ax=ax, font_size=7,
                                 font_color="#c0392b")
    ax.set_title(f"Configuration graph: {len(G)} configurations, {G.number_of_edges()} transitions; "
                 "red: the chosen path, its transitions numbered in order; green ring: the start",
                 fontsize=9)
    ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _step_numbers(order: list[str], G: nx.DiGraph) -> dict:
    """Each chosen transition's place on the path (1, 2, ...; several where the path
    passes it again) with its event, e.g. ``2: contact made``."""
    out: dict = {}
    for i, (a, b) in enumerate(zip(order, order[1:], strict=False), 1):
        if G.has_edge(a, b):
            out.setdefault((a, b), []).append(str(i))
    return {e: f"{','.join(n)}: {G.edges[e].get('kind', '')}".rstrip(": ") for e, n in out.items()}


def graph_writers(data: dict) -> list[tuple[str, object]]:
    """``(file name, writer(path))`` for ``graph.graphml`` and ``graph.png``; the graph is
    built here, so a report without one is refused before anything is written."""
    G = report_graph(data)
    return [("graph.graphml", lambda p: nx.write_graphml(G, p)), ("graph.png", lambda p: _draw(G, p))]


def write_graph(data: dict, folder: Path) -> list[str]:
    """Write ``graph.graphml`` and ``graph.png`` into ``folder`` (atomically)."""
    out = []
    for name, writer in graph_writers(data):
        write_file_atomically(folder / name, writer)
        out.append(name)
    return out
