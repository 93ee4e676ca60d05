"""jaccli's modules import each other one way: the graph of imports in jaccli/ (those
inside functions included) has no cycle."""

from __future__ import annotations

import ast
import pathlib

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / "jaccli"


def modules() -> dict[str, pathlib.Path]:
    """Every module of the package by its dotted name (a package by its own name)."""
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = ("jaccli", *path.relative_to(PACKAGE).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def imports(name: str, source: str, is_package: bool, known) -> set[str]:
    """The modules of ``known`` that module ``name`` imports, anywhere in its code.

    ``from X import y`` imports ``X.y`` when that is a module, else ``X`` itself; importing
    ``a.b.c`` runs the packages ``a.b`` first, counted too unless they enclose ``name``
    (a module's own packages are being imported already)."""
    package = name if is_package else name.rpartition(".")[0]
    targets = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            targets.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join(base + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            subs = {f"{base}.{alias.name}" for alias in node.names} & set(known)
            targets.update(subs)
            if len(subs) < len(node.names):
                targets.add(base)
    found = set()
    for target in targets:
        parts = target.split(".")
        for k in range(1, len(parts) + 1):
            mod = ".".join(parts[:k])
            if mod in known and mod != name and (k == len(parts) or not name.startswith(mod + ".")):
                found.add(mod)
    return found


def cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as [a, b, …, a], or None (depth-first search)."""
    state: dict[str, int] = {}  # 1 on the current path, 2 done
    path: list[str] = []

    def visit(node):
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def graph() -> dict[str, set[str]]:
    known = modules()
    return {name: imports(name, path.read_text(encoding="utf-8"), path.name == "__init__.py", known)
            for name, path in known.items()}


def test_the_rules_of_the_graph():
    """The rules above on small sources (a check of the checker)."""
    known = {"p", "p.a", "p.b", "p.sub", "p.sub.c"}

    def edges(name, source, is_package=False):
        return imports(name, source, is_package, known)

    assert edges("p.a", "from . import b") == {"p.b"}  # a submodule
    assert edges("p.a", "from . import __version__") == {"p"}  # a name of the package
    assert edges("p.a", "def f():\n    from .sub.c import g") == {"p.sub", "p.sub.c"}  # inside a function
    assert edges("p.sub.c", "from ..b import x\nfrom . import y") == {"p.b", "p.sub"}
    assert edges("p.sub.c", "import p.sub.c, p.a\nfrom p import b, os") == {"p.a", "p.b", "p"}
    assert edges("p.sub", "from .c import x", is_package=True) == {"p.sub.c"}
    assert edges("p.a", "import os\nfrom numpy import linalg") == set()
    assert cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None


def test_no_import_cycle():
    g = graph()
    assert "jaccli.robots" in g["jaccli.robotfile"]  # the package's own modules are read
    found = cycle(g)
    assert found is None, "import cycle: " + " -> ".join(found)
