"""The package-level import graph of geosmc has no cycle, and generic packages never import a system kit at module
level (issue 21): a module's top-level ``import``/``from … import`` statements (not those inside functions, which
load heavy optional libraries or a kit on demand) are the edges, between subpackages of geosmc (``geosmc.spec``,
``geosmc.cosim``, …; ``geosmc.systems.<kit>`` each its own node)."""
import ast
from pathlib import Path

import geosmc

ROOT = Path(geosmc.__file__).resolve().parent
ANALYSIS = ROOT.parent / "analysis"  # installed as geosmc.analysis


def _modules():
    for base, pkg in ((ROOT, "geosmc"), (ANALYSIS, "geosmc.analysis")):
        for p in sorted(base.rglob("*.py")):
            rel = p.relative_to(base).with_suffix("")
            parts = [x for x in rel.parts if x != "__init__"]
            name = ".".join([pkg, *parts])
            yield name, p, p.name == "__init__.py"


def _node(module: str) -> str:
    """The graph node of a module: geosmc.<subpackage>, with each kit folder geosmc.systems.<kit> its own node."""
    parts = module.split(".")
    if parts[:2] == ["geosmc", "systems"] and len(parts) > 3:
        return ".".join(parts[:3])
    if parts[:2] == ["geosmc", "systems"] and len(parts) == 3 and parts[2] not in ("kit", "noise"):
        return ".".join(parts[:3])
    return ".".join(parts[:2])


def _resolve(module: str, is_pkg: bool, node) -> list:
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    base = module.split(".") if is_pkg else module.split(".")[:-1]
    if node.level:
        base = base[:len(base) - (node.level - 1)]
        target = ".".join(base + ([node.module] if node.module else []))
    else:
        target = node.module or ""
    out = [target]
    out += [f"{target}.{a.name}" for a in node.names]  # `from . import spec`: the submodule itself
    return out


def _graph(all_levels: bool = False):
    """{node: {(imported node, module, target)}} from module-level imports (``all_levels``: every import
    statement, those inside functions included)."""
    known = {name for name, _, _ in _modules()}
    edges = {}
    for name, path, is_pkg in _modules():
        tree = ast.parse(path.read_text())
        for stmt in (list(ast.walk(tree)) if all_levels else tree.body):  # module level: also top-level if/try
            stack = [stmt]
            while stack:
                n = stack.pop()
                if isinstance(n, (ast.Import, ast.ImportFrom)):
                    for t in _resolve(name, is_pkg, n):
                        if t.startswith("geosmc") and t in known:
                            a, b = _node(name), _node(t)
                            if a != b:
                                edges.setdefault(a, set()).add((b, name, t))
                elif isinstance(n, (ast.If, ast.Try)) and not all_levels:
                    stack.extend(n.body + getattr(n, "orelse", []) + [h for x in getattr(n, "handlers", [])
                                                                     for h in x.body])
    return edges


def _cycle(edges):
    graph = {a: {b for b, _, _ in es} for a, es in edges.items()}
    state = {}

    def visit(v, path):
        state[v] = 1
        for w in sorted(graph.get(v, ())):
            if state.get(w) == 1:
                return path + [v, w]
            if w not in state:
                c = visit(w, path + [v])
                if c:
                    return c
        state[v] = 2
        return None

    for v in sorted(graph):
        if v not in state:
            c = visit(v, [])
            if c:
                return c
    return None


def _assert_acyclic(edges):
    cycle = _cycle(edges)
    if cycle:
        start = cycle.index(cycle[-1])
        loop = cycle[start:]
        why = [next((f"{m} imports {t}" for b, m, t in edges[a] if b == c), "") for a, c in zip(loop, loop[1:])]
        raise AssertionError("package-level import cycle: " + " -> ".join(loop) + "\n  " + "\n  ".join(why))


def test_no_package_level_import_cycle():
    _assert_acyclic(_graph())


def test_no_package_level_import_cycle_counting_function_level_imports():
    """No cycle is held apart by a function-level import: every import statement, at any level, is an edge. (The
    names a package keeps for code that moved above it are forwarded by its ``_MOVED`` table, checked below, and
    the registry finds kits by name: neither is an import of the module's own code.)"""
    _assert_acyclic(_graph(all_levels=True))


def test_moved_names_resolve_to_their_new_home():
    """Every ``_MOVED`` alias table of a generic module forwards each name to the module that defines it now."""
    import importlib

    seen = 0
    for name, path, _ in _modules():
        tree = ast.parse(path.read_text())
        if not any(isinstance(n, ast.Assign) and any(getattr(t, "id", "") == "_MOVED" for t in n.targets)
                   for n in tree.body):
            continue
        mod = importlib.import_module(name)
        for alias, target in mod._MOVED.items():
            got, new = getattr(mod, alias), getattr(importlib.import_module(target), alias)
            assert got is new or got == new, (name, alias)  # a computed table (OWN_FMU) is equal, not the same
            seen += 1
    assert seen >= 5


def test_generic_packages_never_import_a_kit_at_module_level():
    edges = _graph()
    kits = {f"geosmc.systems.{d.name}" for d in (ROOT / "systems").iterdir() if (d / "kit.py").is_file()}
    bad = [(a, m, t) for a, es in edges.items() if a not in kits for b, m, t in es if b in kits]
    assert not bad, bad


def test_generic_packages_never_import_a_kit_even_inside_functions():
    """Shared code reaches a system only through the registry (geosmc.systems.kit: ``get``, ``kits``, ``moved``):
    not one import statement of a generic module, at any level, names a kit's module."""
    edges = _graph(all_levels=True)
    kits = {f"geosmc.systems.{d.name}" for d in (ROOT / "systems").iterdir() if (d / "kit.py").is_file()}
    bad = sorted(f"{m} imports {t}" for a, es in edges.items() if a not in kits for b, m, t in es if b in kits)
    assert not bad, "\n".join(bad)
