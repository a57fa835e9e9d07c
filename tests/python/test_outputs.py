"""Output files (strideplan.outputs): what an atomic write leaves, keeps and refuses.

References: the module's contract (python/strideplan/outputs.py): the old file or the whole new
one, never a part; a killed writer's temporary file removed by the next write of the same path,
and nothing else; a replaced file's permission bits kept; only regular files, links to them and
new names written. The temporary names are read from a real write, not restated here.
"""

from __future__ import annotations

import os
import re
import signal
import socket
import stat
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import pytest

from strideplan.cli import main
from strideplan.errors import OutputPathError
from strideplan.outputs import STALE_TEMP_AGE, atomic_write, check_output

ROOT = Path(__file__).resolve().parents[2]
TABLE = ROOT / "tables" / "front_leg.sptable"


def _own_temp_name(path: Path) -> str:
    """The name of the temporary file a write of ``path`` uses (seen during the write)."""
    seen: list[str] = []

    def write(fh: object) -> None:
        seen.extend(p.name for p in path.parent.iterdir() if p.name.startswith("."))

    atomic_write(path, write)  # type: ignore[arg-type]
    (name,) = [n for n in seen if n.startswith(f".{path.name}.")]
    return name


def _dead_pid() -> int:
    """The id of a process that has exited (and been reaped)."""
    proc = subprocess.Popen([sys.executable, "-c", ""])
    proc.wait()
    return proc.pid


def _kill_mid_write(path: Path) -> None:
    """A process that starts writing ``path`` and is killed (SIGKILL) before the rename."""
    code = (
        "import os, signal, sys\n"
        "from strideplan.outputs import atomic_write\n"
        "def write(fh):\n"
        "    fh.write(b'partial' * 1000)\n"
        "    fh.flush()\n"
        "    os.kill(os.getpid(), signal.SIGKILL)\n"
        "atomic_write(sys.argv[1], write)\n"
    )
    run = subprocess.run([sys.executable, "-c", code, str(path)], check=False)
    assert run.returncode == -signal.SIGKILL


def test_a_killed_writers_temporary_file_goes_with_the_next_write(tmp_path: Path) -> None:
    path = tmp_path / "t.sptable"
    path.write_bytes(b"old")
    _kill_mid_write(path)
    (first,) = (p.name for p in tmp_path.iterdir() if p != path)  # abandoned, 7 kB
    _kill_mid_write(path)  # the second writer removes the first's file, then leaves its own
    (second,) = (p.name for p in tmp_path.iterdir() if p != path)
    assert second != first
    assert path.read_bytes() == b"old"
    atomic_write(path, lambda fh: fh.write(b"new"))
    assert [p.name for p in tmp_path.iterdir()] == ["t.sptable"]
    assert path.read_bytes() == b"new"


def test_only_abandoned_temporary_files_of_the_same_target_are_removed(tmp_path: Path) -> None:
    path = tmp_path / "t.sptable"
    own = _own_temp_name(path)
    m = re.fullmatch(rf"\.t\.sptable\.([a-z]+)-([0-9a-f]+)-{os.getpid()}-[a-z0-9_]+\.tmp", own)
    assert m, own  # tag, host, this process's id, random part
    tag, host = m.group(1), m.group(2)
    dead, old = _dead_pid(), time.time() - STALE_TEMP_AGE - 60

    def temp(name: str = "t.sptable", h: str = host, pid: int = dead, rnd: str = "abc_1234") -> str:
        return f".{name}.{tag}-{h}-{pid}-{rnd}.tmp"

    other_host = "0" * 8 if host != "0" * 8 else "1" * 8
    removed = {
        temp(): None,  # its writer is gone
        temp(pid=os.getpid(), rnd="oldoldol"): old,  # too old, whatever the process id
        temp(h=other_host, rnd="oldother"): old,  # too old, another host
    }
    kept = {
        temp(pid=os.getpid()): None,  # a write of this process (another thread) may be running
        temp(pid=1): None,  # a running process
        temp(h=other_host): None,  # another host's process: its id says nothing here
        temp(name="u.sptable"): None,  # another target
        temp(name="t.sptabl"): None,
        ".t.sptable.abcdefgh.tmp": old,  # not this naming pattern
        temp()[:-4] + ".tmpx": old,
        "t.sptable.bak": old,
    }
    for name, mtime in {**removed, **kept}.items():
        p = tmp_path / name
        p.write_bytes(b"partial")
        if mtime is not None:
            os.utime(p, (mtime, mtime))
    # a folder and a link of the pattern are not temporary files of ours; nor one in a subfolder
    (tmp_path / temp(rnd="folder00")).mkdir()
    outside = tmp_path / "outside.txt"
    outside.write_bytes(b"keep")
    (tmp_path / temp(rnd="link0000")).symlink_to(outside)
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / temp()).write_bytes(b"partial")
    before = {p.name for p in tmp_path.iterdir()}

    atomic_write(path, lambda fh: fh.write(b"new"))
    after = {p.name for p in tmp_path.iterdir()}
    assert after == before - set(removed)
    assert outside.read_bytes() == b"keep"
    assert (tmp_path / "sub" / temp()).is_file()


def test_a_replaced_file_keeps_its_permissions(tmp_path: Path) -> None:
    path = tmp_path / "t.csv"
    for mode in (0o640, 0o600, 0o444, 0o755):
        path.write_bytes(b"old")
        path.chmod(mode)
        atomic_write(path, lambda fh: fh.write(b"new"))
        assert stat.S_IMODE(path.stat().st_mode) == mode, oct(mode)
        assert path.read_bytes() == b"new"
        path.chmod(0o644)
    # a new file gets the umask's mode
    mask = os.umask(0o022)
    os.umask(mask)
    fresh = tmp_path / "fresh.csv"
    atomic_write(fresh, lambda fh: fh.write(b"x"))
    assert stat.S_IMODE(fresh.stat().st_mode) == 0o666 & ~mask


def test_a_link_to_a_file_is_written_through(tmp_path: Path) -> None:
    real = tmp_path / "real" / "v3.sptable"
    real.parent.mkdir()
    real.write_bytes(b"old")
    real.chmod(0o640)
    link = tmp_path / "current.sptable"
    link.symlink_to(os.path.relpath(real, tmp_path))
    assert atomic_write(link, lambda fh: fh.write(b"new")) == link
    assert link.is_symlink()
    assert real.read_bytes() == b"new"
    assert stat.S_IMODE(real.stat().st_mode) == 0o640
    assert sorted(p.name for p in real.parent.iterdir()) == ["v3.sptable"]


def _refused_outputs(tmp_path: Path) -> dict[str, Path]:
    """Outputs that are not regular files, named as headers (export-c takes .h)."""
    folder = tmp_path / "folder.h"
    folder.mkdir()
    fifo = tmp_path / "fifo.h"
    os.mkfifo(fifo)
    sock = tmp_path / "s.h"
    with socket.socket(socket.AF_UNIX) as s:
        s.bind(str(sock))
    links = {
        "link to a folder": ("to_folder.h", folder),
        "link to a FIFO": ("to_fifo.h", fifo),
        "link to a device": ("to_dev_null.h", Path(os.devnull)),  # as -o /dev/stdout is
        "dangling link": ("dangling.h", tmp_path / "nothing.h"),
        "loop of links": ("loop_a.h", tmp_path / "loop_b.h"),
    }
    (tmp_path / "loop_b.h").symlink_to(tmp_path / "loop_a.h")
    cases = {"folder": folder, "FIFO": fifo, "socket": sock}
    for what, (name, target) in links.items():
        (tmp_path / name).symlink_to(target)
        cases[what] = tmp_path / name
    return cases


def test_outputs_that_are_not_regular_files_are_refused(tmp_path: Path) -> None:
    cases = _refused_outputs(tmp_path)
    before = {p.name: os.lstat(p) for p in tmp_path.iterdir()}
    for what, path in cases.items():
        with pytest.raises(OutputPathError, match="cannot write"):
            check_output(path)
        with pytest.raises(OutputPathError, match="cannot write"):
            atomic_write(path, lambda fh: fh.write(b"x"))
        assert {p.name: os.lstat(p) for p in tmp_path.iterdir()} == before, what
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)


@pytest.mark.skipif(not Path("/proc/self/fd").is_dir(), reason="no /proc/self/fd (Linux only)")
def test_a_link_to_a_deleted_file_is_refused(tmp_path: Path) -> None:
    """/dev/stdout (/proc/self/fd/1) redirected to a file deleted meanwhile: nothing to replace
    (the link's target, "NAME (deleted)", would be a new file)."""
    with (
        tempfile.TemporaryFile(dir=tmp_path) as fh,
        pytest.raises(OutputPathError, match="without a name"),
    ):
        check_output(f"/proc/self/fd/{fh.fileno()}")
    assert list(tmp_path.iterdir()) == []


def test_the_cli_refuses_them_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for what, path in _refused_outputs(tmp_path).items():
        assert main(["export-c", str(TABLE), "-o", str(path), "--name", "t"]) == 2, what
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1, what
        assert lines[0].startswith("strideplan export-c: "), what
        assert "cannot write" in lines[0], what
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)


def test_a_long_file_name_is_written(tmp_path: Path) -> None:
    path = tmp_path / ("x" * 240 + ".csv")  # 244 bytes: the temporary name must stay in 255
    _kill_mid_write(path)
    assert len(list(tmp_path.iterdir())) == 1
    atomic_write(path, lambda fh: fh.write(b"new"))
    assert [p.name for p in tmp_path.iterdir()] == [path.name]
    assert path.read_bytes() == b"new"


def test_concurrent_writers_of_one_path_keep_each_others_files(tmp_path: Path) -> None:
    """Threads of one process and another process write the same path at once: no writer removes
    a live writer's temporary file (every write succeeds), the path holds one whole write, and
    nothing else is left."""
    path = tmp_path / "t.csv"
    code = (
        "import sys\n"
        "from strideplan.outputs import atomic_write\n"
        "for k in range(100):\n"
        "    atomic_write(sys.argv[1], lambda fh: fh.write(b'p' * 100_000))\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", code, str(path)])
    failures: list[BaseException] = []

    def writer(mark: bytes) -> None:
        try:
            for _ in range(100):
                atomic_write(path, lambda fh: fh.write(mark * 100_000))
        except BaseException as exc:  # noqa: BLE001  # reported below, not lost in the thread
            failures.append(exc)

    threads = [threading.Thread(target=writer, args=(m,)) for m in (b"a", b"b", b"c")]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert proc.wait() == 0
    assert failures == []
    data = path.read_bytes()
    assert len(data) == 100_000
    assert len(set(data)) == 1
    assert [p.name for p in tmp_path.iterdir()] == [path.name]
