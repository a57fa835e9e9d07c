"""Running a sweep on Dask: chunks of designs to workers, rows streamed to a Parquet dataset.

:func:`run` evaluates every design of a list (:mod:`.space`) with the chosen metrics
(:mod:`.metrics`) on a ``dask.distributed`` cluster: by default a local one, one worker process per
core; with ``scheduler="HOST:PORT"`` a running ``dask scheduler`` and its workers, on any number of
machines (docs/sweeps.md). Designs go out in chunks (a few per worker, so one slow chunk does not
hold the end of the sweep up); each finished chunk is written by this process, the client, as one
Parquet file of the dataset folder, atomically (:func:`strideplan.outputs.atomic_write`). So a
worker that dies mid-chunk writes nothing (Dask runs its chunk again elsewhere), an interrupted
client leaves only whole chunks, and a rerun skips every design whose hash is already written:
each design lands exactly once. ``sweep.json`` beside the chunks records the space, metrics and
settings; a rerun with other metrics or settings into the same folder is refused.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .._core import __version__
from ..errors import OutputPathError, SchedulerUnreachableError, SweepDatasetError
from ..forcemap import force_map, workspace_states
from ..outputs import atomic_write
from .metrics import Metric, Settings, columns, evaluate_chunk, resolve_metrics
from .space import Design, DesignSpace

if TYPE_CHECKING:
    import pyarrow as pa

__all__ = ["SweepReport", "default_force_range", "read_hashes", "run", "schema"]

#: Metadata file of a dataset folder.
META = "sweep.json"
#: Chunk files of a dataset folder.
PART_GLOB = "part-*.parquet"
#: Seconds to wait for a scheduler given by address.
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


def _check_dataset(path: Path, meta: dict[str, Any]) -> None:
    """Refuse, before any work, an output path that cannot hold this sweep's dataset."""
    parent = path.parent if str(path.parent) else Path()
    if not parent.is_dir():
        raise OutputPathError(
            f"cannot write the dataset {str(path)!r}: the folder {str(parent)!r} does not exist"
        )
    if path.exists() and not path.is_dir():
        raise OutputPathError(f"cannot write the dataset {str(path)!r}: it is a file")
    old = path / META
    if old.is_file():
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
    """The dataset folder and its ``sweep.json`` (kept when they exist)."""
    path.mkdir(exist_ok=True)
    if not (path / META).is_file():
        data = (json.dumps(meta, indent=1, sort_keys=True) + "\n").encode()
        atomic_write(path / META, lambda fh: fh.write(data))


def read_hashes(path: str | Path) -> set[str]:
    """The design hashes already written to a dataset folder (none if it does not exist)."""
    import pyarrow.parquet as pq

    p = Path(path)
    if not p.is_dir():
        return set()
    out: set[str] = set()
    for part in sorted(p.glob(PART_GLOB)):
        out.update(pq.read_table(part, columns=["hash"]).column("hash").to_pylist())
    return out


def _write_chunk(path: Path, rows: list[dict[str, Any]], sch: pa.Schema) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pylist(rows, schema=sch)
    key = hashlib.sha256("".join(r["hash"] for r in rows).encode()).hexdigest()[:16]
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    data = sink.getvalue().to_pybytes()
    atomic_write(path / f"part-{key}.parquet", lambda fh: fh.write(data))


def _chunks(designs: Sequence[Design], size: int) -> Iterator[list[Design]]:
    for i in range(0, len(designs), size):
        yield list(designs[i : i + size])


def chunk_size_for(n_designs: int, workers: int) -> int:
    """Designs per chunk: about eight chunks per worker (load balance at the end of the sweep),
    at most 256 (a lost chunk costs little), at least 1."""
    return max(1, min(256, math.ceil(n_designs / (8 * max(1, workers)))))


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def _connect(scheduler: str | None, workers: int | None) -> tuple[Any, Any]:
    """A Dask client and the local cluster it owns (None for a scheduler given by address)."""
    import dask
    from dask.distributed import Client, LocalCluster

    if scheduler is None:
        environ = dask.config.get("distributed.nanny.pre-spawn-environ", {}) | WORKER_MALLOC
        with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
            cluster = LocalCluster(  # type: ignore[no-untyped-call]
                n_workers=workers or _cores(),
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",
            )
        return Client(cluster), cluster  # type: ignore[no-untyped-call]
    try:
        return Client(scheduler, timeout=CONNECT_TIMEOUT), None  # type: ignore[no-untyped-call]
    except (OSError, TimeoutError, ValueError) as exc:
        raise SchedulerUnreachableError(
            f"cannot reach a Dask scheduler at {scheduler!r} within {CONNECT_TIMEOUT:g} s "
            f"({exc}); start one with `dask scheduler` and give its tcp://HOST:PORT"
        ) from exc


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
) -> SweepReport:
    """Evaluate ``designs`` with ``metrics`` and stream one row per design to the Parquet dataset
    folder ``out`` (created in an existing folder; its chunks are read by
    :func:`strideplan.sweep.read_results`).

    ``scheduler``: ``None`` for a local Dask cluster of ``workers`` processes (default one per
    core), an address ``tcp://HOST:PORT`` of a running ``dask scheduler``, or ``"serial"`` to
    evaluate in this process without Dask. Designs already in ``out`` are skipped. ``settings``
    default to :class:`Settings` with the force range of :func:`default_force_range`.
    ``on_dashboard(link)`` is called with the dashboard's address when there is one (the CLI
    prints it). Raises :class:`~strideplan.errors.SchedulerUnreachableError` within a few seconds
    for an address with no scheduler.
    """
    from tqdm.auto import tqdm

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
    sch = schema(space, mets, settings)
    unique = list({d.hash: d for d in designs}.values())
    done = read_hashes(path)
    todo = [d for d in unique if d.hash not in done]
    counts = {"ok": 0, "invalid": 0, "error": 0}
    client = cluster = None
    dashboard = None
    n_workers = 0
    if todo and scheduler != "serial":
        client, cluster = _connect(scheduler, workers)
    try:
        _create_dataset(path, meta)
        if client is not None:
            dashboard = _dashboard(client)
            if dashboard and on_dashboard is not None:
                on_dashboard(dashboard)
            n_workers = max(1, len(client.scheduler_info().get("workers", {})))
        bar = tqdm(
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
                for chunk in _chunks(todo, chunk_size or 64):
                    _record(path, evaluate_chunk(chunk, space, mets, settings), sch, counts, bar)
            else:
                size = chunk_size or chunk_size_for(len(todo), n_workers)
                _distribute(client, todo, size, space, mets, settings, path, sch, counts, bar)
        finally:
            bar.close()
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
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
    todo: list[Design],
    size: int,
    space: DesignSpace,
    metrics: list[Metric],
    settings: Settings,
    path: Path,
    sch: pa.Schema,
    counts: dict[str, int],
    bar: Any,
) -> None:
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
        for chunk in _chunks(todo, size)
    ]
    try:
        for fut in as_completed(futures):  # type: ignore[no-untyped-call]
            _record(path, fut.result(), sch, counts, bar)
            fut.release()
    finally:
        client.cancel(futures)
