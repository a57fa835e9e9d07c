"""``strideplan export-c`` and CMake's ``strideplan_embed_table``: a table as a C++ header.

References: the table file itself (the header's array must hold its bytes, unchanged), the
header CMake generates (cmake/StrideplanEmbed.cmake, compared byte for byte when cmake is on
PATH), and the file checks of tables/README.md (bad input exits 2 with one line).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

import strideplan as sp
from strideplan import _core, errors
from strideplan.__main__ import main

ROOT = Path(__file__).resolve().parents[2]
TABLES = ROOT / "tables"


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


@pytest.mark.skipif(shutil.which("cmake") is None, reason="cmake not on PATH")
def test_cmake_embed_writes_the_same_header(tmp_path: Path) -> None:
    proj = tmp_path / "proj"
    proj.mkdir()
    (proj / "m.cpp").write_text("int main() { return 0; }\n")
    (proj / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.21)\n"
        "project(embed_check LANGUAGES CXX)\n"
        f'include("{(ROOT / "cmake" / "StrideplanEmbed.cmake").as_posix()}")\n'
        "add_executable(fw m.cpp)\n"
        f'strideplan_embed_table(fw "{(TABLES / "front_leg.sptable").as_posix()}")\n'
        f'strideplan_embed_table(fw "{(TABLES / "rear_leg.sptable").as_posix()}" rear_table)\n'
    )
    subprocess.run(
        ["cmake", "-S", str(proj), "-B", str(proj / "b")], check=True, capture_output=True
    )
    gen = proj / "b" / "strideplan_embed" / "fw"
    for leg, name in [("front", "front_leg"), ("rear", "rear_table")]:
        out = tmp_path / f"{name}.h"
        assert main(["export-c", str(TABLES / f"{leg}_leg.sptable"), "-o", str(out)]) == 0
        assert (gen / f"{name}.h").read_bytes() == out.read_bytes()
