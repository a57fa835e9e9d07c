"""The docs site's sources agree with the code: the design notes every docstring cites exist and
have the sections cited, and CI installs the docs tools at the pins of the ``docs`` extra."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DESIGN = ROOT / "docs" / "design.md"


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
        for m in re.finditer(r'docs/design\.md,?\s+"([^"]+)"', text):
            cited.add(" ".join(m.group(1).split()))
    assert cited, "no section of docs/design.md is cited"
    for section in cited:
        assert any(h.startswith(section) for h in headings), f"no section {section!r} in design.md"


def test_ci_pins_the_docs_extra() -> None:
    toml = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    m = re.search(r"^docs = \[(.*)\]$", toml, re.MULTILINE)
    assert m, "pyproject.toml has no docs extra"
    extra = re.findall(r'"([^"]+)"', m.group(1))
    assert extra
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    for pin in extra:
        assert pin in ci, f"{pin} (pyproject docs extra) is not what .ci/run installs"
