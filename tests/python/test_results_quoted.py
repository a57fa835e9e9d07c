"""Every performance figure a page quotes is one that bench/RESULTS.md holds.

bench/RESULTS.md is written by one ``bench/run.sh`` (its Cortex-M7 section by
``tests/cross/run.sh``); the README, the docs pages and CI's comments quote it or link it. A
figure here is a number written with a unit of time (``us``, ``ns``), a count of instructions,
bytes (``B``, ``KiB``) or a ratio (``1,970x``); a page's figure matches when a number of
RESULTS.md rounds to it at the page's precision (a page may quote 0.491 us as 0.49 us; a figure
of one significant digit must be one of RESULTS.md's, such as a budget of 2 us). Ranges
(``0.44..0.83 us``, ``1.2-1.6``) need both ends. bench/README.md, the bench's notebook of
experiments (what was tried, before and after), is not a page that quotes today's figures, and the
generated tables under docs/figures are their own source.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "bench" / "RESULTS.md"
PAGES = sorted([ROOT / "README.md", ROOT / ".ci" / "run", *(ROOT / "docs").glob("*.md")])

_NUM = r"\d{1,3}(?:,\d{3})+(?:\.\d+)?|\d+(?:\.\d+)?"
# A figure: a number or a range, then a unit. Not inside a word or a longer number, not a
# version or a product of two numbers ("0.334 x 48" is arithmetic, "1,970x" a ratio).
FIGURE = re.compile(
    rf"(?<![\w.,/])({_NUM})(?:\s?(?:-|\.\.|–)\s?({_NUM}))?"
    r"(?:\s?(us|µs|ns|instructions|B|KiB)\b|(x)(?![\w]))"
)
# A number of RESULTS.md; not a part of a version (strideplan 0.1.0) or of a longer number.
NUMBER = re.compile(rf"(?<![\w.,])({_NUM})(?![\d]|\.\d)")


def _value(text: str) -> tuple[float, int]:
    """The number and its count of decimals."""
    plain = text.replace(",", "")
    return float(plain), len(plain.split(".")[1]) if "." in plain else 0


def _results_numbers() -> list[float]:
    return [_value(m.group(1))[0] for m in NUMBER.finditer(RESULTS.read_text(encoding="utf-8"))]


def _holds(figure: str, numbers: list[float]) -> bool:
    value, decimals = _value(figure)
    digits = len(figure.replace(",", "").replace(".", "").lstrip("0"))
    if digits < 2:  # "about 0.1 us" could be anything from 0.05 to 0.15: only the exact figure
        return value in numbers
    return any(
        math.isclose(round(n, decimals), value, rel_tol=1e-12, abs_tol=1e-12) for n in numbers
    )


def quoted_figures(text: str) -> list[tuple[int, str, list[str]]]:
    """(line, the figure as written, its numbers) of every figure in a page's text."""
    found = []
    for i, line in enumerate(text.splitlines(), 1):
        for m in FIGURE.finditer(line):
            found.append((i, m.group(0), [g for g in m.groups()[:2] if g]))
    return found


def test_the_pattern_finds_figures_and_only_figures() -> None:
    text = (
        "median 0.49 us, 1.2..1.6 us, 4,306 instructions, 24,885 B, 32 KiB, 1,970x faster;\n"
        "gets 0.334 x 48 / 0.791 = 20.3 N m at 48 V, v2.1, 0.5 ms"
    )
    assert [f for _, f, _ in quoted_figures(text)] == [
        "0.49 us",
        "1.2..1.6 us",
        "4,306 instructions",
        "24,885 B",
        "32 KiB",
        "1,970x",
    ]
    assert _holds("0.49", [0.491])
    assert not _holds("0.49", [0.496, 0.4])
    assert _holds("4,306", [4306.0])
    assert not _holds("4,306", [4307.0])
    assert _holds("2", [2.0])
    assert not _holds("0.1", [0.116])


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_page_quotes_only_figures_of_results(page: Path) -> None:
    numbers = _results_numbers()
    stale = [
        f"{page.relative_to(ROOT)}:{line}: {figure}"
        for line, figure, parts in quoted_figures(page.read_text(encoding="utf-8"))
        if not all(_holds(p, numbers) for p in parts)
    ]
    assert not stale, (
        "figures that bench/RESULTS.md does not hold (quote today's figure from it, or link it):\n"
        + "\n".join(stale)
    )


def test_readme_performance_table_is_the_results_headline() -> None:
    """The README's performance table is RESULTS.md's headline section, as the last full run
    wrote both (bench/run.sh; bench/python/report.py --readme)."""
    results = RESULTS.read_text(encoding="utf-8")
    assert "\n## Headline\n" in results, "bench/RESULTS.md has no headline: run bench/run.sh"
    section = results.split("\n## Headline\n", 1)[1].split("\n## ", 1)[0].strip("\n")
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    begin = "<!-- bench/RESULTS.md: headline (bench/python/report.py writes this block) -->"
    end = "<!-- end of the headline -->"
    assert begin in readme
    assert end in readme
    block = readme.split(begin, 1)[1].split(end, 1)[0].strip("\n")
    assert block == section, (
        "README.md's performance table differs from bench/RESULTS.md's headline"
    )
