"""The house's rules, read off the code: imports flow down the floors of ARCHITECTURE.md,
no module imports another in a circle, and a ``_private`` name stays in its module (except
out of the ground floor's ``_validation`` and ``_io``).

The floors are parsed from the layer table of ``ARCHITECTURE.md``, so the document and the
code cannot drift apart: a room missing from the table, or a table row naming no room,
fails too. Every import statement counts, including those inside functions.
"""

from __future__ import annotations

import ast
import re
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "geodesic_tda"
ARCHITECTURE = ROOT / "ARCHITECTURE.md"
#: modules whose private names other modules may use: the ground floor's shared helpers
OPEN_PRIVATE = {"geodesic_tda._validation", "geodesic_tda._io", "geodesic_tda._core"}


def floors(text: str) -> dict[str, int]:
    """Room -> floor from the layer table: rows ``| N | `room`, `room/` ... | ... |``."""
    out = {}
    for line in text.splitlines():
        m = re.match(r"\|\s*(\d+)\s*\|(.*?)\|", line)
        if m:
            for room in re.findall(r"`([A-Za-z_][\w]*)(?:/|\.py)?`", m.group(2)):
                out[room] = int(m.group(1))
    return out


def module_name(path: Path, package: Path) -> str:
    parts = list(path.relative_to(package.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def modules(package: Path) -> set[str]:
    """Dotted names of every module of ``package`` (sources, and the extension by its stub)."""
    out = set()
    for p in package.rglob("*"):
        if p.suffix in (".py", ".pyi") and "__pycache__" not in p.parts:
            out.add(module_name(p.with_suffix(".py"), package))
    return out


def imports(path: Path, package: Path, known: set[str]):
    """``(line, target module, imported name or None, local alias)`` of every import of the
    package's own modules in ``path`` (relative or absolute); the name is None where a whole
    module is imported."""
    me = module_name(path, package)
    here = me if path.name == "__init__.py" else me.rsplit(".", 1)[0]
    root = package.name
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name == root or alias.name.startswith(root + "."):
                    yield node.lineno, alias.name, None, alias.asname
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not (target == root or target.startswith(root + ".")):
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                if sub in known:
                    yield node.lineno, sub, None, alias.asname or alias.name
                else:
                    yield node.lineno, target, alias.name, alias.asname or alias.name


def room(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def violations(package: Path, table: dict[str, int]) -> list[str]:
    """Every breach of the rules in ``package``'s sources, one line each."""
    out = []
    graph: dict[str, set] = {}
    files = sorted(p for p in package.rglob("*.py") if "__pycache__" not in p.parts)
    known = modules(package)
    rooms = {room(module_name(p, package)) for p in files} - {""}
    for r in sorted(rooms - set(table)):
        out.append(f"room {r!r} is not in the layer table of ARCHITECTURE.md")
    for r in sorted(set(table) - rooms - {"_core"}):
        out.append(f"the layer table names {r!r}, which is not a room of the package")
    for path in files:
        me = module_name(path, package)
        where = f"{path.relative_to(package.parent)}"
        mine = room(me)
        aliases = {}
        for line, target, name, local in imports(path, package, known):
            theirs = room(target)
            if target != me:
                graph.setdefault(me, set()).add(target)
            if name is None and local:
                aliases[local] = target
            if mine == "":  # the package's front door re-exports lazily from every floor
                continue
            if theirs == "" and (name or "").startswith("__"):  # the package's metadata, __version__
                continue
            if theirs == "":
                out.append(f"{where}:{line}: imports {name!r} from the package root (import the module that defines it)")
                continue
            if theirs != mine and table.get(theirs, -1) >= table.get(mine, -1):
                out.append(f"{where}:{line}: {mine} (floor {table.get(mine)}) imports {target} "
                           f"(floor {table.get(theirs)}): imports must flow down")
            if name and name.startswith("_") and not name.startswith("__") and target not in OPEN_PRIVATE:
                out.append(f"{where}:{line}: imports the private name {name!r} of {target}")
        # private attributes of an imported module: `module._name`
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases:
                target = aliases[node.value.id]
                if node.attr.startswith("_") and not node.attr.startswith("__") and target not in OPEN_PRIVATE:
                    out.append(f"{where}:{node.lineno}: uses the private name {node.attr!r} of {target}")
    # circles, among modules
    state: dict[str, int] = {}

    def visit(m, stack):
        state[m] = 1
        for t in sorted(graph.get(m, ())):
            if state.get(t) == 1:
                out.append("circle: " + " -> ".join(stack[stack.index(t):] + [t]))
            elif t not in state:
                visit(t, stack + [t])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    return out


def test_imports_follow_the_layers():
    table = floors(ARCHITECTURE.read_text())
    assert len(table) >= 10, "ARCHITECTURE.md needs its layer table"
    problems = violations(PACKAGE, table)
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("module,line,expected", [
    ("geometry/scale.py", "from ..segmentation import VertexSegmenter\n", "imports must flow down"),
    ("mesh.py", "from .cli import main\n", "imports must flow down"),
    ("segmentation/smoothing.py", "from .estimator import _options\n", "private name '_options'"),
    ("geometry/crease.py", "from . import laplacian\n_ = laplacian._nothing\n", "private name '_nothing'"),
    ("diagrams.py", "from . import persistence\n", "circle"),
    ("stats.py", "from . import MeshGraph\n", "package root"),
])
def test_the_rules_can_fail(tmp_path, module, line, expected):
    # the same check on a copy of the package with one bad import added must say so
    copy = tmp_path / "geodesic_tda"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    target = copy / module
    target.write_text(target.read_text() + "\n" + line)
    problems = violations(copy, floors(ARCHITECTURE.read_text()))
    assert any(expected in p for p in problems), problems


def test_a_new_room_must_be_in_the_table(tmp_path):
    copy = tmp_path / "geodesic_tda"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    (copy / "newroom.py").write_text('"""A room nobody drew."""\n')
    problems = violations(copy, floors(ARCHITECTURE.read_text()))
    assert any("'newroom' is not in the layer table" in p for p in problems), problems
