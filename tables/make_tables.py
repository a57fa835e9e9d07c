"""Regenerate the shipped tables and tables/MANIFEST.json: ``python tables/make_tables.py``.

Each entry's ``args`` are the ``strideplan`` CLI arguments that produce it; the test
``tests/python/test_tables.py::test_shipped_tables_regenerate_to_the_same_bytes`` runs them again
and compares bytes with the shipped file.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import strideplan as sp
from strideplan.__main__ import main
from strideplan.outputs import atomic_write

HERE = Path(__file__).resolve().parent
HEIGHTS = "0.35,0.375,0.40,0.425,0.45,0.475,0.50"
TABLES = {
    "front_leg.sptable": [
        "tabulate",
        "--leg",
        "front",
        "--heights",
        HEIGHTS,
        "--velocities",
        "0,15",
        "--x=-0.30,0.30,50",
    ],
    "rear_leg.sptable": [
        "tabulate",
        "--leg",
        "rear",
        "--heights",
        HEIGHTS,
        "--velocities",
        "0,15",
        "--x=-0.25,0.25,50",
    ],
}


def build() -> dict[str, object]:
    """Write every table and return the manifest."""
    manifest: dict[str, object] = {"format_version": 1, "tables": {}}
    for name, args in TABLES.items():
        path = HERE / name
        if main([*args, "-o", str(path), "--force", "--no-progress"]) != 0:
            raise SystemExit(f"tabulating {name} failed")
        t = sp.load_table(path)
        manifest["tables"][name] = {  # type: ignore[index]
            "command": "strideplan " + " ".join(args) + f" -o tables/{name}",
            "args": args,
            "leg": t.leg.name,
            "leg_sha256": t.leg.sha256(),
            "heights": t.heights.tolist(),
            "x0": t.x0,
            "dx": t.dx,
            "n_positions": t.n_positions,
            "v_min": t.v_min,
            "v_max": t.v_max,
            "ts_max": t.ts_max,
            "tk_max": t.tk_max,
            "mu": t.mu,
            "valid_cells": int(t.valid.sum()),
            "bytes": path.stat().st_size,
            "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
        }
    text = (json.dumps(manifest, indent=2) + "\n").encode()
    atomic_write(HERE / "MANIFEST.json", lambda fh: fh.write(text))
    return manifest


if __name__ == "__main__":
    build()
