"""``strideplan export-c``: a table as a C++17 header for firmware (a const byte array).

Writes ``NAME.h`` holding the table file's bytes, unchanged, as an ``alignas(8)`` constant array
``NAME`` and its size ``NAME_size``, ready for ``strideplan::view_table`` (tables/README.md, "Tables
used in place"). CMake's ``strideplan_embed_table`` (cmake/StrideplanEmbed.cmake) writes the same
header, byte for byte, without Python.

With ``--layout`` the header also holds the table's planner layout (the per-row arrays a Planner
reads each call) as a second array ``NAME_layout`` / ``NAME_layout_size``, for
``strideplan::view_planner_layout``: the layout then lies in flash beside the table instead of
being built into RAM at start (docs/embedded.md). Its bytes are the C++ core's own
(:func:`strideplan._core.planner_layout`), and the core accepts them only if they are, bit for
bit, what it builds for that table. ``--layout-bytes FILE`` writes the same bytes to a file, which
``strideplan_embed_table(... LAYOUT FILE)`` embeds in a build without Python (a cross build
cannot run a host tool it builds).

Nothing from outside reaches the generated code unchecked: the array name must be a C identifier
that is neither a C or C++ keyword nor reserved at global scope (:func:`check_array_name`), and the
table's file name, the only other text in the header, is written into its comment with every byte
that could end or splice the comment escaped (:func:`comment_text`).
"""

from __future__ import annotations

import argparse
import os
import re
from pathlib import Path

from ..errors import StrideplanError
from ..outputs import atomic_write, check_output
from .common import add_verb, exit_2_on, print_json

__all__ = [
    "C_KEYWORDS",
    "add_parser",
    "check_array_name",
    "comment_text",
    "header_text",
    "planner_layout",
    "run",
]

_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_BYTES_PER_LINE = 12
_HEADER_SUFFIXES = (".h", ".hpp")
#: The suffix of a file of planner layout bytes (``--layout-bytes``).
_LAYOUT_SUFFIXES = (".splayout",)

#: The keywords of C23 and C++23, and C++'s alternative tokens (``and``, ``not``, ...): none
#: can name the array. The underscore-capital keywords of C (``_Bool``) are reserved names
#: anyway. cmake/StrideplanEmbed.cmake holds the same list.
C_KEYWORDS = frozenset(
    """
    alignas alignof and and_eq asm auto bitand bitor bool break case catch char char8_t char16_t
    char32_t class co_await co_return co_yield compl concept const const_cast consteval constexpr
    constinit continue decltype default delete do double dynamic_cast else enum explicit export
    extern false float for friend goto if inline int long mutable namespace new noexcept not
    not_eq nullptr operator or or_eq private protected public register reinterpret_cast requires
    restrict return short signed sizeof static static_assert static_cast struct switch template
    this thread_local throw true try typedef typeid typename typeof typeof_unqual union unsigned
    using virtual void volatile wchar_t while xor xor_eq
    """.split()  # noqa: SIM905  # the same layout as the CMake list
)

# Bytes of a file name kept as they are in the header's // comment: printable ASCII but the
# backslash (a line splice at the end of a line), "?" (the trigraph ??/ is one in C) and "*"
# (no /* or */ for a tool that reads the comment); every other byte, the newline first, is
# written \xHH, so the name can neither end the comment nor continue it onto the next line.
_COMMENT_SAFE = frozenset(range(0x20, 0x7F)) - {ord("\\"), ord("?"), ord("*")}


def check_array_name(name: str) -> str:
    """``name`` if it can name the header's array at global scope (and ``name + "_size"`` its
    size), else :class:`StrideplanError` saying why: it must be a C identifier (ASCII letters,
    digits and ``_``, not starting with a digit), not a C or C++ keyword (:data:`C_KEYWORDS`),
    and not reserved (C++ [lex.name]: no leading ``_``, no ``__``, and no trailing ``_``, which
    would put ``__`` in ``NAME__size``)."""
    if not _IDENTIFIER.fullmatch(name):
        raise StrideplanError(
            f"array name {name!r} is not a C identifier: pass --name (ASCII letters, digits and "
            "_, not starting with a digit)"
        )
    if name in C_KEYWORDS:
        raise StrideplanError(f"array name {name!r} is a C or C++ keyword: pass --name")
    if name.startswith("_") or name.endswith("_") or "__" in name:
        raise StrideplanError(
            f"array name {name!r} is reserved in C and C++ (a leading _, __, or a trailing _ "
            f"that puts __ in {name}_size): pass --name"
        )
    return name


def comment_text(name: str) -> str:
    """A file name as the header's comment shows it: printable ASCII kept, every other byte
    (and ``\\``, ``?``, ``*``) as ``\\xHH`` (undecodable bytes of the name are its own bytes,
    :func:`os.fsencode`)."""
    return "".join(chr(b) if b in _COMMENT_SAFE else f"\\x{b:02x}" for b in os.fsencode(name))


def _array_text(data: bytes, name: str) -> str:
    """``data`` as ``alignas(8) inline constexpr std::uint8_t name[n]`` and ``name_size``."""
    lines = [
        "  " + ", ".join(f"0x{b:02x}" for b in data[k : k + _BYTES_PER_LINE]) + ","
        for k in range(0, len(data), _BYTES_PER_LINE)
    ]
    n = len(data)
    return (
        f"alignas(8) inline constexpr std::uint8_t {name}[{n}] = {{\n" + "\n".join(lines) + "\n};\n"
        f"inline constexpr std::size_t {name}_size = {n};\n"
    )


def header_text(data: bytes, name: str, source: str, layout: bytes | None = None) -> str:
    """The header for the table bytes ``data``: array ``name``, from the file named ``source``;
    with ``layout`` (the table's planner layout, :func:`planner_layout`) also the array
    ``name_layout``.

    The text is the one cmake/StrideplanEmbed.cmake generates (same comment, layout and
    numbers), so the two can be compared byte for byte. ``name`` is checked
    (:func:`check_array_name`) and ``source`` escaped (:func:`comment_text`).
    """
    check_array_name(name)
    source = comment_text(source)
    text = (
        f"// {name}: the strideplan table {source} ({len(data)} bytes) as a const byte array.\n"
        "// Generated (strideplan export-c or strideplan_embed_table); do not edit. Use it in\n"
        f"// place: strideplan::view_table({name}, {name}_size, view) (8-byte aligned).\n"
        "#pragma once\n"
        "\n"
        "#include <cstddef>\n"
        "#include <cstdint>\n"
        "\n" + _array_text(data, name)
    )
    if layout is not None:
        text += (
            "\n"
            f"// {name}_layout: the table's planner layout ({len(layout)} bytes), read in place\n"
            f"// after view_table: strideplan::view_planner_layout(view, {name}_layout,\n"
            f"// {name}_layout_size) (8-byte aligned; refused unless it is this table's).\n"
            + _array_text(layout, f"{name}_layout")
        )
    return text


def planner_layout(data: bytes) -> bytes:
    """The planner layout of the table bytes ``data``, as the C++ core builds it
    (``attach_planner_layout``; :func:`strideplan._core.planner_layout`): what
    ``view_planner_layout`` accepts for that table. ``data`` must be a valid table."""
    from .. import _core

    status, table = _core.load_table_from_memory(data)
    if status != _core.Status.Ok:
        raise StrideplanError(f"not a valid table ({_core.to_string(status)}): check it first")
    return _core.planner_layout(table)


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
    p.add_argument(
        "-o", "--output", type=Path, default=None, help="output header NAME.h (or --layout-bytes)"
    )
    p.add_argument(
        "--name",
        default=None,
        help="array name: a C identifier, not a C or C++ keyword, no leading or trailing _, "
        "no __ (default: NAME)",
    )
    p.add_argument(
        "--layout",
        action="store_true",
        help="also embed the table's planner layout as NAME_layout (for "
        "strideplan::view_planner_layout: the layout in flash, no RAM)",
    )
    p.add_argument(
        "--layout-bytes",
        type=Path,
        default=None,
        metavar="FILE",
        help="write the planner layout's bytes to FILE (.splayout), for "
        "strideplan_embed_table(... LAYOUT FILE)",
    )
    p.add_argument(
        "--json", action="store_true", help="print the outputs, array name and sizes as JSON"
    )


@exit_2_on(StrideplanError, OSError, verb="export-c")
def run(args: argparse.Namespace) -> int:
    """Check the names, the output paths and the table (every check of the format), then write
    the header and the layout's bytes, each atomically."""
    from ..tabulate import load_table

    header: Path | None = args.output
    blob_path: Path | None = args.layout_bytes
    if header is None:
        if blob_path is None:
            raise StrideplanError("nothing to write: pass -o NAME.h, --layout-bytes FILE or both")
        if args.name is not None or args.layout:
            raise StrideplanError("--name and --layout are about the header: pass -o NAME.h too")
    name = check_array_name(args.name if args.name is not None else header.stem) if header else ""
    if header is not None:
        check_output(header, _HEADER_SUFFIXES)
    if blob_path is not None:
        check_output(blob_path, _LAYOUT_SUFFIXES)
    load_table(args.table)  # raises a Table*Error for a bad or damaged file
    data = args.table.read_bytes()
    layout = planner_layout(data) if args.layout or blob_path is not None else b""
    report: dict[str, object] = {"table": str(args.table), "bytes": len(data)}
    wrote = []
    if header is not None:
        text = header_text(data, name, args.table.name, layout if args.layout else None)
        # Temp file beside the target, then rename: a reader never sees half a header.
        out = atomic_write(header, lambda fh: fh.write(text.encode("ascii")), _HEADER_SUFFIXES)
        report.update(path=str(out), name=name)
        arrays = f"{name}, {len(data)} bytes"
        if args.layout:
            arrays += f"; {name}_layout, {len(layout)} bytes"
        wrote.append(f"{_printable(out)} ({arrays})")
    if blob_path is not None:
        out = atomic_write(blob_path, lambda fh: fh.write(layout), _LAYOUT_SUFFIXES)
        report["layout_path"] = str(out)
        wrote.append(f"{_printable(out)} (planner layout, {len(layout)} bytes)")
    if layout:
        report["layout_bytes"] = len(layout)
    if args.json:
        print_json(report)
    else:
        print("wrote " + " and ".join(wrote))
    return 0


def _printable(path: Path) -> str:
    """``path`` as one encodable line."""
    return str(path) if str(path).isprintable() else ascii(str(path))
