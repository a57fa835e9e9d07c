"""Faults while a table is written: no table is ever lost.

``strideplan tabulate -o existing.sptable --force`` is killed (SIGKILL) while it writes, and run
with a file-size limit smaller than the new table (``ulimit -f``: the write fails as on a full
disk). Afterwards the existing table must be intact (the same bytes) and loadable by both readers,
or, for a kill after the rename, the new table complete; the temporary file of a killed write goes
with the next write; the failed run must exit with status 2 and one line on stderr. Without
``--force`` an existing table is not replaced at all.
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import strideplan as sp
from strideplan import _core
from strideplan.cli import main

# A table of 1 x 600 cells (154 kB): larger than the file-size limits below, quick to make.
BIG = ["--heights", "0.45", "--x=-0.3,0.3,600", "--no-progress"]


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "strideplan", "tabulate", *args]


@pytest.fixture
def existing(tmp_path: Path) -> tuple[Path, bytes]:
    """A different, small table already at the output path."""
    table = sp.tabulate(
        sp.Leg.front(), heights=[0.45], velocities=[0.0, 5.0], x=np.linspace(-0.1, 0.1, 6)
    )
    path = table.save(tmp_path / "existing.sptable")
    return path, path.read_bytes()


def _intact_or_replaced(path: Path, old: bytes) -> str:
    """'old' if ``path`` holds the old table, 'new' if a complete new one; fails otherwise."""
    data = path.read_bytes()
    sp.load_table(path)  # raises on anything partial
    status, _table = _core.load_table(str(path))
    assert status == _core.Status.Ok
    return "old" if data == old else "new"


def test_an_existing_table_is_kept_without_force(existing, capsys):
    path, old = existing
    assert main(["tabulate", "-o", str(path), "--x=-0.3,0.3,20", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "exists" in err
    assert "--force" in err
    assert len(err.strip().splitlines()) == 1
    assert path.read_bytes() == old


def _temp_files(folder: Path) -> list[str]:
    return [p.name for p in folder.iterdir() if p.name.startswith(".existing.sptable.")]


def test_sigkill_mid_write_leaves_the_old_table(existing):
    """Kill the writer as soon as its own temporary file appears (it is being written; the file
    name holds the writer's process id), until two kills have landed mid-write: every time the
    table is whole, the old one when the kill came before the rename, else the complete new one
    (the rename is atomic: never a mixture). A killed writer's temporary file is left behind;
    the next write of the table removes it, so a last complete write leaves the table alone."""
    path, old = existing
    folder = path.parent
    reference = folder / "reference.sptable"  # the new table, written whole beforehand
    subprocess.run(_cli("-o", str(reference), *BIG), check=True, stdout=subprocess.DEVNULL)
    new = reference.read_bytes()
    reference.unlink()
    assert new != old
    killed_mid_write = 0
    for _attempt in range(8):
        proc = subprocess.Popen(_cli("-o", str(path), "--force", *BIG), stdout=subprocess.DEVNULL)
        own = f"-{proc.pid}-"  # in this writer's temporary file name, not an earlier one's
        deadline = time.monotonic() + 120  # a hang guard, not a measurement
        while proc.poll() is None and time.monotonic() < deadline:
            if any(own in name for name in _temp_files(folder)):
                proc.send_signal(signal.SIGKILL)
                break
        proc.wait()
        state = _intact_or_replaced(path, old)  # fails on a partial table
        if state == "new":
            assert path.read_bytes() == new
        if proc.returncode == -signal.SIGKILL:
            # The kill may land after the rename (the writer finished between the check of the
            # folder and the signal): then the new table is there, whole.
            if state == "old":
                killed_mid_write += 1
                assert any(own in name for name in _temp_files(folder))  # left behind
        else:  # finished before the kill: the new table, complete
            assert proc.returncode == 0
            assert state == "new"
        # earlier writers' temporary files went with this write (the killed one's stays)
        assert all(own in name for name in _temp_files(folder))
        if state == "new":
            path.write_bytes(old)
        if killed_mid_write >= 2:
            break
    assert killed_mid_write >= 2
    assert _temp_files(folder) != []
    subprocess.run(_cli("-o", str(path), "--force", *BIG), check=True, stdout=subprocess.DEVNULL)
    assert [p.name for p in folder.iterdir()] == [path.name]
    assert path.read_bytes() == new


def _limit_file_size(limit: int) -> None:
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))


def test_a_write_beyond_the_file_size_limit_keeps_the_old_table(existing):
    """``ulimit -f`` smaller than the new table: the write fails (EFBIG, as ENOSPC on a full
    disk); exit status 2, one line naming the file, the old table intact, no temporary file."""
    path, old = existing
    run = subprocess.run(
        _cli("-o", str(path), "--force", *BIG),
        check=False,
        capture_output=True,
        text=True,
        preexec_fn=lambda: _limit_file_size(64 * 1024),
    )
    assert run.returncode == 2, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1
    assert "cannot write" in lines[0]
    assert "Traceback" not in run.stderr
    assert _intact_or_replaced(path, old) == "old"
    assert [p.name for p in path.parent.iterdir()] == [path.name]


def test_table_save_beyond_the_file_size_limit_keeps_the_old_table(existing):
    """The same fault under ``Table.save`` in a process of its own: OutputPathError."""
    path, old = existing
    code = (
        "import numpy as np, strideplan as sp\n"
        "from strideplan.errors import OutputPathError\n"
        "t = sp.tabulate(sp.Leg.front(), [0.45], [0, 5], np.linspace(-0.3, 0.3, 600))\n"
        "try:\n"
        f"    t.save({str(path)!r})\n"
        "except OutputPathError as e:\n"
        "    print('refused:', e)\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", code],
        check=False,
        capture_output=True,
        text=True,
        env={**os.environ},
        preexec_fn=lambda: _limit_file_size(64 * 1024),
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("refused: cannot write")
    assert _intact_or_replaced(path, old) == "old"
    assert [p.name for p in path.parent.iterdir()] == [path.name]
