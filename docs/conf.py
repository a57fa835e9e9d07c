"""Sphinx configuration of the strideplan documentation (offline: builtin theme, no intersphinx).

Build from the repository root::

    sphinx-build -W --keep-going -b html docs build/docs

The Python API is read from the docstrings of ``python/strideplan`` (the compiled ``_core`` must
be importable: an installed package or a source checkout with the built extension). The C++ API is
read from the Doxygen XML of ``cpp/include/strideplan``, which this file writes first by running
``doxygen docs/Doxyfile`` (output under ``build/doxygen``).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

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
# Links of the Markdown pages to repository files outside docs/ (they read right on a code host);
# the pages those files are included in are in the toctree (bench/README, bench/RESULTS).
nitpick_ignore_regex = [("myst", r".*/bench/(README|RESULTS)")]

# Docstrings: Google style (Args:, Returns:, Raises:, Attributes:).
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_ivar = True  # dataclass attributes as fields, not duplicate attribute entries
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_typehints = "signature"
autosummary_generate = False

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

html_theme = "alabaster"
html_title = f"strideplan {release}"
html_static_path: list[str] = []
html_theme_options = {
    "description": "Real-time stride planning from state dependent force production envelopes",
    "fixed_sidebar": True,
    "page_width": "1100px",
    "sidebar_width": "240px",
}
