"""Imports point downward only (shared/DESIGN.md), and policies never touch the simulator."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "corca_env"
RANK = {
    "config": 0, "data_types": 0, "geometry": 0, "atomic": 0,
    "physics": 1, "scenarios": 1, "metrics": 1,
    "sensors": 2, "policies": 2,
    "envs": 3,
    "evaluation": 4,
    "training": 5,
    "cli": 6, "__init__": 6,
}  # fmt: skip
# Deliberate, lazy exceptions: the registry's ``sb3:PATH`` factory imports the SB3 adapter only
# when such a policy is asked for (torch stays out of the env), and the CLI dispatches to all.
ALLOWED_UPWARD = {("policies/registry.py", "training")}


def _layer(path: Path) -> str:
    part = path.relative_to(PACKAGE).parts[0]
    return part.removesuffix(".py")


def _imports(path: Path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if (
            isinstance(node, ast.ImportFrom)
            and node.module
            and node.module.startswith("corca_env.")
        ):
            found.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            found |= {a.name.split(".")[1] for a in node.names if a.name.startswith("corca_env.")}
    return found


def test_imports_point_downward() -> None:
    violations = []
    for path in PACKAGE.rglob("*.py"):
        layer = _layer(path)
        for target in _imports(path):
            upward = RANK[target] > RANK[layer]
            exempt = (str(path.relative_to(PACKAGE)), target) in ALLOWED_UPWARD
            if upward and not exempt:
                violations.append(f"{path.relative_to(PACKAGE)} imports corca_env.{target}")
    assert not violations, violations


def test_policies_never_import_the_simulator_or_the_env() -> None:
    banned = {"pymunk", "corca_env.physics", "corca_env.sensors", "corca_env.envs"}
    for path in (PACKAGE / "policies").rglob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            for name in names:
                assert not any(name == b or name.startswith(b + ".") for b in banned), (path, name)
