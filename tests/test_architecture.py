"""The house rules (docs/architecture.md), read from the code: floors, no cycles, pure cores.

The package's imports are read with ast (imports inside functions included). Each module belongs
to a unit: a subpackage (``twin.scenes``), ``core`` (the top-level modules and ``twin.core``) or
``cli`` (``twin.cli``). A unit may import its own floor's allowed neighbours and any lower floor,
never a higher one; no two units may import each other through any chain.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "twin"

#: Floor of each unit, from the ground up.
FLOORS = {
    "core": 1,
    "assets": 2, "kinematics": 2,
    "scenes": 3,
    "perception": 4, "robot": 4, "datagen": 4,
    "train": 5,
    "closedloop": 6, "game": 6, "envs": 6,
    "cli": 7,
}
#: Imports allowed between units of one floor (importer, imported).
SAME_FLOOR = {("kinematics", "assets"), ("datagen", "perception"), ("envs", "closedloop"),
              ("game", "closedloop")}
#: Libraries that a pure core must not load.
HEAVY = ("mujoco", "trimesh", "torch", "cv2")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _unit(module: str) -> str | None:
    parts = module.split(".")
    if parts[0] != "twin":
        return None
    if len(parts) == 1:
        return "core"
    if parts[1] == "cli":
        return "cli"
    return parts[1] if (PACKAGE / parts[1]).is_dir() and parts[1] != "core" else "core"


def _imports(path: Path) -> list[tuple[str, int]]:
    """Return the twin modules a file imports, with line numbers."""
    module = _module_name(path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target == "twin":  # ``from twin import config``: the modules named
                found += [(f"twin.{a.name}", node.lineno) for a in node.names]
            else:
                found.append((target, node.lineno))
    return [(name, line) for name, line in found if name.split(".")[0] == "twin"]


def _edges() -> dict[tuple[str, str], list[str]]:
    edges: dict[tuple[str, str], list[str]] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        source = _unit(_module_name(path))
        for target, line in _imports(path):
            unit = _unit(target)
            if unit and unit != source:
                edges.setdefault((source, unit), []).append(
                    f"{path.relative_to(PACKAGE.parent)}:{line} imports {target}")
    return edges


def test_every_unit_has_a_floor():
    units = {_unit(_module_name(p)) for p in PACKAGE.rglob("*.py")}
    assert units - set(FLOORS) == set(), "give each new subpackage a floor here and in the docs"


def test_no_import_reaches_a_higher_floor_or_a_neighbour():
    wrong = []
    for (source, target), where in _edges().items():
        if FLOORS[target] > FLOORS[source] or (
                FLOORS[target] == FLOORS[source] and (source, target) not in SAME_FLOOR):
            wrong += where
    assert wrong == []


def test_no_cycle_between_units():
    graph: dict[str, set[str]] = {}
    for source, target in _edges():
        graph.setdefault(source, set()).add(target)

    def reaches(start: str, goal: str) -> bool:
        seen, todo = set(), [start]
        while todo:
            unit = todo.pop()
            for nxt in graph.get(unit, ()):
                if nxt == goal:
                    return True
                if nxt not in seen:
                    seen.add(nxt)
                    todo.append(nxt)
        return False

    cycles = sorted({tuple(sorted((a, b))) for a, b in _edges() if reaches(b, a)})
    assert cycles == []


def test_the_rules_catch_a_violation(tmp_path, monkeypatch):
    """The checks above fail on a core module that imports a scene (a check that could fail)."""
    fake = tmp_path / "twin"
    (fake / "scenes").mkdir(parents=True)
    (fake / "__init__.py").write_text("")
    (fake / "scenes" / "__init__.py").write_text("")
    (fake / "scenes" / "x.py").write_text("from twin import config\n")
    (fake / "config.py").write_text("def f():\n    from twin.scenes import x\n")
    monkeypatch.setattr(sys.modules[__name__], "PACKAGE", fake)
    assert ("core", "scenes") in _edges()
    with pytest.raises(AssertionError):
        test_no_import_reaches_a_higher_floor_or_a_neighbour()
    with pytest.raises(AssertionError):
        test_no_cycle_between_units()


def _loaded_after_import(modules: list[str]) -> list[str]:
    code = ("import sys, importlib\n"
            f"for m in {modules!r}: importlib.import_module(m)\n"
            f"print(','.join(k for k in {HEAVY!r} if k in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return [m for m in out.stdout.strip().split(",") if m]


def test_pure_cores_load_no_heavy_library():
    cores = ["twin.config", "twin.board_geometry", "twin.errors", "twin.files", "twin.images",
             "twin.arguments"]
    cores += [f"twin.core.{p.stem}" for p in sorted((PACKAGE / "core").glob("*.py"))
              if p.stem != "__init__"]
    assert _loaded_after_import(cores) == []


def test_training_loads_no_mujoco():
    modules = [f"twin.train.{p.stem}" for p in sorted((PACKAGE / "train").glob("*.py"))
               if p.stem != "__init__"]
    code = ("import sys, importlib\n"
            f"for m in {modules!r}: importlib.import_module(m)\n"
            "print('mujoco' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
