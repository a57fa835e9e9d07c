"""Running a sweep on Dask: chunks of designs to workers, rows streamed to a Parquet dataset.

:func:`run` evaluates every design of a list (:mod:`.space`) with the chosen metrics
(:mod:`.metrics`) on a ``dask.distributed`` cluster: by default a local one, one worker process per
core; with ``scheduler="tcp://HOST:PORT"`` (or ``tls://``, with certificates) a running ``dask
scheduler`` and its workers, on any number of machines (docs/sweeps.md). Designs go out in chunks (a few per worker, so one slow chunk does not
hold the end of the sweep up); each finished chunk is written by this process, the client, as one
Parquet file of the dataset folder, atomically (:func:`strideplan.outputs.atomic_write`). So a
worker that dies mid-chunk writes nothing (Dask runs its chunk again elsewhere), an interrupted
client leaves only whole chunks, and a rerun skips every design whose hash is already written:
each design lands exactly once. A rerun first checks every chunk (readable, this sweep's columns,
each row's hash that of its parameter values): an unsound one (cut short, empty, foreign or
forged) is renamed aside with a ``_bad-`` prefix, reported, and its designs computed again.
``_sweep.json`` beside the chunks records the space, metrics and
settings; a rerun with other metrics or settings into the same folder is refused. Its leading
underscore (and the leading dot of a temporary file) makes dataset readers skip it, so the folder
reads as one table with standard tools: ``pyarrow.parquet.read_table(folder)``, pandas,
``duckdb`` on ``folder/*.parquet``, polars.
"""

from __future__ import annotations

import asyncio
import hashlib
import json
import logging
import math
import os
import signal
import threading
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import ExitStack, contextmanager, suppress
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .._core import __version__
from .._extras import require_extra
from ..errors import (
    OutputPathError,
    SchedulerLostError,
    SchedulerUnreachableError,
    StrideplanError,
    SweepConfigError,
    SweepDatasetError,
)
from ..forcemap import force_map, workspace_states
from ..outputs import atomic_write
from .metrics import Metric, Settings, columns, evaluate_chunk, resolve_metrics
from .space import Design, DesignSpace

if TYPE_CHECKING:
    import pyarrow as pa
    from distributed.security import Security

__all__ = [
    "SweepReport",
    "default_force_range",
    "meta_path",
    "read_hashes",
    "run",
    "schema",
    "tls_security",
]

#: Metadata file of a dataset folder (a leading underscore: Parquet dataset readers skip it).
META = "_sweep.json"
#: Its name in folders written before it had the underscore: read, and renamed on a resume.
OLD_META = "sweep.json"
#: Chunk files of a dataset folder.
PART_GLOB = "part-*.parquet"
#: Key of the sweep's fingerprint in each chunk file's Parquet metadata.
FINGERPRINT_KEY = "strideplan.sweep"
#: Prefix of a chunk file set aside as unsound (a leading underscore: dataset readers skip it).
BAD_PREFIX = "_bad-"
#: Designs of the first chunk of each worker when the chunk size is the default (the following
#: chunks double up to it): a few seconds of work, written before anything larger.
FIRST_CHUNK = 2
#: Where the local cluster's dashboard listens: this machine only, on a free port.
DASHBOARD_ADDRESS = "127.0.0.1:0"
#: Where the local cluster's scheduler, workers and nannies listen: this machine only.
LOCAL_HOST = "127.0.0.1"
#: Seconds to wait for a scheduler given by address to connect and answer, unless told otherwise.
CONNECT_TIMEOUT = 5.0
#: glibc malloc settings of the local workers. Dask's nanny sets ``MALLOC_TRIM_THRESHOLD_=65536``,
#: which also freezes the mmap threshold at 128 KiB: every force grid and SDFE batch is then mapped
#: and unmapped afresh, and the metrics take about 1.5x the CPU time (bench/README.md). These keep
#: such arrays in the heap (docs/sweeps.md gives the same for workers started by hand).
WORKER_MALLOC = {"MALLOC_TRIM_THRESHOLD_": 64 << 20, "MALLOC_MMAP_THRESHOLD_": 32 << 20}


@dataclass(frozen=True)
class SweepReport:
    """What a :func:`run` did."""

    path: Path  #: the dataset folder
    n_designs: int  #: distinct designs asked for
    n_skipped: int  #: already in the dataset
    n_computed: int  #: evaluated by this run
    n_ok: int  #: of those, status "ok"
    n_invalid: int  #: status "invalid"
    n_error: int  #: status "error"
    seconds: float  #: wall time of the evaluation
    workers: int  #: worker processes (0: in this process)
    dashboard: str | None  #: the Dask dashboard's address, when there is one

    @property
    def designs_per_s(self) -> float:
        """Throughput of the evaluation [designs/s]."""
        return self.n_computed / self.seconds if self.seconds > 0 else math.nan


def default_force_range(
    space: DesignSpace, settings: Settings
) -> tuple[tuple[float, float], tuple[float, float]]:
    """The force grid's range for a sweep: the base leg's envelopes' box over the settings'
    speeds, doubled about its centre (room for designs stronger than the base)."""
    leg = space.base
    ws = workspace_states(leg, settings.n_configs)[1]
    boxes = [force_map(leg, v, grid=(8, 8), shoulder=ws) for v in settings.speeds]
    out = []
    for axis in ("fx", "fy"):
        lo = min(float(getattr(fm, axis)[0]) for fm in boxes)
        hi = max(float(getattr(fm, axis)[-1]) for fm in boxes)
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        out.append((round(mid - 2 * half), round(mid + 2 * half)))
    return (float(out[0][0]), float(out[0][1])), (float(out[1][0]), float(out[1][1]))


def schema(space: DesignSpace, metrics: Sequence[Metric], settings: Settings) -> pa.Schema:
    """The dataset's columns: ``hash``, the parameters, ``status``, ``error``, the metrics."""
    require_extra("sweep", "pyarrow", needed_by="the sweep's Parquet schema")
    import pyarrow as pa

    fields = [pa.field("hash", pa.string())]
    fields += [pa.field(n, pa.string() if n == "motor" else pa.float64()) for n in space.names]
    fields += [pa.field("status", pa.string()), pa.field("error", pa.string())]
    fields += [pa.field(c, pa.float64()) for c in columns(metrics, settings)]
    return pa.schema(fields)


def _meta(space: DesignSpace, metrics: Sequence[Metric], settings: Settings) -> dict[str, Any]:
    body = {
        "space": space.to_dict(),
        "metrics": [m.name for m in metrics],
        "settings": settings.to_dict(),
        "strideplan": __version__,
    }
    text = json.dumps(body, sort_keys=True, separators=(",", ":"))
    return body | {"fingerprint": hashlib.sha256(text.encode()).hexdigest()}


def meta_path(path: Path) -> Path | None:
    """The metadata file of a dataset folder: ``_sweep.json``, or the older ``sweep.json``;
    None when it has neither."""
    for name in (META, OLD_META):
        if (path / name).is_file():
            return path / name
    return None


def _check_dataset(path: Path, meta: dict[str, Any]) -> None:
    """Refuse, before any work, an output path that cannot hold this sweep's dataset."""
    parent = path.parent if str(path.parent) else Path()
    if not parent.is_dir():
        raise OutputPathError(
            f"cannot write the dataset {str(path)!r}: the folder {str(parent)!r} does not exist"
        )
    if path.exists() and not path.is_dir():
        raise OutputPathError(f"cannot write the dataset {str(path)!r}: it is a file")
    old = meta_path(path)
    if old is not None:
        try:
            prev = json.loads(old.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as exc:
            raise SweepDatasetError(f"cannot read {old}: {exc}") from exc
        if prev.get("fingerprint") != meta["fingerprint"]:
            raise SweepDatasetError(
                f"the dataset {str(path)!r} holds another sweep (other base, parameters, metrics, "
                "settings or strideplan version); write this one to another folder"
            )
    elif path.is_dir() and any(path.glob(PART_GLOB)):
        raise SweepDatasetError(f"{str(path)!r} holds chunk files but no {META}: not a sweep")


def _create_dataset(path: Path, meta: dict[str, Any]) -> None:
    """The dataset folder and its ``_sweep.json`` (kept when they exist; an older
    ``sweep.json`` is renamed to it, so that dataset readers skip it)."""
    path.mkdir(exist_ok=True)
    if not (path / META).is_file() and (path / OLD_META).is_file():
        try:
            os.replace(path / OLD_META, path / META)
        except OSError as exc:
            raise OutputPathError(
                f"cannot rename {str(path / OLD_META)!r} to {META}: {exc.strerror or exc}"
            ) from exc
    if not (path / META).is_file():
        data = (json.dumps(meta, indent=1, sort_keys=True) + "\n").encode()
        atomic_write(path / META, lambda fh: fh.write(data))


def read_hashes(path: str | Path) -> set[str]:
    """The design hashes already written to a dataset folder (none if it does not exist).
    Raises :class:`~strideplan.errors.SweepDatasetError` naming a chunk file that cannot be
    read (a rerun of the sweep sets it aside)."""
    require_extra("sweep", "pyarrow", needed_by="read_hashes (the sweep's Parquet files)")
    import pyarrow as pa
    import pyarrow.parquet as pq

    p = Path(path)
    if not p.is_dir():
        return set()
    out: set[str] = set()
    for part in sorted(p.glob(PART_GLOB)):
        try:
            out.update(pq.read_table(part, columns=["hash"]).column("hash").to_pylist())
        except (OSError, pa.ArrowException, KeyError) as exc:
            raise SweepDatasetError(
                f"cannot read the chunk {str(part)!r} ({_one_line(exc)}); rerun the sweep to set "
                "it aside and compute its designs again"
            ) from exc
    return out


def _one_line(exc: BaseException) -> str:
    """An exception's message on one line (pyarrow's span several)."""
    return " ".join(str(exc).split()) or type(exc).__name__


def _check_chunk(part: Path, space: DesignSpace, sch: pa.Schema) -> tuple[str | None, list[str]]:
    """A chunk file's fault (None when it is sound) and its design hashes. Sound: readable
    Parquet with this sweep's columns and, when it records one, this sweep's fingerprint (chunks
    written before it did record none), at least one row, each row's status known and its hash
    that of its parameter values in this space (so a chunk of another sweep, or an edited one,
    is caught)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(part)
    except (OSError, pa.ArrowException) as exc:
        return f"not a readable Parquet file ({_one_line(exc)})", []
    if not table.schema.equals(sch):
        return "its columns are not this sweep's", []
    written_by = (table.schema.metadata or {}).get(FINGERPRINT_KEY.encode())
    if written_by is not None and written_by != (sch.metadata or {}).get(FINGERPRINT_KEY.encode()):
        return "it was written by another sweep (other space, metrics or settings)", []
    if table.num_rows == 0:
        return "it holds no rows", []
    values = {n: table.column(n).to_pylist() for n in space.names}
    statuses = table.column("status").to_pylist()
    hashes: list[str] = table.column("hash").to_pylist()
    for i, h in enumerate(hashes):
        if statuses[i] not in ("ok", "invalid", "error"):
            return f"row {i} has the unknown status {statuses[i]!r}", []
        try:
            design = space.design({n: values[n][i] for n in space.names})
        except (TypeError, ValueError, StrideplanError):
            return f"row {i} has no valid parameter values", []
        if design.hash != h:
            return f"row {i}'s hash is not that of its parameter values in this sweep", []
    return None, hashes


def _set_aside(part: Path) -> Path:
    """Rename an unsound chunk file to a free ``_bad-`` name beside it (kept, never deleted)."""
    target = part.with_name(BAD_PREFIX + part.name)
    n = 1
    while target.exists():
        target = part.with_name(f"{BAD_PREFIX}{part.stem}.{n}{part.suffix}")
        n += 1
    try:
        os.rename(part, target)
    except OSError as exc:
        raise OutputPathError(
            f"cannot set the unsound chunk {str(part)!r} aside: {exc.strerror or exc}"
        ) from exc
    return target


def _sound_hashes(
    path: Path, space: DesignSpace, sch: pa.Schema, warn: Callable[[str], None]
) -> set[str]:
    """The design hashes of the folder's sound chunks (:func:`_check_chunk`); each unsound chunk
    is set aside (:func:`_set_aside`) with one line to ``warn``, and its designs count as not
    written."""
    out: set[str] = set()
    if not path.is_dir():
        return out
    for part in sorted(path.glob(PART_GLOB)):
        fault, hashes = _check_chunk(part, space, sch)
        if fault is None:
            out.update(hashes)
            continue
        aside = _set_aside(part)
        warn(
            f"the chunk {str(part)!r} is set aside as {aside.name} ({fault}); its designs are "
            "computed again"
        )
    return out


def _warn(message: str) -> None:
    """The default report of an unsound chunk: a :class:`RuntimeWarning`."""
    warnings.warn(message, RuntimeWarning, stacklevel=4)  # at the caller of run


def _write_chunk(path: Path, rows: list[dict[str, Any]], sch: pa.Schema) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pylist(rows, schema=sch)
    key = hashlib.sha256("".join(r["hash"] for r in rows).encode()).hexdigest()[:16]
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    data = sink.getvalue().to_pybytes()
    atomic_write(path / f"part-{key}.parquet", lambda fh: fh.write(data))


class _NoBar:
    """Stands in for the tqdm bar of :func:`run` when tqdm is not installed: shows nothing."""

    def update(self, n: int = 1) -> None:
        """Nothing to show."""

    def close(self) -> None:
        """Nothing to close."""


def _progress_bar(**options: Any) -> Any:
    """A tqdm bar of ``options``; without tqdm (it only draws the bar) a :class:`_NoBar`."""
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return _NoBar()
    return tqdm(**options)


def _chunks(designs: Sequence[Design], size: int, ramp: int = 0) -> Iterator[list[Design]]:
    """Consecutive chunks of ``size`` designs; with ``ramp`` (workers) > 0 the first ones small,
    :data:`FIRST_CHUNK` designs for each worker, doubling each round up to ``size``: an early
    interrupt then keeps the designs finished so far, and a large chunk is never the first
    result a sweep waits for."""
    i, step, given = 0, min(size, FIRST_CHUNK) if ramp else size, 0
    while i < len(designs):
        yield list(designs[i : i + step])
        i += step
        given += 1
        if ramp and step < size and given % ramp == 0:
            step = min(size, 2 * step)


def chunk_size_for(n_designs: int, workers: int) -> int:
    """Designs per chunk: about eight chunks per worker (load balance at the end of the sweep),
    at most 256 (a lost chunk costs little), at least 1."""
    return max(1, min(256, math.ceil(n_designs / (8 * max(1, workers)))))


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def tls_security(ca_file: str | Path, cert: str | Path, key: str | Path | None = None) -> Security:
    """Dask's ``distributed.security.Security`` for a sweep's client on a ``tls://``
    scheduler: the certificate authority that signed the scheduler's and the workers'
    certificates (``ca_file``), and this client's certificate (``cert``) and private key
    (``key``; None when the certificate file holds it), PEM files. Dask's TLS is mutual: the
    scheduler admits only clients and workers whose certificate its authority signed. Each file
    is loaded here: one that is missing or not a certificate or key raises
    :class:`~strideplan.errors.SweepConfigError` naming it."""
    require_extra("sweep", "distributed", needed_by="a TLS connection to a Dask scheduler")
    import ssl

    from distributed.security import Security

    for option, f in (("--tls-ca-file", ca_file), ("--tls-cert", cert), ("--tls-key", key)):
        if f is not None and not Path(f).is_file():
            raise SweepConfigError(f"{option}: no such file {str(f)!r}")
    security = Security(  # type: ignore[no-untyped-call]
        tls_ca_file=str(ca_file),
        tls_client_cert=str(cert),
        tls_client_key=None if key is None else str(key),
        require_encryption=True,
    )
    try:
        security.get_connection_args("client")  # type: ignore[no-untyped-call]
    except (OSError, ssl.SSLError, ValueError) as exc:
        raise SweepConfigError(
            f"cannot load the TLS files (--tls-ca-file {str(ca_file)!r}, --tls-cert {str(cert)!r}"
            f"{'' if key is None else f', --tls-key {str(key)!r}'}): {_one_line(exc)}; give PEM "
            "files: the authority's certificate, this client's certificate and its key"
        ) from exc
    return security


def _security_for(scheduler: str, security: Security | None) -> Security:
    """The security of a connection to ``scheduler``: the one given, else Dask's configuration
    (``distributed.comm.tls.*``). A ``tls://`` address without a certificate authority and a
    client certificate, or certificates for a plain ``tcp://`` address, raise
    :class:`~strideplan.errors.SweepConfigError`."""
    from distributed.security import Security

    sec = Security() if security is None else security  # type: ignore[no-untyped-call]
    tls = scheduler.startswith("tls://")
    has_tls = bool(getattr(sec, "tls_ca_file", None) and getattr(sec, "tls_client_cert", None))
    if tls and not has_tls:
        raise SweepConfigError(
            f"the scheduler {scheduler!r} speaks TLS: give the certificate authority and this "
            "client's certificate and key (--tls-ca-file, --tls-cert, --tls-key; docs/sweeps.md)"
        )
    if security is not None and has_tls and not tls:
        raise SweepConfigError(
            f"TLS certificates are given but the scheduler address {scheduler!r} is not "
            "tls://HOST:PORT"
        )
    return sec


def _probe(scheduler: str, security: Security, timeout: float) -> None:
    """Raise :class:`~strideplan.errors.SchedulerUnreachableError` unless a Dask scheduler at
    ``scheduler`` connects and answers an identity request within ``timeout`` seconds. Dask's
    own connect bounds the TCP connection but not the handshake after it: a port where something
    else listens (the dashboard's HTTP, a listener that never answers) would hold it forever.
    Asked in a thread of its own, with its own event loop (the caller may have one running)."""
    from distributed.comm.core import connect

    try:
        args = security.get_connection_args("client")  # type: ignore[no-untyped-call]
    except (OSError, ValueError) as exc:  # ssl.SSLError is an OSError
        raise SweepConfigError(f"cannot load the TLS files: {_one_line(exc)}") from exc

    async def ask() -> Any:
        comm = await connect(scheduler, timeout=timeout, **args)  # type: ignore[no-untyped-call]
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    outcome: dict[str, Any] = {}

    def target() -> None:
        try:
            outcome["reply"] = asyncio.run(asyncio.wait_for(ask(), timeout))
        except Exception as exc:  # noqa: BLE001 - whatever the peer made of it, reported below
            outcome["error"] = exc

    thread = threading.Thread(target=target, name="strideplan-sweep-probe", daemon=True)
    thread.start()
    thread.join(timeout + 5.0)  # wait_for ends the thread within timeout; a margin for a busy host
    reply = outcome.get("reply")
    if isinstance(reply, dict) and reply.get("type") == "Scheduler":
        return
    error = outcome.get("error")
    if error is None or isinstance(error, (TimeoutError, asyncio.TimeoutError)):
        why = "no Dask scheduler answered"
        if error is None and "reply" in outcome:
            why = "something answered, but not a Dask scheduler"
    else:
        why = _one_line(error)
    hint = "start one with `dask scheduler` and give its tcp://HOST:PORT (port 8786 by default)"
    if scheduler.startswith("tls://"):
        hint = (
            "check that a `dask scheduler --protocol tls` listens there and that the authority "
            "of --tls-ca-file signed its certificate and this client's"
        )
    raise SchedulerUnreachableError(
        f"cannot reach a Dask scheduler at {scheduler!r} within {timeout:g} s ({why}); {hint}"
    )


def _connect(
    scheduler: str | None,
    workers: int | None,
    dashboard_address: str | None,
    *,
    security: Security | None = None,
    timeout: float = CONNECT_TIMEOUT,
) -> tuple[Any, Any]:
    """A Dask client and the local cluster it owns (None for a scheduler given by address)."""
    import dask
    from dask.distributed import Client, LocalCluster

    if scheduler is None:
        if security is not None:
            raise SweepConfigError(
                "TLS certificates are for a scheduler given by address (--scheduler tls://...); "
                "the local cluster listens on this machine only"
            )
        environ = dask.config.get("distributed.nanny.pre-spawn-environ", {}) | WORKER_MALLOC
        cluster = None
        try:
            with (
                dask.config.set({"distributed.nanny.pre-spawn-environ": environ}),
                _children_ignore_sigint(),
            ):
                cluster = LocalCluster(  # type: ignore[no-untyped-call]
                    n_workers=workers or _cores(),
                    threads_per_worker=1,
                    processes=True,
                    host=LOCAL_HOST,
                    dashboard_address=dashboard_address,
                    worker_dashboard_address=f"{LOCAL_HOST}:0",
                )
            return Client(cluster), cluster  # type: ignore[no-untyped-call]
        except KeyboardInterrupt:  # before the client is connected
            if cluster is not None:
                _close(None, cluster, interrupted=True)
            raise
    if not (isinstance(timeout, (int, float)) and math.isfinite(timeout) and timeout > 0):
        raise SweepConfigError(f"the connect timeout must be > 0 s, got {timeout!r}")
    sec = _security_for(scheduler, security)
    _probe(scheduler, sec, timeout)
    try:
        return Client(scheduler, timeout=timeout, security=sec), None  # type: ignore[no-untyped-call]
    except (OSError, TimeoutError, ValueError) as exc:
        raise SchedulerUnreachableError(
            f"cannot reach a Dask scheduler at {scheduler!r} within {timeout:g} s "
            f"({_one_line(exc)}); start one with `dask scheduler` and give its tcp://HOST:PORT"
        ) from exc


@contextmanager
def _children_ignore_sigint() -> Iterator[None]:
    """SIGINT ignored while the local cluster starts its workers: an ignored signal stays
    ignored in a child process, and Python then installs no KeyboardInterrupt handler, so a
    Ctrl-C at the terminal, which reaches the whole process group, interrupts only this process,
    whose clean-up closes the workers: they print no tracebacks. (A Ctrl-C during those few
    seconds of start is not seen.) Only from the main thread, where signal handlers live."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextmanager
def _quiet_after_sigint() -> Iterator[None]:
    """From the moment a Ctrl-C arrives, drop the log records of distributed, tornado and asyncio
    in this process: Dask's client thread cancels its pending calls when the main thread is
    interrupted, tornado logs each cancelled callback's error and the in-process scheduler each
    closed worker connection, with tracebacks, possibly before the clean-up has begun, and
    possibly after it, until the program ends. So from the interrupt on, in this process, the
    records of these three libraries are dropped for good (other records pass). The SIGINT
    handler in place (Python's, or the CLI's) runs as before, after marking the interrupt; a
    non-Python disposition is left alone."""
    previous = signal.getsignal(signal.SIGINT)
    if threading.current_thread() is not threading.main_thread() or not callable(previous):
        yield
        return
    hit = threading.Event()

    def on_sigint(signum: int, frame: Any) -> None:
        hit.set()
        previous(signum, frame)

    def keep(record: logging.LogRecord) -> bool:
        return not (hit.is_set() and record.name.partition(".")[0] in _QUIET_AFTER_SIGINT)

    # On the handlers, which see every record they write whatever logger made it (a logger's own
    # filter sees only that logger's records, not its children's).
    handlers = _log_handlers()
    for handler in handlers:
        handler.addFilter(keep)
    signal.signal(signal.SIGINT, on_sigint)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        # After an interrupt the filter stays: the closed cluster's threads can still report its
        # closed connections while the interrupt ends the program.
        if not hit.is_set():
            for handler in handlers:
                handler.removeFilter(keep)


#: The libraries whose log records are dropped from a Ctrl-C on (:func:`_quiet_after_sigint`).
_QUIET_AFTER_SIGINT = ("distributed", "tornado", "asyncio")


def _log_handlers() -> list[logging.Handler]:
    """The handlers that write the records of distributed, tornado and asyncio in this process:
    theirs and their descendants', the root logger's, and logging's last resort."""
    names = _QUIET_AFTER_SIGINT
    loggers = [logging.getLogger(), *(logging.getLogger(n) for n in names)]
    loggers += [
        logger
        for name, logger in logging.Logger.manager.loggerDict.items()
        if isinstance(logger, logging.Logger) and name.startswith(tuple(f"{n}." for n in names))
    ]
    found = {id(h): h for logger in loggers for h in logger.handlers}
    if logging.lastResort is not None:
        found[id(logging.lastResort)] = logging.lastResort
    return list(found.values())


def _close(client: Any, cluster: Any, *, interrupted: bool) -> None:
    """Close the client and the local cluster. After an interrupt the local workers are killed
    first (their chunks in flight are lost either way; a worker asked to close mid-chunk logs
    the cancelled task and the lost scheduler connection) and distributed's loggers in this
    process are silent while the rest shuts down: the caller reports the interrupt."""
    quiet = logging.getLogger("distributed")
    level = quiet.level
    if interrupted:
        quiet.setLevel(logging.CRITICAL + 1)
        for nanny in list(getattr(cluster, "workers", {}).values()):
            nanny.auto_restart = False
            pid = getattr(getattr(getattr(nanny, "process", None), "process", None), "pid", None)
            if pid:
                with suppress(ProcessLookupError):
                    os.kill(pid, getattr(signal, "SIGKILL", signal.SIGTERM))
    try:
        if cluster is not None:
            cluster.close()
        if client is not None:
            client.close()
    finally:
        quiet.setLevel(level)


def _dashboard(client: Any) -> str | None:
    """The dashboard's address, when the scheduler serves one (it needs bokeh)."""
    try:
        if "dashboard" not in client.scheduler_info().get("services", {}):
            return None
        link = client.dashboard_link
    except (KeyError, AttributeError):
        return None
    return str(link) if link else None


def run(
    space: DesignSpace,
    designs: Sequence[Design],
    metrics: Sequence[str | Metric],
    out: str | Path,
    *,
    settings: Settings | None = None,
    scheduler: str | None = None,
    workers: int | None = None,
    chunk_size: int | None = None,
    progress: bool = True,
    on_dashboard: Any = None,
    dashboard_address: str | None = DASHBOARD_ADDRESS,
    security: Security | None = None,
    connect_timeout: float | None = None,
    on_warning: Callable[[str], None] | None = None,
) -> SweepReport:
    """Evaluate ``designs`` with ``metrics`` and stream one row per design to the Parquet dataset
    folder ``out`` (created in an existing folder; its chunks are read by
    :func:`strideplan.sweep.read_results`).

    ``scheduler``: ``None`` for a local Dask cluster of ``workers`` processes (default one per
    core; its scheduler, workers and nannies listen on 127.0.0.1), an address
    ``tcp://HOST:PORT`` or ``tls://HOST:PORT`` of a running ``dask scheduler``, or ``"serial"``
    to evaluate in this process without Dask. ``security``: the certificates of a ``tls://``
    scheduler (:func:`~strideplan.sweep.execution.tls_security`; default Dask's configuration, ``distributed.comm.tls``).
    Designs already in ``out`` are skipped; first each chunk there is checked, and an unsound one
    (unreadable, other columns, no rows, a row whose hash is not its design's) is renamed aside
    (prefix ``_bad-``), reported as one line to ``on_warning`` (default a
    :class:`RuntimeWarning`), and its designs computed again. ``settings`` default to
    :class:`Settings` with the force range of :func:`default_force_range`. ``chunk_size``:
    designs per task (default :func:`chunk_size_for`, with the first chunks of each worker
    :data:`FIRST_CHUNK` designs, doubling up to it). ``on_dashboard(link)`` is called with the
    dashboard's address when there is one (the CLI prints it); a local cluster serves it at
    ``dashboard_address`` (default 127.0.0.1 on a free port: this machine only; ``":8787"`` for
    every interface, None for no dashboard). A KeyboardInterrupt (Ctrl-C) closes the workers
    quietly and propagates; the chunks finished before it are in ``out``, and a rerun computes
    the rest; from then on this process drops the log records of distributed, tornado and
    asyncio (the closed cluster's threads would report its closed connections).

    Raises :class:`~strideplan.errors.SchedulerUnreachableError` when no Dask scheduler connects
    and answers at the address within ``connect_timeout`` seconds (default
    :data:`~strideplan.sweep.execution.CONNECT_TIMEOUT`), :class:`~strideplan.errors.SchedulerLostError` when it stops
    answering mid-sweep (the chunks finished before are kept; distributed's log records of the
    lost connection are dropped), and :class:`~strideplan.errors.MissingExtraError` before the
    work without pyarrow or, unless ``scheduler="serial"``, Dask (the ``sweep`` extra). The
    progress bar needs tqdm; without it none is shown.
    """
    require_extra("sweep", "pyarrow", needed_by="sweep.run (its Parquet dataset)")
    if scheduler != "serial":
        require_extra(
            "sweep",
            "dask",
            "distributed",
            needed_by='sweep.run on Dask (scheduler="serial": without)',
        )
    mets = resolve_metrics(metrics)
    settings = settings or Settings()
    if settings.fx_range is None or settings.fy_range is None:
        fx, fy = default_force_range(space, settings)
        settings = replace(
            settings, fx_range=settings.fx_range or fx, fy_range=settings.fy_range or fy
        )
    path = Path(out)
    meta = _meta(space, mets, settings)
    _check_dataset(path, meta)
    # Each chunk carries the sweep's fingerprint: a chunk of another sweep with the same columns
    # and designs (other settings) is not taken for this one's.
    sch = schema(space, mets, settings).with_metadata({FINGERPRINT_KEY: meta["fingerprint"]})
    unique = list({d.hash: d for d in designs}.values())
    done = _sound_hashes(path, space, sch, on_warning or _warn)
    todo = [d for d in unique if d.hash not in done]
    counts = {"ok": 0, "invalid": 0, "error": 0}
    client = cluster = None
    dashboard = None
    n_workers = 0
    if todo and scheduler != "serial":
        client, cluster = _connect(
            scheduler,
            workers,
            dashboard_address,
            security=security,
            timeout=CONNECT_TIMEOUT if connect_timeout is None else connect_timeout,
        )
    interrupted = False
    lost = threading.Event()  # set when the scheduler given by address stops answering
    with ExitStack() as quiet:
        quiet.enter_context(_quiet_after_sigint())
        if client is not None and cluster is None:
            quiet.enter_context(_quiet_once_lost(client, lost))
        try:
            _create_dataset(path, meta)
            if client is not None:
                dashboard = _dashboard(client)
                if dashboard and on_dashboard is not None:
                    on_dashboard(dashboard)
                n_workers = max(1, len(client.scheduler_info().get("workers", {})))
            bar = _progress_bar(
                total=len(unique),
                initial=len(unique) - len(todo),
                unit="design",
                desc="sweep",
                disable=not progress,
                smoothing=0.05,
            )
            t0 = time.perf_counter()
            try:
                if client is None:
                    chunks = _chunks(todo, chunk_size or 64, 0 if chunk_size else 1)
                    for chunk in chunks:
                        rows = evaluate_chunk(chunk, space, mets, settings)
                        _record(path, rows, sch, counts, bar)
                else:
                    size = chunk_size or chunk_size_for(len(todo), n_workers)
                    chunks = _chunks(todo, size, 0 if chunk_size else n_workers)
                    _distribute(client, chunks, space, mets, settings, path, sch, counts, bar)
            except KeyboardInterrupt:
                interrupted = True
                raise
            except SchedulerLostError:
                lost.set()  # before the client closes: its cancelled reconnection logs
                raise
            finally:
                bar.close()
        finally:
            if client is not None:
                _close(client, cluster, interrupted=interrupted)
    return SweepReport(
        path=path,
        n_designs=len(unique),
        n_skipped=len(unique) - len(todo),
        n_computed=sum(counts.values()),
        n_ok=counts["ok"],
        n_invalid=counts["invalid"],
        n_error=counts["error"],
        seconds=time.perf_counter() - t0,
        workers=n_workers,
        dashboard=dashboard,
    )


def _record(
    path: Path, rows: list[dict[str, Any]], sch: pa.Schema, counts: dict[str, int], bar: Any
) -> None:
    _write_chunk(path, rows, sch)
    for r in rows:
        counts[r["status"]] += 1
    bar.update(len(rows))


def _distribute(
    client: Any,
    chunks: Iterator[list[Design]],
    space: DesignSpace,
    metrics: list[Metric],
    settings: Settings,
    path: Path,
    sch: pa.Schema,
    counts: dict[str, int],
    bar: Any,
) -> None:
    from concurrent.futures import CancelledError

    from dask.distributed import as_completed

    futures = [
        client.submit(
            evaluate_chunk,
            chunk,
            space,
            metrics,
            settings,
            key=f"sweep-chunk-{chunk[0].hash}-{len(chunk)}",
            retries=2,
        )
        for chunk in chunks
    ]
    try:
        for fut in as_completed(futures):  # type: ignore[no-untyped-call]
            try:
                rows = fut.result()
            except Exception as exc:
                # A lost scheduler cancels every future, or fails the one being fetched.
                if client.status != "running" or isinstance(exc, (OSError, CancelledError)):
                    raise _lost(client.scheduler.address, path, counts) from exc
                raise
            _record(path, rows, sch, counts, bar)
            fut.release()
    except SchedulerLostError:
        raise
    except Exception:
        client.cancel(futures)  # not on Ctrl-C: run closes the workers whole, without their logs
        raise


def _lost(scheduler: str | None, path: Path, counts: dict[str, int]) -> SchedulerLostError:
    """The error of a scheduler that stopped answering mid-sweep."""
    return SchedulerLostError(
        f"the Dask scheduler at {scheduler!r} stopped answering mid-sweep; the "
        f"{sum(counts.values())} designs finished by this run are kept in {str(path)!r}: "
        "restart the scheduler and its workers and rerun the same command to compute the rest"
    )


@contextmanager
def _quiet_once_lost(client: Any, lost: threading.Event) -> Iterator[None]:
    """Drop the log records of distributed, tornado and asyncio in this process once the
    client's connection to its scheduler is lost (it reconnects, or the caller sets ``lost``
    as it raises :class:`~strideplan.errors.SchedulerLostError`): the client
    thread logs each failed reconnection and the cancelled one with tracebacks, while
    :func:`run` reports the loss as one :class:`~strideplan.errors.SchedulerLostError`. After a
    loss the filter stays (the closing client's threads can still log)."""

    def keep(record: logging.LogRecord) -> bool:
        if client.status == "connecting":  # reconnecting: the connection is lost
            lost.set()
        return not (lost.is_set() and record.name.partition(".")[0] in _QUIET_AFTER_SIGINT)

    handlers = _log_handlers()
    for handler in handlers:
        handler.addFilter(keep)
    try:
        yield
    finally:
        if not lost.is_set():
            for handler in handlers:
                handler.removeFilter(keep)
