"""``strideplan export-c`` and CMake's ``strideplan_embed_table``: a table as a C++ header.

References: the table file itself (the header's array must hold its bytes, unchanged), the
header CMake generates (cmake/StrideplanEmbed.cmake, compared byte for byte; the test extra's
cmake, PyPI's), and the file checks of tables/README.md (bad input exits 2 with one line).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

import strideplan as sp
from strideplan import _core, errors
from strideplan.__main__ import main
from strideplan.cli import export_c

ROOT = Path(__file__).resolve().parents[2]
TABLES = ROOT / "tables"


def _cmake() -> str:
    """The cmake executable: the test extra's (PyPI's ``cmake``), else the one on PATH; a missing
    cmake fails the test (it is a dependency of the suite, not an option)."""
    try:
        import cmake  # type: ignore[import-untyped]

        exe = Path(cmake.CMAKE_BIN_DIR) / "cmake"
        if exe.is_file():
            return str(exe)
    except ImportError:
        pass
    found = shutil.which("cmake")
    if found is None:
        pytest.fail("cmake is missing: pip install '.[test]' installs it")
    return found


def _configure(proj: Path, calls: str, *, check: bool = True) -> subprocess.CompletedProcess[str]:
    """Configure a one-target CMake project (``fw``, an empty main) that includes
    StrideplanEmbed.cmake and then makes ``calls``; its build folder is ``proj / "b"``."""
    proj.mkdir()
    (proj / "m.cpp").write_text("int main() { return 0; }\n")
    (proj / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.21)\n"
        "project(embed_check LANGUAGES CXX)\n"
        f'include("{(ROOT / "cmake" / "StrideplanEmbed.cmake").as_posix()}")\n'
        "add_executable(fw m.cpp)\n" + calls
    )
    return subprocess.run(
        [_cmake(), "-S", str(proj), "-B", str(proj / "b")],
        check=check,
        capture_output=True,
        text=True,
    )


def _array_bytes(text: str, name: str) -> bytes:
    m = re.search(
        rf"alignas\(8\) inline constexpr std::uint8_t {name}\[(\d+)\] = \{{(.*?)\}};",
        text,
        re.DOTALL,
    )
    assert m, "no aligned array in the header"
    data = bytes(int(v, 16) for v in re.findall(r"0x([0-9a-f]{2})", m.group(2)))
    assert len(data) == int(m.group(1))
    size = re.search(rf"inline constexpr std::size_t {name}_size = (\d+);", text)
    assert size
    assert int(size.group(1)) == len(data)
    return data


@pytest.mark.parametrize("leg", ["front", "rear"])
def test_header_holds_the_file_bytes(
    tmp_path: Path, leg: str, capsys: pytest.CaptureFixture[str]
) -> None:
    src = TABLES / f"{leg}_leg.sptable"
    out = tmp_path / f"{leg}_table.h"
    assert main(["export-c", str(src), "-o", str(out)]) == 0
    assert capsys.readouterr().out.startswith("wrote ")
    data = _array_bytes(out.read_text(), f"{leg}_table")
    assert data == src.read_bytes()
    # the embedded bytes load (and, in C++, view) as the file does
    st, t = _core.load_table_from_memory(data)
    assert st == _core.Status.Ok
    assert t.n_positions == sp.load_table(src).coeffs.shape[1]
    assert list(tmp_path.iterdir()) == [out]  # no temp file left behind


def test_name_option_and_identifier_check(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = TABLES / "front_leg.sptable"
    out = tmp_path / "front-leg.h"
    assert main(["export-c", str(src), "-o", str(out)]) == 2  # stem is not an identifier
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1
    assert "C identifier" in lines[0]
    assert not out.exists()
    assert main(["export-c", str(src), "-o", str(out), "--name", "kFrontLeg"]) == 0
    assert _array_bytes(out.read_text(), "kFrontLeg") == src.read_bytes()
    for bad in ["9lives", "a-b", "", "__x", "a b"]:
        assert main(["export-c", str(src), "-o", str(out), "--name", bad]) == 2
    capsys.readouterr()


def test_bad_tables_exit_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    good = (TABLES / "front_leg.sptable").read_bytes()
    cases = {
        "missing.sptable": None,
        "magic.sptable": b"NOTATABLE" + good[9:],
        "cut.sptable": good[:-16],
        "crc.sptable": good[:300] + bytes([good[300] ^ 1]) + good[301:],
        "trailing.sptable": good + b"\x00" * 8,
    }
    for fname, data in cases.items():
        src = tmp_path / fname
        if data is not None:
            src.write_bytes(data)
        out = tmp_path / "t.h"
        assert main(["export-c", str(src), "-o", str(out)]) == 2, fname
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1, fname
        assert lines[0].startswith("strideplan export-c: "), fname
        assert not out.exists()
    assert (
        main(["export-c", str(TABLES / "front_leg.sptable"), "-o", str(tmp_path / "no" / "t.h")])
        == 2
    )
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_trailing_bytes_in_a_file_are_rejected_by_both_readers(tmp_path: Path) -> None:
    good = (TABLES / "front_leg.sptable").read_bytes()
    path = tmp_path / "long.sptable"
    path.write_bytes(good + b"\x00")
    with pytest.raises(errors.TableShapeError, match="trailing bytes"):
        sp.load_table(path)
    st, _ = _core.load_table(str(path))
    assert st == _core.Status.ErrorTableShape
    # in memory, a table may sit in a larger region: both readers accept it
    sp.Table.from_bytes(good + b"\x00")
    assert _core.load_table_from_memory(good + b"\x00")[0] == _core.Status.Ok


def test_cmake_embed_writes_the_same_header(tmp_path: Path) -> None:
    proj = tmp_path / "proj"
    _configure(
        proj,
        f'strideplan_embed_table(fw "{(TABLES / "front_leg.sptable").as_posix()}")\n'
        f'strideplan_embed_table(fw "{(TABLES / "rear_leg.sptable").as_posix()}" rear_table)\n',
    )
    gen = proj / "b" / "strideplan_embed" / "fw"
    for leg, name in [("front", "front_leg"), ("rear", "rear_table")]:
        out = tmp_path / f"{name}.h"
        assert main(["export-c", str(TABLES / f"{leg}_leg.sptable"), "-o", str(out)]) == 0
        assert (gen / f"{name}.h").read_bytes() == out.read_bytes()


# File names that would end the header's // comment or splice it onto the next line (a backslash
# before a newline), the trigraph ??= (a #), carriage returns, "*", non-ASCII: none may change
# the code (tables/README.md, "Tables used in place").
EVIL_FILE_NAMES = [
    "a\n#error injected\n.sptable",
    "b **.sptable",
    "c\\\nint injected;\\\n.sptable",
    "d\n??=error injected\n.sptable",
    "e\r#error injected\r.sptable",
    "f\u00e9\u2028.sptable",
]


def _header_lines_are_the_layout(text: str, name: str, n: int) -> None:
    """Three one-line comments (no continuation), then the fixed declarations."""
    lines = text.split("\n")
    assert re.fullmatch(
        rf"// {name}: the strideplan table [ -~]+ \({n} bytes\) as a const byte array\.", lines[0]
    ), lines[0]
    assert not re.search(r"[*?]", lines[0])
    assert all(line.isascii() and "\r" not in line for line in lines)
    assert lines[1:8] == [
        "// Generated (strideplan export-c or strideplan_embed_table); do not edit. Use it in",
        f"// place: strideplan::view_table({name}, {name}_size, view) (8-byte aligned).",
        "#pragma once",
        "",
        "#include <cstddef>",
        "#include <cstdint>",
        "",
    ]
    assert lines[8] == f"alignas(8) inline constexpr std::uint8_t {name}[{n}] = {{"
    assert all(re.fullmatch(r"  (0x[0-9a-f]{2}, )*0x[0-9a-f]{2},", line) for line in lines[9:-3])
    assert lines[-3:] == ["};", f"inline constexpr std::size_t {name}_size = {n};", ""]


@pytest.mark.parametrize("fname", EVIL_FILE_NAMES, ids=range(len(EVIL_FILE_NAMES)))
def test_a_file_name_cannot_inject_code(tmp_path: Path, fname: str) -> None:
    good = (TABLES / "front_leg.sptable").read_bytes()
    src = tmp_path / fname
    src.write_bytes(good)
    out = tmp_path / "t.h"
    assert main(["export-c", str(src), "-o", str(out), "--name", "kTable"]) == 0
    text = out.read_text(encoding="ascii")
    _header_lines_are_the_layout(text, "kTable", len(good))
    assert _array_bytes(text, "kTable") == good
    # the escapes name the file's bytes: \xHH for each byte outside the kept printable set
    shown = re.match(r"// kTable: the strideplan table (.*) \(\d+ bytes\)", text)
    assert shown
    decoded = re.sub(rb"\\x([0-9a-f]{2})", lambda m: bytes([int(m[1], 16)]), shown[1].encode())
    assert decoded == os.fsencode(fname)


def test_undecodable_bytes_of_a_file_name_are_escaped_as_themselves() -> None:
    assert export_c.comment_text(os.fsdecode(b"g\xff\n*.sptable")) == r"g\xff\x0a\x2a.sptable"


def test_array_names_that_are_keywords_or_reserved_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = TABLES / "front_leg.sptable"
    out = tmp_path / "t.h"
    # C++ keywords, alternative tokens, C-only keywords, reserved names (C++ [lex.name])
    bad = ["int", "class", "new", "and", "xor_eq", "char8_t", "co_await", "restrict", "typeof"]
    bad += ["_Bool", "_table", "_", "a__b", "front_", "x\n", "x;int", "na\u00efve", "ｆｕｌｌ"]
    for name in bad:
        assert main(["export-c", str(src), "-o", str(out), "--name", name]) == 2, name
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1, name
        assert lines[0].startswith("strideplan export-c: error: array name "), name
        assert not out.exists()
    # the output's stem is the default name: the same checks
    assert main(["export-c", str(src), "-o", str(tmp_path / "int.h")]) == 2
    assert "keyword" in capsys.readouterr().err
    for name in ["a", "Int", "int8", "front_leg", "kFrontLeg", "x_y_z"]:
        assert main(["export-c", str(src), "-o", str(out), "--name", name]) == 0, name
    capsys.readouterr()


def _cmake_quoted(text: str) -> str:
    """``text`` as a CMake quoted argument."""
    for a, b in [("\\", "\\\\"), ('"', '\\"'), ("$", "\\$")]:
        text = text.replace(a, b)
    return f'"{text}"'


def test_cmake_embed_checks_names_as_export_c_does(tmp_path: Path) -> None:
    names = [*sorted(export_c.C_KEYWORDS), "_Bool", "_t", "a__b", "t_", "9a", "a-b", "ok", "kX"]
    script = tmp_path / "names.cmake"
    script.write_text(
        f'include("{(ROOT / "cmake" / "StrideplanEmbed.cmake").as_posix()}")\n'
        f"foreach(n {' '.join(names)})\n"
        '  _strideplan_embed_name_error("${n}" why)\n'
        '  message("${n}=${why}")\n'
        "endforeach()\n"
    )
    run = subprocess.run([_cmake(), "-P", str(script)], check=True, capture_output=True, text=True)
    verdicts = [line.split("=", 1) for line in run.stderr.splitlines() if "=" in line]
    refused = {n: why != "" for n, why in verdicts}
    assert set(refused) == set(names)
    for n in names:
        try:
            export_c.check_array_name(n)
            ours = False
        except errors.StrideplanError:
            ours = True
        assert refused[n] == ours, n


def test_cmake_embed_escapes_file_names_as_export_c_does(tmp_path: Path) -> None:
    good = (TABLES / "front_leg.sptable").read_bytes()
    proj = tmp_path / "proj"
    # CMake reads a backslash in a path as a separator (that table is "not found" there)
    fnames = [f for f in EVIL_FILE_NAMES if "\\" not in f]
    calls = []
    for k, fname in enumerate(fnames):
        (tmp_path / fname).write_bytes(good)
        calls.append(f"strideplan_embed_table(fw {_cmake_quoted(str(tmp_path / fname))} t{k})\n")
    _configure(proj, "".join(calls))
    gen = proj / "b" / "strideplan_embed" / "fw"
    for k, fname in enumerate(fnames):
        out = tmp_path / f"t{k}.h"
        assert main(["export-c", str(tmp_path / fname), "-o", str(out)]) == 0
        assert (gen / f"t{k}.h").read_bytes() == out.read_bytes(), fname


# The planner layout (export-c --layout, --layout-bytes; strideplan_embed_table LAYOUT): the
# bytes of the core's layout, checked against the table's coefficients by an independent
# computation (the layout's documented arrays, detail/table_layout.hpp), and the committed
# layout the firmware image embeds.
_LAYOUT_ARRAYS = {"T00": 0, "T01": 1, "T10": 2, "T11": 3, "C0": 4, "C1": 5, "C0xx": 6, "C1xx": 7}
_LAYOUT_ARRAYS |= {"Zx": 8, "Zy": 9, "Zxxx": 10, "Zyxx": 11, "Fax": 12, "Fay": 13}
_LAYOUT_ARRAYS |= {"Faxx": 14, "Fayxx": 15}
FIRMWARE_LAYOUT = ROOT / "cpp" / "examples" / "firmware" / "front_leg.splayout"


def _expected_layout(src: Path) -> bytes:
    """The planner layout of a version-1 table from its coefficients (numpy, one rounding per
    operation as the core's scalar code): per row 16 arrays of P entries, each padded with zeros
    to P rounded up to 4 plus 4; an unreachable cell all zeros but Zy = +inf."""
    import numpy as np

    t = sp.load_table(src)
    c = t.coeffs
    h, p = t.valid.shape
    assert c.shape[2] == 32
    stride = (p + 3) // 4 * 4 + 4
    out = np.zeros((h, 16, stride))
    a = _LAYOUT_ARRAYS
    tinv = {"T00": 0, "T01": 1, "T10": 2, "T11": 3}
    for k, i in tinv.items():
        out[:, a[k], :p] = c[:, :, i]
    out[:, a["C0"], :p] = -(c[:, :, 0] * c[:, :, 4] + c[:, :, 1] * c[:, :, 5])
    out[:, a["C1"], :p] = -(c[:, :, 2] * c[:, :, 4] + c[:, :, 3] * c[:, :, 5])
    out[:, a["C0xx"], :p] = -(c[:, :, 0] * c[:, :, 6] + c[:, :, 1] * c[:, :, 7])
    out[:, a["C1xx"], :p] = -(c[:, :, 2] * c[:, :, 6] + c[:, :, 3] * c[:, :, 7])
    for k, i in {"Zx": 8, "Zy": 9, "Zxxx": 10, "Zyxx": 11}.items():
        out[:, a[k], :p] = c[:, :, i]
    for k, i in {"Fax": 4, "Fay": 5, "Faxx": 6, "Fayxx": 7}.items():
        out[:, a[k], :p] = c[:, :, i]
    invalid = ~t.valid
    cells = out[:, :, :p]
    cells[np.broadcast_to(invalid[:, None, :], cells.shape)] = 0.0
    zy = out[:, a["Zy"], :p]
    zy[invalid] = np.inf
    return out.astype("<f8").tobytes()


@pytest.mark.parametrize("leg", ["front", "rear"])
def test_layout_option_embeds_the_cores_layout(tmp_path: Path, leg: str) -> None:
    src = TABLES / f"{leg}_leg.sptable"
    out = tmp_path / "t.h"
    blob = tmp_path / "t.splayout"
    assert (
        main(["export-c", str(src), "-o", str(out), "--layout", "--layout-bytes", str(blob)]) == 0
    )
    text = out.read_text(encoding="ascii")
    assert _array_bytes(text, "t") == src.read_bytes()
    layout = _array_bytes(text, "t_layout")
    st, core = _core.load_table(str(src))
    assert st == _core.Status.Ok
    assert layout == _core.planner_layout(core) == blob.read_bytes()
    assert layout == _expected_layout(src)
    assert _core.planner_layout(_core.EnvelopeTable()) == b""  # an empty table has none
    assert text.index("t_layout[") > text.index("t_size =")
    # without --layout, the header is the table's alone, byte for byte as before
    assert main(["export-c", str(src), "-o", str(out)]) == 0
    assert "_layout" not in out.read_text(encoding="ascii")


def test_the_firmware_layout_is_the_front_tables() -> None:
    # cpp/examples/firmware embeds it (strideplan_embed_table LAYOUT); the image refuses it at
    # init unless it is the table's. Regenerate with: strideplan export-c
    # tables/front_leg.sptable --layout-bytes cpp/examples/firmware/front_leg.splayout
    _, core = _core.load_table(str(TABLES / "front_leg.sptable"))
    assert FIRMWARE_LAYOUT.read_bytes() == _core.planner_layout(core)
    assert len(FIRMWARE_LAYOUT.read_bytes()) == 7 * 16 * 56 * 8  # H = 7, P = 50


def test_layout_options_refuse_bad_names_and_requests(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = TABLES / "front_leg.sptable"
    out = tmp_path / "t.h"
    blob = tmp_path / "t.splayout"
    cases = [
        ["-o", str(out), "--layout", "--name", "int"],
        ["-o", str(out), "--layout", "--name", "a__b"],
        ["-o", str(out), "--layout", "--layout-bytes", str(blob), "--name", "x_"],
        ["-o", str(tmp_path / "9x.h"), "--layout"],
        [],  # nothing to write
        ["--layout"],  # a layout array needs a header
        ["--layout-bytes", str(blob), "--name", "kT"],
        ["--layout-bytes", str(tmp_path / "t.bin")],  # not a .splayout
        ["--layout-bytes", str(tmp_path / "no" / "t.splayout")],
        ["-o", str(out), "--layout-bytes", str(tmp_path / "no" / "t.splayout")],
    ]
    for extra in cases:
        assert main(["export-c", str(src), *extra]) == 2, extra
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1, extra
        assert lines[0].startswith("strideplan export-c: error: "), extra
        assert list(tmp_path.iterdir()) == [], extra  # neither output written
    assert main(["export-c", str(src), "--layout-bytes", str(blob)]) == 0
    assert list(tmp_path.iterdir()) == [blob]
    capsys.readouterr()


def test_the_layout_of_a_bad_table_is_not_written(tmp_path: Path) -> None:
    bad = bytearray((TABLES / "front_leg.sptable").read_bytes())
    bad[300] ^= 1
    src = tmp_path / "bad.sptable"
    src.write_bytes(bytes(bad))
    blob = tmp_path / "t.splayout"
    assert main(["export-c", str(src), "--layout-bytes", str(blob)]) == 2
    assert not blob.exists()
    with pytest.raises(errors.StrideplanError, match="not a valid table"):
        export_c.planner_layout(bytes(bad))


def test_cmake_embed_layout_writes_the_same_header(tmp_path: Path) -> None:
    proj = tmp_path / "proj"
    blobs = {}
    for leg in ["front", "rear"]:
        blobs[leg] = tmp_path / f"{leg}.splayout"
        src = TABLES / f"{leg}_leg.sptable"
        assert main(["export-c", str(src), "--layout-bytes", str(blobs[leg])]) == 0
    _configure(
        proj,
        f'strideplan_embed_table(fw "{(TABLES / "front_leg.sptable").as_posix()}" '
        f'LAYOUT "{blobs["front"].as_posix()}")\n'
        f'strideplan_embed_table(fw "{(TABLES / "rear_leg.sptable").as_posix()}" rear_table '
        f'LAYOUT "{blobs["rear"].as_posix()}")\n',
    )
    gen = proj / "b" / "strideplan_embed" / "fw"
    for leg, name in [("front", "front_leg"), ("rear", "rear_table")]:
        out = tmp_path / f"{name}.h"
        src = TABLES / f"{leg}_leg.sptable"
        assert main(["export-c", str(src), "-o", str(out), "--layout"]) == 0
        assert (gen / f"{name}.h").read_bytes() == out.read_bytes()


def test_cmake_embed_refuses_a_layout_of_another_size(tmp_path: Path) -> None:
    # (a layout of the right size but another table's is refused by view_planner_layout at run
    # time: the rear table's has the front's size; tests/cpp/test_table_view.cpp)
    short = tmp_path / "short.splayout"
    short.write_bytes(FIRMWARE_LAYOUT.read_bytes()[:-8])
    front = TABLES / "front_leg.sptable"
    calls = {
        "a short file": f'LAYOUT "{short.as_posix()}"',
        "a missing file": f'LAYOUT "{(tmp_path / "none.splayout").as_posix()}"',
        "no file": "LAYOUT",
        "two names": f'kA kB LAYOUT "{short.as_posix()}"',
    }
    messages = {
        "a short file": "holds 50168 bytes, not the 50176",
        "a missing file": "not found",
        "no file": "LAYOUT needs the layout file",
        "two names": "too many arguments",
    }
    for case, args in calls.items():
        proj = tmp_path / case.replace(" ", "_").replace("'", "")
        run = _configure(
            proj, f'strideplan_embed_table(fw "{front.as_posix()}" {args})\n', check=False
        )
        assert run.returncode != 0, case
        assert messages[case] in " ".join(run.stderr.split()), (case, run.stderr)
