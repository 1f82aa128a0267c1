"""The package's architecture, checked on its import graph (docs/architecture.md).

Every import statement of python/railvib (module-level and inside functions alike: a lazy
import is still a dependency; only those under ``if TYPE_CHECKING:``, for annotations, are
not) is read with ``ast`` and resolved to the module it names. Three
rules follow from the layout:

1. Layers, lowest first: the foundations (the compiled engine ``_core``, conventions, argument
   checks, the cores, the cache folder, piecewise integrals, one-third-octave bands, the
   version), then the ground, the
   roughness and the assessment (weightings, metrics, criteria), the track, the prediction,
   the vehicles and the coupled train model, the presets, the scenario files, and the
   application (command line, results, plots, paper figures). A module imports only from its
   own layer or below.
2. No import cycle between modules.
3. No private name (``_x``) is imported from another subpackage: what one part of the model
   offers another is public and documented. The compiled ``_core`` is the one private module
   every subpackage may import: it is the engine the Python layer wraps.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "python" / "railvib"

#: Layer of each top-level part of the package, lowest first.
LAYERS = {
    "_core": 0, "axle_distances": 0, "conventions": 0, "checks": 0, "cores": 0, "disk_cache": 0, "lagrange": 0, "memory": 0, "phasors": 0, "piecewise": 0,
    "progress": 0, "third_octave_bands": 0, "version": 0,
    "ground": 1, "roughness": 1, "assessment": 1,
    "track": 2,
    "prediction": 3,
    "vehicle": 4,
    "presets": 5,
    "scenario": 6,
    "study": 7,
    "results": 7, "plotting": 7, "paper": 7, "cli": 7, "__main__": 7, "": 7,
}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict:
    return {_module_name(path): path for path in sorted(PACKAGE.rglob("*.py"))}


def _is_module(name: str, modules: dict) -> bool:
    return name in modules or name == "railvib._core"


def _runtime_nodes(tree):
    """Every node of the tree except those under ``if TYPE_CHECKING:`` (imports for annotations
    only, never executed: they may point anywhere without making a dependency)."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and isinstance(child.test, ast.Name) and child.test.id == "TYPE_CHECKING":
                stack.extend(child.orelse)
                continue
            stack.append(child)


def _imports(name: str, path: Path, modules: dict):
    """(target module, imported name or None, line) for every railvib import in the file."""
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    for node in _runtime_nodes(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "railvib":
                    yield alias.name, None, node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            if source.split(".")[0] != "railvib":
                continue
            for alias in node.names:
                candidate = f"{source}.{alias.name}"
                if _is_module(candidate, modules):
                    yield candidate, None, node.lineno
                else:
                    yield source, alias.name, node.lineno


def _part(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _graph() -> dict:
    modules = _modules()
    return {name: list(_imports(name, path, modules)) for name, path in modules.items()}


def test_every_part_of_the_package_has_a_layer():
    unknown = sorted({_part(name) for name in _modules()} - set(LAYERS))
    assert not unknown, f"add these to LAYERS (and docs/architecture.md): {unknown}"


def test_modules_import_only_from_their_layer_or_below():
    violations = []
    for name, edges in _graph().items():
        for target, _, line in edges:
            if LAYERS[_part(target)] > LAYERS[_part(name)]:
                violations.append(f"{name}:{line} imports {target}")
    assert not violations, "\n".join(violations)


def test_no_import_cycle():
    graph = {name: sorted({target for target, _, _ in edges if target != name}) for name, edges in _graph().items()}
    state, cycles = {}, []

    def visit(node, trail):
        state[node] = "open"
        for target in graph.get(node, []):
            if state.get(target) == "open":
                cycles.append(" -> ".join(trail[trail.index(target):] + [target]))
            elif target not in state:
                visit(target, trail + [target])
        state[node] = "done"

    for node in graph:
        if node not in state:
            visit(node, [node])
    assert not cycles, "\n".join(cycles)


def test_no_private_name_crosses_a_subpackage():
    crossings = []
    for name, edges in _graph().items():
        for target, imported, line in edges:
            private_name = imported is not None and imported.startswith("_") and not imported.endswith("__")
            private_module = target.rsplit(".", 1)[-1].startswith("_") and target not in ("railvib._core",) \
                and not target.endswith("__init__")
            if (private_name or private_module) and _part(target) != _part(name):
                crossings.append(f"{name}:{line} imports {imported or target} from {target}")
    assert not crossings, "\n".join(crossings)


@pytest.mark.parametrize("public", ["railvib.ground", "railvib.track", "railvib.vehicle", "railvib.roughness",
                                    "railvib.prediction", "railvib.scenario", "railvib.presets",
                                    "railvib.assessment"])
def test_each_subpackage_says_what_it_holds(public):
    path = PACKAGE / public.split(".")[1] / "__init__.py"
    docstring = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8")))
    assert docstring, f"{public} has no docstring"
