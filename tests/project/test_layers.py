"""The package's subpackages form layers: no import cycle between them, and no private name
(``_x``) imported from another subpackage (issue 14, deliverable 3).

Imports are read from the source (``ast``), at module level and inside functions alike: a
lazy import is still a dependency. Imports under ``if TYPE_CHECKING:`` are annotations only
and do not count. A top-level module (``planner/kernels.py``) is a unit of its own.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2] / "planner"


def unit_of(module: str) -> str | None:
    """The layer unit of a dotted module name: ``planner.<subpackage>`` or
    ``planner.<module>`` for a top-level module, ``planner`` for the package itself; None
    outside the package."""
    parts = module.split(".")
    if parts[0] != "planner":
        return None
    return ".".join(parts[:2])


def _module_name(path: Path, root: Path) -> str:
    rel = path.relative_to(root.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def imports_of(path: Path, root: Path = ROOT) -> list[tuple[str, list[str], int]]:
    """(module imported, names imported from it, line) of every import in ``path`` outside
    ``if TYPE_CHECKING:`` blocks; relative imports resolved."""
    tree = ast.parse(path.read_text(), filename=str(path))
    here = _module_name(path, root).split(".")
    package = here if path.name == "__init__.py" else here[:-1]
    out: list[tuple[str, list[str], int]] = []

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            out.extend((a.name, [], node.lineno) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.append((mod, [a.name for a in node.names], node.lineno))
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return out


def dependency_graph(root: Path = ROOT) -> tuple[dict[str, set[str]], list[str]]:
    """Edges between layer units, and the private names imported across units
    (``file:line: name from module``)."""
    edges: dict[str, set[str]] = {}
    private: list[str] = []
    for path in sorted(root.rglob("*.py")):
        src = unit_of(_module_name(path, root))
        for mod, names, line in imports_of(path, root):
            dst = unit_of(mod)
            if dst is None or dst == src:
                continue
            if dst == "planner":  # the package itself: a name it defines, or a subpackage
                subs = [n for n in names if (root / n).is_dir() or (root / f"{n}.py").is_file()]
                targets = [f"planner.{n}" for n in subs] or ["planner"]
            else:
                targets = [dst]
            for t in targets:
                if t != src:
                    edges.setdefault(src, set()).add(t)
            hidden = [n for n in names if n.startswith("_") and not n.startswith("__")]
            hidden += [p for p in mod.split(".") if p.startswith("_") and not p.startswith("__")]
            private += [f"{path.relative_to(root.parent)}:{line}: {n} from {mod}" for n in hidden]
    return edges, private


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one unit (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def connect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    nodes = set(edges) | {w for ws in edges.values() for w in ws}
    for v in sorted(nodes):
        if v not in index:
            connect(v)
    return found


def test_no_import_cycle_between_subpackages():
    edges, _ = dependency_graph()
    found = cycles(edges)
    detail = [" <-> ".join(c) + ": " + "; ".join(f"{a} -> {sorted(edges[a] & set(c))}" for a in c) for c in found]
    assert not found, "import cycles between subpackages:\n" + "\n".join(detail)


def test_no_private_name_imported_across_subpackages():
    _, private = dependency_graph()
    assert not private, "private names imported from another subpackage:\n" + "\n".join(private)


def test_the_pipeline_sits_above_timing_export_and_verify():
    edges, _ = dependency_graph()
    for low in ("planner.timing", "planner.exporters", "planner.verification"):
        assert "planner.pipeline" not in edges.get(low, set()), low
    assert "planner.verification" not in edges.get("planner.timing", set())
    assert "planner.exporters" not in edges.get("planner.timing", set())


@pytest.mark.parametrize("source, expected", [
    ("import planner.a\nfrom planner.b import _x\n", {"planner.a", "planner.b"}),
    ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from planner.c import C\n", set()),
    ("def f():\n    from planner.d.e import g\n", {"planner.d"}),
    ("from ..a import b\n", {"planner.a"}),
])
def test_the_reader_sees_lazy_imports_and_skips_annotations(tmp_path, source, expected):
    """The checks above can fail: lazy and relative imports count, TYPE_CHECKING imports do not."""
    root = tmp_path / "planner"
    (root / "z").mkdir(parents=True)
    (root / "z" / "m.py").write_text(source)
    edges, _ = dependency_graph(root)
    assert edges.get("planner.z", set()) == expected


def test_a_cycle_and_a_private_import_are_found(tmp_path):
    root = tmp_path / "planner"
    for name, text in {"a/m.py": "from planner.b.n import f\n", "b/n.py": "def f():\n    from planner.a import _g\n"}.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)
    edges, private = dependency_graph(root)
    assert cycles(edges) == [["planner.a", "planner.b"]]
    assert private == ["planner/b/n.py:2: _g from planner.a"]
    assert cycles({"planner.a": {"planner.b"}}) == []
