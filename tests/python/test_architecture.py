"""The package's import graph follows the layer rule of docs/architecture.md.

Checked facts: every module imports on its own (from an empty ``strideplan.*`` module cache, see
:func:`import_failures`); every module is placed in exactly one layer of the architecture table; a
module imports (at run time, function-level imports included; ``if TYPE_CHECKING:`` blocks
excluded) only modules of its own layer or below, and in a lettered sub-layer (``4a``) nothing of
its own sub-layer outside its own table entry; the run-time graph has no cycle; no module imports a private name of another module; the package never imports
the numpy reference of the tests (``tests/python/reference``, imported there as ``reference``).
"""

from __future__ import annotations

import ast
import functools
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import strideplan

PACKAGE = Path(strideplan.__file__).resolve().parent
DOC = Path(__file__).resolve().parents[2] / "docs" / "architecture.md"


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


#: Every module of the package: its Python files and the compiled extension.
MODULES = sorted({_module_name(p) for p in PACKAGE.rglob("*.py")} | {"strideplan._core"})


#: A layer: its number and its sub-layer letter (``""`` for an unsplit layer), ordered as in the table.
Layer = tuple[int, str]


def _layers() -> dict[str, Layer]:
    """Layer of every listed module, from the table rows ``| N | name | `module`, ... |`` (``N``
    a number, or a number and a sub-layer letter: ``4a``)."""
    layer_of: dict[str, Layer] = {}
    for line in DOC.read_text(encoding="utf-8").splitlines():
        m = re.match(r"\|\s*(\d+)([a-z]?)\s*\|[^|]*\|([^|]*)\|", line)
        if not m:
            continue
        for name in re.findall(r"`([A-Za-z_][\w.]*)`", m.group(3)):
            full = "strideplan" if name == "strideplan" else f"strideplan.{name}"
            assert full not in layer_of, f"{full} is listed twice in {DOC.name}"
            layer_of[full] = (int(m.group(1)), m.group(2))
    return layer_of


def _entry(module: str, layer_of: dict[str, Layer]) -> str:
    """The table entry that places a module: itself, or the subpackage it belongs to."""
    probe = module
    while probe:
        if probe in layer_of:
            return probe
        probe = probe.rpartition(".")[0]
    msg = f"{module} is not placed in a layer of {DOC.name}"
    raise AssertionError(msg)


def _layer(module: str, layer_of: dict[str, Layer]) -> Layer:
    """A listed module's layer; a subpackage's members share its layer unless listed."""
    return layer_of[_entry(module, layer_of)]


def _name(layer: Layer) -> str:
    return f"{layer[0]}{layer[1]}"


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _source(module: str) -> Path:
    """A Python module's file (a package's ``__init__.py``)."""
    path = PACKAGE.parent.joinpath(*module.split("."))
    return path / "__init__.py" if path.is_dir() else path.with_suffix(".py")


@functools.cache
def _tree(module: str) -> ast.Module:
    """A Python module's syntax tree, parsed once for all the checks."""
    return ast.parse(_source(module).read_text(encoding="utf-8"))


@functools.cache
def _imports(module: str) -> list[tuple[str, list[str]]]:
    """Run-time imports of package modules: ``(target module, imported names)``."""
    if module == "strideplan._core":
        return []
    tree = _tree(module)
    package = module if _source(module).name == "__init__.py" else module.rpartition(".")[0]
    found: list[tuple[str, list[str]]] = []

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            found.extend((a.name, []) for a in node.names if a.name.startswith("strideplan"))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.startswith("strideplan"):
                names = [a.name for a in node.names]
                # `from . import errors`: the names are modules themselves.
                subs = [f"{target}.{n}" for n in names if f"{target}.{n}" in MODULES]
                found.extend((s, []) for s in subs)
                rest = [n for n in names if f"{target}.{n}" not in MODULES]
                if rest or not subs:
                    found.append((target, rest))
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def _graph() -> dict[str, set[str]]:
    return {m: {t for t, _ in _imports(m) if t in MODULES and t != m} for m in MODULES}


#: Run in one child interpreter: import each module named on the command line from an empty
#: ``strideplan.*`` cache and print ``{module: traceback}`` of the failures as JSON.
_IMPORT_EACH = """
import importlib, json, sys, traceback
failures = {}
for name in sys.argv[1:]:
    for loaded in [m for m in sys.modules if m == "strideplan" or m.startswith("strideplan.")]:
        del sys.modules[loaded]
    try:
        importlib.import_module(name)
    except Exception:
        failures[name] = traceback.format_exc()[-2000:]
print(json.dumps(failures))
"""


@pytest.fixture(scope="module")
def import_failures(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """Traceback of each module that fails to import on its own, from one child interpreter.

    Before each import every ``strideplan`` module is dropped from ``sys.modules``, so the import
    runs the package's code from scratch as in a fresh interpreter: a module that works only
    because another module imported its dependency first fails here too. Third-party modules
    (numpy, scipy) stay loaded: they are not the package's graph, and numpy cannot be loaded twice
    in one process. The compiled ``_core`` is re-bound from the interpreter's extension cache (an
    extension module initialises once per process), which is what a fresh import of it gives.
    One interpreter instead of one per module: the check costs one start-up and numpy import.
    The child may write bytecode, into a temporary ``PYTHONPYCACHEPREFIX`` (never beside the
    sources), so each module's source is compiled once rather than at each of its imports.
    """
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = str(tmp_path_factory.mktemp("pycache"))
    done = subprocess.run(
        [sys.executable, "-c", _IMPORT_EACH, *MODULES],
        capture_output=True,
        text=True,
        check=False,
        env=env,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    failures: dict[str, str] = json.loads(done.stdout.splitlines()[-1])
    return failures


@pytest.mark.parametrize("module", MODULES)
def test_module_imports_in_isolation(module: str, import_failures: dict[str, str]) -> None:
    assert module not in import_failures, import_failures[module]


def test_every_module_has_a_layer() -> None:
    layer_of = _layers()
    for module in MODULES:
        _layer(module, layer_of)
    stale = sorted(set(layer_of) - set(MODULES))
    assert not stale, f"{DOC.name} lists modules that do not exist: {stale}"


def test_imports_follow_the_layer_rule() -> None:
    layer_of = _layers()

    def breaks_rule(m: str, t: str) -> bool:
        lm, lt = _layer(m, layer_of), _layer(t, layer_of)
        same_sub_layer = lt == lm and lm[1] != ""
        return lt > lm or (same_sub_layer and _entry(t, layer_of) != _entry(m, layer_of))

    violations = [
        f"{m} (layer {_name(_layer(m, layer_of))}) imports {t} (layer {_name(_layer(t, layer_of))})"
        for m, targets in _graph().items()
        for t in targets
        if breaks_rule(m, t)
    ]
    assert not violations, "\n".join(violations)


def test_the_table_has_sub_layers() -> None:
    """The split layers are read as sub-layers (a parse that dropped the letters would pass the
    rule above trivially)."""
    subs = {layer for layer in _layers().values() if layer[1]}
    assert {(4, "a"), (4, "d"), (6, "a"), (6, "d")} <= subs


def test_no_import_cycle() -> None:
    graph = _graph()
    state: dict[str, int] = {}
    stack: list[str] = []

    def dfs(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return [*stack[stack.index(nxt) :], nxt]
            if nxt not in state and (cycle := dfs(nxt)):
                return cycle
        stack.pop()
        state[node] = 2
        return None

    for module in MODULES:
        if module not in state:
            cycle = dfs(module)
            assert cycle is None, " -> ".join(cycle)


def test_no_private_names_across_modules() -> None:
    bad = [
        f"{m} imports {n} from {t}"
        for m in MODULES
        for t, names in _imports(m)
        for n in names
        if n.startswith("_") and not n.startswith("__") and t != m
    ]
    assert not bad, "\n".join(bad)


def _imported_top_names(module: str) -> set[str]:
    """First components of every absolute import of a module, ``if TYPE_CHECKING:`` included."""
    if module == "strideplan._core":
        return set()
    names: set[str] = set()
    for node in ast.walk(_tree(module)):
        if isinstance(node, ast.Import):
            names.update(a.name.partition(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            names.add(node.module.partition(".")[0])
    return names


def test_package_never_imports_the_reference() -> None:
    bad = [m for m in MODULES if "reference" in _imported_top_names(m)]
    assert not bad, f"these modules import the tests' numpy reference: {bad}"


def test_every_exception_lives_in_errors() -> None:
    """Each exception class of the package is defined in strideplan.errors (other modules may
    re-export it under its name). The one exception of the compiled ``_core``, ``PlanError``, is
    the fast plan call's signal to ``strideplan.planner``, which turns it into the errors module's
    exception (tests/python/test_planner.py): no other module may hold it."""
    import importlib
    import inspect

    from strideplan import _core, errors

    stray = []
    for module in MODULES:
        mod = importlib.import_module(module)
        for name, obj in vars(mod).items():
            if (
                inspect.isclass(obj)
                and issubclass(obj, BaseException)
                and obj.__module__.startswith("strideplan")
                and obj.__module__ != "strideplan.errors"
                and not (module == "strideplan._core" and obj is _core.PlanError)
            ):
                stray.append(f"{module}.{name}")
    assert not stray, stray
    for name in errors.__all__:
        obj = getattr(errors, name)
        if inspect.isclass(obj):
            assert issubclass(obj, errors.StrideplanError), name
