"""Design-space sweeps on Dask (strideplan.sweep): spaces, metrics, execution, results.

Checked against: the studies' own design variants (a sweep design is the leg ``add_point_mass``,
``regear_knee`` and ``lengthen_link`` build), closed forms (the apparent mass at the foot of a leg
whose mass sits at the foot; the gallop's steady winding temperature, eq. 4.2/4.3), a brute-force
Pareto filter, :func:`strideplan.studies.compare_designs` (the thesis's comparisons as slices of a
sweep, to its printed digits), and a serial run (a real ``dask scheduler`` and ``dask worker``
processes on 127.0.0.1 give the same rows to the bit, also when a worker is SIGKILLed mid-sweep,
and a client killed mid-sweep leaves a dataset whose rerun computes only what is missing).
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import cloudpickle
import numpy as np
import pytest

import strideplan as sp
from strideplan import studies, sweep
from strideplan.cli import main
from strideplan.errors import SweepConfigError
from strideplan.sweep.metrics import Metric, Settings

# Sweeps across worker processes, a scheduler and the dashboard (process start-ups, seconds each):
# the ``long`` tests, which CI runs in its own step (``pytest -m long``, pyproject.toml).
LONG = pytest.mark.long

CHEAP = ["leg_mass", "foot_inertia"]
#: Designs of the sweeps on several processes, and their chunk size: 64 chunks, so a worker or a
#: client killed after the first chunks leaves most of the sweep to do.
N_PROCESS = 512
CHUNK = 8

# The workers unpickle this module's test metric by value: they cannot import a test module.
cloudpickle.register_pickle_by_value(sys.modules[__name__])


def _space(**extra: Any) -> sweep.DesignSpace:
    return sweep.DesignSpace(
        [
            sweep.Parameter("point_mass", 0.0, 0.2),
            sweep.Parameter("length.radius", 0.26, 0.38),
            sweep.Parameter("com.radius", 0.10, 0.30),
            sweep.Parameter("gear.knee", 4.0, 9.0),
            # Up to 0.62 m: above the leg's reach some designs have no stride (invalid).
            sweep.Parameter("shoulder_height", 0.30, 0.62),
        ],
        **extra,
    )


def _fails_on_heavy(leg: sp.Leg, ctx: sweep.Context) -> dict[str, float]:
    """A metric that raises for the heavier designs (the sweep must record it and go on)."""
    if float(ctx.design.values["point_mass"]) > 0.17:
        raise RuntimeError("heavy design")
    return {"fails_on_heavy": leg.mass}


FAILING = Metric("fails_on_heavy", _fails_on_heavy, lambda _s: ["fails_on_heavy"])


def _rows(path: Path) -> dict[str, dict[str, Any]]:
    rows = sweep.read_results(path).rows()
    out = {r["hash"]: r for r in rows}
    assert len(out) == len(rows)
    return out


def _same_bits(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """Equal rows: the same keys, text, and float bits (NaN included)."""
    if a.keys() != b.keys():
        return False
    for k, va in a.items():
        vb = b[k]
        if isinstance(va, float):
            if np.float64(va).tobytes() != np.float64(vb).tobytes():
                print(f"{k}: {va!r} != {vb!r}")
                return False
        elif va != vb:
            print(f"{k}: {va!r} != {vb!r}")
            return False
    return True


# --------------------------------------------------------------------------------------- space
def test_space_sampling_and_hash() -> None:
    space = _space()
    grid = space.grid()
    assert len(grid) == 5**5
    sob = space.sample(1000, "sobol", seed=3)
    assert len(sob) == 1000
    for p in space:
        col = np.array([d.values[p.name] for d in sob])
        assert p.lo <= col.min()
        assert col.max() <= p.hi
        # A low-discrepancy sequence fills each axis: every tenth of the range is hit.
        assert len(np.unique(np.floor((col - p.lo) / (p.hi - p.lo) * 10))) == 10
    again = _space().sample(1000, "sobol", seed=3)
    assert [d.hash for d in sob] == [d.hash for d in again]
    assert len({d.hash for d in sob}) == 1000
    hal = space.sample(50, "halton", seed=1)
    assert {d.hash for d in hal}.isdisjoint(d.hash for d in sob)
    motors = sweep.DesignSpace([sweep.Parameter("motor", values=("HT05001", "HT05001-w0.8"))])
    assert {d.values["motor"] for d in motors.sample(16, "sobol")} == {"HT05001", "HT05001-w0.8"}


def test_designs_are_the_studies_variants() -> None:
    front = sp.Leg.front()
    space = sweep.DesignSpace(
        [
            sweep.Parameter("point_mass", values=(0.0, 0.1)),
            sweep.Parameter("gear.knee", values=(5.8, 7.0)),
        ]
    )
    for d in space.grid():
        leg, _, height = sweep.build_leg(space, d)
        want = front
        if d.values["point_mass"] > 0:
            want = studies.add_point_mass(want, 0.1)
        want = studies.regear_knee(want, float(d.values["gear.knee"]))
        got, exp = leg.to_dict(), want.to_dict()
        assert got.pop("name") != exp.pop("name")
        assert got == exp
        assert height == 0.45
    one = sweep.DesignSpace([sweep.Parameter("length.radius", values=(0.33,))])
    leg, _, _ = sweep.build_leg(one, one.grid()[0])
    ref = studies.lengthen_link(front, 1, 0.01)
    for a, b in zip(leg.links, ref.links, strict=True):
        assert a.length == pytest.approx(b.length, rel=1e-15)
        assert a.inertia == pytest.approx(b.inertia, rel=1e-14)


def test_invalid_designs_are_recorded_with_the_reason() -> None:
    space = sweep.DesignSpace(
        [
            sweep.Parameter("com.radius", values=(0.16, 0.5)),
            sweep.Parameter("shoulder_height", values=(0.45, 0.7)),
        ]
    )
    rows = {
        (d.values["com.radius"], d.values["shoulder_height"]): sweep.evaluate(
            d, space, sweep.metrics.resolve_metrics(CHEAP), Settings()
        )
        for d in space.grid()
    }
    assert rows[(0.16, 0.45)]["status"] == "ok"
    assert rows[(0.5, 0.45)]["status"] == "invalid"
    assert "outside the link" in rows[(0.5, 0.45)]["error"]
    assert rows[(0.16, 0.7)]["status"] == "invalid"
    assert "shoulder height 0.7 m" in rows[(0.16, 0.7)]["error"]
    assert math.isnan(rows[(0.16, 0.7)]["leg_mass"])


# ------------------------------------------------------------------------------------- metrics
def test_foot_inertia_closed_form() -> None:
    """All the mass at the foot and no drive inertia: the leg weighs ``m`` at the foot in every
    direction (``M = J^T m J``, so ``(J M^-1 J^T)^-1 = m I``)."""
    front = sp.Leg.front()
    m = 0.37
    leg = front.replace(
        links=[
            sp.Link("humerus", 0.24, 0.12, 0.0, 0.0),
            sp.Link("radius", 0.32, 0.32, m, 0.0),
        ],
        drive_inertia=(0.0, 0.0),
    )
    space = sweep.DesignSpace([sweep.Parameter("shoulder_height", values=(0.40, 0.5))], base=leg)
    for d in space.grid():
        row = sweep.evaluate(d, space, sweep.metrics.resolve_metrics(CHEAP), Settings())
        assert row["status"] == "ok", row["error"]
        assert row["foot_mass_x"] == pytest.approx(m, rel=1e-12)
        assert row["foot_mass_y"] == pytest.approx(m, rel=1e-12)
        assert row["leg_mass"] == pytest.approx(m)


def test_gallop_temperature_closed_form() -> None:
    """After 300 s (8.4 time constants) the winding sits at the periodic steady state: the mean
    rise ``I_rms^2 R / H`` (eq. 4.3) within the stride's ripple; the current, so the rise's square
    root, scales with 1 / gear ratio."""
    space = sweep.DesignSpace([sweep.Parameter("gear.knee", values=(5.8, 7.0, 4.0))])
    ht = sp.MotorThermal.ht05001()
    rows = [
        sweep.evaluate(d, space, sweep.metrics.resolve_metrics(["gallop_temperature"]), Settings())
        for d in space.grid()
    ]
    for row, ratio in zip(rows[:2], (5.8, 7.0), strict=True):
        peak = 23.2 * 5.8 / (ht.kt * ratio)
        rms = sp.half_sine_rms(peak, 0.065, 0.390)
        mean = ht.T_ambient + rms**2 * ht.R / ht.H
        assert row["gallop_temperature_knee"] == pytest.approx(mean, abs=0.5)
        assert row["gallop_temperature"] == max(
            row["gallop_temperature_knee"], row["gallop_temperature_shoulder"]
        )
    # At 4:1 the knee would need 100.7 A, above the 69.5 A demagnetisation current: invalid.
    assert rows[2]["status"] == "invalid"
    assert "demagnetisation" in rows[2]["error"]


def test_bus_voltage_is_the_voltage_study() -> None:
    """The base design's bus voltage equals ``voltage_study``'s for the thesis's drives (same
    gallop, table and planner; Supply.thesis), to the bit; another knee gear changes it."""
    from strideplan.voltage import voltage_study

    speeds = (3.0, 4.0)
    space = sweep.DesignSpace([sweep.Parameter("gear.knee", values=(5.8, 7.0))])
    metrics = sweep.metrics.resolve_metrics(["bus_voltage"])
    rows = [sweep.evaluate(d, space, metrics, Settings(speeds=speeds)) for d in space.grid()]
    study = voltage_study(sp.Leg.front(), speeds, height=0.45)
    for v, ref in zip(speeds, study.rows, strict=True):
        assert ref["feasible"]
        assert rows[0][f"bus_voltage_v{v:g}"] == ref["v_required"]
        assert 5.0 < rows[1][f"bus_voltage_v{v:g}"] != ref["v_required"]


def test_example_config_is_valid() -> None:
    cfg = sweep.load_config(Path(__file__).resolve().parents[2] / "examples" / "sweep_front.toml")
    assert len(cfg.designs) == 64
    assert cfg.space.names == [
        "length.radius",
        "point_mass",
        "gear.knee",
        "motor",
        "shoulder_height",
    ]
    assert [m.name for m in cfg.metrics] == [
        "leg_mass",
        "foot_inertia",
        "force_map",
        "top_speed",
        "gallop_temperature",
    ]
    assert set(cfg.pareto) == {"propulsive_area_v5", "top_speed", "leg_mass"}


def test_metric_registry() -> None:
    assert {"leg_mass", "foot_inertia", "force_map", "top_speed", "gallop_temperature"} <= set(
        sweep.METRICS
    )

    @sweep.register_metric("test_total_length", columns=["test_total_length"])
    def _length(leg: sp.Leg, ctx: sweep.Context) -> dict[str, float]:
        return {"test_total_length": sum(lk.length for lk in leg.links)}

    try:
        space = sweep.DesignSpace([sweep.Parameter("length.radius", values=(0.30, 0.34))])
        rows = [
            sweep.evaluate(
                d, space, sweep.metrics.resolve_metrics(["test_total_length"]), Settings()
            )
            for d in space.grid()
        ]
        assert [r["test_total_length"] for r in rows] == pytest.approx([0.54, 0.58])
    finally:
        del sweep.METRICS["test_total_length"]
    with pytest.raises(SweepConfigError, match="unknown metric 'no_such'"):
        sweep.metrics.resolve_metrics(["no_such"])


# ------------------------------------------------------------------------------------- results
def test_pareto_mask_brute_force() -> None:
    rng = np.random.default_rng(7)
    v = rng.normal(size=(400, 3))
    v[::37, 1] = np.nan
    v[5] = v[6]  # equal rows: both kept or both dropped
    senses = ["min", "max", "min"]
    got = sweep.pareto_mask(v, senses)
    f = v * np.array([1.0, -1.0, 1.0])
    want = np.zeros(len(v), dtype=bool)
    for i in range(len(v)):
        if not np.all(np.isfinite(f[i])):
            continue
        dom = np.all(f <= f[i], axis=1) & np.any(f < f[i], axis=1)
        want[i] = not dom.any()
    np.testing.assert_array_equal(got, want)
    assert got[5] == got[6]


def _compare_line(row_a: dict[str, Any], row_b: dict[str, Any], rel: dict[str, Any]) -> list[str]:
    """The lines ``strideplan compare`` prints."""
    out = []
    for key in ("propulsive_area", "envelope_area", "Fby_max", "max_speed_estimate"):
        change = f"({100 * rel[key]:+.2f} %)" if math.isfinite(rel[key]) else "(no relative change)"
        out.append(f"{key:20s} {row_a[key]:12.6g} -> {row_b[key]:12.6g}  {change}")
    return out


@pytest.mark.parametrize(
    ("param", "values", "variant"),
    [
        ("point_mass", (0.0, 0.1), lambda leg: studies.add_point_mass(leg, 0.1)),
        ("gear.knee", (5.8, 7.0), lambda leg: studies.regear_knee(leg, 7.0)),
        ("length.radius", (0.32, 0.33), lambda leg: studies.lengthen_link(leg, 1, 0.01)),
    ],
    ids=["+100g_near_foot", "knee_7to1", "radius_+1cm"],
)
def test_thesis_comparisons_are_sweep_slices(
    tmp_path: Path, param: str, values: tuple[float, float], variant: Any
) -> None:
    front = sp.Leg.front()
    kw = {"n_configs": 150, "grid": (150, 150)}
    st = studies.compare_designs(front, variant(front), velocity=2.0, progress=False, **kw)
    fm = st.maps[0]  # the common grid compare_designs chose for the pair
    settings = Settings(
        speeds=(2.0,),
        grid=kw["grid"],
        n_configs=kw["n_configs"],
        fx_range=(float(fm.fx[0]), float(fm.fx[-1])),
        fy_range=(float(fm.fy[0]), float(fm.fy[-1])),
    )
    space = sweep.DesignSpace([sweep.Parameter(param, values=values)])
    sweep.run(
        space,
        space.grid(),
        ["force_map", "top_speed"],
        tmp_path / "cmp",
        settings=settings,
        scheduler="serial",
        progress=False,
    )
    res = sweep.read_results(tmp_path / "cmp")
    rows = res.compare({param: values[0]}, {param: values[1]})
    assert _compare_line(rows[0], rows[1], rows[3]) == _compare_line(*st.rows[:2], st.rows[3])
    for k in ("propulsive_area", "envelope_area", "Fby_max", "max_speed_estimate"):
        assert rows[1][k] == pytest.approx(st.rows[1][k], rel=1e-12)


def test_sensitivity_and_figures(tmp_path: Path) -> None:
    space = sweep.DesignSpace(
        [sweep.Parameter("point_mass", 0.0, 0.2), sweep.Parameter("length.radius", 0.28, 0.36)]
    )
    sweep.run(
        space,
        space.sample(48, "sobol"),
        CHEAP,
        tmp_path / "s",
        scheduler="serial",
        settings=Settings(fx_range=(-1, 1), fy_range=(-1, 1)),
        progress=False,
    )
    res = sweep.read_results(tmp_path / "s")
    assert len(res) == 48
    sens = res.sensitivity()
    # The leg's mass grows with the point mass alone (the radius keeps its mass when stretched).
    assert sens["leg_mass"]["point_mass"] == pytest.approx(1.0)
    assert (
        math.isnan(sens["leg_mass"]["length.radius"])
        or abs(sens["leg_mass"]["length.radius"]) < 0.3
    )
    assert sens["foot_mass_y"]["point_mass"] > 0.9
    front = res.pareto({"leg_mass": "min", "foot_mass_y": "max"})
    assert 1 <= len(front) < len(res)
    from strideplan.plot.sweep import plot_parallel, plot_scatter_matrix

    cols = ["point_mass", "length.radius", "leg_mass", "foot_mass_y"]
    fig = plot_parallel(res, cols, front=front, path=tmp_path / "par.svg")
    (ax,) = fig.axes
    by_gid = {c.get_gid(): c for c in ax.collections}
    assert len(by_gid["pareto"].get_segments()) == len(front)
    assert len(by_gid["designs"].get_segments()) == len(res) - len(front)
    assert (tmp_path / "par.svg").stat().st_size > 0
    fig = plot_scatter_matrix(res, cols, front=front, path=tmp_path / "sm.png")
    assert sum(ax.get_visible() for ax in fig.axes) == 10
    assert (tmp_path / "sm.png").stat().st_size > 0


# ----------------------------------------------------------------------------- real processes
def _spawn(*args: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-m", *args],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )


def _worker(scheduler_file: Path) -> subprocess.Popen[bytes]:
    return _spawn(
        "distributed.cli.dask_worker",
        "--scheduler-file",
        str(scheduler_file),
        "--nthreads",
        "1",
        "--no-nanny",
        "--no-dashboard",
        "--dashboard-address",  # on 127.0.0.1 should it start all the same (Dask 2026.11 does)
        "127.0.0.1:0",
        "--host",
        "127.0.0.1",
        "--death-timeout",
        "60",
    )


def _stop(p: subprocess.Popen[bytes]) -> None:
    if p.poll() is None:
        p.terminate()
        try:
            p.wait(10)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(10)


def _wait_workers(address: str, n: int) -> None:
    from dask.distributed import Client

    with Client(address, timeout=20) as c:
        c.wait_for_workers(n, timeout=60)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Any]]:
    """A ``dask scheduler`` and two ``dask worker`` processes on 127.0.0.1."""
    d = tmp_path_factory.mktemp("dask")
    sfile = d / "scheduler.json"
    sched = _spawn(
        "distributed.cli.dask_scheduler",
        "--host",
        "127.0.0.1",
        "--port",
        "0",
        "--no-dashboard",
        "--dashboard-address",  # as the workers'
        "127.0.0.1:0",
        "--scheduler-file",
        str(sfile),
    )
    workers: list[subprocess.Popen[bytes]] = []
    try:
        deadline = time.monotonic() + 60
        while not sfile.is_file() and time.monotonic() < deadline:
            time.sleep(0.05)
        import json

        time.sleep(0.1)
        address = json.loads(sfile.read_text())["address"]
        workers = [_worker(sfile) for _ in range(2)]
        _wait_workers(address, 2)
        yield {"address": address, "file": sfile, "workers": workers}
    finally:
        for w in workers:
            _stop(w)
        _stop(sched)


@pytest.fixture(scope="module")
def serial_rows(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, Any]]:
    out = tmp_path_factory.mktemp("serial") / "rows"
    space = _space()
    sweep.run(
        space,
        space.sample(N_PROCESS, "sobol"),
        [*CHEAP, FAILING],
        out,
        scheduler="serial",
        settings=Settings(fx_range=(-1, 1), fy_range=(-1, 1)),
        progress=False,
    )
    return _rows(out)


@LONG
def test_two_worker_processes_match_a_serial_run(
    cluster: dict[str, Any], serial_rows: dict[str, dict[str, Any]], tmp_path: Path
) -> None:
    space = _space()
    rep = sweep.run(
        space,
        space.sample(N_PROCESS, "sobol"),
        [*CHEAP, FAILING],
        tmp_path / "d",
        scheduler=cluster["address"],
        settings=Settings(fx_range=(-1, 1), fy_range=(-1, 1)),
        progress=False,
    )
    assert rep.workers == 2
    assert rep.n_computed == rep.n_designs == N_PROCESS
    assert rep.n_invalid > 0  # heights above the leg's reach
    assert rep.n_error > 0  # the failing metric
    assert rep.n_ok + rep.n_invalid + rep.n_error == N_PROCESS
    rows = _rows(tmp_path / "d")
    assert rows.keys() == serial_rows.keys()
    assert all(_same_bits(rows[h], serial_rows[h]) for h in rows)
    bad = next(r for r in rows.values() if r["status"] == "error")
    assert "fails_on_heavy: RuntimeError: heavy design" in bad["error"]
    assert bad["leg_mass"] == bad["leg_mass"]  # the other metrics of that design were computed


@LONG
def test_worker_killed_mid_sweep(
    cluster: dict[str, Any], serial_rows: dict[str, dict[str, Any]], tmp_path: Path
) -> None:
    victim = _worker(cluster["file"])
    _wait_workers(cluster["address"], 3)
    out = tmp_path / "k"
    killed: list[int] = []

    def kill_when_started() -> None:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not any(out.glob("part-*.parquet")):
            time.sleep(0.01)
        killed.append(len(list(out.glob("part-*.parquet"))))
        os.kill(victim.pid, signal.SIGKILL)

    t = threading.Thread(target=kill_when_started)
    t.start()
    space = _space()
    try:
        rep = sweep.run(
            space,
            space.sample(N_PROCESS, "sobol"),
            [*CHEAP, FAILING],
            out,
            scheduler=cluster["address"],
            settings=Settings(fx_range=(-1, 1), fy_range=(-1, 1)),
            chunk_size=CHUNK,
            progress=False,
        )
    finally:
        t.join()
        victim.wait(10)
    assert victim.returncode == -signal.SIGKILL
    assert 1 <= killed[0] < N_PROCESS // CHUNK  # killed while most chunks were still to do
    assert rep.n_computed == N_PROCESS
    hashes = [h for p in out.glob("part-*.parquet") for h in _part_hashes(p)]
    assert len(hashes) == len(set(hashes)) == N_PROCESS  # every design exactly once
    rows = _rows(out)
    assert all(_same_bits(rows[h], serial_rows[h]) for h in rows)


def _part_hashes(path: Path) -> list[str]:
    import pyarrow.parquet as pq

    out: list[str] = pq.read_table(path, columns=["hash"]).column("hash").to_pylist()
    return out


def _config(tmp_path: Path, body: str) -> Path:
    cfg = tmp_path / "sweep.toml"
    cfg.write_text(body)
    return cfg


CHEAP_CONFIG = f"""
[sweep]
sampling = "sobol"
n = {N_PROCESS}
[parameters]
point_mass = [0.0, 0.2]
"length.radius" = [0.26, 0.38]
"com.radius" = [0.10, 0.30]
"gear.knee" = [4.0, 9.0]
shoulder_height = [0.30, 0.62]
[metrics]
names = ["leg_mass", "foot_inertia"]
fx_range = [-1, 1]
fy_range = [-1, 1]
[output]
path = "out"
chunk_size = {CHUNK}
"""


@LONG
def test_client_killed_rerun_computes_only_the_rest(
    cluster: dict[str, Any], serial_rows: dict[str, dict[str, Any]], tmp_path: Path
) -> None:
    cfg = _config(tmp_path, CHEAP_CONFIG)
    out = tmp_path / "out"
    client = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "strideplan",
            "sweep",
            str(cfg),
            "--no-progress",
            "--scheduler",
            cluster["address"],
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(out.glob("part-*.parquet"))) < 3:
        time.sleep(0.01)
    client.send_signal(signal.SIGKILL)
    client.wait(10)
    before = set(sweep.execution.read_hashes(out))
    assert 0 < len(before) < N_PROCESS
    conf = sweep.load_config(cfg)
    rep = sweep.run(
        conf.space,
        conf.designs,
        conf.metrics,
        conf.out,
        settings=conf.settings,
        scheduler=cluster["address"],
        chunk_size=conf.chunk_size,
        progress=False,
    )
    assert rep.n_skipped == len(before)
    assert rep.n_computed == N_PROCESS - len(before)
    hashes = [h for p in out.glob("part-*.parquet") for h in _part_hashes(p)]
    assert len(hashes) == len(set(hashes)) == N_PROCESS
    rows = _rows(out)
    for h, r in rows.items():  # the same designs as the serial run, without its extra metric
        want = {k: v for k, v in serial_rows[h].items() if k != "fails_on_heavy"}
        if want["status"] == "error":  # failed only in the extra metric
            want |= {"status": "ok", "error": ""}
        assert _same_bits(r, want)


# ------------------------------------------------------------------------------------------ CLI
def _run(capsys: pytest.CaptureFixture[str], argv: list[str]) -> tuple[int, str, str]:
    try:
        code = main(argv)
    except SystemExit as exc:
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize(
    ("edit", "key"),
    [
        (("point_mass = [0.0, 0.2]", "wing_span = [0.0, 0.2]"), "'wing_span'"),
        (("point_mass = [0.0, 0.2]", "point_mass = [0.2, 0.2]"), "'point_mass'"),
        (("point_mass = [0.0, 0.2]", "point_mass = [0.2, 0.0]"), "'point_mass'"),
        (('names = ["leg_mass", "foot_inertia"]', 'names = ["leg_mass", "jump"]'), "'jump'"),
        (("[output]", "[outputs]"), "'outputs'"),
        (('"gear.knee" = [4.0, 9.0]', '"gear.knee" = {values = []}'), "'gear.knee'"),
    ],
    ids=[
        "unknown_parameter",
        "empty_range",
        "inverted_range",
        "unknown_metric",
        "unknown_section",
        "no_values",
    ],
)
def test_malformed_config_exits_2_naming_the_key(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, edit: tuple[str, str], key: str
) -> None:
    cfg = _config(tmp_path, CHEAP_CONFIG.replace(*edit))
    code, out, err = _run(capsys, ["sweep", str(cfg), "--serial"])
    assert code == 2
    assert out == ""
    assert err.startswith("strideplan sweep: error:")
    assert key in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()  # refused before any work


def test_unreachable_scheduler_is_a_quick_clear_error(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """A port where nothing listens: exit 2 naming the address and the wait, --connect-timeout
    (here 0.5 s, so the test does not wait the default's few seconds)."""
    import socket

    assert sweep.execution.CONNECT_TIMEOUT <= 10.0
    with socket.socket() as s:  # a free port: nothing listens there
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    cfg = _config(tmp_path, CHEAP_CONFIG)
    address = f"tcp://127.0.0.1:{port}"
    code, _, err = _run(
        capsys, ["sweep", str(cfg), "--scheduler", address, "--connect-timeout", "0.5"]
    )
    assert code == 2
    assert f"cannot reach a Dask scheduler at {address!r} within 0.5 s" in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_cli_sweep_json_is_all_of_stdout(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    body = CHEAP_CONFIG.replace(f"n = {N_PROCESS}", "n = 32") + '[pareto]\nleg_mass = "min"\n'
    cfg = _config(tmp_path, body)
    code, out, err = _run(capsys, ["sweep", str(cfg), "--serial", "--no-progress", "--json"])
    assert code == 0, err
    report = json.loads(out)  # stdout is the JSON alone; the header line went to stderr
    assert err.startswith("sweep: 32 designs")
    res = sweep.read_results(tmp_path / "out")
    assert report["designs"] == report["computed"] == len(res) == 32
    assert report["ok"] + report["invalid"] + report["error"] == 32
    assert report["ok"] == len(res.ok())
    front = res.pareto({"leg_mass": "min"})
    assert [d["hash"] for d in report["pareto"]["designs"]] == [r["hash"] for r in front.rows()]
    assert report["pareto"]["designs"][0]["leg_mass"] == pytest.approx(
        min(res.ok().column("leg_mass"))
    )
    assert report["results"] == str(tmp_path / "out")


def test_cli_sweep_end_to_end(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    body = CHEAP_CONFIG.replace(f"n = {N_PROCESS}", "n = 64") + (
        'figure = "front.png"\n[pareto]\nleg_mass = "min"\nfoot_mass_y = "max"\n'
    )
    cfg = _config(tmp_path, body)
    code, out, err = _run(capsys, ["sweep", str(cfg), "--serial", "--no-progress"])
    assert code == 0, err
    res = sweep.read_results(tmp_path / "out")
    assert len(res) == 64
    n_front = len(res.pareto({"leg_mass": "min", "foot_mass_y": "max"}))
    assert f"pareto set for leg_mass (min), foot_mass_y (max): {n_front} of" in out
    assert (tmp_path / "front.png").stat().st_size > 0
    # The rerun redraws the figure: --force replaces it.
    code, out, _ = _run(capsys, ["sweep", str(cfg), "--serial", "--no-progress", "--force"])
    assert code == 0
    assert "designs: 64 (64 already written, 0 computed" in out
    # Another sweep into the same folder is refused, not mixed in.
    cfg.write_text(body.replace("fx_range = [-1, 1]", "fx_range = [-2, 2]"))
    code, _, err = _run(capsys, ["sweep", str(cfg), "--serial", "--force"])
    assert code == 2
    assert "holds another sweep" in err


# ------------------------------------------------------------------- the dataset, standard tools
def test_dataset_reads_with_standard_tools_and_old_folders_resume(tmp_path: Path) -> None:
    """The folder is a Parquet dataset as it is: pyarrow and DuckDB read it whole (the metadata
    file's leading underscore makes them skip it); a folder of the older ``sweep.json`` reads
    and resumes, and the resume renames the file."""
    import duckdb
    import pyarrow.parquet as pq

    space = _space()
    designs = space.sample(64, "sobol")
    kw: dict[str, Any] = {
        "scheduler": "serial",
        "settings": Settings(fx_range=(-1, 1), fy_range=(-1, 1)),
        "progress": False,
    }
    out = tmp_path / "d"
    sweep.run(space, designs[:40], CHEAP, out, **kw)
    assert (out / "_sweep.json").is_file()
    res = sweep.read_results(out)
    table = pq.read_table(out)
    assert table.num_rows == len(res) == 40
    assert sorted(table.column("hash").to_pylist()) == sorted(res.column("hash").tolist())
    con = duckdb.connect()
    n, n_ok, mass = con.execute(
        "SELECT count(*), count(*) FILTER (WHERE status = 'ok'), "
        "sum(leg_mass) FILTER (WHERE status = 'ok') "
        f"FROM read_parquet('{out}/*.parquet')"
    ).fetchone()
    assert n == 40
    assert n_ok == len(res.ok())
    assert mass == pytest.approx(float(res.ok().column("leg_mass").sum()), rel=1e-12)

    (out / "_sweep.json").rename(out / "sweep.json")  # a folder written before the rename
    assert len(sweep.read_results(out)) == 40
    rep = sweep.run(space, designs, CHEAP, out, **kw)
    assert (rep.n_skipped, rep.n_computed) == (40, 24)
    assert not (out / "sweep.json").exists()
    assert pq.read_table(out).num_rows == len(sweep.read_results(out)) == 64


def test_first_chunks_are_small() -> None:
    """Default chunks start at FIRST_CHUNK designs per worker and double up to the chunk size:
    an interrupt early in a sweep keeps what is finished."""
    from strideplan.sweep.execution import FIRST_CHUNK, _chunks

    designs = _space().sample(200, "sobol")
    sizes = [len(c) for c in _chunks(designs, 16, 2)]
    assert sizes[:8] == [FIRST_CHUNK, FIRST_CHUNK, 4, 4, 8, 8, 16, 16]
    assert set(sizes[8:-1]) == {16}
    assert sum(sizes) == 200
    assert [len(c) for c in _chunks(designs, 64)] == [64, 64, 64, 8]  # a chunk size as given
    assert [d.hash for c in _chunks(designs, 16, 2) for d in c] == [d.hash for d in designs]


# ----------------------------------------------------------------------------- Ctrl-C, dashboard
#: About 2 s of work for two workers after the first chunk: the interrupt lands mid-sweep.
INTERRUPT_CONFIG = """
[sweep]
sampling = "sobol"
n = 256
[parameters]
point_mass = [0.0, 0.2]
"gear.knee" = [5.8, 9.0]
[metrics]
names = ["leg_mass", "foot_inertia", "force_map"]
speeds = [2.0]
grid = [40, 40]
n_configs = 40
[output]
path = "out"
"""


@LONG
def test_ctrl_c_exits_130_with_one_line_and_keeps_the_finished_rows(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """SIGINT to the whole process group (what Ctrl-C at a terminal sends, workers included)
    after the first chunk is written: exit 130, one line on stderr and no worker traceback;
    the finished chunks stay, and a rerun (here, in this process) computes only the rest."""
    cfg = _config(tmp_path, INTERRUPT_CONFIG)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "strideplan", "sweep", str(cfg), "--no-progress"]
    # Python's Ctrl-C handler as in a terminal's job, whatever this test inherited (a shell's
    # background job has SIGINT ignored, and Python then installs no handler).
    terminal = [
        sys.executable,
        "-c",
        (
            "import signal, sys\n"
            "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
            "from strideplan.cli import main\n"
            "sys.exit(main(sys.argv[1:]))\n"
        ),
        *cmd[3:],
    ]
    proc = subprocess.Popen(
        [*terminal, "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,  # its own process group, as a terminal's foreground job
    )
    try:
        deadline = time.monotonic() + 120
        while not any(out.glob("part-*.parquet")) and proc.poll() is None:
            assert time.monotonic() < deadline, "no chunk written"
            time.sleep(0.01)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(10)
    text = err.decode()
    assert proc.returncode == 130, text
    assert "Traceback" not in text
    assert len(text.strip().splitlines()) <= 2, text
    assert "interrupted" in text
    done = sweep.execution.read_hashes(out)
    assert 0 < len(done) < 256
    code, rerun, err = _run(capsys, [*cmd[3:], "--serial"])
    assert code == 0, err
    assert f"designs: 256 ({len(done)} already written, {256 - len(done)} computed" in rerun
    assert len(sweep.read_results(out)) == 256


def _listening(port: int) -> set[str]:
    """Local addresses of the TCP sockets listening on ``port`` (Linux's /proc/net/tcp*)."""
    import ipaddress

    found = set()
    for name, size in (("tcp", 4), ("tcp6", 16)):
        for line in Path(f"/proc/net/{name}").read_text().splitlines()[1:]:
            local, state = line.split()[1], line.split()[3]
            addr, p = local.split(":")
            if state != "0A" or int(p, 16) != port:  # 0A: LISTEN
                continue
            raw = bytes.fromhex(addr)
            words = b"".join(raw[i : i + 4][::-1] for i in range(0, size, 4))  # host order
            found.add(str(ipaddress.ip_address(words)))
    return found


@LONG
def test_local_dashboard_listens_on_loopback_only() -> None:
    from strideplan.sweep.execution import DASHBOARD_ADDRESS, _close, _connect

    client, cluster = _connect(None, 1, DASHBOARD_ADDRESS)
    try:
        port = client.scheduler_info()["services"]["dashboard"]
        assert _listening(port) == {"127.0.0.1"}
        assert client.dashboard_link.startswith("http://127.0.0.1:")
    finally:
        _close(client, cluster, interrupted=False)


def test_cli_refuses_a_malformed_dashboard_address(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    cfg = _config(tmp_path, CHEAP_CONFIG)
    code, out, err = _run(capsys, ["sweep", str(cfg), "--dashboard", "localhost"])
    assert out == ""
    assert code == 2
    assert "--dashboard: expected HOST:PORT" in err
    assert len(err.strip().splitlines()) == 1


def test_after_a_ctrl_c_the_dask_records_stay_dropped_and_others_pass(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """From a SIGINT inside a sweep's run on, distributed's records are dropped on the handlers
    they reach, also after the sweep returned (the closed cluster's threads may still log), while
    records of other loggers pass; without an interrupt the filter goes with the sweep."""
    import logging

    seen: list[str] = []

    class Keep(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            seen.append(record.name)

    handler = Keep()
    root = logging.getLogger()
    root.addHandler(handler)
    monkeypatch.setattr(root, "level", logging.INFO)
    try:
        with sweep.execution._quiet_after_sigint():
            logging.getLogger("distributed.batched").warning("before")
        logging.getLogger("distributed.batched").warning("no interrupt: kept")
        assert seen == ["distributed.batched", "distributed.batched"]
        seen.clear()
        with pytest.raises(KeyboardInterrupt), sweep.execution._quiet_after_sigint():
            signal.raise_signal(signal.SIGINT)
        logging.getLogger("distributed.batched").warning("after the interrupt: dropped")
        logging.getLogger("tornado.general").warning("dropped")
        logging.getLogger("strideplan.other").warning("kept")
        assert seen == ["strideplan.other"]
    finally:
        root.removeHandler(handler)
