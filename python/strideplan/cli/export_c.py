"""``strideplan export-c``: a table as a C++17 header for firmware (a const byte array).

Writes ``NAME.h`` holding the table file's bytes, unchanged, as an ``alignas(8)`` constant array
``NAME`` and its size ``NAME_size``, ready for ``strideplan::view_table`` (tables/README.md, "Tables
used in place"). CMake's ``strideplan_embed_table`` (cmake/StrideplanEmbed.cmake) writes the same
header, byte for byte, without Python.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from ..errors import StrideplanError
from ..outputs import atomic_write
from .common import add_verb, exit_2_on, print_json

__all__ = ["add_parser", "header_text", "run"]

_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_BYTES_PER_LINE = 12


def header_text(data: bytes, name: str, source: str) -> str:
    """The header for the table bytes ``data``: array ``name``, from the file named ``source``.

    The text is the one cmake/StrideplanEmbed.cmake generates (same comment, layout and
    numbers), so the two can be compared byte for byte.
    """
    lines = [
        "  " + ", ".join(f"0x{b:02x}" for b in data[k : k + _BYTES_PER_LINE]) + ","
        for k in range(0, len(data), _BYTES_PER_LINE)
    ]
    n = len(data)
    return (
        f"// {name}: the strideplan table {source} ({n} bytes) as a const byte array.\n"
        "// Generated (strideplan export-c or strideplan_embed_table); do not edit. Use it in\n"
        f"// place: strideplan::view_table({name}, {name}_size, view) (8-byte aligned).\n"
        "#pragma once\n"
        "\n"
        "#include <cstddef>\n"
        "#include <cstdint>\n"
        "\n"
        f"alignas(8) inline constexpr std::uint8_t {name}[{n}] = {{\n" + "\n".join(lines) + "\n};\n"
        f"inline constexpr std::size_t {name}_size = {n};\n"
    )


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``export-c`` verb."""
    p = add_verb(
        subparsers,
        "export-c",
        run,
        help="write a table as a C++ header (aligned const byte array) for firmware",
        description="Write TABLE as a C++17 header for firmware: an 8-byte aligned constant byte "
        "array NAME holding the file's bytes and its size NAME_size, to read in place with "
        "strideplan::view_table (no copy). NAME is --name, else the output file's stem. The "
        "table is checked first (every check of the format); an existing header is replaced.",
    )
    p.add_argument("table", type=Path, help="the .sptable to embed")
    p.add_argument("-o", "--output", type=Path, required=True, help="output header NAME.h")
    p.add_argument("--name", default=None, help="array name, a C identifier (default: NAME)")
    p.add_argument(
        "--json", action="store_true", help="print the header's path, array name and size as JSON"
    )


@exit_2_on(StrideplanError, OSError, verb="export-c")
def run(args: argparse.Namespace) -> int:
    """Check the table as a file (every check of the format), then write the header atomically."""
    from ..tabulate import load_table

    name = args.name if args.name is not None else args.output.stem
    if not _IDENTIFIER.fullmatch(name) or name.startswith("__"):
        raise StrideplanError(
            f"array name {name!r} is not a C identifier: pass --name (letters, digits, _)"
        )
    load_table(args.table)  # raises a Table*Error for a bad or damaged file
    data = args.table.read_bytes()
    text = header_text(data, name, args.table.name)
    # Temp file beside the target, then rename: a reader never sees half a header.
    out = atomic_write(args.output, lambda fh: fh.write(text.encode("ascii")), (".h", ".hpp"))
    if args.json:
        print_json({"path": str(out), "name": name, "table": str(args.table), "bytes": len(data)})
    else:
        print(f"wrote {out} ({name}, {len(data)} bytes)")
    return 0
