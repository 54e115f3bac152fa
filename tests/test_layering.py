"""The package layout's rules (docs/architecture.md), checked on the source.

Every module's imports are read with :mod:`ast`, including those inside
functions (a lazy import is still a dependency).  ``from pkg import name``
counts as an import of ``pkg.name`` when that is a module, else of ``pkg``.
The implicit import of a parent package's ``__init__`` is not counted: it is
how Python loads any submodule, not a dependency one module chose; nor are
imports under ``if TYPE_CHECKING:``, which never run.
"""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("contacts", "planner")


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for f in sorted((ROOT / pkg).rglob("*.py")):
            parts = f.relative_to(ROOT).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = f
    return out


def _resolve(name: str, modules: dict[str, Path]) -> str | None:
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def _imports(mod: str, path: Path, modules: dict[str, Path]) -> set[str]:
    is_pkg = path.name == "__init__.py"
    here = mod if is_pkg else mod.rpartition(".")[0]
    found: set[str] = set()
    tree = ast.parse(path.read_text(), str(path))
    typing_only = {id(n) for block in ast.walk(tree) if isinstance(block, ast.If)
                   and getattr(block.test, "id", None) == "TYPE_CHECKING"
                   for stmt in block.body for n in ast.walk(stmt)}
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue  # annotations only: never executed, not a dependency
        if isinstance(node, ast.Import):
            for a in node.names:
                found.add(a.name)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = here.split(".")
                anchor = anchor[: len(anchor) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            for a in node.names:
                sub = f"{base}.{a.name}"
                found.add(sub if sub in modules else base)
    return {r for n in found if (r := _resolve(n, modules)) and r != mod}


def _loaded_by_name(path: Path) -> set[str]:
    """The modules a module imports by name at run time: the string entries of its
    ``COMMAND_MODULES`` tuple (how the CLI loads its sub-commands with importlib)."""
    tree = ast.parse(path.read_text(), str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "COMMAND_MODULES"
                                                for t in node.targets):
            names |= {e.value for e in node.value.elts if isinstance(e, ast.Constant)}
    return names


@pytest.fixture(scope="module")
def graph() -> nx.DiGraph:
    modules = _modules()
    g = nx.DiGraph()
    g.add_nodes_from(modules)
    for mod, path in modules.items():
        for dep in _imports(mod, path, modules) | _loaded_by_name(path):
            g.add_edge(mod, dep)
    return g


def test_the_graph_sees_known_imports(graph):
    # The checker itself must see static, lazy and relative imports, or the
    # tests below would pass on an empty graph.
    assert graph.has_edge("planner.cli.entry", "contacts.errors")
    assert graph.has_edge("contacts.configurations", "contacts.planar.enumeration")
    assert graph.number_of_edges() > 100


def test_the_graph_sees_the_commands_loaded_by_name(graph):
    # entry.COMMAND_MODULES are imported with importlib: still dependencies
    assert graph.has_edge("planner.cli.entry", "planner.cli.sweep")
    assert graph.has_edge("planner.cli.entry", "planner.cli.plan")


def test_nothing_outside_the_cli_imports_the_cli(graph):
    # The CLI is a thin shell over the library: no room below it may call back up into it
    # (the API and the sweep call the pipelines, never argv).
    bad = [(a, b) for a, b in graph.edges
           if b.startswith("planner.cli") and not a.startswith("planner.cli")]
    assert bad == []


def test_the_library_rooms_sit_below_the_pipelines(graph):
    # spec -> ... -> strategy -> report -> check / simulate -> pipelines -> api / sweep -> cli
    below = ("contacts", "planner.planar", "planner.spatial", "planner.feasibility")
    above = ("planner.pipelines", "planner.api", "planner.sweep", "planner.cli")
    bad = [(a, b) for a, b in graph.edges if a.startswith(below) and b.startswith(above)]
    assert bad == []


def test_no_import_cycles(graph):
    cycles = [sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1]
    assert cycles == [], f"import cycles: {cycles}"


def test_contacts_never_imports_planner(graph):
    bad = [(a, b) for a, b in graph.edges if a.startswith("contacts") and b.startswith("planner")]
    assert bad == []


def test_planar_and_spatial_rooms_are_independent(graph):
    # A 2-D module and a 3-D module share mechanics through contacts/ or a
    # shared planner module, never by importing each other's room.
    rooms = {"planner.planar": "planner.spatial", "planner.spatial": "planner.planar",
             "contacts.planar": "contacts.spatial", "contacts.spatial": "contacts.planar"}
    bad = [(a, b) for a, b in graph.edges for src, dst in rooms.items()
           if a.startswith(src + ".") and b.startswith(dst)]
    assert bad == []


def test_mechanics_and_search_do_not_import_feasibility_or_cli(graph):
    # Data flows one way: spec -> ... -> strategy -> report -> check / simulate.
    bad = [(a, b) for a, b in graph.edges
           if a.startswith(("planner.planar", "planner.spatial"))
           and b.startswith(("planner.feasibility", "planner.cli"))]
    assert bad == []


def test_no_module_is_too_long_to_read():
    # "A class or module should read in one sitting": a few hundred lines.
    long = {str(p.relative_to(ROOT)): n for p in _modules().values()
            if (n := len(p.read_text().splitlines())) > 600}
    assert long == {}


def _definitions():
    for path in _modules().values():
        tree = ast.parse(path.read_text(), str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                yield path, node, node.end_lineno - node.lineno + 1


def test_no_function_or_class_is_too_long_to_read():
    # Split along their own seams: a function reads at a glance (60 lines), a class in one
    # sitting (250).  Counted from the def line to the last line, as ast sees them.
    long = sorted(f"{p.relative_to(ROOT)}:{n.lineno} {n.name} ({size} lines)"
                  for p, n, size in _definitions()
                  if size > (250 if isinstance(n, ast.ClassDef) else 60))
    assert long == []
