"""Output files: checked before the work starts, written atomically.

Every file strideplan writes (tables, figures, CSV) goes through :func:`atomic_write`: the bytes
go to a temporary file in the destination's folder, which then replaces the destination in one
step (``os.replace``), so a reader never sees a half-written file and a failed write leaves an
existing file as it was. Folders are never created: a missing folder is an error that names it.
"""

from __future__ import annotations

import contextlib
import csv
import io
import os
import tempfile
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import IO, Any

from .errors import OutputPathError

__all__ = ["FIGURE_SUFFIXES", "atomic_write", "check_output", "check_output_dir", "write_csv"]

#: File types of figures, chosen by the path's suffix.
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def check_output(path: str | os.PathLike[str], suffixes: Sequence[str] | None = None) -> Path:
    """``path`` as a Path, checked to be writable as a file before any work is done.

    Raises :class:`OutputPathError` when its folder does not exist or is not writable, when the
    path is an existing folder, or when ``suffixes`` is given and the suffix is not one of them.
    """
    p = Path(path)
    if suffixes is not None and p.suffix.lower() not in suffixes:
        kinds = ", ".join(suffixes)
        raise OutputPathError(f"cannot write {str(p)!r}: the file name must end in {kinds}")
    if p.is_dir():
        raise OutputPathError(f"cannot write {str(p)!r}: it is a folder; give a file name")
    parent = p.parent if str(p.parent) else Path()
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


@contextlib.contextmanager
def _temporary_beside(path: Path) -> Iterator[tuple[IO[bytes], Path]]:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    tmp_path = Path(tmp)
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh, tmp_path
            # On disk before the rename: a crash leaves the old file or the whole new one.
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp_path, 0o666 & ~_UMASK)  # mkstemp makes 0600; give a new file's mode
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
    which then replaces ``path`` (an existing file is replaced). Returns ``path`` as a Path.

    The path is checked first (:func:`check_output`); an exception in ``write`` leaves ``path``
    untouched.
    """
    p = check_output(path, suffixes)
    try:
        with _temporary_beside(p) as (fh, _tmp):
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
