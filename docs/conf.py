"""Sphinx configuration of the strideplan documentation (offline: no intersphinx, no downloads).

Build from the repository root (nitpicky: every cross-reference must resolve)::

    python -m sphinx -W --keep-going -n -b html docs build/docs

The Python API is read from the docstrings of ``python/strideplan`` (the compiled ``_core`` must
be importable: an installed package or a source checkout with the built extension). The C++ API is
read from the Doxygen XML of ``cpp/include/strideplan``, which this file writes first by running
``doxygen docs/Doxyfile`` (output under ``build/doxygen``).
"""

from __future__ import annotations

import dataclasses
import inspect
import os
import re
import subprocess
import sys
import types
from pathlib import Path
from typing import Any, TypeVar

from docutils import nodes
from sphinx.addnodes import pending_xref
from sphinx.application import Sphinx
from sphinx.environment import BuildEnvironment
from sphinx.util.inspect import signature as sphinx_signature
from sphinx.util.inspect import stringify_signature
from sphinx.util.nodes import make_refnode

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("MPLBACKEND", "Agg")
try:  # an installed package, or the sources on PYTHONPATH
    import strideplan
except ImportError:  # a source checkout whose python/ holds the built extension
    sys.path.insert(0, str(ROOT / "python"))
    import strideplan

project = "strideplan"
author = "strideplan developers"
copyright = "strideplan developers, BSD-3-Clause"
release = strideplan.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "breathe",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "Doxyfile", "_cpp_api.py"]
myst_heading_anchors = 3
myst_enable_extensions = ["colon_fence"]

# Every cross-reference must resolve (CI builds with -W). The ones that cannot, because their
# targets are documented elsewhere and there is no inventory offline, are listed with the reason.
nitpicky = True
nitpick_ignore_regex = [
    # Links of the Markdown pages to repository files outside docs/ (they read right on a code
    # host); the pages those files are included in are in the toctree (bench/README, bench/RESULTS).
    ("myst", r".*/bench/(README|RESULTS)"),
    # numpy's types in signatures (ndarray, dtype, float64, NDArray, ArrayLike and the private
    # classes ArrayLike expands to): numpy's inventory is not available offline.
    ("py:class", r"(numpy|np)\..+|NDArray|ArrayLike|(Float|Bool|Int)Array"),
    # Standard-library and third-party types in signatures (pathlib, os, collections.abc;
    # matplotlib, pyarrow, scipy.sparse, Dask's Security): no inventory offline.
    ("py:class", r"(pathlib\.)?Path|os\.PathLike|collections\.abc\.\w+"),
    ("py:class", r"(matplotlib\.\w+\.)?(Figure|Axes)|pa\.\w+|scipy\.sparse\.\w+|Security"),
    # The compiled extension's classes (Supply.to_core's results): the binding layer, not API.
    ("py:class", r"strideplan\._core\.\w+"),
    # Eigen's types and their static members in the C++ signatures: Eigen has no inventory.
    ("cpp:identifier", r"Eigen(::.*)?|\w+::(Zero|Identity)"),
    # The namespace in qualified C++ names: Sphinx's C++ domain has no entry for a namespace.
    ("cpp:identifier", r"strideplan"),
    # strideplan::detail, left out of the docs (Doxyfile EXCLUDE_SYMBOLS), where a public header
    # names it (its friend declarations, the envelope test's lane template).
    ("cpp:identifier", r"detail(::\w+)?"),
]

# Docstrings: Google style (Args:, Returns:, Raises:, Attributes:); Raises: becomes a field list
# whose exception names link to strideplan.errors.
napoleon_google_docstring = True
napoleon_numpy_docstring = False
# Attributes: a field list like Args (no attribute entries that would repeat the dataclass fields),
# where "a, b: ..." names two attributes at once, as Args does.
napoleon_custom_sections = [("Attributes", "params_style")]
autodoc_member_order = "bysource"
# Each automodule directive says which members it documents (:members: with no list: all of the
# module's __all__); a default "members" would add every member to a directive that lists some.
autodoc_default_options = {"show-inheritance": True}
autodoc_typehints = "signature"
autosummary_generate = False

# Classes whose constructor is not API: a Plan comes from Planner.plan (its __init__ refuses).
NO_SIGNATURE = {"strideplan.planner.Plan"}

# C++ API: Doxygen XML of the public headers, rendered by breathe.
DOXYGEN_XML = ROOT / "build" / "doxygen" / "xml"
if os.environ.get("STRIDEPLAN_DOCS_SKIP_DOXYGEN") != "1":
    (ROOT / "build" / "doxygen").mkdir(parents=True, exist_ok=True)
    subprocess.run(["doxygen", str(ROOT / "docs" / "Doxyfile")], cwd=ROOT, check=True)
sys.path.insert(0, str(ROOT / "docs"))
from _cpp_api import write_cpp_api

write_cpp_api(DOXYGEN_XML, ROOT / "docs" / "api" / "cpp.rst")
breathe_projects = {"strideplan": str(DOXYGEN_XML)}
breathe_default_project = "strideplan"
breathe_default_members = ("members",)
breathe_domain_by_extension = {"hpp": "cpp"}

# Furo: a fluid content column (long signatures wrap, code blocks scroll instead of being clipped).
html_theme = "furo"
html_title = f"strideplan {release}"
html_static_path: list[str] = []


# ---------------------------------------------------------------------------------------------
# Python names by any import path: ``strideplan.Planner`` is ``strideplan.planner.Planner``.
# The API pages document each object once, where it is defined (or on the package that exports
# it); docstrings and guide pages name it as users import it. A reference that Sphinx cannot
# find is looked up in the imported package: if it names a documented object, it links there.

_PLAIN = (int, float, complex, str, bytes, bool, type(None))


def _lookup(path: str) -> Any:
    """The object ``path`` names among the imported strideplan modules, or None."""
    parts = path.split(".")
    for i in range(len(parts), 0, -1):
        obj = sys.modules.get(".".join(parts[:i]))
        if obj is None:
            continue
        for attr in parts[i:]:
            try:
                obj = inspect.getattr_static(obj, attr)
            except AttributeError:
                if not isinstance(obj, types.ModuleType):
                    return None
                obj = getattr(obj, attr, None)  # a name the package loads on first use (PEP 562)
                if obj is None:
                    return None
        return obj
    return None


def _documented(env: BuildEnvironment) -> dict[int, tuple[str, Any]]:
    """Documented Python objects by identity: id -> (full name, domain entry)."""
    objects = env.get_domain("py").objects  # type: ignore[attr-defined]
    cache = getattr(env, "_strideplan_documented", None)
    if cache is not None and cache[0] == len(objects):
        return cache[1]
    by_id: dict[int, tuple[str, Any]] = {}
    for name, entry in objects.items():
        if entry.aliased or not name.startswith("strideplan"):
            continue
        obj = _lookup(name)
        if obj is None or isinstance(obj, _PLAIN) or (isinstance(obj, tuple) and not obj):
            continue
        by_id.setdefault(id(obj), (name, entry))
    env._strideplan_documented = (len(objects), by_id)  # type: ignore[attr-defined]
    return by_id


def _resolve_import_path(
    app: Sphinx, env: BuildEnvironment, node: pending_xref, contnode: nodes.TextElement
) -> nodes.Element | None:
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"]
    module, cls = node.get("py:module"), node.get("py:class")
    candidates = [target]
    if module and cls:
        candidates.append(f"{module}.{cls}.{target}")
    if module:
        candidates.append(f"{module}.{target}")
    home = _defining_module(node)
    if home:
        candidates.append(f"{home}.{target}")
    documented = _documented(env)
    objects = env.get_domain("py").objects  # type: ignore[attr-defined]
    for path in candidates:
        if not path.startswith("strideplan"):
            continue
        if path in objects:  # documented under this very name (data, found by name not identity)
            entry = objects[path]
            return make_refnode(
                app.builder, node["refdoc"], entry.docname, entry.node_id, contnode, path
            )
        obj = _lookup(path)
        if isinstance(obj, TypeVar):  # a generic signature's type variable: its name says it all
            return contnode
        found = None if obj is None or isinstance(obj, _PLAIN) else documented.get(id(obj))
        if found is None:  # a field listed in its class's Attributes: the class's entry
            owner = _field_owner(path)
            found = None if owner is None else documented.get(id(owner))
        if found is not None:
            name, entry = found
            return make_refnode(
                app.builder, node["refdoc"], entry.docname, entry.node_id, contnode, name
            )
    return None


def _defining_module(node: nodes.Node) -> str | None:
    """The module that defines the object whose docstring holds ``node``: a docstring's names
    are that module's (a function documented on its package page may name its module's data)."""
    n: nodes.Node | None = node
    while n is not None and not n.source:
        n = n.parent
    m = re.search(r"docstring of (strideplan[\w.]*)", n.source if n is not None else "")
    if m is None:
        return None
    parts = m.group(1).split(".")
    for i in range(len(parts), 0, -1):
        if ".".join(parts[:i]) in sys.modules:
            return ".".join(parts[:i])
    return None


def _field_owner(path: str) -> type | None:
    """The class whose field (NamedTuple or dataclass) ``path`` names, or None."""
    parent, _, attr = path.rpartition(".")
    owner = _lookup(parent)
    if not isinstance(owner, type):
        return None
    fields = set(getattr(owner, "_fields", ()))
    if dataclasses.is_dataclass(owner):
        fields |= {f.name for f in dataclasses.fields(owner)}
    return owner if attr in fields else None


class _Factory:
    """A dataclass field's default made by its factory, shown as the call (``list()``)."""

    def __init__(self, factory: Any) -> None:
        self.factory = factory

    def __repr__(self) -> str:
        return f"{getattr(self.factory, '__qualname__', 'factory')}()"


def _class_signature(
    app: Sphinx,
    what: str,
    name: str,
    obj: object,
    options: dict[str, Any],
    signature: str | None,
    return_annotation: str | None,
) -> tuple[str, str | None] | None:
    """Constructor signatures without the internals: none for NO_SIGNATURE, a dataclass's without
    its underscore fields (caches), its factory defaults as calls (Sphinx cannot parse
    ``<factory>``)."""
    del options
    if what != "class":
        return None
    if name in NO_SIGNATURE:
        return "", return_annotation
    if not (isinstance(obj, type) and dataclasses.is_dataclass(obj)) or signature is None:
        return None
    fields = {f.name: f for f in dataclasses.fields(obj)}
    sig = sphinx_signature(
        obj.__init__, bound_method=True, type_aliases=app.config.autodoc_type_aliases
    )
    params = []
    for p in sig.parameters.values():
        if p.name.startswith("_"):
            continue
        f = fields.get(p.name)
        made = f is not None and f.default_factory is not dataclasses.MISSING
        params.append(p.replace(default=_Factory(f.default_factory)) if made else p)
    short = app.config.autodoc_typehints_format == "short"
    text = stringify_signature(
        sig.replace(parameters=params), show_return_annotation=False, unqualified_typehints=short
    )
    return text, return_annotation


def _napoleon_without_inline_types(app: Sphinx) -> None:
    """Parse the docstrings of attributes, data and properties as any other docstring.

    Napoleon reads the first line of those as ``type: description``; here their types are the
    annotations, and a first line such as ``Speeds of the study [m/s]: 2 to 9 m/s`` is prose.
    """
    from sphinx.ext import napoleon

    for listener in list(app.events.listeners.get("autodoc-process-docstring", [])):
        if listener.handler is napoleon._process_docstring:
            app.disconnect(listener.id)

    def process(
        app: Sphinx, what: str, name: str, obj: object, options: Any, lines: list[str]
    ) -> None:
        kind = "object" if what in {"attribute", "data", "property"} else what
        napoleon._process_docstring(app, kind, name, obj, options, lines)

    app.connect("autodoc-process-docstring", process)


def setup(app: Sphinx) -> None:
    _napoleon_without_inline_types(app)
    app.connect("missing-reference", _resolve_import_path)
    app.connect("autodoc-process-signature", _class_signature)
