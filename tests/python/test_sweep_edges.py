"""Sweeps at their edges: who can reach the cluster, schedulers that do not answer or die, chunk
files that cannot be trusted, sweeps too large to start, figures that would be overwritten.

Real processes on 127.0.0.1 (a ``dask scheduler`` and ``dask worker``, plain or TLS with
certificates made here by ``trustme``, listeners that never answer), each wait bounded: a
process that does not finish in time is killed and the test fails, never hangs. Results are
checked against a serial run (the same rows to the bit).
"""

from __future__ import annotations

import http.server
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from strideplan import sweep
from strideplan.cli import main
from strideplan.errors import SizeLimitError, SweepDatasetError
from strideplan.sweep.metrics import Settings

LONG = pytest.mark.long
CHEAP = ["leg_mass", "foot_inertia"]
SETTINGS = Settings(fx_range=(-1, 1), fy_range=(-1, 1))
#: Seconds any child process (a CLI run, a scheduler start) may take before the test fails.
BOUND = 120


def _space() -> sweep.DesignSpace:
    return sweep.DesignSpace(
        [
            sweep.Parameter("point_mass", 0.0, 0.2),
            sweep.Parameter("gear.knee", 4.0, 9.0),
            sweep.Parameter("shoulder_height", 0.30, 0.62),
        ]
    )


CONFIG = """
[sweep]
sampling = "sobol"
n = {n}
[parameters]
point_mass = [0.0, 0.2]
"gear.knee" = [4.0, 9.0]
shoulder_height = [0.30, 0.62]
[metrics]
names = ["leg_mass", "foot_inertia"]
fx_range = [-1, 1]
fy_range = [-1, 1]
[output]
path = "out"
chunk_size = {chunk}
"""


def _config(tmp_path: Path, n: int = 64, chunk: int = 8, extra: str = "") -> Path:
    cfg = tmp_path / "sweep.toml"
    cfg.write_text(CONFIG.format(n=n, chunk=chunk) + extra)
    return cfg


def _run(capsys: pytest.CaptureFixture[str], argv: list[str]) -> tuple[int, str, str]:
    try:
        code = main(argv)
    except SystemExit as exc:
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def _run_bounded(
    capsys: pytest.CaptureFixture[str], argv: list[str], timeout: float = BOUND
) -> tuple[int, str, str]:
    """:func:`_run` in a thread of its own, the test failed if it has not returned after
    ``timeout`` (a hang fails the test instead of holding the suite)."""
    result: list[tuple[int, str, str]] = []
    thread = threading.Thread(target=lambda: result.append(_run(capsys, argv)), daemon=True)
    thread.start()
    thread.join(timeout)
    assert result, f"strideplan {' '.join(argv)} still runs after {timeout} s"
    return result[0]


def _cli(*args: str, timeout: float = BOUND) -> subprocess.CompletedProcess[str]:
    """``strideplan ARGS`` in a child process, killed (and the test failed) after ``timeout``."""
    return subprocess.run(
        [sys.executable, "-m", "strideplan", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


def _rows(path: Path) -> dict[str, dict[str, Any]]:
    return {r["hash"]: r for r in sweep.read_results(path).rows()}


def _same_bits(a: dict[str, Any], b: dict[str, Any]) -> bool:
    if a.keys() != b.keys():
        return False
    for k, va in a.items():
        vb = b[k]
        if isinstance(va, float):
            if np.float64(va).tobytes() != np.float64(vb).tobytes():
                return False
        elif va != vb:
            return False
    return True


def _serial(out: Path, n: int = 64, chunk: int = 8) -> sweep.SweepReport:
    space = _space()
    return sweep.run(
        space,
        space.sample(n, "sobol"),
        CHEAP,
        out,
        scheduler="serial",
        settings=SETTINGS,
        chunk_size=chunk,
        progress=False,
    )


# ------------------------------------------------------------------------- processes on loopback
def _spawn(*args: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-m", *args],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )


def _stop(p: subprocess.Popen[bytes]) -> None:
    if p.poll() is None:
        p.kill()
    p.wait(10)


def _scheduler(
    folder: Path, *extra: str, dashboard: bool = False
) -> tuple[subprocess.Popen[bytes], str]:
    """A ``dask scheduler`` on 127.0.0.1 (a free port; with ``dashboard``, its dashboard's on a
    free port of 127.0.0.1 too) and its address; the scheduler file ``folder/scheduler.json``
    has its services. Without ``dashboard`` it is turned off and, in case it starts all the same
    (Dask 2026.11's ``--no-dashboard`` does not stop it, and its default ``:8787`` is every
    interface), bound to 127.0.0.1."""
    sfile = folder / "scheduler.json"
    proc = _spawn(
        "distributed.cli.dask_scheduler",
        "--host",
        "127.0.0.1",
        "--port",
        "0",
        "--dashboard-address",
        "127.0.0.1:0",
        *([] if dashboard else ["--no-dashboard"]),
        "--scheduler-file",
        str(sfile),
        *extra,
    )
    deadline = time.monotonic() + BOUND
    while True:
        try:
            return proc, json.loads(sfile.read_text())["address"]
        except (OSError, ValueError, KeyError):
            if time.monotonic() > deadline or proc.poll() is not None:
                _stop(proc)
                pytest.fail("the scheduler did not start")
            time.sleep(0.05)


def _worker(address: str, *extra: str) -> subprocess.Popen[bytes]:
    """A ``dask worker`` process on 127.0.0.1, its dashboard too (see :func:`_scheduler`)."""
    return _spawn(
        "distributed.cli.dask_worker",
        address,
        "--nthreads",
        "1",
        "--no-nanny",
        "--no-dashboard",
        "--dashboard-address",
        "127.0.0.1:0",
        "--host",
        "127.0.0.1",
        "--death-timeout",
        "30",
        *extra,
    )


@pytest.fixture
def processes() -> Iterator[list[subprocess.Popen[bytes]]]:
    """Processes a test starts, killed at its end whatever happened."""
    started: list[subprocess.Popen[bytes]] = []
    yield started
    for p in started:
        _stop(p)


def _listening_of(pids: set[int]) -> set[tuple[str, int]]:
    """(address, port) of the TCP sockets listening in the processes ``pids``."""
    import psutil

    found = set()
    for c in psutil.net_connections(kind="tcp"):
        if c.status == psutil.CONN_LISTEN and c.pid in pids:
            found.add((c.laddr.ip, c.laddr.port))
    return found


@LONG
def test_local_cluster_listens_on_loopback_only() -> None:
    """Every socket of the local cluster (scheduler, dashboard, workers, nannies and their
    dashboards) listens on 127.0.0.1: nothing of it is reachable from another machine."""
    import psutil

    from strideplan.sweep.execution import DASHBOARD_ADDRESS, _close, _connect

    client, cluster = _connect(None, 2, DASHBOARD_ADDRESS)
    try:
        me = psutil.Process()
        pids = {me.pid} | {c.pid for c in me.children(recursive=True)}
        listening = _listening_of(pids)
        info = client.scheduler_info()
        ports = {int(client.scheduler.address.rsplit(":", 1)[1]), info["services"]["dashboard"]}
        for address, w in info["workers"].items():
            ports |= {int(address.rsplit(":", 1)[1]), int(w["nanny"].rsplit(":", 1)[1])}
            ports |= {int(p) for p in w["services"].values()}
        assert len(ports) == 2 + 2 * 3  # the scheduler and its dashboard; each worker's three
        assert ports <= {port for _, port in listening}
        assert {ip for ip, _ in listening} == {"127.0.0.1"}
    finally:
        _close(client, cluster, interrupted=False)


# ------------------------------------------------------------------------------------------- TLS
@pytest.fixture(scope="module")
def certificates(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A certificate authority and certificates for 127.0.0.1 it signed (scheduler, worker,
    client), a client certificate of another authority, PEM files, made here."""
    import trustme

    d = tmp_path_factory.mktemp("tls")
    ca = trustme.CA()
    ca.cert_pem.write_to_path(str(d / "ca.pem"))
    files = {"ca": d / "ca.pem"}
    for name in ("scheduler", "worker", "client"):
        cert = ca.issue_cert("127.0.0.1", "localhost")
        cert.cert_chain_pems[0].write_to_path(str(d / f"{name}-cert.pem"))
        cert.private_key_pem.write_to_path(str(d / f"{name}-key.pem"))
        files[f"{name}-cert"] = d / f"{name}-cert.pem"
        files[f"{name}-key"] = d / f"{name}-key.pem"
    other = trustme.CA().issue_cert("127.0.0.1")
    other.private_key_and_cert_chain_pem.write_to_path(str(d / "stranger.pem"))
    files["stranger"] = d / "stranger.pem"
    return files


def _tls_args(files: dict[str, Path], who: str) -> list[str]:
    return [
        "--tls-ca-file",
        str(files["ca"]),
        "--tls-cert",
        str(files[f"{who}-cert"]),
        "--tls-key",
        str(files[f"{who}-key"]),
    ]


@LONG
def test_tls_sweep_matches_a_serial_run(
    certificates: dict[str, Path],
    processes: list[subprocess.Popen[bytes]],
    tmp_path: Path,
) -> None:
    """A TLS scheduler and worker: the sweep with the client's certificate gives the serial
    run's rows to the bit; a client certificate of another authority, or none, is refused
    with one line (exit 2) and writes nothing."""
    sched, address = _scheduler(
        tmp_path, "--protocol", "tls", *_tls_args(certificates, "scheduler")
    )
    processes.append(sched)
    assert address.startswith("tls://127.0.0.1:")
    processes.append(_worker(address, *_tls_args(certificates, "worker")))
    cfg = _config(tmp_path)
    base = ["sweep", str(cfg), "--no-progress", "--scheduler", address, "--connect-timeout", "30"]
    stranger = _cli(*base, "--tls-ca-file", str(certificates["ca"]), "--tls-cert",
                    str(certificates["stranger"]))  # fmt: skip
    assert stranger.returncode == 2, stranger.stderr
    assert len(stranger.stderr.strip().splitlines()) == 1, stranger.stderr
    assert f"cannot reach a Dask scheduler at {address!r}" in stranger.stderr
    bare = _cli(*base)
    assert bare.returncode == 2, bare.stderr
    assert len(bare.stderr.strip().splitlines()) == 1, bare.stderr
    assert "--tls-ca-file, --tls-cert, --tls-key" in bare.stderr
    assert not (tmp_path / "out").exists()

    done = _cli(*base, *_tls_args(certificates, "client"))
    assert done.returncode == 0, done.stderr
    assert "designs: 64 (0 already written, 64 computed" in done.stdout
    serial = _rows(_serial(tmp_path / "serial").path)
    rows = _rows(tmp_path / "out")
    assert rows.keys() == serial.keys()
    assert all(_same_bits(rows[h], serial[h]) for h in rows)


def test_tls_options_are_checked_before_any_work(
    capsys: pytest.CaptureFixture[str], certificates: dict[str, Path], tmp_path: Path
) -> None:
    cfg = _config(tmp_path)
    ca, cert = str(certificates["ca"]), str(certificates["client-cert"])
    cases = [
        (["--scheduler", "tls://127.0.0.1:1"], "speaks TLS"),
        (["--tls-ca-file", ca, "--tls-cert", cert], "for a scheduler given as --scheduler tls://"),
        (
            ["--scheduler", "tcp://127.0.0.1:1", "--tls-ca-file", ca, "--tls-cert", cert],
            "for a scheduler given as --scheduler tls://",
        ),
        (["--scheduler", "tls://127.0.0.1:1", "--tls-cert", cert], "give both"),
        (
            ["--scheduler", "tls://127.0.0.1:1", "--tls-ca-file", ca, "--tls-cert", ca + ".none"],
            "--tls-cert: no such file",
        ),
        (
            ["--scheduler", "tls://127.0.0.1:1", "--tls-ca-file", cert, "--tls-cert", ca],
            "cannot load the TLS files",
        ),
        (["--scheduler", "tcp://127.0.0.1:1", "--connect-timeout", "0"], "--connect-timeout"),
    ]
    for args, message in cases:
        code, _, err = _run_bounded(capsys, ["sweep", str(cfg), "--no-progress", *args], 60)
        assert code == 2, (args, err)
        assert err.startswith("strideplan sweep: error:"), err
        assert message in err, (args, err)
        assert len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "out").exists()


# ------------------------------------------------------------------- ports that are not Dask's
@pytest.fixture
def silent_port() -> Iterator[int]:
    """A port on 127.0.0.1 whose listener accepts connections and never sends a byte."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    server.settimeout(0.2)
    accepted: list[socket.socket] = []
    stop = threading.Event()

    def accept() -> None:
        while not stop.is_set():
            try:
                accepted.append(server.accept()[0])
            except TimeoutError:
                continue
            except OSError:
                return

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    try:
        yield server.getsockname()[1]
    finally:
        stop.set()
        thread.join(5)
        for c in accepted:
            c.close()
        server.close()


@pytest.fixture
def http_port() -> Iterator[int]:
    """A port on 127.0.0.1 with an HTTP server (as the dashboard's 8787 next to the 8786)."""

    class Quiet(http.server.BaseHTTPRequestHandler):
        def log_message(self, format: str, *args: Any) -> None:
            """No request log on stderr."""

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield server.server_address[1]
    finally:
        server.shutdown()
        server.server_close()
        thread.join(5)


@pytest.mark.parametrize("kind", ["silent", "http"])
def test_a_port_that_is_not_a_scheduler_is_a_bounded_clear_error(
    capsys: pytest.CaptureFixture[str], request: pytest.FixtureRequest, tmp_path: Path, kind: str
) -> None:
    """A listener that accepts and never answers, or an HTTP server: exit 2 with one line
    within --connect-timeout (a run still going after a minute fails the test)."""
    port = request.getfixturevalue(f"{kind}_port")
    address = f"tcp://127.0.0.1:{port}"
    cfg = _config(tmp_path)
    argv = ["sweep", str(cfg), "--no-progress", "--scheduler", address, "--connect-timeout", "1"]
    code, _, err = _run_bounded(capsys, argv, timeout=60)
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1, err
    assert f"cannot reach a Dask scheduler at {address!r} within 1 s" in err
    assert "port 8786 by default" in err
    assert not (tmp_path / "out").exists()


@LONG
def test_a_dask_port_that_is_not_the_scheduler_is_a_bounded_clear_error(
    capsys: pytest.CaptureFixture[str],
    processes: list[subprocess.Popen[bytes]],
    tmp_path: Path,
) -> None:
    """The ports beside a running scheduler: its dashboard (HTTP) and a worker (Dask, but not a
    scheduler) are each refused with one line, exit 2, within --connect-timeout."""
    sched, address = _scheduler(tmp_path, dashboard=True)
    processes.append(sched)
    processes.append(_worker(address))
    from dask.distributed import Client

    with Client(address, timeout=30) as c:
        c.wait_for_workers(1, timeout=60)
        worker = next(iter(c.scheduler_info()["workers"]))
    services = json.loads((tmp_path / "scheduler.json").read_text())["services"]
    dashboard = f"tcp://127.0.0.1:{services['dashboard']}"
    cfg = _config(tmp_path)
    for wrong, why in ((dashboard, "no Dask scheduler answered"), (worker, "not a Dask scheduler")):
        argv = ["sweep", str(cfg), "--no-progress", "--scheduler", wrong, "--connect-timeout", "2"]
        code, _, err = _run_bounded(capsys, argv, timeout=60)
        assert code == 2, err
        assert len(err.strip().splitlines()) == 1, err
        assert f"cannot reach a Dask scheduler at {wrong!r} within 2 s" in err
        assert why in err
    assert not (tmp_path / "out").exists()


# ------------------------------------------------------------------------ a scheduler that dies
#: Force maps (tens of ms per design): a few seconds of work for one worker after its first
#: chunks, so the kill lands mid-sweep.
SLOW_CONFIG = """
[sweep]
sampling = "sobol"
n = {n}
[parameters]
point_mass = [0.0, 0.2]
"gear.knee" = [5.8, 9.0]
[metrics]
names = ["leg_mass", "force_map"]
speeds = [2.0]
grid = [40, 40]
n_configs = 40
[output]
path = "out"
chunk_size = 4
"""


@LONG
def test_scheduler_killed_mid_sweep_is_one_line_and_keeps_the_chunks(
    capsys: pytest.CaptureFixture[str],
    processes: list[subprocess.Popen[bytes]],
    tmp_path: Path,
) -> None:
    """SIGKILL to the scheduler once chunks are written: the client exits 2 with one line
    naming the lost scheduler, no traceback; the chunks stay and a rerun computes the rest."""
    sched, address = _scheduler(tmp_path)
    processes.append(sched)
    processes.append(_worker(address))
    n = 512
    cfg = tmp_path / "sweep.toml"
    cfg.write_text(SLOW_CONFIG.format(n=n))
    out = tmp_path / "out"
    client = subprocess.Popen(
        [sys.executable, "-m", "strideplan", "sweep", str(cfg), "--no-progress",
         "--scheduler", address, "--connect-timeout", "30"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + BOUND
        while not any(out.glob("part-*.parquet")) and client.poll() is None:
            assert time.monotonic() < deadline, "no chunk written"
            time.sleep(0.01)
        os.kill(sched.pid, signal.SIGKILL)
        _, err = client.communicate(timeout=BOUND)
    finally:
        if client.poll() is None:
            client.kill()
            client.wait(10)
    assert client.returncode == 2, err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err
    assert f"the Dask scheduler at {address!r} stopped answering mid-sweep" in err
    kept = sweep.execution.read_hashes(out)
    assert 0 < len(kept) < n
    code, rerun, err = _run(capsys, ["sweep", str(cfg), "--serial", "--no-progress"])
    assert code == 0, err
    assert f"designs: {n} ({len(kept)} already written, {n - len(kept)} computed" in rerun
    assert len(sweep.read_results(out)) == n


# ------------------------------------------------------------------------ chunks on a resume
def _parts(path: Path) -> list[Path]:
    return sorted(path.glob("part-*.parquet"))


def _bad_chunks(out: Path) -> dict[str, bytes]:
    """Spoil four of the dataset's chunk files, each its own way; their names and old bytes."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    parts = _parts(out)
    assert len(parts) >= 6
    spoiled = {}
    truncated, empty, foreign, forged, edited = parts[:5]
    data = truncated.read_bytes()
    truncated.write_bytes(data[: len(data) // 2])  # cut short
    empty.write_bytes(b"")
    pq.write_table(pa.table({"a": [1, 2]}), foreign)  # valid Parquet of something else
    # Valid Parquet with the sweep's columns, one row's parameter changed under its hash.
    table = pq.read_table(forged)
    col = table.column_names.index("point_mass")
    values = table.column("point_mass").to_pylist()
    values[0] = 0.123
    pq.write_table(table.set_column(col, table.schema.field(col), pa.array(values)), forged)
    # Valid rows of these designs, but written with other settings (another sweep's chunk).
    table = pq.read_table(edited)
    meta = dict(table.schema.metadata or {})
    meta[b"strideplan.sweep"] = b"0" * 64
    pq.write_table(table.replace_schema_metadata(meta), edited)
    for p in (truncated, empty, foreign, forged, edited):
        spoiled[p.name] = p.read_bytes()
    return spoiled


def test_resume_sets_unsound_chunks_aside_and_recomputes_them(tmp_path: Path) -> None:
    out = tmp_path / "d"
    _serial(out)
    want = _rows(out)
    spoiled = _bad_chunks(out)
    # A sound chunk of a version that recorded no fingerprint is still trusted.
    import pyarrow.parquet as pq

    old = _parts(out)[-1]
    assert old.name not in spoiled
    pq.write_table(pq.read_table(old).replace_schema_metadata(None), old)
    with pytest.raises(SweepDatasetError, match="cannot read the chunk"):
        sweep.read_results(out)  # named, not a pyarrow traceback
    warned: list[str] = []
    space = _space()
    rep = sweep.run(
        space,
        space.sample(64, "sobol"),
        CHEAP,
        out,
        scheduler="serial",
        settings=SETTINGS,
        chunk_size=8,
        progress=False,
        on_warning=warned.append,
    )
    assert len(warned) == len(spoiled) == 5
    for name, data in spoiled.items():  # renamed aside, not deleted, and said so in one line
        line = next(w for w in warned if name in w)
        assert "\n" not in line
        assert f"set aside as _bad-{name}" in line
        assert (out / f"_bad-{name}").read_bytes() == data
    assert "not a readable Parquet file" in next(w for w in warned if "row 0" not in w)
    assert any("its columns are not this sweep's" in w for w in warned)
    assert any("hash is not that of its parameter values" in w for w in warned)
    assert any("written by another sweep" in w for w in warned)
    assert rep.n_computed == 64 - rep.n_skipped == 5 * 8
    rows = _rows(out)
    assert rows.keys() == want.keys()
    assert all(_same_bits(rows[h], want[h]) for h in rows)
    assert old.is_file()
    # The set-aside files are not part of the dataset for standard readers either.
    assert pq.read_table(out).num_rows == 64


def test_cli_resume_warns_one_line_per_unsound_chunk(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    cfg = _config(tmp_path)
    code, _, err = _run(capsys, ["sweep", str(cfg), "--serial", "--no-progress"])
    assert code == 0, err
    out = tmp_path / "out"
    first = _parts(out)[0]
    first.write_bytes(first.read_bytes()[:100])
    (out / "part-0000000000000000.parquet").write_text("not parquet\n")
    code, stdout, err = _run(capsys, ["sweep", str(cfg), "--serial", "--no-progress"])
    assert code == 0, err
    lines = err.strip().splitlines()
    assert len(lines) == 2, err
    assert all(line.startswith("strideplan sweep: warning: the chunk ") for line in lines)
    assert "designs: 64 (56 already written, 8 computed" in stdout
    assert (out / f"_bad-{first.name}").is_file()
    assert (out / "_bad-part-0000000000000000.parquet").is_file()
    assert len(sweep.read_results(out)) == 64
    # A second set-aside of the same name keeps the first.
    (out / "part-0000000000000000.parquet").write_text("not parquet either\n")
    code, _, err = _run(capsys, ["sweep", str(cfg), "--serial", "--no-progress"])
    assert code == 0, err
    assert (out / "_bad-part-0000000000000000.parquet").read_text() == "not parquet\n"
    assert (out / "_bad-part-0000000000000000.1.parquet").read_text() == "not parquet either\n"


# ---------------------------------------------------------------------------- limits, figures
@pytest.mark.parametrize(
    ("edit", "limit_args", "key", "limit"),
    [
        (("n = 64", "n = 1_000_001"), [], "sweep.n", "MAX_DESIGNS"),
        (("n = 64", "n = 65"), ["--max-designs", "64"], "sweep.n", "MAX_DESIGNS"),
        (
            ('sampling = "sobol"', 'sampling = "grid"\npoints = 1001'),
            [],
            "the grid of [parameters]",
            "MAX_DESIGNS",
        ),
        (
            ('sampling = "sobol"', 'sampling = "grid"\npoints = 15'),
            ["--max-designs", "3000"],
            "the grid of [parameters]",
            "MAX_DESIGNS",
        ),
        (("[metrics]", "[metrics]\nn_configs = 100_001"), [], "metrics.n_configs", "MAX_CONFIGS"),
        (("[metrics]", "[metrics]\ngrid = [2001, 2000]"), [], "metrics.grid", "MAX_FORCE_CELLS"),
        (
            ("[metrics]", "[metrics]\ngrid = [11, 10]"),
            ["--max-cells", "100"],
            "metrics.grid",
            "MAX_FORCE_CELLS",
        ),
    ],
    ids=["n", "n_option", "grid", "grid_option", "n_configs", "force_grid", "force_grid_option"],
)
def test_a_sweep_over_a_limit_is_refused_before_sampling(
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    tmp_path: Path,
    edit: tuple[str, str],
    limit_args: list[str],
    key: str,
    limit: str,
) -> None:
    body = CONFIG.format(n=64, chunk=8)
    assert edit[0] in body
    body = body.replace(*edit)
    cfg = tmp_path / "sweep.toml"
    cfg.write_text(body)

    def no_sampling(*_: Any, **__: Any) -> None:
        raise AssertionError("designs sampled before the limit was checked")

    monkeypatch.setattr(sweep.DesignSpace, "sample", no_sampling)
    code, out, err = _run(capsys, ["sweep", str(cfg), "--serial", *limit_args])
    assert code == 2, err
    assert out == ""
    assert err.startswith(f"strideplan sweep: error: {key}: ")
    assert f"({limit})" in err
    assert "exceed the limit of" in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()
    with pytest.raises(SizeLimitError, match=limit):
        sweep.parse_config(
            sweep.config.tomllib.loads(body),
            tmp_path,
            **{"max_designs": int(limit_args[1]), "max_cells": int(limit_args[1])}
            if limit_args
            else {},
        )


def test_limits_are_the_documented_ones() -> None:
    from strideplan.cli.legs import MAX_CONFIGS, MAX_GRID_CELLS

    assert sweep.config.MAX_DESIGNS == 1_000_000
    assert sweep.config.MAX_FORCE_CELLS == MAX_GRID_CELLS  # as strideplan forcemap's
    assert sweep.config.MAX_CONFIGS == MAX_CONFIGS
    text = " ".join(
        (Path(__file__).resolve().parents[2] / "docs" / "sweeps.md").read_text().split()
    )
    for figure in ("1,000,000 designs", "4,000,000 cells", "100,000 workspace configurations"):
        assert figure in text


def test_figure_is_not_overwritten_without_force(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    cfg = _config(tmp_path, n=16, extra='figure = "front.png"\n[pareto]\nleg_mass = "min"\n')
    fig = tmp_path / "front.png"
    fig.write_bytes(b"a figure someone kept")
    code, out, err = _run(capsys, ["sweep", str(cfg), "--serial", "--no-progress"])
    assert code == 2
    assert out == ""
    assert "front.png' exists; pass --force to replace it" in err
    assert "[output] figure" in err
    assert len(err.strip().splitlines()) == 1
    assert fig.read_bytes() == b"a figure someone kept"
    assert not (tmp_path / "out").exists()  # refused before any work
    code, out, err = _run(capsys, ["sweep", str(cfg), "--serial", "--no-progress", "--force"])
    assert code == 0, err
    assert fig.read_bytes().startswith(b"\x89PNG")
