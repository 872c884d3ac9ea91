"""The package's import graph: no cycle among mlpcpg modules, and no chain deeper than MAX_DEPTH.

The graph is read from the source (an AST scan, nothing imported): an edge from a module to
every mlpcpg module it imports, at module level or inside a function (a lazy import runs too,
only later), but not under `if TYPE_CHECKING:` (never runs). `from mlpcpg.a import b` names the
submodule `mlpcpg.a.b` where there is one, else the package `mlpcpg.a`. Importing a module
also runs the `__init__` of each package above it, so a module outside a package that imports
from inside it also depends on that package's `__init__` (a module inside it does not: the
package is already being imported).
"""

from __future__ import annotations

import ast
from functools import cache
from pathlib import Path

import pytest

PACKAGE = "mlpcpg"
ROOT = Path(__file__).resolve().parents[1] / PACKAGE
#: Modules in the longest chain of imports, its ends counted. Issue 30 aims at 9 (it was 13,
#: with two cycles); the longest is the figures' (cli -> figures.cli -> figures.make ->
#: figures.<figure> -> figures.panels -> figures.tables -> figures.style -> configurations ->
#: actor_spec -> policies.mlp_cpg -> symmetry -> contract), the evaluation's is 11 (cli ->
#: evaluation.cli -> evaluate -> locomotion -> settings.evaluation -> settings.train ->
#: configurations -> ...), training's 11 (cli -> training.dispatch -> training.loop ->
#: training.run_folder -> checkpoint -> settings.train -> configurations -> ...). A ratchet:
#: lower it as the layers below flatten (`build_actor` out of actor_spec takes 2 levels off
#: every chain through it).
MAX_DEPTH = 12


def module_files(root: Path = ROOT) -> dict[str, Path]:
    """Every module of the package by dotted name (a package by its own name)."""
    modules = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        modules[name] = path
    return modules


def _runtime_imports(tree: ast.AST):
    """The import statements of `tree`, except those under `if TYPE_CHECKING:`."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.If) and ast.unparse(node.test) in ("TYPE_CHECKING",
                                                                    "typing.TYPE_CHECKING"):
            yield from (n for child in node.orelse for n in _runtime_imports_of(child))
            continue
        yield from _runtime_imports_of(node)


def _runtime_imports_of(node: ast.AST):
    if isinstance(node, ast.Import | ast.ImportFrom):
        yield node
    else:
        yield from _runtime_imports(node)


def _targets(node: ast.Import | ast.ImportFrom, importer: str, is_package: bool,
             modules: dict[str, Path]) -> set[str]:
    if isinstance(node, ast.Import):
        return {alias.name for alias in node.names if alias.name in modules}
    base = node.module or ""
    if node.level:  # relative: from the importer's package
        package = importer.split(".") if is_package else importer.split(".")[:-1]
        anchor = package[:len(package) - node.level + 1]
        base = ".".join([*anchor, base] if base else anchor)
    names = {f"{base}.{alias.name}" for alias in node.names}
    submodules = {name for name in names if name in modules}
    return submodules | ({base} if base in modules and names - submodules else set())


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    """Each module's intra-package imports (module docstring)."""
    modules = module_files(root)
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        edges: set[str] = set()
        for node in _runtime_imports(ast.parse(path.read_text(), str(path))):
            for target in _targets(node, name, is_package, modules):
                edges.add(target)
                parts = target.split(".")
                for k in range(2, len(parts)):  # the packages above it, below the root
                    package = ".".join(parts[:k])
                    if package in modules and not (name + ".").startswith(package + "."):
                        edges.add(package)
        graph[name] = edges - {name}
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of `graph` as [a, b, ..., a], or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for target in sorted(graph[node]):
            if state.get(target) == 1:
                return [*path[path.index(target):], target]
            if target not in state and (cycle := visit(target)):
                return cycle
        state[node] = 2
        path.pop()
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def longest_chain(graph: dict[str, set[str]]) -> list[str]:
    """The longest chain of imports of an acyclic `graph`, from importer to imported."""
    @cache
    def chain(node: str) -> tuple[str, ...]:
        below = [chain(target) for target in graph[node]]
        return (node, *max(below, key=len, default=()))

    return list(max((chain(node) for node in sorted(graph)), key=len))


def test_the_scan_reads_lazy_relative_and_package_imports(tmp_path):
    root = tmp_path / PACKAGE
    (root / "sub").mkdir(parents=True)
    (root / "__init__.py").write_text("")
    (root / "sub" / "__init__.py").write_text("from mlpcpg.sub.leaf import VALUE\n")
    (root / "sub" / "leaf.py").write_text("VALUE = 1\n")
    (root / "top.py").write_text(
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n    from mlpcpg import lazy\n"
        "def f():\n    from mlpcpg.sub.leaf import VALUE\n    return VALUE\n")
    (root / "lazy.py").write_text("from . import top\nfrom .sub import VALUE\n")
    graph = import_graph(root)
    assert graph == {"mlpcpg": set(), "mlpcpg.sub": {"mlpcpg.sub.leaf"},
                     "mlpcpg.sub.leaf": set(), "mlpcpg.top": {"mlpcpg.sub.leaf", "mlpcpg.sub"},
                     "mlpcpg.lazy": {"mlpcpg.top", "mlpcpg.sub"}}
    assert find_cycle(graph) is None
    assert longest_chain(graph) == ["mlpcpg.lazy", "mlpcpg.top", "mlpcpg.sub", "mlpcpg.sub.leaf"]
    assert find_cycle({**graph, "mlpcpg.sub.leaf": {"mlpcpg.lazy"}}) == [
        "mlpcpg.lazy", "mlpcpg.sub", "mlpcpg.sub.leaf", "mlpcpg.lazy"]


@pytest.fixture(scope="module")
def graph():
    return import_graph()


def test_no_module_imports_itself_back_through_others(graph):
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_no_chain_of_imports_is_deeper_than_the_limit(graph):
    chain = longest_chain(graph)
    assert len(chain) <= MAX_DEPTH, f"{len(chain)} levels: " + " -> ".join(chain)
