"""``strideplan export-c``: a table as a C++17 header for firmware (a const byte array).

Writes ``NAME.h`` holding the table file's bytes, unchanged, as an ``alignas(8)`` constant array
``NAME`` and its size ``NAME_size``, ready for ``strideplan::view_table`` (tables/README.md, "Tables
used in place"). CMake's ``strideplan_embed_table`` (cmake/StrideplanEmbed.cmake) writes the same
header, byte for byte, without Python.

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
from ..outputs import atomic_write
from .common import add_verb, exit_2_on, print_json

__all__ = ["C_KEYWORDS", "add_parser", "check_array_name", "comment_text", "header_text", "run"]

_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_BYTES_PER_LINE = 12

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


def header_text(data: bytes, name: str, source: str) -> str:
    """The header for the table bytes ``data``: array ``name``, from the file named ``source``.

    The text is the one cmake/StrideplanEmbed.cmake generates (same comment, layout and
    numbers), so the two can be compared byte for byte. ``name`` is checked
    (:func:`check_array_name`) and ``source`` escaped (:func:`comment_text`).
    """
    check_array_name(name)
    source = comment_text(source)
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
    p.add_argument(
        "--name",
        default=None,
        help="array name: a C identifier, not a C or C++ keyword, no leading or trailing _, "
        "no __ (default: NAME)",
    )
    p.add_argument(
        "--json", action="store_true", help="print the header's path, array name and size as JSON"
    )


@exit_2_on(StrideplanError, OSError, verb="export-c")
def run(args: argparse.Namespace) -> int:
    """Check the table as a file (every check of the format), then write the header atomically."""
    from ..tabulate import load_table

    name = check_array_name(args.name if args.name is not None else args.output.stem)
    load_table(args.table)  # raises a Table*Error for a bad or damaged file
    data = args.table.read_bytes()
    text = header_text(data, name, args.table.name)
    # Temp file beside the target, then rename: a reader never sees half a header.
    out = atomic_write(args.output, lambda fh: fh.write(text.encode("ascii")), (".h", ".hpp"))
    if args.json:
        print_json({"path": str(out), "name": name, "table": str(args.table), "bytes": len(data)})
    else:
        shown = str(out) if str(out).isprintable() else ascii(str(out))  # one line, encodable
        print(f"wrote {shown} ({name}, {len(data)} bytes)")
    return 0
