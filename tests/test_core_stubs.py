"""python/railvib/_core.pyi describes the compiled module railvib._core as built.

Every public name of the module (recursively through classes and submodules) is in the stub
and every public name of the stub is in the module, with the same kind (class, function,
property, attribute, submodule); every function has the parameter names, order, markers
(/, *) and defaults of its pybind11 signature (the first line of its __doc__, or the numbered
lines after "Overloaded function."). So adding, removing or renaming a binding, or one of its
keyword arguments, without updating the stub fails here. Types are not compared: pybind11's
spelling of them (typing.SupportsFloat | ...) is not the stub's.

A submodule railvib._core.sub would need a stub package: python/railvib/_core/__init__.pyi
with `from . import sub as sub` and python/railvib/_core/sub.pyi.
"""

import ast
import re
import types
from pathlib import Path

import pytest

import railvib._core as core

PACKAGE_SOURCE = Path(__file__).resolve().parents[1] / "python"

NO_DEFAULT = object()  # a parameter without a default
SOME_DEFAULT = object()  # a default that is not a literal (or `...` in the stub): compared by presence


# --- the pybind11 side ---------------------------------------------------------------------


def split_top_level(text, separator=","):
    """text split at separators outside brackets and quotes."""
    parts, depth, quote, start = [], 0, None, 0
    for i, ch in enumerate(text):
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        elif depth == 0 and text.startswith(separator, i):
            parts.append(text[start:i])
            start = i + len(separator)
    parts.append(text[start:])
    return [p.strip() for p in parts]


def parse_default(text):
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return SOME_DEFAULT


def parse_pybind11_signature(line, name):
    """[(parameter name or '/', '*', '*args', '**kwargs', default)] of `name(...) -> ...`."""
    assert line.startswith(name + "("), f"{name}: unexpected pybind11 signature {line!r}"
    depth = 0
    for end in range(len(name), len(line)):
        depth += {"(": 1, ")": -1}.get(line[end], 0)
        if depth == 0:
            break
    inner = line[len(name) + 1 : end].strip()
    params = []
    for part in split_top_level(inner) if inner else []:
        head, *default = split_top_level(part, " = ")
        pname = split_top_level(head, ":")[0]
        params.append((pname, parse_default(default[0]) if default else NO_DEFAULT))
    return params


def pybind11_signatures(func, name):
    doc = func.__doc__ or ""
    lines = doc.splitlines()
    if len(lines) > 1 and lines[1].strip() == "Overloaded function.":
        numbered = [re.sub(r"^\d+\.\s+", "", line) for line in lines if re.match(rf"^\d+\.\s+{re.escape(name)}\(", line)]
        return sorted(parse_pybind11_signature(line, name) for line in numbered)
    return [parse_pybind11_signature(lines[0] if lines else "", name)]


def runtime_members(obj, qualname):
    """{name: (kind, detail)} of a module or class; detail: signatures, or members of a class/module."""
    members = {}
    for name, value in vars(obj).items():
        if name.startswith("_") and name != "__init__":
            continue
        kind = type(value).__name__
        if name == "__init__" and kind == "wrapper_descriptor":
            continue  # pybind11's placeholder for a class without py::init ("No constructor defined")
        where = f"{qualname}.{name}"
        if isinstance(value, types.ModuleType):
            if value.__name__.startswith(core.__name__ + "."):
                members[name] = ("module", runtime_members(value, value.__name__))
        elif isinstance(value, type):
            members[name] = ("class", runtime_members(value, where))
        elif kind == "pybind11_static_property":
            members[name] = ("attribute", None)
        elif isinstance(value, property):
            members[name] = ("property", None)
        elif isinstance(value, staticmethod) or callable(value):
            func = getattr(obj, name)
            members[name] = ("function", pybind11_signatures(func, name))
        else:
            members[name] = ("attribute", None)
    return members


# --- the stub side -------------------------------------------------------------------------


def stub_file(module_name):
    base = PACKAGE_SOURCE.joinpath(*module_name.split("."))
    for path in (base.with_suffix(".pyi"), base / "__init__.pyi"):
        if path.exists():
            return path
    raise AssertionError(f"no stub for {module_name}: expected {base}.pyi or {base}/__init__.pyi")


def stub_default(node):
    if isinstance(node, ast.Constant) and node.value is Ellipsis:
        return SOME_DEFAULT
    try:
        return ast.literal_eval(node)
    except ValueError:
        return SOME_DEFAULT


def stub_signature(fn):
    a = fn.args
    positional = a.posonlyargs + a.args
    defaults = [NO_DEFAULT] * (len(positional) - len(a.defaults)) + [stub_default(d) for d in a.defaults]
    params = [(arg.arg, d) for arg, d in zip(positional, defaults)]
    if a.posonlyargs:
        params.insert(len(a.posonlyargs), ("/", NO_DEFAULT))
    if a.vararg:
        params.append(("*" + a.vararg.arg, NO_DEFAULT))
    elif a.kwonlyargs:
        params.append(("*", NO_DEFAULT))
    for arg, d in zip(a.kwonlyargs, a.kw_defaults):
        params.append((arg.arg, NO_DEFAULT if d is None else stub_default(d)))
    if a.kwarg:
        params.append(("**" + a.kwarg.arg, NO_DEFAULT))
    return params


def decorator_names(fn):
    return {d.id if isinstance(d, ast.Name) else getattr(d, "attr", None) for d in fn.decorator_list}


def stub_members(body, module_name):
    members = {}
    for node in body:
        if isinstance(node, ast.ImportFrom):
            # `from . import sub as sub`: a submodule re-exported by the stub package.
            for alias in node.names:
                if alias.asname == alias.name and node.level == 1 and not node.module:
                    sub = f"{module_name}.{alias.name}"
                    members[alias.name] = ("module", stub_members(ast.parse(stub_file(sub).read_text()).body, sub))
            continue
        name = getattr(node, "name", None)
        if isinstance(node, ast.ClassDef):
            members[name] = ("class", stub_members(node.body, module_name))
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            decorators = decorator_names(node)
            if "property" in decorators:
                members[name] = ("property", None)
            elif {"setter", "deleter"} & decorators:
                continue
            elif "overload" in decorators:
                previous = members.get(name, ("function", []))[1]
                members[name] = ("function", sorted(previous + [stub_signature(node)]))
            else:
                members[name] = ("function", [stub_signature(node)])
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            members[node.target.id] = ("attribute", None)
        elif isinstance(node, ast.Assign):
            for target in node.targets:
                if isinstance(target, ast.Name):
                    members[target.id] = ("attribute", None)
    return {n: m for n, m in members.items() if not n.startswith("_") or n == "__init__"}


# --- the comparison ------------------------------------------------------------------------


def describe(params):
    def one(p):
        name, default = p
        if default is NO_DEFAULT:
            return name
        return f"{name}=..." if default is SOME_DEFAULT else f"{name}={default!r}"

    return "(" + ", ".join(one(p) for p in params) + ")"


def same_params(stub, runtime):
    if [n for n, _ in stub] != [n for n, _ in runtime]:
        return False
    for (_, s), (_, r) in zip(stub, runtime):
        if (s is NO_DEFAULT) != (r is NO_DEFAULT):
            return False
        if s is not SOME_DEFAULT and r is not SOME_DEFAULT and s is not NO_DEFAULT and s != r:
            return False
    return True


def differences(stub, runtime, where):
    """Human-readable mismatches between two {name: (kind, detail)} trees."""
    found = []
    for name in sorted(runtime.keys() - stub.keys()):
        found.append(f"{where}.{name}: in the module, missing from the stub")
    for name in sorted(stub.keys() - runtime.keys()):
        found.append(f"{where}.{name}: in the stub, not in the module")
    for name in sorted(stub.keys() & runtime.keys()):
        (s_kind, s_detail), (r_kind, r_detail) = stub[name], runtime[name]
        here = f"{where}.{name}"
        if s_kind != r_kind:
            found.append(f"{here}: a {s_kind} in the stub, a {r_kind} in the module")
        elif s_kind in ("class", "module"):
            found += differences(s_detail, r_detail, here)
        elif s_kind == "function":
            if len(s_detail) != len(r_detail) or not all(same_params(s, r) for s, r in zip(s_detail, r_detail)):
                found.append(
                    f"{here}: stub {' | '.join(map(describe, s_detail))} != module {' | '.join(map(describe, r_detail))}"
                )
    return found


def stub_tree(source=None):
    path = stub_file(core.__name__)
    return stub_members(ast.parse(source if source is not None else path.read_text()).body, core.__name__)


@pytest.fixture(scope="module")
def runtime():
    return runtime_members(core, core.__name__)


def test_stub_matches_the_compiled_module(runtime):
    found = differences(stub_tree(), runtime, core.__name__)
    assert not found, "python/railvib/_core.pyi is out of date:\n  " + "\n  ".join(found)


def test_the_module_has_what_python_uses(runtime):
    # Sanity of the walk itself: classes, their methods and properties, functions all seen.
    assert runtime["TrackGround"][0] == "class"
    assert runtime["WinklerFoundation"][1]["__init__"][1] == [[("self", NO_DEFAULT), ("stiffness", NO_DEFAULT),
                                                               ("damping", NO_DEFAULT)]]
    assert runtime["ThinLayerModel"][1]["omega"][0] == "property"
    assert runtime["TabulatedGroundUnderTrack"][1]["block_size"][0] == "attribute"
    assert runtime["TrackGround"][1]["rail_receptance"][1][0][-1] == ("two_level", True)
    assert runtime["dispersion_secular"][0] == "function"


# Each edit makes the stub disagree with the module as if the module had changed behind it:
# "a binding added" to the module is a stub without it, "removed" a stub with one too many.
STUB_EDITS = {
    "a binding added": ("    def is_singular(self, beta: float) -> bool: ...\n", ""),
    "a binding removed": ("class WinklerFoundation(GroundUnderTrack):\n",
                          "def removed_binding() -> None: ...\n\nclass WinklerFoundation(GroundUnderTrack):\n"),
    "a keyword renamed": ("def dispersion_secular(ground: LayeredGround, kappa: float",
                          "def dispersion_secular(ground: LayeredGround, wavenumber: float"),
    "a default changed": ("        max_sublayers: int = 4000,\n", "        max_sublayers: int = 4001,\n"),
    "a default added": ("    def is_singular(self, beta: float) -> bool: ...\n",
                        "    def is_singular(self, beta: float = 0.0) -> bool: ...\n"),
    "a property made a method": ("    @property\n    def table_end(self) -> float: ...\n",
                                 "    def table_end(self) -> float: ...\n"),
}


@pytest.mark.parametrize("change", sorted(STUB_EDITS))
def test_drift_is_caught(runtime, change):
    old, new = STUB_EDITS[change]
    source = stub_file(core.__name__).read_text()
    assert source.count(old) == 1, f"edit {change!r} no longer applies to the stub"
    assert differences(stub_tree(source.replace(old, new)), runtime, core.__name__)
