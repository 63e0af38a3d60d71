"""Imports point down the layers of docs/architecture.md, never up, and never in a circle.

The table under "## Layers" there is read here: each row names a layer and its files and
folders, top row first. Every module of `tampddl/` must belong to one layer, and every import
it makes of another `tampddl` module (at the top, inside a function, under TYPE_CHECKING,
relative or absolute) must go to its own layer or a lower one. A failure names the file and
line of each import that does not.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "tampddl"
ARCHITECTURE = ROOT / "docs" / "architecture.md"


def layer_table(text: str) -> list[tuple[str, list[str]]]:
    """[(layer, [path, ...]), ...] from the Layers table, bottom layer first."""
    section = text.split("\n## Layers", 1)[1].split("\n## ", 1)[0]
    rows = []
    for line in section.splitlines():
        cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
        if len(cells) < 2 or not line.startswith("|") or set(cells[0]) <= {"-", " "} \
                or cells[0] == "layer":
            continue
        rows.append((cells[0], re.findall(r"`(tampddl/[^`]*)`", cells[1])))
    return rows[::-1]


LAYERS = layer_table(ARCHITECTURE.read_text(encoding="utf-8"))


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def layer_of(path: Path) -> int | None:
    """The index (0 = bottom) of the layer holding `path`: its longest listed prefix."""
    relative = path.relative_to(ROOT).as_posix()
    best, depth = None, -1
    for index, (_, paths) in enumerate(LAYERS):
        for listed in paths:
            folder = listed.endswith("/")
            if (relative.startswith(listed) if folder else relative == listed) \
                    and len(listed) > depth:
                best, depth = index, len(listed)
    return best


MODULES = {module_name(path): path for path in PACKAGE.rglob("*.py")}


def imported_modules(node: ast.AST, importer: str, is_package: bool) -> list[str]:
    """The `tampddl` modules an import statement loads (a `from M import name` loads M.name
    where that is a module, else M)."""
    if isinstance(node, ast.Import):
        return [alias.name for alias in node.names if alias.name.split(".")[0] == "tampddl"]
    if not isinstance(node, ast.ImportFrom):
        return []
    base = node.module or ""
    if node.level:
        parent = importer.split(".")
        parent = parent[:len(parent) - node.level + (1 if is_package else 0)]
        base = ".".join(parent + ([base] if base else []))
    if base.split(".")[0] != "tampddl":
        return []
    found = [f"{base}.{alias.name}" for alias in node.names if f"{base}.{alias.name}" in MODULES]
    return found if len(found) == len(node.names) else found + [base]


def imports_of(source: str, path: Path) -> list[tuple[int, str]]:
    """(line, module) for every `tampddl` import in `source`, lazy ones included."""
    name = module_name(path)
    return [(node.lineno, target) for node in ast.walk(ast.parse(source))
            for target in imported_modules(node, name, path.name == "__init__.py")]


def upward_imports(source: str, path: Path) -> list[str]:
    """`file:line: ...` for each import in `source` (as if it were `path`) that points up."""
    own = layer_of(path)
    found = []
    for line, target in imports_of(source, path):
        target_path = MODULES.get(target)
        if target_path is None:
            continue
        theirs = layer_of(target_path)
        if theirs is not None and own is not None and theirs > own:
            found.append(f"{path.relative_to(ROOT)}:{line}: imports {target} "
                         f"(layer {LAYERS[theirs][0]}) from layer {LAYERS[own][0]}")
    return found


def import_graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {}
    for name, path in MODULES.items():
        graph[name] = {target for _, target in imports_of(path.read_text(encoding="utf-8"), path)
                       if target in MODULES and target != name}
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in sorted(graph[node]):
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def test_the_table_names_the_layers_in_order():
    names = [name for name, _ in LAYERS]
    assert names[0] == "foundation" and names[-1] == "commands", names
    assert all(paths for _, paths in LAYERS), LAYERS
    for _, paths in LAYERS:
        for listed in paths:
            assert (ROOT / listed).exists(), f"docs/architecture.md lists {listed}, not a file"


def test_every_module_belongs_to_a_layer():
    unplaced = [str(path.relative_to(ROOT)) for path in MODULES.values() if layer_of(path) is None]
    assert not unplaced, f"add these to the Layers table of docs/architecture.md: {unplaced}"


def test_every_import_points_down():
    found = [line for path in sorted(MODULES.values())
             for line in upward_imports(path.read_text(encoding="utf-8"), path)]
    assert not found, "imports that point up the layers:\n" + "\n".join(found)


def test_no_modules_import_each_other_in_a_circle():
    assert circles(import_graph()) == []


# ---------------------------------------------------------------- tests of the test
ANSWER = PACKAGE / "motion" / "answer.py"


@pytest.mark.parametrize("added", [
    "from tampddl.solve.result import Outcome\n",
    "def later():\n    from tampddl.solve import meta\n",
    "import tampddl.commands.solve\n",
    "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from tampddl.lower.up import lower_to_up\n",
    "def later():\n    from ..solve.meta import meta_solve\n",
])
def test_an_upward_import_is_found_with_its_file_and_line(added: str):
    source = ANSWER.read_text(encoding="utf-8") + "\n\n" + added
    line = source.count("\n", 0, len(source) - len(added)) + added.count("\n")
    found = upward_imports(source, ANSWER)
    assert len(found) == 1, found
    assert found[0].startswith(f"tampddl/motion/answer.py:{line}: imports tampddl."), found
    assert "from layer motion" in found[0]


def test_downward_and_sideways_imports_pass():
    source = ("from tampddl.motion.types import Pose\nfrom tampddl.manifest.model import Geometry\n"
              "from tampddl import diagnostics\nfrom . import cache\n")
    assert upward_imports(source, ANSWER) == []


def test_a_circle_is_found():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert circles(graph) == [["a", "b", "c"]]
