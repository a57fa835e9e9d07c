"""Output files: checked before the work starts, written atomically.

Every file strideplan writes (tables, figures, CSV, headers, sweep chunks) goes through
:func:`atomic_write`: the bytes go to a temporary file in the destination's folder, which then
replaces the destination in one step (``os.replace``), so a reader never sees a half-written file
and a failed write leaves an existing file as it was. Folders are never created: a missing folder
is an error that names it.

An output is a regular file, a link to one (the file it points to is replaced and the link kept)
or a new name; a folder, device (``/dev/stdout``), FIFO, socket, dangling link or loop of links
is refused (:class:`OutputPathError`). A replaced file keeps its permission bits; a new one gets
the umask's. The temporary file is named ``.NAME.strideplan-HOST-PID-XXXXXXXX.tmp`` (HOST a hash of
the host name, PID the writer's process id; a hash of NAME for a name over 200 bytes): a writer
killed mid-write leaves it behind, and the next write to NAME removes those of its own name whose
writer is gone (same host, no such process) or that are older than :data:`STALE_TEMP_AGE` (any
host); no other file is touched.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import os
import re
import socket
import stat
import tempfile
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import IO, Any

from .errors import OutputPathError

__all__ = [
    "FIGURE_SUFFIXES",
    "STALE_TEMP_AGE",
    "atomic_write",
    "check_output",
    "check_output_dir",
    "write_csv",
]

#: File types of figures, chosen by the path's suffix.
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")

#: Age (s) past which another writer's temporary file of the same target counts as abandoned
#: whatever its process id says (a writer on another host, or a reused process id). A live writer
#: touches its file as it writes; none takes an hour over one file.
STALE_TEMP_AGE = 3600.0

_TEMP_TAG = "strideplan"
# This host in temporary file names: a process id is only checked on the host that wrote it.
_HOST = hashlib.sha256(socket.gethostname().encode()).hexdigest()[:8]


def _kind(mode: int) -> str:
    """What a non-regular file is, for an error message."""
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "a special file"


def _target(p: Path) -> tuple[Path, os.stat_result | None]:
    """The file an output path writes (a link's target) and its status (None: a new file);
    :class:`OutputPathError` for anything but a regular file, a link to one or a new name."""
    try:
        st = os.stat(p)
    except FileNotFoundError:
        if p.is_symlink():
            raise OutputPathError(
                f"cannot write {str(p)!r}: it is a link to {os.readlink(p)!r}, which does not "
                "exist; give a file name"
            ) from None
        return p, None
    except OSError as exc:  # a loop of links, a file where a folder should be
        raise OutputPathError(f"cannot write {str(p)!r}: {exc.strerror or exc}") from exc
    if stat.S_ISDIR(st.st_mode):
        raise OutputPathError(f"cannot write {str(p)!r}: it is a folder; give a file name")
    if not stat.S_ISREG(st.st_mode):
        raise OutputPathError(
            f"cannot write {str(p)!r}: it is {_kind(st.st_mode)}, not a regular file; give a "
            "file name"
        )
    if not p.is_symlink():
        return p, st
    real = Path(os.path.realpath(p))
    try:
        same = os.path.samestat(os.stat(real), st)
    except OSError:
        same = False
    if not same:  # a /proc/self/fd link to a deleted file: no name to replace
        raise OutputPathError(f"cannot write {str(p)!r}: it links to a file without a name")
    return real, st


def check_output(path: str | os.PathLike[str], suffixes: Sequence[str] | None = None) -> Path:
    """``path`` as a Path, checked to be writable as a file before any work is done.

    Raises :class:`OutputPathError` when its folder does not exist or is not writable, when the
    path exists and is neither a regular file nor a link to one (a folder, a device such as
    ``/dev/stdout``, a FIFO, a socket, a dangling link), or when ``suffixes`` is given and the
    suffix is not one of them. For a link, the folder checked is its target's.
    """
    p = Path(path)
    if suffixes is not None and p.suffix.lower() not in suffixes:
        kinds = ", ".join(suffixes)
        raise OutputPathError(f"cannot write {str(p)!r}: the file name must end in {kinds}")
    target, _st = _target(p)
    parent = target.parent if str(target.parent) else Path()
    if not parent.is_dir():
        raise OutputPathError(
            f"cannot write {str(p)!r}: the folder {str(parent)!r} does not exist; create it first"
        )
    if not os.access(parent, os.W_OK):
        raise OutputPathError(f"cannot write {str(p)!r}: the folder {str(parent)!r} is read-only")
    return p


def check_output_dir(path: str | os.PathLike[str]) -> Path:
    """``path`` as a Path, checked to be an existing, writable folder (:class:`OutputPathError`)."""
    p = Path(path)
    if not p.is_dir():
        what = "is a file" if p.exists() else "does not exist"
        raise OutputPathError(f"output folder {str(p)!r} {what}; give an existing folder")
    if not os.access(p, os.W_OK):
        raise OutputPathError(f"output folder {str(p)!r} is read-only")
    return p


def _temp_prefix(path: Path) -> str:
    """The start of ``path``'s temporary file names: ``.NAME.strideplan-``, a hash of NAME in
    place of a name too long to take the rest within a file name's 255 bytes."""
    name = path.name
    if len(os.fsencode(name)) > 200:
        name = "long-" + hashlib.sha256(os.fsencode(name)).hexdigest()[:16]
    return f".{name}.{_TEMP_TAG}-"


def _pid_gone(pid: int) -> bool:
    """Whether no process ``pid`` runs on this host (False when it cannot be told)."""
    if os.name != "posix" or pid == os.getpid() or pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except OSError:  # it exists (another user's) or cannot be asked
        return False
    return False


def _remove_stale_temporaries(path: Path) -> None:
    """Remove the temporary files of earlier writes of ``path`` that no writer will finish: of
    this naming pattern and this target name only, in its folder only, regular files only,
    written on this host by a process that is gone or older than :data:`STALE_TEMP_AGE`."""
    prefix = _temp_prefix(path)
    pattern = re.compile(rf"{re.escape(prefix)}([0-9a-f]{{8}})-([0-9]+)-[a-z0-9_]+\.tmp")
    now = time.time()
    try:
        entries = list(os.scandir(path.parent))
    except OSError:
        return  # the write itself reports an unreadable folder
    for entry in entries:
        m = pattern.fullmatch(entry.name) if entry.name.startswith(prefix) else None
        if m is None:
            continue
        with contextlib.suppress(OSError):  # gone meanwhile, or not ours to remove: left alone
            st = entry.stat(follow_symlinks=False)
            if not stat.S_ISREG(st.st_mode):
                continue
            gone = m.group(1) == _HOST and _pid_gone(int(m.group(2)))
            if gone or now - st.st_mtime > STALE_TEMP_AGE:
                os.unlink(entry.path)


@contextlib.contextmanager
def _temporary_beside(path: Path, mode: int) -> Iterator[tuple[IO[bytes], Path]]:
    fd, tmp = tempfile.mkstemp(
        prefix=f"{_temp_prefix(path)}{_HOST}-{os.getpid()}-", suffix=".tmp", dir=path.parent
    )
    tmp_path = Path(tmp)
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh, tmp_path
            # On disk before the rename: a crash leaves the old file or the whole new one.
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp_path, mode)  # mkstemp makes 0600
        os.replace(tmp_path, path)
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise


def _read_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


# Read once at import (reading it means setting it), not while other threads create files.
_UMASK = _read_umask()


def atomic_write(
    path: str | os.PathLike[str],
    write: Callable[[IO[bytes]], object],
    suffixes: Sequence[str] | None = None,
) -> Path:
    """Write a file atomically: ``write(fh)`` fills a temporary binary file beside ``path``,
    which then replaces ``path`` (an existing file is replaced and keeps its permission bits; for
    a link to a file, the file). Returns ``path`` as a Path.

    The path is checked first (:func:`check_output`); an exception in ``write`` leaves ``path``
    untouched. Temporary files that killed writes of ``path`` left behind are removed first
    (the module's docstring says which).
    """
    p = check_output(path, suffixes)
    target, st = _target(p)
    mode = 0o666 & ~_UMASK if st is None else stat.S_IMODE(st.st_mode) & 0o777
    try:
        _remove_stale_temporaries(target)
        with _temporary_beside(target, mode) as (fh, _tmp):
            write(fh)
    except OSError as exc:
        if isinstance(exc, OutputPathError):
            raise
        raise OutputPathError(f"cannot write {str(p)!r}: {exc.strerror or exc}") from exc
    return p


def write_csv(rows: Sequence[Mapping[str, Any]], path: str | os.PathLike[str]) -> Path:
    """Write rows of metrics as CSV (header from the first row's keys, floats to 6 significant
    digits) atomically, replacing an existing file; the folder must exist
    (:class:`~strideplan.errors.OutputPathError`)."""
    text = io.StringIO(newline="")
    w = csv.DictWriter(text, fieldnames=list(rows[0]))
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    data = text.getvalue().encode()
    return atomic_write(path, lambda fh: fh.write(data))
