"""``strideplan sweep CONFIG``: a design-space sweep on Dask (docs/sweeps.md)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from .._extras import require_extra
from ..errors import (
    OutputPathError,
    SchedulerUnreachableError,
    SizeLimitError,
    SweepConfigError,
    SweepDatasetError,
)
from .common import (
    add_verb,
    check_figure,
    exit_2_on,
    finite_float,
    json_safe,
    keep_existing,
    print_json,
)

if TYPE_CHECKING:
    from ..sweep.execution import SweepReport

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``sweep`` verb."""
    p = add_verb(
        subparsers,
        "sweep",
        run,
        help="sweep a design space of legs on Dask: metrics per design to a Parquet dataset",
        description="""\
Evaluate every design of the space a TOML file describes (parameters with ranges around
a base leg, sampled on a grid or a Sobol/Halton sequence) with its metrics (leg mass,
inertia at the foot, force-map areas, top speed, gallop winding temperature, ...) and
write one row per design to a Parquet dataset folder. By default on a local Dask
cluster, one worker process per core; --scheduler connects to a running "dask
scheduler" whose workers may be on other machines (anyone who reaches a scheduler runs
code on its workers: keep it on a trusted network, or use TLS). A rerun skips every
design already written, so an interrupted sweep goes on where it stopped; a chunk file
that is cut short, empty, foreign or forged is set aside (renamed, with a warning) and
its designs computed again. Invalid designs (that cannot reach their stride) and designs
whose metric failed are written with the reason. The file format, and how to start a
scheduler and workers: docs/sweeps.md.""",
    )
    p.add_argument("config", help="the sweep's TOML file")
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="tcp://HOST:PORT or tls://HOST:PORT of a running dask scheduler (default: a local "
        "cluster on 127.0.0.1)",
    )
    p.add_argument(
        "--connect-timeout",
        type=finite_float,
        default=None,
        metavar="SECONDS",
        help="give up on a --scheduler that does not connect and answer within this time "
        "(default 5)",
    )
    p.add_argument(
        "--tls-ca-file",
        default=None,
        metavar="PEM",
        help="for a tls:// scheduler: the certificate authority that signed the scheduler's, "
        "the workers' and this client's certificates",
    )
    p.add_argument(
        "--tls-cert",
        default=None,
        metavar="PEM",
        help="for a tls:// scheduler: this client's certificate (with its key, or see --tls-key)",
    )
    p.add_argument(
        "--tls-key",
        default=None,
        metavar="PEM",
        help="for a tls:// scheduler: this client's private key, when --tls-cert does not hold it",
    )
    p.add_argument(
        "--workers", type=int, default=None, help="local worker processes (default: one per core)"
    )
    p.add_argument(
        "--dashboard",
        default=None,
        metavar="HOST:PORT",
        help="where the local cluster's Dask dashboard listens (default 127.0.0.1:0: this "
        "machine only, a free port; :8787 for every interface on port 8787, which shows the "
        "workers' logs and call stacks to whoever reaches it)",
    )
    p.add_argument("--serial", action="store_true", help="evaluate in this process, without Dask")
    p.add_argument("--force", action="store_true", help="replace an existing [output] figure file")
    p.add_argument(
        "--max-designs",
        type=int,
        default=None,
        help="refuse sweeps of more designs (n, or the grid's combinations) than this "
        "(default 1,000,000)",
    )
    p.add_argument(
        "--max-cells",
        type=int,
        default=None,
        help="refuse force grids (metrics.grid) of more cells than this (default 4,000,000)",
    )
    p.add_argument(
        "--max-configs",
        type=int,
        default=None,
        help="refuse more workspace configurations (metrics.n_configs) than this (default 100,000)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--json",
        action="store_true",
        help="print the counts, throughput, dataset path, Pareto set and figure as JSON alone on "
        "stdout (the lines of progress on stderr)",
    )


@exit_2_on(
    SweepConfigError,
    SweepDatasetError,
    SchedulerUnreachableError,
    OutputPathError,
    SizeLimitError,
    verb="sweep",
)
def run(args: argparse.Namespace) -> int:
    """Run the sweep; print the counts, throughput, and the Pareto set when asked."""
    require_extra("sweep", "pyarrow", needed_by="sweep (its Parquet results)")
    if not args.serial:
        require_extra("sweep", "dask", "distributed", needed_by="sweep on Dask (--serial: without)")
    from ..sweep import load_config, read_results
    from ..sweep import run as run_sweep
    from ..sweep.config import MAX_CONFIGS, MAX_DESIGNS, MAX_FORCE_CELLS
    from ..sweep.execution import DASHBOARD_ADDRESS, tls_security

    limits = {}
    for key, given, default in (
        ("max_designs", args.max_designs, MAX_DESIGNS),
        ("max_cells", args.max_cells, MAX_FORCE_CELLS),
        ("max_configs", args.max_configs, MAX_CONFIGS),
    ):
        if given is not None and given < 1:
            raise SweepConfigError(f"--{key.replace('_', '-')}: must be >= 1, got {given}")
        limits[key] = default if given is None else given
    cfg = load_config(args.config, **limits)
    fig = check_figure(cfg.figure, "[output] figure")
    if fig is not None:
        keep_existing(fig, args.force, "[output] figure")
    if args.workers is not None and args.workers < 1:
        raise SweepConfigError(f"--workers: must be >= 1, got {args.workers}")
    if args.serial and args.scheduler:
        raise SweepConfigError("--serial and --scheduler: give one or other")
    if args.connect_timeout is not None and args.connect_timeout <= 0:
        raise SweepConfigError(f"--connect-timeout: must be > 0 s, got {args.connect_timeout:g}")
    security = None
    if args.tls_ca_file or args.tls_cert or args.tls_key:
        if not (args.tls_ca_file and args.tls_cert):
            raise SweepConfigError(
                "--tls-ca-file and --tls-cert: give both (and --tls-key unless the certificate "
                "file holds the key)"
            )
        if not (args.scheduler or "").startswith("tls://"):
            raise SweepConfigError(
                "--tls-ca-file, --tls-cert, --tls-key: for a scheduler given as --scheduler "
                "tls://HOST:PORT"
            )
        security = tls_security(args.tls_ca_file, args.tls_cert, args.tls_key)
    dashboard = DASHBOARD_ADDRESS if args.dashboard is None else args.dashboard
    host, colon, port = dashboard.rpartition(":")
    if not colon or not port.isdigit() or int(port) > 65535 or " " in host:
        raise SweepConfigError(f"--dashboard: expected HOST:PORT or :PORT, got {dashboard!r}")
    # With --json, stdout is the JSON alone: what is said along the way goes to stderr.
    say = sys.stderr if args.json else sys.stdout
    print(
        f"sweep: {len(cfg.designs)} designs of {len(cfg.space.names)} parameters "
        f"({', '.join(cfg.space.names)}), metrics {', '.join(m.name for m in cfg.metrics)}",
        file=say,
    )
    try:
        rep = run_sweep(
            cfg.space,
            cfg.designs,
            cfg.metrics,
            cfg.out,
            settings=cfg.settings,
            scheduler="serial" if args.serial else args.scheduler,
            workers=args.workers,
            chunk_size=cfg.chunk_size,
            progress=not args.no_progress,
            on_dashboard=lambda link: print(f"dashboard: {link}", file=say, flush=True),
            dashboard_address=dashboard,
            security=security,
            connect_timeout=args.connect_timeout,
            on_warning=lambda text: print(f"strideplan sweep: warning: {text}", file=sys.stderr),
        )
    except KeyboardInterrupt:
        print(
            f"strideplan sweep: interrupted; the finished chunks are in {cfg.out}: rerun the "
            "same command to compute only what is missing",
            file=sys.stderr,
        )
        return 130
    summary: dict[str, object] = {
        "config": str(args.config),
        "designs": rep.n_designs,
        "already_written": rep.n_skipped,
        "computed": rep.n_computed,
        "ok": rep.n_ok,
        "invalid": rep.n_invalid,
        "error": rep.n_error,
        "seconds": rep.seconds,
        "designs_per_s": rep.designs_per_s if rep.n_computed else None,
        "workers": rep.workers,
        "results": str(rep.path),
        "pareto": None,
        "figure": None,
    }
    if not args.json:
        _print_counts(rep)
    if cfg.pareto or fig is not None:
        res = read_results(cfg.out)
        objectives = cfg.pareto or {}
        front = res.pareto(objectives) if objectives else None
        if front is not None:
            rows = front.rows()
            summary["pareto"] = {
                "objectives": dict(objectives),
                "ok_designs": len(res.ok()),
                "designs": [
                    {"hash": r["hash"], **{n: r[n] for n in (*objectives, *res.parameters)}}
                    for r in rows
                ],
            }
            if not args.json:
                _print_pareto(objectives, rows, len(res.ok()), res.parameters)
        if fig is not None:
            from ..plot.sweep import plot_parallel

            cols = res.parameters + list(objectives or res.metrics[:4])
            plot_parallel(res, cols, front=front, path=fig)
            summary["figure"] = str(fig)
            if not args.json:
                print(f"figure: {fig}")
    if args.json:
        print_json(json_safe(summary))
    return 0


def _print_counts(rep: SweepReport) -> None:
    """The run's counts, throughput and dataset folder, one line each."""
    print(
        f"designs: {rep.n_designs} ({rep.n_skipped} already written, {rep.n_computed} computed: "
        f"{rep.n_ok} ok, {rep.n_invalid} invalid, {rep.n_error} error)"
    )
    if rep.n_computed:
        where = f"{rep.workers} workers" if rep.workers else "this process"
        print(f"time: {rep.seconds:.1f} s, {rep.designs_per_s:.1f} designs/s on {where}")
    print(f"results: {rep.path}")


def _print_pareto(
    objectives: Mapping[str, str],
    rows: Sequence[Mapping[str, Any]],
    n_ok: int,
    parameters: Sequence[str],
) -> None:
    """The Pareto set: its size, then up to ten designs (hash, objectives <- parameters)."""
    goals = ", ".join(f"{k} ({v})" for k, v in objectives.items())
    print(f"pareto set for {goals}: {len(rows)} of {n_ok} ok designs")
    for row in rows[:10]:
        vals = ", ".join(f"{n}={row[n]:.4g}" for n in objectives)
        params = ", ".join(
            f"{n}={row[n]}" if isinstance(row[n], str) else f"{n}={row[n]:.4g}" for n in parameters
        )
        print(f"  {row['hash'][:12]}  {vals}  <- {params}")
    if len(rows) > 10:
        print(f"  ... {len(rows) - 10} more (strideplan.sweep.read_results)")
