"""Write (or check) tests/cpp/bench_demands.txt: the benchmark's demand cases on the shipped table.

The cases are bench/python/benchlib.py's (thesis and thesis_blend: the shipped front table,
P = 50, s = 20, 8 demands each), in its case-file format with the table path relative to the
repository root. ``plan_digest.cpp`` plans them on every platform and the firmware example
(cpp/examples/firmware) embeds the thesis case, so the file is committed: the cross builds need
no Python. ``--check`` fails when the file differs from what benchlib gives today (.ci/run).

    python tests/cpp/make_bench_demands.py [--check]
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "tests" / "cpp" / "bench_demands.txt"
sys.path.insert(0, str(ROOT / "bench" / "python"))

import benchlib


def render() -> str:
    """The case file's text."""
    lines = [
        "# strideplan benchmark demands on the shipped table (tests/cpp/make_bench_demands.py)"
    ]
    for c in benchlib.build_cases(shipped_only=True):
        table = c.table.resolve().relative_to(ROOT).as_posix()
        lines.append(f"case {c.name} {table} {c.positions} {c.samples} {len(c.demands)}")
        for d in c.demands:
            vals = " ".join(f"{v:.17g}" for v in d.forces.ravel())
            lines.append(f"demand {d.height:.17g} {d.velocity:.17g} {vals}")
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> int:
    text = render()
    if "--check" in argv:
        if not OUT.is_file() or OUT.read_text() != text:
            print(f"{OUT} is stale: run python {Path(__file__).relative_to(ROOT)}", file=sys.stderr)
            return 1
        return 0
    OUT.write_text(text)
    print(OUT)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
