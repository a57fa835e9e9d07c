"""Write the fuzz targets' seed corpus, tests/fuzz/corpus/ (tests/fuzz/README.md).

Seeds are small real inputs, so the fuzzer starts from the structure it must keep:

* ``table/``: tables tabulated from the shipped legs (1 to 3 rows, 4 to 6 positions, some cells
  unreachable), each alone and with plan demands appended after ``file_size`` (the bytes the
  readers ignore and the table targets decode as a stride, tests/fuzz/table_oracle.hpp);
* ``forcemap/``: configurations, limits and a force grid of a tabulated table;
* ``thermal/``: the HT05001 winding parameters and a current sequence.

The encodings are the targets' readers (tests/fuzz/fuzz_input.hpp: ``num`` is a tag byte, then a
raw binary64 when the tag's top bit is set). Run from anywhere with the package importable:

    python tests/fuzz/make_corpus.py
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

import strideplan as sp

OUT = Path(__file__).resolve().parent / "corpus"


def raw(x: float) -> bytes:
    """A ``Reader::num`` value given exactly (tag 0x80, then the binary64)."""
    return b"\x80" + struct.pack("<d", x)


def unit(w: float) -> bytes:
    """A ``Reader::unit`` fraction in [0, 1]."""
    return struct.pack("<H", round(w * 65535))


def demand(s: int, p: int, h: float, v: float, forces: np.ndarray, limits: bool = False) -> bytes:
    """A plan demand (table_oracle.hpp decode_demand): s samples, height and speed as fractions
    of the table's ranges, forces given exactly (scale unused), optional torque limits."""
    flags = 0x08 if limits else 0
    out = bytes([flags, (s - 1) % min(p, 48)]) + unit(h) + unit(v)
    if limits:
        out += raw(20.0) + raw(100.0)
    out += unit(0.0)
    return out + b"".join(raw(float(f)) for f in forces.ravel())


def stride(s: int, peak: float) -> np.ndarray:
    """A half-sine vertical force with a small forward push: (s, 2)."""
    ph = (np.arange(s) + 0.5) / s
    return np.stack([0.1 * peak * np.cos(np.pi * ph), peak * np.sin(np.pi * ph)], axis=1)


def tables() -> dict[str, sp.Table]:
    """The seed tables, small enough to mutate quickly (2-5 KB)."""
    return {
        "front_2x6": sp.tabulate(
            sp.Leg.front(), [0.40, 0.45], [0.0, 15.0], np.linspace(-0.10, 0.10, 6)
        ),
        "rear_1x4": sp.tabulate(sp.Leg.rear(), [0.42], [1.0, 8.0], np.linspace(-0.05, 0.05, 4)),
        # Format version 2: the joint rates per unit speed of the supply limit.
        "front_2x6_v2": sp.tabulate(
            sp.Leg.front(),
            [0.40, 0.45],
            [0.0, 15.0],
            np.linspace(-0.10, 0.10, 6),
            format_version=2,
        ),
        "front_3x5": sp.tabulate(
            sp.Leg.front(), [0.30, 0.45, 0.52], [0.5, 10.0], np.linspace(-0.40, 0.40, 5)
        ),
    }


def write(folder: str, name: str, data: bytes) -> None:
    """One seed file."""
    d = OUT / folder
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data)


def main() -> None:
    """Write every seed."""
    ts = tables()
    for name, t in ts.items():
        b = t.to_bytes()
        p = t.n_positions
        write("table", f"{name}.sptable", b)
        write("table", f"{name}_on_row.bin", b + demand(min(p, 4), p, 0.0, 0.5, stride(4, 120.0)))
        write("table", f"{name}_blend.bin", b + demand(3, p, 0.37, 0.9, stride(3, 250.0)))
        write("table", f"{name}_limits.bin", b + demand(2, p, 1.0, 0.1, stride(2, 80.0), True))

    # Force map: the reachable cells of front_3x5 at rest, its limits, a 31 x 31 grid.
    t = ts["front_3x5"]
    cells = t.coeffs[t.valid][:8]
    fm = bytes([len(cells), 30, 30])
    fm += raw(-300.0) + raw(20.0) + raw(-100.0) + raw(20.0)
    fm += raw(t.ts_max) + raw(t.tk_max) + raw(t.mu)
    for c in cells:
        fm += b"".join(raw(float(x)) for x in c[0:4])
    for c in cells:
        fm += raw(float(c[4])) + raw(float(c[5]))
    for c in cells:
        fm += raw(float(c[8])) + raw(float(c[9]))
    write("forcemap", "front_3x5_cells.bin", fm)

    # Thermal: HT05001 (thesis 4.1: C 170.7 J/K, H 4.802 W/K, R 0.791 ohm), 1 ms steps at 20 A,
    # a variable step, a reset and a rest.
    th = raw(170.7) + raw(4.802) + raw(0.791) + raw(25.0) + raw(1e-3)
    th += b"".join(b"\x00" + raw(20.0) for _ in range(8))
    th += b"\x01" + raw(35.0) + raw(0.5)
    th += b"\x02" + raw(80.0)
    th += b"\x00" + raw(0.0)
    write("thermal", "ht05001_steps.bin", th)


if __name__ == "__main__":
    main()
