"""Figures (strideplan.plot), studies (strideplan.studies) and their CLI verbs.

Checked: the SVG files hold the expected elements (parsed as XML, found by the artists' gids, with
the right kind of content: paths, images, text), PNG files have the expected pixel size and are not
blank, the drawn leg has the right geometry, the study CSVs have the expected rows and columns.
"""

from __future__ import annotations

import csv
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib as mpl
import numpy as np
import pytest

import strideplan as sp
from strideplan import forcemap as fmod
from strideplan import plot, studies
from strideplan.cli import main
from strideplan.errors import OutputPathError, StrideplanError
from strideplan.stance import stride_states

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from matplotlib.transforms import Bbox

SVG = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def leg() -> sp.Leg:
    return sp.Leg.front()


@pytest.fixture(scope="module")
def small_map(leg: sp.Leg) -> fmod.ForceMap:
    return fmod.force_map(leg, 2.0, grid=(120, 100), n_configs=80)


def _ids(path: Path) -> dict[str, list[ET.Element]]:
    out: dict[str, list[ET.Element]] = {}
    for el in ET.parse(path).getroot().iter():
        if "id" in el.attrib:
            out.setdefault(el.attrib["id"], []).append(el)
    return out


def _has(el: ET.Element, tag: str) -> bool:
    return any(e.tag == SVG + tag for e in el.iter())


def _text(el: ET.Element) -> str:
    return " ".join("".join(t.itertext()) for t in el.iter(SVG + "text"))


def _check_png(path: Path, size: tuple[float, float], dpi: int = 120) -> None:
    img = mpl.image.imread(path)
    assert img.shape[:2] == (round(size[1] * dpi), round(size[0] * dpi))
    flat = img.reshape(-1, img.shape[2])
    assert flat.std(axis=0).max() > 0.05
    # Distinct colours at two decimals: each pixel's rounded channels packed into one integer
    # (a 1-D unique, far cheaper than a row-wise one over the whole image).
    codes = np.rint(flat * 100).astype(np.int64) @ (101 ** np.arange(flat.shape[1]))
    assert len(np.unique(codes)) > 30


def _covered(fig: Figure, legend: Any, *axes: Any) -> list[Any]:
    """The axes of ``axes`` whose data region ``legend`` overlaps once the figure is laid out
    (drawn once; empty when the legend is off every one)."""
    fig.draw_without_rendering()
    box: Bbox = legend.get_window_extent()
    return [ax for ax in axes if box.overlaps(ax.get_window_extent())]


def _by_gid(fig: Figure, gid: str) -> list[Any]:
    return [a for a in fig.findobj() if a.get_gid() == gid]


def test_sdfe_figure(tmp_path: Path, leg: sp.Leg) -> None:
    env = leg.envelope(0.05, 0.45, 2.0)
    fig = plot.plot_sdfe(env, tmp_path / "sdfe.svg")
    ids = _ids(tmp_path / "sdfe.svg")
    for gid in ("torque_parallelogram", "friction_cone", "sdfe", "F_zf", "F_za", "F_10", "F_01"):
        assert gid in ids, gid
        assert _has(ids[gid][0], "path"), gid
    # The drawn parallelogram is the torque box mapped by T; the F_zf marker sits at F_zf.
    arts = {a.get_gid(): a for a in fig.axes[0].get_children() if a.get_gid()}
    para = arts["torque_parallelogram"].get_xydata()[:4]
    np.testing.assert_allclose(
        np.abs(env.torques(para)), [env.ts_max, env.tk_max] * np.ones((4, 1))
    )
    np.testing.assert_allclose(arts["F_zf"].get_xydata()[0], env.F_zf)
    # The four points at their own scale: the inset's view holds them and is far smaller than
    # the main view; the title names the unit.
    assert "points_inset" in ids
    inset = next(a for a in fig.axes[0].child_axes if a.get_gid() == "points_inset")
    pts = np.array([env.F_zf, env.F_za, env.F_10, env.F_01])
    (x0, x1), (y0, y1) = inset.get_xlim(), inset.get_ylim()
    assert np.all((pts[:, 0] > x0) & (pts[:, 0] < x1) & (pts[:, 1] > y0) & (pts[:, 1] < y1))
    main_span = np.ptp(fig.axes[0].get_xlim())
    assert (x1 - x0) < 0.2 * main_span
    for name in ("F_zf", "F_za", "F_10", "F_01"):
        assert f"inset_{name}" in ids, name
    assert "[N]" in fig.axes[0].get_title()
    plot.plot_sdfe(env, tmp_path / "sdfe.png")
    _check_png(tmp_path / "sdfe.png", (6.4, 4.8))
    plot.plot_sdfe(env, tmp_path / "sdfe.pdf")
    assert (tmp_path / "sdfe.pdf").read_bytes().startswith(b"%PDF")
    with pytest.raises(StrideplanError, match=r"\.png, \.svg or \.pdf"):
        plot.plot_sdfe(env, tmp_path / "sdfe.jpg")


def test_save_checks_the_folder_and_replaces_atomically(tmp_path: Path, leg: sp.Leg) -> None:
    """No folder is created; an existing file is replaced whole; no temporary file is left."""
    env = leg.envelope(0.05, 0.45, 2.0)
    with pytest.raises(OutputPathError, match="does not exist"):
        plot.plot_sdfe(env, tmp_path / "missing" / "sdfe.png")
    assert not (tmp_path / "missing").exists()
    out = tmp_path / "sdfe.png"
    out.write_bytes(b"old")
    plot.plot_sdfe(env, out)
    assert out.read_bytes().startswith(b"\x89PNG")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sdfe.png"]


def test_stride_envelopes_figure(tmp_path: Path, leg: sp.Leg) -> None:
    n = 8  # up to MAX_OUTLINES states: every outline drawn
    plot.plot_stride_envelopes(leg, 0.45, 2.0, tmp_path / "stride.svg", n=n)
    ids = _ids(tmp_path / "stride.svg")
    env_ids = [k for k in ids if k.startswith("envelope_")]
    nonempty = sum(len(e.polygon()) > 0 for e in fmod.stride_envelopes(leg, 0.45, 2.0, n=n))
    assert len(env_ids) == nonempty >= n - 2
    assert all(_has(ids[k][0], "path") for k in env_ids)
    assert "stride_counts" in ids
    assert "stride_colorbar" in ids


def test_stride_envelopes_of_50_states_have_one_colour_key(leg: sp.Leg) -> None:
    """50 states: one colour bar (shoulder x), outlines of MAX_OUTLINES states spread over the
    stride, the greys in bands of whole state counts keyed below the axes, off the data."""
    from strideplan.plot.envelope import MAX_OUTLINES, count_levels

    fig = plot.plot_stride_envelopes(leg, 0.45, 2.0, n=50)
    main, *others = fig.axes
    assert [a.get_gid() for a in others] == ["stride_colorbar"]
    assert others[0].get_ylabel() == "shoulder x [m]"
    gids = [str(a.get_gid()) for a in main.lines]
    drawn = sorted(int(g[9:]) for g in gids if g.startswith("envelope_"))
    assert len(drawn) == MAX_OUTLINES
    assert drawn[0] == 0
    assert drawn[-1] == 49
    key = main.get_legend()
    assert key.get_gid() == "stride_counts_key"
    assert [t.get_text() for t in key.get_texts()] == ["1", "2-4", "5-9", "10-19", "20-49", "50"]
    assert "of 50" in key.get_title().get_text()
    assert not _covered(fig, key, main)
    assert count_levels(50) == [0.5, 1.5, 4.5, 9.5, 19.5, 49.5, 50.5]
    (fill,) = _by_gid(fig, "stride_counts")
    assert list(fill.levels) == count_levels(50)


def test_force_map_figure(tmp_path: Path, small_map: fmod.ForceMap) -> None:
    with mpl.rc_context({"svg.fonttype": "none"}):  # keep text as <text> to read it back
        plot.plot_force_map(small_map, tmp_path / "map.svg")
    ids = _ids(tmp_path / "map.svg")
    assert _has(ids["force_map_counts"][0], "image")
    for gid in ("envelope_boundary", "Fbx_zero", "Fby_max", "force_map_colorbar"):
        assert gid in ids, gid
    fig = plot.plot_force_map(small_map)
    (image,) = fig.axes[0].images
    assert image.get_cmap().name == "viridis"  # perceptual, not jet
    for ax in fig.axes[:1]:  # at most six labelled ticks: four-digit labels do not collide
        assert len(ax.get_xticks()) <= 8
    txt = _text(ids["metrics"][0])
    assert "propulsive area" in txt
    assert f"configurations {small_map.n_configs}" in txt
    # The colour is a count, as the title and colour bar say; the star is named in the key.
    assert "[count]" in fig.axes[0].get_title()
    assert "[N]" not in fig.axes[0].get_title()
    assert "[count]" in fig.axes[1].get_ylabel()
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert f"F_by,max = {small_map.Fby_max:.0f} N: the largest vertical force at F_bx = 0" in labels
    assert not _covered(fig, fig.axes[0].get_legend(), fig.axes[0])
    plot.plot_force_map(small_map, tmp_path / "map.png")
    _check_png(tmp_path / "map.png", (7.0, 5.2))


def test_capability_figure(tmp_path: Path) -> None:
    r = np.zeros((30, 8), bool)
    k = 11
    r[np.arange(8) + k, np.arange(8)] = True
    fig = plot.plot_capability(r, k, tmp_path / "cap.svg", x=np.linspace(-0.3, 0.3, 30))
    ids = _ids(tmp_path / "cap.svg")
    assert _has(ids["capability"][0], "image")
    assert _has(ids["chosen_diagonal"][0], "path")
    assert "capability_key" in ids
    key = fig.axes[0].get_legend()
    labels = [t.get_text() for t in key.get_texts()]
    assert labels[:2] == ["inside its envelope", "outside"]
    assert labels[2].startswith("chosen touchdown")
    line = next(a for a in fig.axes[0].lines if a.get_gid() == "chosen_diagonal")
    np.testing.assert_array_equal(line.get_ydata(), k + np.arange(8))
    assert not _covered(fig, key, fig.axes[0])  # the key hides no entry of the matrix
    plot.plot_capability(r, None, tmp_path / "none.svg")
    assert "chosen_diagonal" not in _ids(tmp_path / "none.svg")
    with pytest.raises(StrideplanError):
        plot.plot_capability(r, 25, None)


def test_torque_profile_figure(tmp_path: Path) -> None:
    tau = np.column_stack([np.linspace(-10, 20, 15), np.linspace(50, -80, 15)])
    fig = plot.plot_torque_profile(tau, (23.2, 134.56), 0.01, tmp_path / "tau.svg")
    ids = _ids(tmp_path / "tau.svg")
    for gid in ("tau_shoulder", "tau_knee"):
        assert _has(ids[gid][0], "path")
    assert len(ids["limit_shoulder"]) == 2
    assert len(ids["limit_knee"]) == 2
    knee = next(a for a in fig.axes[1].lines if a.get_gid() == "tau_knee")
    np.testing.assert_allclose(knee.get_xdata()[-1], 0.14)
    np.testing.assert_allclose(knee.get_ydata(), tau[:, 1])


@pytest.mark.parametrize("which", ["front", "rear"])
def test_leg_figure(tmp_path: Path, which: str) -> None:
    leg = sp.Leg.front() if which == "front" else sp.Leg.rear()
    h = 0.45 if which == "front" else 0.40
    lo, hi = leg.reachable_x(h)
    x_td, x_lo = lo + 0.2 * (hi - lo), hi - 0.2 * (hi - lo)
    fig = plot.plot_leg(leg, x_td, x_lo, h, tmp_path / "leg.svg")
    ids = _ids(tmp_path / "leg.svg")
    for gid in ("leg_touchdown", "leg_liftoff", "shoulder_path", "ground", "foot"):
        assert gid in ids, gid
    lines = {a.get_gid(): a for a in fig.axes[0].lines}
    for gid, x in (("leg_touchdown", x_td), ("leg_liftoff", x_lo)):
        pts = lines[gid].get_xydata()
        np.testing.assert_allclose(pts[0], [x, h], atol=1e-12)  # shoulder
        np.testing.assert_allclose(pts[-1], [0.0, 0.0], atol=1e-9)  # foot pinned at the origin
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        np.testing.assert_allclose(seg, [lk.length for lk in leg.links], rtol=1e-9)


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as fh:
        return list(csv.DictReader(fh))


def test_height_and_speed_studies(tmp_path: Path, leg: sp.Leg) -> None:
    st = studies.height_sweep(
        leg,
        (0.40, 0.50),
        n=15,
        figure_path=tmp_path / "h.svg",
        csv_path=tmp_path / "h.csv",
        progress=False,
    )
    rows = _rows(tmp_path / "h.csv")
    assert [float(r["height"]) for r in rows] == [0.40, 0.50]
    assert float(rows[0]["cone_spread_deg"]) > float(rows[1]["cone_spread_deg"])
    ids = _ids(tmp_path / "h.svg")
    assert "height_0.400" in ids
    assert "height_0.500" in ids
    assert len(st.maps) == 2
    # One colour bar of shoulder x for both panels, over both strides' range.
    (cbar,) = [a for a in st.figure.axes if a.get_gid() == "stride_colorbar"]
    assert "shoulder x" in cbar.get_ylabel()
    strides = [stride_states(leg, h, 15)[:, 0] for h in (0.40, 0.50)]
    lo, hi = cbar.get_ylim()
    assert lo == pytest.approx(min(x[0] for x in strides))
    assert hi == pytest.approx(max(x[-1] for x in strides))
    assert "stride_counts_key" in ids

    ss = studies.speed_sweep(
        leg,
        (2.0, 12.0),
        n=15,
        n_configs=80,
        grid=(80, 80),
        figure_path=tmp_path / "s.svg",
        csv_path=tmp_path / "s.csv",
        progress=False,
    )
    rows = _rows(tmp_path / "s.csv")
    assert len(rows) == 2
    assert float(rows[0]["propulsive_area"]) > float(rows[1]["propulsive_area"])
    assert rows[0]["max_speed_estimate"] == rows[1]["max_speed_estimate"]
    ids = _ids(tmp_path / "s.svg")
    for gid in (
        "speed_2",
        "speed_12",
        "propulsive_area_workspace",
        "propulsive_area_stride",
        "max_speed",
        "planner_top_speed",
        "stride_colorbar",
    ):
        assert gid in ids, gid
    # Beside the force-map estimate, the planner's top speed for the same leg and gait, each
    # named in the key (off the data).
    from strideplan.topspeed import peak_torque_planner, planner_top_speed

    top = planner_top_speed(*peak_torque_planner(leg, height=0.45), height=0.45).speed
    assert ss.rows[0]["planner_top_speed"] == top
    assert float(rows[0]["planner_top_speed"]) == pytest.approx(top, rel=1e-5)  # 6 digits
    summary = next(a for a in ss.figure.axes if a.get_xlabel() == "speed [m/s]")
    (line,) = _by_gid(ss.figure, "planner_top_speed")
    assert line.get_xdata()[0] == pytest.approx(top)
    key = next(a.get_legend() for a in ss.figure.axes if a.get_legend() is not None)
    labels = [t.get_text() for t in key.get_texts()]
    assert any(lbl.startswith("planner's top speed") for lbl in labels), labels
    assert any(lbl.startswith("force map:") for lbl in labels), labels
    assert not _covered(ss.figure, key, summary)


def test_compare_designs(tmp_path: Path, leg: sp.Leg) -> None:
    b = studies.regear_knee(leg, 7.0)
    assert b.torque_limits[1] == pytest.approx(23.2 * 7.0)
    assert b.drive_inertia[1] == pytest.approx(9.9e-4 * (7.0 / 5.8) ** 2)
    longer = studies.lengthen_link(leg, 1, 0.01)
    assert longer.links[1].length == pytest.approx(0.33)
    st = studies.compare_designs(
        leg,
        b,
        n_configs=80,
        grid=(80, 80),
        figure_path=tmp_path / "c.svg",
        csv_path=tmp_path / "c.csv",
        progress=False,
    )
    rows = _rows(tmp_path / "c.csv")
    assert [r["design"] for r in rows] == [
        "front",
        "front knee 7:1",
        "change (B - A)",
        "relative change",
    ]
    # A stronger knee widens the envelope: more propulsive area and a higher speed estimate.
    assert st.rows[2]["propulsive_area"] > 0
    assert st.rows[2]["max_speed_estimate"] > 0
    ids = _ids(tmp_path / "c.svg")
    for gid in (
        "design_a_boundary",
        "design_b_boundary",
        "change_propulsive_area",
        "change_max_speed_estimate",
        "difference_map",
        "difference_colorbar",
        "only_b_legend",
    ):
        assert gid in ids, gid
    # The difference map is B's counts minus A's on their common grid.
    diff_ax = st.figure.axes[1]
    (image,) = diff_ax.images
    a, bm = st.maps
    np.testing.assert_array_equal(a.fx, bm.fx)
    data = np.ma.getdata(image.get_array())
    mask = np.ma.getmaskarray(image.get_array())
    expected = bm.counts.astype(int) - a.counts.astype(int)
    np.testing.assert_array_equal(data[~mask], expected[~mask])
    assert np.all(mask == ((a.counts == 0) & (bm.counts == 0)))


def test_cli_verbs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    def run(*argv: str) -> int:
        try:
            return int(main(list(argv)))
        except SystemExit as exc:
            return int(exc.code or 0)

    assert run("envelope", "--x", "0.0", "--plot", str(tmp_path / "e.svg")) == 0
    assert "F_zf" in capsys.readouterr().out
    assert "sdfe" in _ids(tmp_path / "e.svg")
    assert (
        run(
            "forcemap",
            "--grid",
            "60",
            "50",
            "--configs",
            "60",
            "--json",
            "--plot",
            str(tmp_path / "m.png"),
        )
        == 0
    )
    assert '"propulsive_area"' in capsys.readouterr().out
    _check_png(tmp_path / "m.png", (7.0, 5.2))
    assert (
        run(
            "compare",
            "--variant",
            "mass:0.1",
            "--configs",
            "60",
            "--no-progress",
            "--out",
            str(tmp_path),
            "--format",
            "svg",
        )
        == 0
    )
    assert "max_speed_estimate" in capsys.readouterr().out
    assert len(_rows(tmp_path / "compare.csv")) == 4
    assert run("compare", "--variant", "nonsense:1") == 2
    assert run("envelope", "--x", "5.0") == 2


def test_plan_figure_keys(tmp_path: Path) -> None:
    """The whole-plan figure: the capability key, the limit lines named in the torque legend."""
    table = sp.load_table(sp.shipped_table("front"))
    forces = table.f_zf(0.45, 5.0)[15:35] + np.stack(
        [np.zeros(20), 20.0 + 300.0 * np.sin(np.linspace(0.0, np.pi, 20))], axis=1
    )
    plan = sp.Planner(table).plan(forces, height=0.45, velocity=5.0)
    assert plan.feasible
    fig = plot.plot_plan(table, plan, forces, tmp_path / "plan.svg")
    ids = _ids(tmp_path / "plan.svg")
    for gid in ("capability", "capability_key", "chosen_diagonal", "limit_shoulder"):
        assert gid in ids, gid
    torque_ax = fig.axes[2]
    labels = [t.get_text() for t in torque_ax.get_legend().get_texts()]
    assert any(lbl.startswith("limits") for lbl in labels), labels
    cap = fig.axes[0]
    assert not _covered(fig, cap.get_legend(), cap)  # the capability key is off the matrix


@pytest.fixture(scope="module")
def sweep_results(tmp_path_factory: pytest.TempPathFactory) -> Any:
    """A small serial sweep over a motor, a point mass and a shoulder height above the leg's
    reach for some designs (invalid)."""
    from strideplan import sweep

    space = sweep.DesignSpace(
        [
            sweep.Parameter("motor", values=("HT05001", "HT05001-w0.8")),
            sweep.Parameter("point_mass", 0.0, 0.2),
            sweep.Parameter("shoulder_height", values=(0.45, 0.7)),
        ]
    )
    out = tmp_path_factory.mktemp("sweep") / "d"
    sweep.run(
        space,
        space.sample(32, "sobol"),
        ["leg_mass", "foot_inertia", "gallop_temperature"],
        out,
        scheduler="serial",
        settings=sweep.Settings(fx_range=(-1, 1), fy_range=(-1, 1)),
        progress=False,
    )
    return sweep.read_results(out)


@pytest.mark.parametrize("kind", ["parallel", "matrix"])
def test_sweep_figures_units_counts_motor_and_key(sweep_results: Any, kind: str) -> None:
    """The invalid designs counted in the title, a unit in brackets on every numeric axis, the
    motor shown by name, the Pareto key off the data."""
    from strideplan.plot.sweep import plot_parallel, plot_scatter_matrix

    res = sweep_results
    n_invalid = int((res.column("status") == "invalid").sum())
    assert 0 < n_invalid < len(res)
    front = res.pareto({"leg_mass": "min", "foot_mass_y": "max"})
    cols = ["motor", "point_mass", "leg_mass", "gallop_temperature"]
    draw = plot_parallel if kind == "parallel" else plot_scatter_matrix
    fig = draw(res, cols, front=front)
    title = fig.axes[0].get_title("left") if kind == "parallel" else fig.get_suptitle()
    assert f"{n_invalid} invalid" in title
    assert f"{len(res.ok())} ok" in title
    want = ["point_mass [kg]", "leg_mass [kg]", "gallop_temperature [°C]"]
    if kind == "parallel":
        labels = [t.get_text() for t in fig.axes[0].get_xticklabels()]
        names = {t.get_text() for t in fig.axes[0].texts}
    else:
        labels = [a.get_xlabel() for a in fig.axes if a.get_visible() and a.get_xlabel()]
        names = {t.get_text() for a in fig.axes for t in a.get_xticklabels()}
    assert labels == ["motor", *want]
    assert {"HT05001", "HT05001-w0.8"} <= names
    (key,) = fig.legends
    assert [t.get_text() for t in key.get_texts()] == [
        f"designs ({len(res.ok()) - len(front)})",
        f"Pareto set ({len(front)})",
    ]
    assert not _covered(fig, key, *(ax for ax in fig.axes if ax.get_visible()))
    assert len(_by_gid(fig, "pareto")) >= 1
