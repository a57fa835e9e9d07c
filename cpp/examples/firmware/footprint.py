"""Footprint of the firmware image from its linker map: flash and RAM per part.

    python footprint.py IMAGE.map [RUN_OUTPUT] [--guard NAME=BYTES]... [--markdown]

Parts, by the input file of each section the linker kept: ``planner`` (libstrideplan.a: the
planner, its kernels, the table loader, status strings), ``runtime`` (what newlib, libstdc++
and libgcc contribute: malloc, memcpy, operator new, soft helpers), ``table`` (the embedded
table bytes, ``kTable``, read in place), ``layout`` (the table's planner layout: the embedded
``kTable_layout``, read in place, or a ``planner_layout`` buffer in RAM), ``demands`` (the
embedded demands, ``kDemands``) and ``application`` (the rest of the firmware: startup,
semihosting, digest text). Flash is code + read-only data + initialised data; static RAM is
.data + .bss; ``static_ram`` is the image's, all parts. RUN_OUTPUT is the image's output under
QEMU: its ``# footprint`` line gives the heap and stack figures measured at run time:
``planner_ram`` is the Planner's and PlanResult's heap and objects, ``table_ram`` the table's and
its layout's (heap, none when both are read in place, + the layout's static RAM). ``--guard``:
exit 1 when a figure (``planner_flash``, ``planner_ram``, ``layout_ram``, ...) exceeds BYTES.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

FLASH = (".text", ".rodata", ".ARM.exidx", ".ARM.extab", ".isr_vector", ".init_array")
RAM = (".data", ".bss")
RUNTIME = ("libc", "libm", "libstdc++", "libsupc++", "libgcc", "libnosys", "libg")
ROW = re.compile(r"^ (\.[\w.]+|COMMON)?\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S.*)$")


def part(section: str, origin: str) -> str:
    name = Path(origin.split("(", maxsplit=1)[0]).name
    if "libstrideplan" in name:
        return "planner"
    if any(name.startswith(r) for r in RUNTIME):
        return "runtime"
    if section.endswith(".kTable"):
        return "table"
    if section.endswith((".kTable_layout", ".planner_layout")):
        return "layout"
    if section.endswith(".kDemands"):
        return "demands"
    return "application"


def kind(section: str) -> str | None:
    if section == "COMMON" or section.startswith(RAM):
        return "ram" if not section.startswith(".data") else "data"
    if section.startswith(FLASH):
        return "flash"
    return None


def parse_map(text: str) -> dict[str, dict[str, int]]:
    sizes: dict[str, dict[str, int]] = {}
    pending = ""
    in_memory_map = False
    for line in text.splitlines():
        if line.startswith("Linker script and memory map"):
            in_memory_map = True
            continue
        if not in_memory_map:
            continue
        # A long input section name is alone on its line; address, size and file follow.
        if re.match(r"^ \.[\w.$]+$", line):
            pending = line.strip()
            continue
        m = ROW.match(line)
        if m is None:
            pending = ""
            continue
        section = m.group(1) or pending
        pending = ""
        size = int(m.group(3), 16)
        k = kind(section)
        if k is None or size == 0 or (int(m.group(2), 16) == 0 and k != "flash"):
            continue
        p = part(section, m.group(4))
        d = sizes.setdefault(p, {"flash": 0, "ram": 0})
        if k == "data":  # stored in flash, copied to RAM
            d["flash"] += size
            d["ram"] += size
        else:
            d[k] += size
    return sizes


def run_figures(text: str) -> dict[str, int]:
    for line in text.splitlines():
        if line.startswith("# footprint"):
            return {k: int(v) for k, v in re.findall(r"(\w+)=(\d+)", line)}
    return {}


def main(argv: list[str]) -> int:
    args = [a for a in argv if not a.startswith("--")]
    guards: dict[str, int] = {}
    for i, a in enumerate(argv):
        if a == "--guard":
            name, value = argv[i + 1].split("=")
            guards[name] = int(value)
    args = [a for i, a in enumerate(argv) if not a.startswith("--") and argv[i - 1] != "--guard"]
    sizes = parse_map(Path(args[0]).read_text())
    run = run_figures(Path(args[1]).read_text()) if len(args) > 1 else {}
    figures = {f"{p}_{k}": v for p, d in sizes.items() for k, v in d.items()}
    figures.setdefault("layout_ram", 0)
    figures["static_ram"] = sum(d["ram"] for d in sizes.values())
    if run:
        figures["planner_heap"] = run["planner_result_heap"]
        figures["planner_ram"] = (
            run["planner_result_heap"] + run["planner_object"] + run["result_object"]
        )
        figures["table_ram"] = run["table_heap"] + figures["layout_ram"]
        figures["plan_stack"] = run["plan_stack"]
        figures["table_heap"] = run["table_heap"]
    for name in sorted(figures):
        print(f"{name} {figures[name]}")
    failed = [n for n, limit in guards.items() if figures.get(n, 0) > limit]
    for n in failed:
        print(f"footprint guard: {n} = {figures[n]} > {guards[n]}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
