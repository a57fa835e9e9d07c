"""The docs site's sources agree with the code: the design notes every docstring cites exist and
have the sections cited, every public module has an API page, the pages' member lists name what
the modules define, the site's start is the README's, and CI installs the docs tools at the pins of
the ``docs`` extra. (CI builds the site itself, nitpicky and with warnings as errors.)"""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DESIGN = ROOT / "docs" / "design.md"
PACKAGE = ROOT / "python" / "strideplan"
API = ROOT / "docs" / "api"
# A directive and its options (an option's value may go on over lines indented under it).
AUTOMODULE = re.compile(r"^\.\. automodule:: (\S+)\n((?:   :.*\n(?: {4,}\S.*\n)*)*)", re.MULTILINE)


def _public_modules() -> dict[str, Path]:
    """Dotted name -> file of every public module: no part starts with ``_`` (a package is its
    ``__init__.py``); the command line (``strideplan.cli``) is documented by its ``--help``."""
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        parts = ["strideplan", *path.relative_to(PACKAGE).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        if any(p.startswith("_") for p in parts) or parts[1:2] == ["cli"]:
            continue
        modules[".".join(parts)] = path
    return modules


def _directives() -> dict[str, str]:
    """Module -> options of its ``automodule`` directive on the API pages."""
    found: dict[str, str] = {}
    for page in API.glob("*.rst"):
        for m in AUTOMODULE.finditer(page.read_text(encoding="utf-8")):
            assert m.group(1) not in found, f"{m.group(1)} has two automodule directives"
            found[m.group(1)] = m.group(2)
    return found


def _defined(path: Path) -> set[str]:
    """The names a module defines at its top level (functions, classes, assignments)."""
    defined: set[str] = set()
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            defined.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            defined |= {t.id for t in targets if isinstance(t, ast.Name)}
    return defined


def test_every_public_module_has_an_api_page() -> None:
    modules = _public_modules()
    assert {"strideplan", "strideplan.planner", "strideplan.stance", "strideplan.chain"} <= set(
        modules
    )
    directives = _directives()
    missing = sorted(set(modules) - set(directives))
    assert not missing, f"no automodule directive in docs/api/*.rst for {missing}"
    stale = sorted(set(directives) - set(modules))
    assert not stale, f"docs/api/*.rst documents modules that do not exist: {stale}"


def test_api_member_lists_name_defined_names() -> None:
    """A directive that lists its members (a subpackage's module: the package page documents
    what the package exports) names only what the module defines."""
    modules = _public_modules()
    listed = 0
    for module, options in _directives().items():
        m = re.search(r"^   :members: (.+(?:\n {4,}\S.*)*)$", options, re.MULTILINE)
        if m is None:
            continue
        names = {n.strip() for n in m.group(1).split(",")}
        unknown = sorted(names - _defined(modules[module]))
        assert not unknown, f"docs/api lists {unknown} as members of {module}, which has none"
        listed += len(names)
    assert listed, "no directive lists its members"


def _start_block(page: Path, heading: str) -> str:
    """The fenced bash block (with the marker line before it) under ``heading`` of ``page``."""
    text = page.read_text(encoding="utf-8")
    m = re.search(
        rf"^## {re.escape(heading)}\n.*?((?:<!-- [^\n]* -->\n)?```bash\n.*?\n```)\n",
        text,
        re.MULTILINE | re.DOTALL,
    )
    assert m, f"{page.name} has no bash block under {heading!r}"
    return m.group(1)


def test_site_starts_with_the_readmes_two_commands() -> None:
    readme = _start_block(ROOT / "README.md", "Set-up: two commands")
    assert "pip install" in readme
    assert _start_block(ROOT / "docs" / "index.md", "Start: two commands") == readme


def _sources() -> list[Path]:
    dirs = ("python", "cpp", "tests", "bench", "tables", "docs", "examples")
    files = [
        p for d in dirs for p in (ROOT / d).rglob("*") if p.suffix in {".py", ".hpp", ".cpp", ".md"}
    ]
    return [*files, ROOT / "README.md"]


def test_design_notes_cited_sections_exist() -> None:
    headings = {
        m.group(1).strip()
        for m in re.finditer(r"^#+ (.+)$", DESIGN.read_text(encoding="utf-8"), re.MULTILINE)
    }
    cited: set[str] = set()
    for path in _sources():
        text = path.read_text(encoding="utf-8", errors="replace")
        assert "DESIGN" + ".md" not in text, f"{path} cites a file that does not exist"
        assert not re.search("STYLE" + r" \d", text), f"{path} cites a style guide outside the repo"
        for m in re.finditer(r'docs/design\.md,?\s+"([^"]+)"', text):
            cited.add(" ".join(m.group(1).split()))
    assert cited, "no section of docs/design.md is cited"
    for section in cited:
        assert any(h.startswith(section) for h in headings), f"no section {section!r} in design.md"


def test_ci_pins_the_docs_extra() -> None:
    """The docs extra pins every tool (==), and .ci/run installs that extra's list itself (read
    from pyproject.toml), not a second copy of it."""
    toml = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    m = re.search(r"^docs = \[(.*)\]$", toml, re.MULTILINE)
    assert m, "pyproject.toml has no docs extra"
    extra = re.findall(r'"([^"]+)"', m.group(1))
    assert extra
    assert all(re.fullmatch(r"[A-Za-z0-9_.-]+==[0-9][0-9A-Za-z.]*", p) for p in extra), extra
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert '["optional-dependencies"]["docs"]' in ci, ".ci/run no longer reads the docs extra"
    for pin in extra:
        assert pin not in ci, f"{pin}: a second copy of the docs extra's pin in .ci/run"


def test_readme_quotes_the_generated_closed_loop_table() -> None:
    """The README's closed-loop table is the one docs/figures/closed_loop.py wrote (the page
    includes the file itself): a rerun that moves a figure moves it in both places, or fails."""
    table = (ROOT / "docs" / "figures" / "closed_loop_ramp.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith("|")]
    assert len(rows) == 8, "closed_loop_ramp.md: a header, a rule and six runs"
    assert table in (ROOT / "README.md").read_text()
    assert "{include} figures/closed_loop_ramp.md" in (ROOT / "docs" / "closed-loop.md").read_text()
