"""Imports point downward only, the core is framework-free, the adapter thin, kernels narrow."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "corca_env"
RANK = {
    "config": 0, "data_types": 0, "geometry": 0, "atomic": 0, "kernel_cache": 0,
    "physics": 1, "scenarios": 1, "metrics": 1,
    "sensors": 2, "policies": 2,
    "sim": 3,
    "envs": 4,
    "evaluation": 5, "testing": 5,
    "training": 6,
    "cli": 7, "__init__": 7,
}  # fmt: skip
# Deliberate, lazy exceptions: the registry's ``sb3:PATH`` and ``rllib:PATH`` factories import
# the SB3 and RLlib adapters (corca_env.training.policy, .rllib_policy) only when such a policy
# is asked for, so that torch and Ray stay out of the env; and the CLI dispatches to all.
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


def _module_imports(path: Path) -> set[str]:
    """Every module name ``path`` imports at any level (``import a.b`` gives ``a.b``)."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
        elif isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
    return names


CORE_LAYERS = ("config.py", "data_types.py", "geometry.py", "physics", "scenarios", "metrics",
               "sensors", "sim")  # fmt: skip


def test_the_core_imports_neither_pettingzoo_nor_gymnasium() -> None:
    offenders = []
    for layer in CORE_LAYERS:
        target = PACKAGE / layer
        for path in [target] if target.suffix == ".py" else target.rglob("*.py"):
            for name in _module_imports(path):
                if name.split(".")[0] in ("pettingzoo", "gymnasium", "torch", "stable_baselines3"):
                    offenders.append(f"{path.relative_to(PACKAGE)} imports {name}")
    assert not offenders, offenders


def test_the_pettingzoo_adapter_is_thin() -> None:
    lines = (PACKAGE / "envs" / "corca_env.py").read_text(encoding="utf-8").count("\n")
    assert lines <= 300, f"envs/corca_env.py has {lines} lines"


def _module_name(path: Path) -> str:
    parts = ("corca_env", *path.relative_to(PACKAGE).with_suffix("").parts)
    return ".".join(parts).removesuffix(".__init__")


def _top_level_graph() -> dict[str, set[str]]:
    """Module -> corca_env modules it imports anywhere (lazy and TYPE_CHECKING imports too).

    ``from pkg import sub`` of a submodule links to the submodule, not the package.
    """
    paths = {_module_name(path): path for path in PACKAGE.rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for module, path in paths.items():
        deps = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module:
                subs = {f"{node.module}.{a.name}" for a in node.names}
                deps |= (subs & paths.keys()) or {node.module}
            elif isinstance(node, ast.Import):
                deps |= {a.name for a in node.names}
        graph[module] = {d for d in deps if d in paths}
    return graph


def test_no_import_cycle_between_modules() -> None:
    graph = _top_level_graph()
    cycles = []

    def visit(node: str, trail: list[str]) -> None:
        for dep in sorted(graph.get(node, ())):
            if dep in trail:
                cycles.append(" -> ".join([*trail[trail.index(dep) :], dep]))
            elif dep in graph and dep not in done:
                visit(dep, [*trail, dep])
        done.add(node)

    done: set[str] = set()
    for start in sorted(graph):
        if start not in done:
            visit(start, [start])
    assert not cycles, cycles


MAX_PARAMETERS = 10
# Kernels that still take more than MAX_PARAMETERS arguments, with their count today. The list may
# only shrink: a new wide function fails the test, and so does a listed one that got narrower
# (take it off the list). RVO2's obstacle routine keeps its shape: it mirrors RVO2's
# computeNewVelocity argument for argument so the differential test reads line by line.
# Per-step kernels group their arrays in plain tuples, not named ones: numba types a named tuple
# argument in Python, several times the cost of a plain one (docs/performance.md).
WIDE_FUNCTIONS = {
    ("policies/orca/lines.py", "add_agent_lines"): 12,
    ("policies/orca/velocity.py", "build_lines"): 13,
    ("policies/orca/velocity.py", "compute_new_velocity"): 14,
    ("policies/orca/velocity.py", "compute_new_velocities"): 11,
}


def _parameter_counts() -> dict[tuple[str, str], int]:
    counts = {}
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                a = node.args
                names = [*a.posonlyargs, *a.args, *a.kwonlyargs]
                count = len(names) + bool(a.vararg) + bool(a.kwarg)
                if names and names[0].arg in ("self", "cls"):
                    count -= 1
                counts[(str(path.relative_to(PACKAGE)), node.name)] = count
    return counts


def test_no_new_function_over_ten_parameters() -> None:
    wide = {key: n for key, n in _parameter_counts().items() if n > MAX_PARAMETERS}
    new = {key: n for key, n in wide.items() if key not in WIDE_FUNCTIONS}
    assert not new, f"functions over {MAX_PARAMETERS} parameters: {new}"


@pytest.mark.parametrize("key", sorted(WIDE_FUNCTIONS))
def test_listed_wide_functions_only_get_narrower(key: tuple[str, str]) -> None:
    count = _parameter_counts().get(key, 0)
    assert count == WIDE_FUNCTIONS[key], (
        f"{key} now takes {count} parameters: update WIDE_FUNCTIONS (drop it if <= 10)"
    )
