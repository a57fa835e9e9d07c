"""Write bench/RESULTS.md from the JSON files bench/run.sh leaves in the build directory.

``python bench/python/report.py --build build/bench --out bench/RESULTS.md [--quick 0|1]``

The report names no path of the machine it ran on: paths in the logged commands are written
relative to the repository (the build directory as ``$BENCH_BUILD`` when it lies outside it), and
tools by their name.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]


def _load(path: Path) -> Any:
    return json.loads(path.read_text()) if path.is_file() else None


def _sh(*cmd: str) -> str:
    try:
        return subprocess.run(cmd, capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return ""


def machine(build: Path) -> list[str]:
    lscpu = _sh("lscpu")
    field = {
        m.group(1).strip(): m.group(2).strip()
        for m in re.finditer(r"^([^:]+):\s*(.*)$", lscpu, re.MULTILINE)
    }
    cache = (build / "CMakeCache.txt").read_text() if (build / "CMakeCache.txt").is_file() else ""

    def cmake_var(name: str) -> str:
        m = re.search(rf"^{name}:\w+=(.*)$", cache, re.MULTILINE)
        return m.group(1) if m else "?"

    cxx = cmake_var("CMAKE_CXX_COMPILER")
    versions = _sh(str(Path(cxx)), "--version").splitlines()[:1] if cxx != "?" else []
    compiler = versions[0] if versions else Path(cxx).name
    import numpy as np
    import pinocchio

    import strideplan

    rev = _sh("git", "-C", str(ROOT), "rev-parse", "--short", "HEAD")
    dirty = bool(_sh("git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"))
    return [
        (
            f"- CPU: {field.get('Model name', '?')}, {field.get('CPU(s)', '?')} logical CPUs "
            f"({field.get('Core(s) per socket', '?')} cores/socket, "
            f"{field.get('Thread(s) per core', '?')} thread/core), L1d {field.get('L1d cache', '?')}, "
            f"L2 {field.get('L2 cache', '?')}, L3 {field.get('L3 cache', '?')}; "
            f"{field.get('Hypervisor vendor', 'bare metal')} guest; "
            f"AVX2 {'yes' if ' avx2 ' in field.get('Flags', '') + ' ' else 'no'}, "
            f"AVX-512F {'yes' if ' avx512f ' in field.get('Flags', '') + ' ' else 'no'}"
        ),
        (f"- OS: {platform.platform()}"),
        (
            f"- Compiler: {compiler}; build type "
            f"{cmake_var('CMAKE_BUILD_TYPE')}; flags `{cmake_var('CMAKE_CXX_FLAGS')} "
            f"{cmake_var('CMAKE_CXX_FLAGS_RELEASE')}` (no -march: the baseline x86-64 ISA the "
            "wheel ships)"
        ),
        (
            f"- Python {platform.python_version()}, numpy {np.__version__}, pin "
            f"{pinocchio.__version__}, strideplan {strideplan.__version__}; git {rev}"
            f"{' (uncommitted changes)' if dirty else ''}"
        ),
    ]


def portable_command(cmd: str, build: Path) -> str:
    """`cmd` without the machine's paths: the build directory relative to the repository (or
    ``$BENCH_BUILD`` outside it), other repository paths relative, Python's site-packages as
    ``<site-packages>``, and any other absolute path (the interpreter, cmake) by its name."""
    b = build.resolve()
    b_rel = os.path.relpath(b, ROOT) if b.is_relative_to(ROOT) else "$BENCH_BUILD"
    cmd = re.sub(rf"{re.escape(str(b))}(?=/|\s|$)", b_rel, cmd)
    cmd = cmd.replace(f"{ROOT}/", "")
    cmd = re.sub(r"(?<![\w.$])/\S*/site-packages/", "<site-packages>/", cmd)
    return re.sub(r"(?<![\w.$<>])/(?:[^\s/=]+/)*([^\s/=]+)", r"\1", cmd)


def _mark(ok: bool | None) -> str:
    return "n/a" if ok is None else ("met" if ok else "**missed**")


def _feasibility(fz: dict[str, Any]) -> list[str]:
    """The section "One feasibility check" (bench/python/test_bench_feasibility.py)."""
    per = fz["planner_per_entry_ns"] * 1e-3  # [us]
    out = ["### One feasibility check (`bench/python/test_bench_feasibility.py`)", ""]
    out.append(
        "Is this body force inside the SDFE of this state? The planner answers P s = "
        f"{fz['entries_per_plan']} of these per full-R plan (its state from the table "
        "included); the alternatives a user would pick for one check, each given the state's "
        "data once (untimed), in the same run. Test set: "
        f"{fz['test_pairs']} (position, sample) pairs of the thesis case, half inside, drawn "
        f"from the {fz['candidates']:,} pairs farther than {fz['band_n']:g} N from every "
        f"constraint line ({fz['band_excluded']} left out); every alternative gives the "
        "planner's answer on every pair (asserted)."
    )
    out.append("")
    out.append("| check | models | median us | x the planner's per entry |")
    out.append("|---|---|---|---|")
    out.append(
        f"| planner, full-R plan / {fz['entries_per_plan']} entries ({fz['planner_source']}, "
        f"{fz['planner_full_us']:.3f} us per plan) | the SDFE: torque box, contact, friction, "
        f"load, supply | {per:.4f} ({per * 1e3:.2f} ns) | 1 |"
    )
    rows = (
        ("numpy `np.all(A @ F <= b)`, `Planner.constraints` rows", "the same rows", "numpy"),
        (
            "OSQP: nearest force inside the rows, set up once, `update` + `solve` per check",
            "the same rows",
            "osqp",
        ),
        (
            "pycapacity `force_polytope` + `find_halfplanes` + `H f <= d`",
            (
                "the torque box only (J, limits, bias n_u from Pinocchio; F_zf added here; no "
                "contact, friction, load, supply): checked against the planner's torque rows, "
                f"which differ from R on {fz['pycapacity_torque_box_differs_from_R']} of "
                f"{fz['pycapacity_pairs']} pairs"
            ),
            "pycapacity",
        ),
        ("scipy `linprog` (HiGHS), feasibility LP on the rows", "the same rows", "linprog"),
    )
    for label, models, key in rows:
        out.append(
            f"| {label} | {models} | {fz[key + '_us']:,.1f} | "
            f"{fz[key + '_over_planner_entry']:,.0f} |"
        )
    out.append("")
    return out


_ROW = re.compile(r"^\|(.+)\|\s*$")


def _table(text: str, heading: str) -> list[list[str]]:
    """The body rows (cells stripped) of the first table under the heading that starts with
    ``heading``, in a RESULTS.md text; [] when there is none."""
    start = text.find("\n" + heading)
    if start < 0:
        return []
    rows: list[list[str]] = []
    for line in text[start + 1 :].splitlines()[1:]:
        if line.startswith("#"):
            break
        m = _ROW.match(line)
        if m is None:
            if rows:
                break
            continue
        cells = [c.strip() for c in m.group(1).split("|")]
        if all(set(c) <= set("-: ") for c in cells):
            continue
        rows.append(cells)
    return rows[1:]  # without the header


def _number(cell: str) -> float | None:
    m = re.match(r"^[+]?(-?[\d,]+(?:\.\d+)?)", cell.replace("**", ""))
    return float(m.group(1).replace(",", "")) if m else None


def previous(path: Path) -> dict[str, Any]:
    """The figures of the RESULTS.md a run replaces (its latency medians, instruction counts and
    Python calls by row, and its git revision), shown beside the new ones."""
    text = path.read_text(encoding="utf-8") if path.is_file() else ""
    rev = re.search(r"; git ([0-9a-f]{7,})", text)
    lat = {r[0]: _number(r[4]) for r in _table(text, "## plan() latency") if len(r) > 4}
    ins = {r[0]: _number(r[1]) for r in _table(text, "## Instructions") if len(r) > 1}
    py = {r[0]: _number(r[1]) for r in _table(text, "## Through Python") if len(r) > 1}
    return {"rev": rev.group(1) if rev else None, "median_us": lat, "instructions": ins, "py": py}


def _before(value: float | None, fmt: str) -> str:
    return "" if value is None else format(value, fmt)


# Instruction goals per plan() (callgrind), by case.
INSTRUCTION_GOALS = (("thesis", 3_800), ("thesis_full", 15_000), ("thesis_supply", 3_900))
HEADLINE = "## Headline"
README_BEGIN = "<!-- bench/RESULTS.md: headline (bench/python/report.py writes this block) -->"
README_END = "<!-- end of the headline -->"


def headline(
    cases: dict[str, Any], cgc: dict[str, Any], base: dict[Any, Any], pl: dict[str, Any]
) -> list[str]:
    """The section the README quotes whole: plan() per case, the baselines of the same run with
    the fair one first, and the Python call."""
    out = [HEADLINE, ""]
    labels = (
        ("thesis", "P = 50, s = 20, early exit"),
        ("thesis_full", "same, full capability matrix R"),
        ("thesis_blend", "between height rows"),
        ("thesis_supply", "with the 48 V supply limit"),
        ("large", "P = 200, s = 40"),
        ("thesis_constraints", "`Planner::constraints`: the SDFE halfspaces of a 20-sample stride"),
    )
    out.append("| `Planner::plan` (C++) | median | p90 | p99 | instructions (callgrind) |")
    out.append("|---|---|---|---|---|")
    for key, label in labels:
        c = cases.get(key)
        if not c:
            continue
        n = cgc.get(key, {}).get("instructions_per_call_toggle")
        out.append(
            f"| {label} | {c['median_us']:.2f} us | {c['p90_us']:.2f} us | {c['p99_us']:.2f} us | "
            f"{'' if n is None else format(n, ',.0f')} |"
        )
    out.append("")
    th = cases.get("thesis")
    if th:
        out.append("| baseline, thesis case, same run | time per plan | plan() is faster by |")
        out.append("|---|---|---|")
        for name, label in (
            ("pinocchio_direct", "SDFE without a table: one Pinocchio RNEA per position (C++)"),
            (
                "pinocchio_pairwise_cached",
                "Pinocchio, states once per position, one RNEA per (position, sample) pair (C++)",
            ),
            ("pinocchio_bruteforce", "Pinocchio brute force: IK + RNEA for every pair (C++)"),
        ):
            b = base.get((name, "thesis"))
            if b:
                out.append(
                    f"| {label} | {b['median_us']:,.1f} us | "
                    f"{b['median_us'] / th['median_us']:,.0f}x |"
                )
        if pl:
            t = pl["numpy_reference_us"]
            out.append(f"| numpy reference planner | {t:,.1f} us | {t / pl['cpp_us']:,.0f}x |")
        out.append("")
    if pl and pl.get("public_api_overhead_us") is not None:
        out.append("| through Python | median | over the C++ call |")
        out.append("|---|---|---|")
        harness = pl.get("harness_us", 0.0)
        out.append(
            f"| binding `_core.Planner.plan` | {pl['python_binding_us'] - harness:.2f} us | "
            f"+{pl['binding_overhead_us']:.2f} us |"
        )
        out.append(
            f"| public `strideplan.Planner.plan` (a `Plan` record) | "
            f"{pl['python_public_api_us'] - harness:.2f} us | "
            f"+{pl['public_api_overhead_us']:.2f} us |"
        )
        out.append(
            f"| `Plan.required_bus_voltage()` (48 V supply case) | "
            f"{pl['required_bus_voltage_us']:.2f} us | |"
        )
        out.append(
            f"| first read of a lazy `plan.capability` | "
            f"{pl['lazy_capability_first_read_us']:.2f} us | |"
        )
        out.append("")
    return out


CLOSED_LOOP = ROOT / "docs" / "figures" / "closed_loop.json"


def closed_loop() -> list[str]:
    """Timings of the closed-loop runs (docs/figures/closed_loop.json, written by
    ``python docs/figures/closed_loop.py``; not re-run by bench/run.sh: ~10 min)."""
    data = _load(CLOSED_LOOP)
    if not data:
        return []
    runs = [r for group in ("runs", "ramp", "robust") for r in data.get(group, [])]
    runs = [r for r in runs if r.get("tick_us") and r.get("mpc_ms")]
    if not runs:
        return []
    out = ["## Closed loop in MuJoCo (`docs/figures/closed_loop.json`)", ""]
    out.append(
        f"Timings of the {len(runs)} runs of `python docs/figures/closed_loop.py` (not re-run by "
        "bench/run.sh): `tick_us` is the controller's calls into the core per 1 kHz tick through "
        "the Python binding (inverse kinematics, halfspaces, plans, envelopes); the MPC is "
        "OSQP's solve at 100 Hz, median and p99 of each run."
    )
    out.append("")
    out.append("| controller | runs | tick_us median | tick_us p99 | MPC ms median | MPC ms p99 |")
    out.append("|---|---|---|---|---|---|")

    def span(values: list[float], fmt: str) -> str:
        lo, hi = min(values), max(values)
        return (
            format(lo, fmt)
            if format(lo, fmt) == format(hi, fmt)
            else (f"{format(lo, fmt)}-{format(hi, fmt)}")
        )

    names = sorted({r["controller"] for r in runs})
    for name in [*names, "all"]:
        sel = [r for r in runs if name in ("all", r["controller"])]
        out.append(
            f"| {name} | {len(sel)} | {span([r['tick_us']['median'] for r in sel], '.0f')} | "
            f"{span([r['tick_us']['p99'] for r in sel], ',.0f')} | "
            f"{span([r['mpc_ms']['median'] for r in sel], '.1f')} | "
            f"{span([r['mpc_ms']['p99'] for r in sel], '.0f')} |"
        )
    out.append("")
    return out


FOOTPRINT = "## Cortex-M7 footprint"


def footprint(path: Path, ci: Path = ROOT / ".ci" / "run") -> list[str]:
    """The section "Cortex-M7 footprint" from the figures ``tests/cross/run.sh`` keeps in
    OUT/footprint.txt (``name bytes`` lines of cpp/examples/firmware/footprint.py), with the
    guards CI passes to it (``STRIDEPLAN_FW_*_MAX`` in .ci/run)."""
    f = {
        name: int(value)
        for name, value in (
            line.split() for line in path.read_text(encoding="utf-8").splitlines() if line.strip()
        )
    }
    guards = {
        m.group(1).lower(): int(m.group(2))
        for m in re.finditer(r"STRIDEPLAN_FW_(\w+)_MAX=(\d+)", ci.read_text(encoding="utf-8"))
    }

    def b(n: int) -> str:
        return f"{n:,} B"

    objects = f["planner_ram"] - f["planner_heap"]
    out = [FOOTPRINT, ""]
    out.append(
        'Measured by `tests/cross/run.sh` (CI: `.ci/run`, step "cross builds") on the firmware '
        "image of `cpp/examples/firmware` (arm-none-eabi-g++, `-mcpu=cortex-m7 -mfpu=fpv5-d16 "
        "-mfloat-abi=hard -fno-exceptions -fno-rtti`, newlib-nano, `--gc-sections`, MinSizeRel "
        "`-Os`), run on QEMU's `mps2-an500`: flash and static RAM from the linker map by "
        "`cpp/examples/firmware/footprint.py`, heap and stack from the image's own `# footprint` "
        "line."
    )
    out.append("")
    out.append("| part | flash (code + read-only data) | RAM |")
    out.append("|---|---|---|")
    goal_flash, goal_ram = 32 * 1024, 16 * 1024
    out.append(
        "| planner (libstrideplan.a: Planner, kernels, supply and load limits, `view_table`, "
        "`view_planner_layout`, `attach_planner_layout`, status strings) | "
        f"{b(f['planner_flash'])} (goal 32 KiB: {_mark(f['planner_flash'] <= goal_flash)}) | – |"
    )
    out.append(
        f"| Planner + PlanResult, P = 50, s = 64 | – | {b(f['planner_ram'])}: heap "
        f"{f['planner_heap']:,} + the two objects {objects:,} (goal 16 KiB: "
        f"{_mark(f['planner_ram'] <= goal_ram)}) |"
    )
    out.append(f"| stack of one plan() | – | {b(f['plan_stack'])} |")
    out.append(
        "| runtime it pulls in (newlib-nano malloc, memcpy/memset, operator new, libgcc) | "
        f"{b(f['runtime_flash'])} | {b(f['runtime_ram'])} static |"
    )
    out.append(
        "| front table, embedded bytes (`strideplan_embed_table`: `kTable`, read in place by "
        f"`view_table`) | {b(f['table_flash'])} | {b(f['table_heap'])} heap |"
    )
    out.append(
        "| front table's planner layout (`strideplan_embed_table(... LAYOUT)`: `kTable_layout`, "
        f"checked and read in place by `view_planner_layout`) | {b(f['layout_flash'])} | "
        f"{b(f['layout_ram'])} |"
    )
    out.append(
        "| firmware (startup, semihosting, digest text) + the 8 thesis demands | "
        f"{f['application_flash']:,} + {b(f['demands_flash'])} | "
        f"{b(f['application_ram'])} static |"
    )
    out.append(f"| the image's static RAM (.data + .bss) | – | {b(f['static_ram'])} |")
    out.append("")
    named = (
        ("planner_flash", "the planner's flash"),
        ("planner_ram", "Planner + PlanResult RAM"),
        ("static_ram", "the image's static RAM"),
    )
    margin = {
        "planner_flash": f" (the measured + {guards.get('planner_flash', 0) - f['planner_flash']} B)",
        "planner_ram": (
            f" (the measured + {100 * (guards.get('planner_ram', 0) / f['planner_ram'] - 1):.0f} %)"
        ),
        "static_ram": "",
    }
    out.append(
        "CI guards "
        + ", ".join(f"{what} at {b(guards[k])}{margin[k]}" for k, what in named if k in guards)
        + ", and the table's and its layout's RAM at 0 B."
    )
    out.append("")
    return out


def write_readme(readme: Path, results: str) -> bool:
    """Put RESULTS.md's headline section between the README's markers; False when the README
    has no such block or the results no headline."""
    start = results.find("\n" + HEADLINE + "\n")
    if start < 0:
        return False
    body = results[start + 1 :]
    end = body.find("\n## ", 1)
    section = (body if end < 0 else body[: end + 1]).split("\n", 2)[2].strip("\n")
    text = readme.read_text(encoding="utf-8")
    if README_BEGIN not in text or README_END not in text:
        return False
    head, rest = text.split(README_BEGIN, 1)
    _, tail = rest.split(README_END, 1)
    new = f"{head}{README_BEGIN}\n{section}\n{README_END}{tail}"
    if new != text:
        tmp = readme.with_name(f".{readme.name}.report-tmp")
        tmp.write_text(new, encoding="utf-8")
        tmp.replace(readme)
    return True


def report(build: Path, quick: bool, before: dict[str, Any] | None = None) -> str:
    cpp = _load(build / "bench_plan.json")
    cg = _load(build / "callgrind.json")
    pyb = _load(build / "pytest_bench.json")
    summ = _load(build / "python_summary.json") or {}
    cases = {c["name"]: c for c in cpp["cases"]} if cpp else {}
    base = {(b["name"], b["case"]): b for b in cpp["baselines"]} if cpp else {}
    cgc = {c["case"]: c for c in cg["cases"]} if cg else {}
    pl = summ.get("planner", {})
    tb = summ.get("tabulate", {})
    sw = summ.get("sweep", {})
    thr = summ.get("threads", {})
    out: list[str] = []
    out.append("# strideplan benchmark results")
    out.append("")
    out.append(
        f"Written by `bench/run.sh{' --quick' if quick else ''}` (see bench/README.md). "
        "Times are per plan() call on one core of the machine below, measured in one run "
        "together with their baselines; instruction counts are callgrind's."
    )
    if quick:
        out.append("")
        out.append(
            "**Quick (CI) run**: few iterations, time budgets with x4 slack; figures are "
            "indicative only."
        )
    out.append("")
    # ---------------------------------------------------------------- goals
    out.append("## Goals")
    out.append("")
    out.append("| goal | measured | status |")
    out.append("|---|---|---|")
    th = cases.get("thesis")
    if th:
        out.append(
            f"| plan() P=50 s=20 median <= 0.5 us | {th['median_us']:.3f} us | "
            f"{_mark(th['median_us'] <= 0.5)} ({th['median_us'] / 0.5:.2f}x the budget) |"
        )
        out.append(
            f"| plan() P=50 s=20 p99 <= 2 us | {th['p99_us']:.3f} us | "
            f"{_mark(th['p99_us'] <= 2.0)} |"
        )
    ts = cases.get("thesis_supply")
    if ts:
        out.append(
            f"| plan() with the 48 V supply limit median <= 0.5 us | {ts['median_us']:.3f} us | "
            f"{_mark(ts['median_us'] <= 0.5)} ({ts['median_us'] / 0.5:.2f}x the budget) |"
        )
    for case, goal in INSTRUCTION_GOALS:
        if case in cgc:
            n = cgc[case]["instructions_per_call_toggle"]
            out.append(
                f"| {case}: <= {goal:,} instructions per plan() | {n:,.0f} | "
                f"{_mark(n <= goal)} ({n / goal:.2f}x) |"
            )
    tc = cases.get("thesis_constraints")
    if tc:
        out.append(
            f"| SDFE halfspaces of a 20-sample stride (`Planner::constraints`) median <= 0.3 us | "
            f"{tc['median_us']:.3f} us | {_mark(tc['median_us'] <= 0.3)} |"
        )
    if "thesis_constraints" in cgc:
        n = cgc["thesis_constraints"]["instructions_per_call_toggle"]
        out.append(
            f"| instructions per `Planner::constraints` (s = 20), measured | {n:,.0f} | n/a |"
        )
    bf = base.get(("pinocchio_bruteforce", "thesis"))
    if bf and th:
        # The fair Pinocchio baseline first (one RNEA per position: the state depends on the
        # position only), then the goal, which is set against the brute force.
        fair = base.get(("pinocchio_direct", "thesis"))
        pair = base.get(("pinocchio_pairwise_cached", "thesis"))
        ratios = [
            f"{b['median_us'] / th['median_us']:,.0f}x {what}"
            for b, what in (
                (fair, "one RNEA per position (fair)"),
                (pair, "pair-wise RNEA, states cached"),
            )
            if b
        ]
        r = bf["median_us"] / th["median_us"]
        out.append(
            "| faster than Pinocchio: one RNEA per position (fair baseline), pair-wise RNEA with "
            "the states cached; >= 500x the brute force (IK + RNEA per pair) | "
            f"{'; '.join(ratios)}; {r:,.0f}x brute force | {_mark(r >= 500)} (brute force) |"
        )
    if pl:
        r = pl["numpy_over_cpp"]
        out.append(f"| >= 50x faster than the numpy reference | {r:,.0f}x | {_mark(r >= 50)} |")
        ov = pl.get("binding_overhead_us")
        if ov is not None:
            out.append(
                f"| Python overhead <= 2 us (binding `_core.Planner.plan`) | {ov:.2f} us | "
                f"{_mark(ov <= 2.0)} |"
            )
        ov2 = pl.get("public_api_overhead_us")
        if ov2 is not None:
            out.append(
                f"| Python overhead <= 1 us (public `strideplan.Planner.plan`) | "
                f"{ov2:.2f} us | {_mark(ov2 <= 1.0)} |"
            )
        for key, goal_us, what in (
            ("required_bus_voltage_us", 5.0, "`Plan.required_bus_voltage()`"),
            ("lazy_capability_first_read_us", 4.0, "first read of a lazy `plan.capability`"),
        ):
            if pl.get(key) is not None:
                out.append(
                    f"| {what} <= {goal_us:g} us | {pl[key]:.2f} us | {_mark(pl[key] <= goal_us)} |"
                )
    if "large" in thr:
        r = thr["large"]["ratio_2_over_1"]
        out.append(
            f"| Python planners on 2 threads >= 1.7x one thread's throughput (1 ms calls) | "
            f"{r:.2f}x | {_mark(r >= 1.7)} |"
        )
    if tb:
        out.append(
            f"| tabulation >= 20x a per-state Pinocchio loop | "
            f"{tb['ratio']:.3f}x | {_mark(tb['ratio'] >= 20)} |"
        )
    if sw:
        out.append(
            f"| design sweep: 2 Dask workers >= {sw['goal_speedup']:g}x the designs/s of 1 | "
            f"{sw['speedup']:.2f}x | {_mark(sw['speedup'] >= sw['goal_speedup'])} |"
        )
    out.append("")
    out.extend(headline(cases, cgc, base, pl))
    prev = before or {}
    since = f" (git {prev['rev']})" if prev.get("rev") else ""
    # ---------------------------------------------------------------- C++ latency
    if cpp:
        out.append("## plan() latency, C++ (`bench/cpp/bench_plan.cpp`)")
        out.append("")
        out.append(
            f"{cpp['iters']:,} single calls after {cpp['warmup']:,} warm-up calls, 8 stride "
            "demands cycled, behind a non-inlined wrapper, in 10 blocks interleaved across the "
            "cases (`block medians`: the spread of their medians shows the load from other "
            "processes; the lowest is the quiet-machine figure); timer overhead "
            f"{cpp['timer_overhead_ns']:.0f} ns (included). `batch` = mean of a loop of "
            "calls timed as a whole. `tests` = point-in-SDFE tests per call. Cold = L1/L2 "
            "evicted (16 MiB written) before each call."
        )
        out.append("")
        out.append(
            "| case | P | s | full R | median us | p90 | p99 | max | batch | block medians | "
            f"tests | feasible demands | median us, run before{since} |"
        )
        out.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for c in cpp["cases"]:
            batch = f"{c['batch_mean_us']:.3f}" if c["batch_mean_us"] else ""
            lo, hi = c.get("block_median_min_us", 0.0), c.get("block_median_max_us", 0.0)
            blocks = f"{lo:.3f}..{hi:.3f}" if hi > 0 and not c["cold_cache"] else ""
            out.append(
                f"| {c['name']} | {c['positions']} | {c['samples']} | "
                f"{'yes' if c['full_capability'] else 'no'} | {c['median_us']:.3f} | "
                f"{c['p90_us']:.3f} | {c['p99_us']:.3f} | {c['max_us']:.1f} | {batch} | {blocks} | "
                f"{c['tests_mean']:.0f} | {c['feasible_demands']}/8 | "
                f"{_before(prev.get('median_us', {}).get(c['name']), '.3f')} |"
            )
        out.append("")
        out.append(
            "Checks: "
            + "; ".join(
                f"{k['what']} {k['value']:.3f} {k['op']} {k['limit']:.3f} "
                f"{'PASS' if k['pass'] else 'FAIL'}"
                for k in cpp["checks"]
            )
            + "."
        )
        out.append("")
        out.append("### Baselines in the same run")
        out.append("")
        out.append(
            "| baseline | case | median us | p99 us | RNEA per plan | x plan() | "
            "x plan(full R) | agrees with plan() |"
        )
        out.append("|---|---|---|---|---|---|---|---|")
        for b in cpp["baselines"]:
            c, cf = cases[b["case"]], cases[b["case"] + "_full"]
            agree = b["touchdown_mismatches"] == 0 and b["capability_mismatches"] == 0
            out.append(
                f"| {b['name']} | {b['case']} | {b['median_us']:.1f} | {b['p99_us']:.1f} | "
                f"{b['rnea_per_plan']} | {b['median_us'] / c['median_us']:,.0f} | "
                f"{b['median_us'] / cf['median_us']:,.0f} | "
                f"{'yes (touchdown, every R entry)' if agree else 'NO'} |"
            )
        if pl:
            for name, key in (
                ("numpy reference (Python)", "numpy_reference_us"),
                ("direct SDFE, sdfe_points per plan (Python)", "direct_sdfe_us"),
            ):
                t = pl[key]
                out.append(
                    f"| {name} | thesis | {t:.1f} | | | {t / pl['cpp_us']:,.0f} | "
                    f"{t / pl['cpp_full_us']:,.0f} | yes (touchdown, every R entry) |"
                )
        out.append("")
        out.append(
            "pinocchio_direct (the fair baseline: the state depends on the position only): the "
            "SDFE without a table, per position closed-form IK, joint rates and accelerations "
            "and one `pinocchio::rnea` (armature = drive inertias) at zero foot force, then "
            "every sample's torques and SDFE test; then the same diagonal search. "
            "pinocchio_pairwise_cached: the states once per position (IK, rates, "
            "accelerations, one RNEA for the carriers' force), then one `pinocchio::rnea` per "
            "(position, sample) pair with the demanded foot force as external force, whose "
            "actuated rows are the torques (its carrier rows checked to be -F). "
            "pinocchio_bruteforce: IK, rates, accelerations and one RNEA repeated for every "
            "(position, sample) pair."
        )
        out.append("")
    fz = summ.get("feasibility", {})
    if fz:
        out.extend(_feasibility(fz))
    # ---------------------------------------------------------------- instructions
    if cg:
        out.append("## Instructions and table bytes per plan() (`bench/cpp/callgrind_plan.sh`)")
        out.append("")
        out.append(
            "| case | instructions (toggle on call_plan) | (N - 0 calls difference) | "
            "table bytes loaded | in 64-byte lines | computed from the layout | "
            f"instructions, run before{since} |"
        )
        out.append("|---|---|---|---|---|---|---|")
        for c in cg["cases"]:
            out.append(
                f"| {c['case']} | {c['instructions_per_call_toggle']:,.0f} | "
                f"{c['instructions_per_call_diff']:,.0f} | {c['table_bytes_loaded']:,} | "
                f"{c['table_cache_line_bytes']:,} | {c['table_bytes_computed']:,} | "
                f"{_before(prev.get('instructions', {}).get(c['case']), ',.0f')} |"
            )
        out.append("")
        out.append(
            "Table bytes: distinct bytes of the table's storage loaded by one call "
            "(valgrind lackey); computed = positions x arrays x 8 B, 12 arrays on a height "
            "row (Tinv, C, Cxx, Z, Zxx), 24 between rows."
        )
        out.append("")
    # ---------------------------------------------------------------- python
    if pl:
        out.append("## Through Python (`bench/python/test_bench_planner.py`)")
        out.append("")
        out.append(
            f"| call | median us | over the C++ call (harness subtracted) | median us, run "
            f"before{since} |"
        )
        out.append("|---|---|---|---|")
        rows = (
            ("`_core.Planner.plan` (binding), early exit", "python_binding_us", "cpp_us"),
            ("`_core.Planner.plan` (binding), full R", "python_binding_full_us", "cpp_full_us"),
            (
                "`strideplan.Planner.plan` (public API, Plan record)",
                "python_public_api_us",
                "cpp_us",
            ),
        )
        harness = pl.get("harness_us", 0.0)
        py_before = prev.get("py", {})
        for label, key, ref in rows:
            out.append(
                f"| {label} | {pl[key]:.3f} | {pl[key] - harness - pl[ref]:+.3f} us | "
                f"{_before(py_before.get(label), '.3f')} |"
            )
        label = "harness alone (input cycling, timer; subtracted above)"
        out.append(f"| {label} | {harness:.3f} | | {_before(py_before.get(label), '.3f')} |")
        label = f"C++ plan() ({pl['cpp_source']})"
        out.append(f"| {label} | {pl['cpp_us']:.3f} | | {_before(py_before.get(label), '.3f')} |")
        for label, key in (
            (
                "`Plan.required_bus_voltage()`, thesis_supply (s = 20, 48 V)",
                "required_bus_voltage_us",
            ),
            (
                "first read of a lazy `plan.capability` (plan + read, less the plan)",
                "lazy_capability_first_read_us",
            ),
            ('between rows (thesis_blend), `between_rows="blend"` (default)', "between_blend_us"),
            (
                'between rows, `between_rows="exact"`, the height\'s row kept (cached)',
                "between_exact_us",
            ),
            (
                (
                    'between rows, `between_rows="exact"`, a new height each call (its row from '
                    "the dynamics)"
                ),
                "between_exact_new_height_us",
            ),
        ):
            if pl.get(key) is not None:
                out.append(
                    f"| {label} | {pl[key]:.3f} | | {_before(py_before.get(label), '.3f')} |"
                )
        q = pl.get("binding_overhead_quiet_us")
        if q is not None:
            out.append(
                f"| binding overhead, quiet-machine estimate (best of repeats minus the lowest "
                f"C++ block median) | | {q:+.3f} us | |"
            )
        out.append("")
    if thr:
        out.append("## Planners on threads (`bench/python/test_bench_threads.py`)")
        out.append("")
        out.append(
            "Public `strideplan.Planner.plan` calls per second, median of 7 rounds: one thread "
            "(one planner), two threads with a planner each, two threads sharing one planner "
            "(its calls take turns); the C++ work alone (`_core.Planner.plan`) on 2 threads "
            "against 1 in the same rounds, and the minor page faults per call."
        )
        out.append("")
        out.append(
            "| call | us per call, 1 thread | 1 thread /s | 2 threads /s | ratio | shared /s "
            "| ratio | C++ work alone, ratio | page faults per call |"
        )
        out.append("|---|---|---|---|---|---|---|---|---|")
        for name, r in thr.items():
            if "positions" not in r:  # the machine baseline, reported below
                continue
            what = f"{name}: P = {r['positions']:.0f}, s = {r['samples']:.0f}, " + (
                "full capability" if r["full_capability"] else "early exit"
            )
            out.append(
                f"| {what} | {r['us_per_call_1_thread']:,.1f} | {r['calls_per_s_1_thread']:,.0f} "
                f"| {r['calls_per_s_2_threads']:,.0f} | {r['ratio_2_over_1']:.2f}x "
                f"| {r['calls_per_s_2_threads_shared']:,.0f} | {r['ratio_shared_over_1']:.2f}x "
                f"| {r['core_ratio']:.2f}x | {r['minor_faults_per_call']:.1f} |"
            )
        if "machine_sha256" in thr:
            m = thr["machine_sha256"]["ratio_2_over_1"]
            out.append(
                f"| baseline: `hashlib.sha256` of 16 MiB (GIL released) | | | | {m:.2f}x | | | | |"
            )
        out.append("")
        if "gil_hand_off" in thr:
            g = thr["gil_hand_off"]
            out.append(
                f"GIL hand-off inside a binding call ({g['ms_per_call']:.1f} ms, full capability "
                f"matrix): another thread's time stamps fell in the middle half of "
                f"{100 * g['share_with_a_stamp_inside']:.0f} % of {g['calls']:.0f} calls; the "
                f"first stamp came {100 * g['first_stamp_at']:.0f} % into a call (median)."
            )
            out.append("")
    if tb:
        out.append("## Tabulation (`bench/python/test_bench_tabulate.py`)")
        out.append("")
        out.append(
            f"The shipped front table's grid, {tb['cells']} cells: `strideplan.tabulate` "
            f"{tb['tabulate_s'] * 1e6:,.0f} us = {tb['tabulate_cells_per_s']:,.0f} cells/s "
            f"({tb['tabulate_basis_evaluations_per_s']:,.0f} basis evaluations/s, 6 per "
            "cell); per-state Pinocchio loop (Python pin: IK, RNEA, the four points) "
            f"{tb['pin_loop_states_per_s']:,.0f} states/s. Ratio {tb['ratio']:.3f}x "
            f"(goal {tb['goal']:.0f}x)."
        )
        out.append("")
    if sw:
        out.append("## Design sweeps on Dask (`bench/python/test_bench_sweep.py`)")
        out.append("")
        out.append(
            f"{sw['designs']} designs of the front leg (Sobol), metrics {', '.join(sw['metrics'])} "
            f"(force maps at {', '.join(f'{v:g}' for v in sw['speeds'])} m/s on a "
            f"{sw['grid'][0]} x {sw['grid'][1]} grid, {sw['n_configs']} configurations), run by "
            "`strideplan.sweep.run` through a `dask scheduler` with one, then two single-threaded "
            "`dask worker` processes on 127.0.0.1 (each in its own session), Parquet writes "
            f"included, on {sw['cores']} cores; both runs write the same rows, to the bit. Each "
            "count is run twice, interleaved, and the faster run kept."
        )
        out.append("")
        out.append("| workers | designs/s | seconds |")
        out.append("|---|---|---|")
        for n in (1, 2):
            out.append(f"| {n} | {sw[f'designs_per_s_{n}']:.2f} | {sw[f'seconds_{n}']:.1f} |")
        out.append(f"| speedup | {sw['speedup']:.2f}x | (goal {sw['goal_speedup']:g}x) |")
        out.append("")
        out.append(
            f"Worker CPU per design: {sw['worker_cpu_s_per_design_1'] * 1e3:.0f} ms with one "
            f"worker, {sw['worker_cpu_s_per_design_2'] * 1e3:.0f} ms with two; load average "
            f"{sw['load_average']:.1f} at the end of the bench. This machine schedules with "
            "Linux autogroups (one CPU share per session), so on a shared machine two workers "
            "get less than twice the CPU of one; with the CPU figures above, an idle machine "
            "would give at most "
            f"{2 * sw['worker_cpu_s_per_design_1'] / sw['worker_cpu_s_per_design_2']:.2f}x."
        )
        out.append("")
        out.append(
            "Cost of one design on the worker (medians; `force_map` includes the workspace "
            "sweep that `top_speed` reuses; `tabulate` is the shipped front table's grid, the "
            "step a planner-based top speed adds):"
        )
        out.append("")
        out.append("| step | ms |")
        out.append("|---|---|")
        for k, v in sw["cost_s"].items():
            out.append(f"| {k} | {v * 1e3:.2f} |")
        out.append("")
    # ---------------------------------------------------------------- pytest table (incl. force maps)
    if pyb:
        out.append("## All pytest-benchmark results (`pytest bench/python`)")
        out.append("")
        out.append("| benchmark | median | min | rounds | extra |")
        out.append("|---|---|---|---|---|")
        for b in pyb["benchmarks"]:
            st = b["stats"]
            extra = ", ".join(
                f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                for k, v in b.get("extra_info", {}).items()
            )
            out.append(
                f"| {b['name']} | {st['median'] * 1e6:,.2f} us | {st['min'] * 1e6:,.2f} us "
                f"| {st['rounds']} | {extra} |"
            )
        out.append("")
    # ---------------------------------------------------------------- machine, commands
    out.extend(closed_loop())
    out.append("## Machine")
    out.append("")
    out.extend(machine(build))
    out.append("")
    out.append("## Commands")
    out.append("")
    out.append("```")
    log = build / "commands.log"
    if log.is_file():
        out.extend(
            portable_command(line[2:], build)
            for line in log.read_text().splitlines()
            if line.startswith("+ ")
        )
    out.append("```")
    failed = (
        [x for x in (build / "failed.txt").read_text().splitlines() if x.strip()]
        if (build / "failed.txt").is_file()
        else []
    )
    out.append("")
    out.append(
        "Steps that failed (budget or goal missed): "
        + ("none." if not failed else "; ".join(f"`{portable_command(x, build)}`" for x in failed))
    )
    misses_file = build / "time_misses.txt"
    if misses_file.is_file():
        misses = [x for x in misses_file.read_text().splitlines() if x.strip()]
        out.append("")
        out.append(
            "Wall-time budgets missed, reported and not failed (`--report-times`: a shared "
            "host's load moves wall times): "
            + (
                "none."
                if not misses
                else "; ".join(f"`{portable_command(x, build)}`" for x in misses)
            )
        )
    out.append("")
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", type=Path, default=ROOT / "build" / "bench")
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "RESULTS.md")
    ap.add_argument("--quick", type=int, default=0)
    ap.add_argument(
        "--readme",
        type=Path,
        default=None,
        help="also write the headline section into this README, between its markers",
    )
    ap.add_argument(
        "--footprint",
        type=Path,
        default=None,
        help="the Cortex-M7 figures tests/cross/run.sh keeps (OUT/footprint.txt)",
    )
    args = ap.parse_args()
    text = report(args.build, bool(args.quick), previous(args.out))
    # The Cortex-M7 footprint is measured by tests/cross/run.sh, not by this run: written from its
    # figures when given, else the section of the RESULTS.md replaced is kept.
    old = args.out.read_text() if args.out.is_file() else ""
    mark = "\n" + FOOTPRINT
    if args.footprint is not None:
        text = text.rstrip("\n") + "\n\n" + "\n".join(footprint(args.footprint))
    elif mark in old:
        section = old[old.index(mark) + 1 :]
        nxt = section.find("\n## ", 1)
        text = text.rstrip("\n") + "\n\n" + (section if nxt < 0 else section[: nxt + 1])
    args.out.write_text(text)
    if args.readme is not None and not write_readme(args.readme, text):
        raise SystemExit(f"{args.readme}: no headline block ({README_BEGIN} ... {README_END})")


if __name__ == "__main__":
    main()
