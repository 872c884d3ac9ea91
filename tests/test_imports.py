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
#: Modules in the longest chain of imports, its ends counted. Issue 30 aimed at 9 (it was 13,
#: with two cycles). The longest chains are 9 (the figures': cli -> figures.figures_cli ->
#: figures.video_grid -> figures.video -> checkpoint -> policies.build -> policies.mlp_cpg ->
#: cpg -> contract; training's: cli -> training.dispatch -> training.ppo_algorithm ->
#: rl.ppo.runner_config -> ...). A ratchet: lower it as the layers flatten.
MAX_DEPTH = 9
#: The layers, from the ground up (README.md, Layout): a module imports only modules of its own
#: layer or of the layers below. Each entry names a module, or a package with all its modules;
#: a module's layer is that of the longest name that covers it.
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("facts", ("mlpcpg", "mlpcpg.contract", "mlpcpg.robot", "mlpcpg.seeds", "mlpcpg.io",
               "mlpcpg.provenance", "mlpcpg.capability", "mlpcpg.child_process",
               "mlpcpg.divergence")),
    ("settings", ("mlpcpg.settings",)),
    ("physics and rhythm", ("mlpcpg.cpg", "mlpcpg.symmetry", "mlpcpg.envs")),
    ("actors", ("mlpcpg.policies", "mlpcpg.checkpoint")),
    ("learners", ("mlpcpg.rl",)),
    ("evaluation", ("mlpcpg.evaluation",)),
    ("training", ("mlpcpg.training",)),
    ("figures", ("mlpcpg.figures",)),
    ("command line", ("mlpcpg.cli", "mlpcpg.status", "mlpcpg.training_time",
                      "mlpcpg.pipeline_schema")),
)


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


def layer_of(module: str) -> int | None:
    """The index in LAYERS of `module`'s layer (the longest entry naming it or a package above
    it; the root package `mlpcpg` names only itself), or None."""
    best: tuple[int, int] | None = None  # (length of the entry, layer)
    for index, (_, names) in enumerate(LAYERS):
        for name in names:
            covers = module == name or (name != PACKAGE and module.startswith(name + "."))
            if covers and (best is None or len(name) > best[0]):
                best = (len(name), index)
    return None if best is None else best[1]


def test_the_layer_lookup_takes_the_longest_name():
    assert LAYERS[layer_of("mlpcpg")][0] == "facts"
    assert LAYERS[layer_of("mlpcpg.settings.train_config")][0] == "settings"
    assert LAYERS[layer_of("mlpcpg.rl.ppo.models")][0] == "learners"
    assert layer_of("mlpcpg.new_module") is None  # the root names only itself


def test_every_module_is_assigned_a_layer(graph):
    unassigned = sorted(m for m in graph if layer_of(m) is None)
    assert not unassigned, "modules in no layer of LAYERS: " + ", ".join(unassigned)


def test_no_module_imports_a_module_of_a_higher_layer(graph):
    upward = sorted(
        f"{importer} ({LAYERS[layer_of(importer)][0]}) -> {target} "
        f"({LAYERS[layer_of(target)][0]})"
        for importer, targets in graph.items() for target in targets
        if None not in (layer_of(importer), layer_of(target))
        and layer_of(target) > layer_of(importer))
    assert not upward, "upward imports:\n" + "\n".join(upward)


def test_no_two_modules_share_a_file_name():
    """A name says which module it is without its folder (no two `cli.py`): every module file
    and every package folder of the package has a name of its own."""
    names: dict[str, list[str]] = {}
    for name, path in module_files().items():
        stem = path.parent.name if path.name == "__init__.py" else path.stem
        names.setdefault(stem, []).append(name)
    shared = {stem: modules for stem, modules in names.items() if len(modules) > 1}
    assert not shared, f"modules sharing a name: {shared}"
