"""The import structure of the package: every module imports, no module imports a module that
(directly or not) imports it back, and the command line (``motionid.cli``) is the top layer:
nothing outside it imports it.

Imports are read from the source with :mod:`ast`, function-level ones included (a lazy import
is still a dependency); imports under ``if TYPE_CHECKING:`` are left out (they never run).
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

import motionid

ROOT = Path(motionid.__file__).parent

#: Cycles between top-level parts of the package (``motionid.X``, a module or a package taken
#: whole) that are known and still to be resolved; a new one fails the test.
KNOWN_TOP_LEVEL_CYCLES: set[frozenset[str]] = set()


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        elif parts[-1] == "__main__":
            continue  # runs the command; importing it would run it
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def _import_nodes(tree: ast.AST):
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and _is_type_checking(node):
            stack.extend(node.orelse)
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        stack.extend(ast.iter_child_nodes(node))


def _known(name: str) -> str | None:
    """The module ``name`` is, or the innermost package it is in."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _imported(module: str, path: Path) -> set[str]:
    """The motionid modules that ``module`` imports (``from P import m`` of a submodule ``m``
    counts as an import of ``P.m``, of anything else as an import of ``P``)."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = set()
    for node in _import_nodes(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(_known(a.name) for a in node.names if a.name.split(".")[0] == "motionid")
            continue
        if node.level:
            base = package.split(".")[:len(package.split(".")) - node.level + 1]
            source = ".".join(base + ([node.module] if node.module else []))
        else:
            source = node.module or ""
        if source.split(".")[0] != "motionid":
            continue
        for a in node.names:
            sub = f"{source}.{a.name}"
            out.add(sub if sub in MODULES else _known(source))
    out.discard(None)
    out.discard(module)
    return out


GRAPH = {m: _imported(m, p) for m, p in MODULES.items()}


def _cycles(graph: dict[str, set[str]]) -> list[set[str]]:
    """The strongly connected components of more than one node (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            v, children = work[-1]
            w = next(children, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph.get(w, ())))))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                component = set()
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    component.add(w)
                    if w == v:
                        break
                if len(component) > 1:
                    found.append(component)
    return found


def _top(module: str) -> str:
    return ".".join(module.split(".")[:2])


def test_the_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [{"a", "b", "c"}]
    assert _cycles({"a": {"b"}, "b": set()}) == []


@pytest.mark.parametrize("module", sorted(MODULES))
def test_every_module_imports(module):
    importlib.import_module(module)


def test_no_import_cycle_between_modules():
    cycles = _cycles(GRAPH)
    assert not cycles, "import cycles: " + "; ".join(" <-> ".join(sorted(c)) for c in cycles)


def test_no_new_import_cycle_between_top_level_parts():
    top: dict[str, set[str]] = {}
    for m, imported in GRAPH.items():
        top.setdefault(_top(m), set()).update(_top(x) for x in imported if _top(x) != _top(m))
    new = [c for c in _cycles(top) if not any(c <= known for known in KNOWN_TOP_LEVEL_CYCLES)]
    assert not new, "new cycles: " + "; ".join(" <-> ".join(sorted(c)) for c in new)


def test_only_the_command_line_imports_the_command_line():
    def is_cli(m: str) -> bool:
        return m == "motionid.cli" or m.startswith("motionid.cli.")

    importers = sorted(m for m, imported in GRAPH.items()
                       if not is_cli(m) and any(is_cli(x) for x in imported))
    assert not importers, f"outside motionid.cli, these import it: {importers}"
    assert "motionid.cli.parser" in MODULES  # the rule is about a package that exists


def test_no_subcommand_module_imports_another():
    """A subcommand module of ``motionid.cli`` imports only the shared helpers
    (``options``, ``types``, ``outputs``: the checks of what a command writes, ``impedance``:
    the impedance law's flags and commands, which ``identify`` and ``validate`` both take, and
    ``lab_input``: reading lab files, which ``convert`` and ``identify`` both do); ``parser``
    and the package itself gather the subcommands."""
    shared = {"motionid.cli.options", "motionid.cli.types", "motionid.cli.impedance",
              "motionid.cli.lab_input", "motionid.cli.outputs"}
    gatherers = {"motionid.cli", "motionid.cli.parser"}
    for m, imported in GRAPH.items():
        if m.startswith("motionid.cli.") and m not in gatherers | shared:
            wrong = {x for x in imported if x.startswith("motionid.cli") and x not in shared}
            assert not wrong, f"{m} imports {sorted(wrong)}"


#: The layers of the package, lowest first: a part imports only from its own layer or below.
LAYERS = [
    {"motionid.errors", "motionid.filters", "motionid.timeseries", "motionid.swing_path",
     "motionid.frames"},
    {"motionid.recording", "motionid.signal_table", "motionid.plants", "motionid.controllers",
     "motionid.core"},
    {"motionid.lab"},
    {"motionid.walking_recording"},
    {"motionid.io"},
    {"motionid.standing", "motionid.walking", "motionid.exo"},
    {"motionid.identify", "motionid.progress", "motionid.bundled"},
    {"motionid.report"},
    {"motionid.study", "motionid.demo"},
    {"motionid.results"},
    {"motionid.cli"},
]


def _layer(part: str) -> int:
    return next(i for i, layer in enumerate(LAYERS) if part in layer)


def test_every_top_level_part_has_a_layer():
    parts = {_top(m) for m in MODULES} - {"motionid"}
    assert parts == set().union(*LAYERS)


def test_parts_import_only_downward_and_the_engine_knows_no_family():
    upward = sorted((m, d) for m, deps in GRAPH.items() for d in deps
                    if _top(m) != "motionid" and _top(d) != "motionid"
                    and _layer(_top(d)) > _layer(_top(m)))
    assert upward == []
    core = {d for m, deps in GRAPH.items() if _top(m) == "motionid.core" for d in deps}
    assert {_top(d) for d in core} <= {"motionid.core", "motionid.errors"}
    for a, b in (("motionid.standing", "motionid.walking"), ("motionid.walking", "motionid.standing")):
        assert not any(_top(d) == b for m, deps in GRAPH.items() if _top(m) == a for d in deps)
