"""``strideplan study height``: the envelopes along a stride over shoulder heights (thesis 4.2.2,
figs 4-10..4-17): one panel per height at ``--velocity``, ``height_sweep.csv`` and the figure into
``--out``."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..common import (
    add_list_option,
    add_verb,
    json_safe,
    load_leg,
    note,
    print_json,
    show_progress,
)
from ..legs import (
    add_velocity_option,
    check_stride_height,
    figure_and_csv,
    reports_bad_input,
    speed,
)

__all__ = ["add_output_options", "add_parser", "report", "run"]


def add_output_options(p: argparse.ArgumentParser) -> None:
    """``--out``, ``--format``, ``--json`` and ``--no-progress`` of the sweeps."""
    p.add_argument("--out", default=".", help="existing output folder")
    p.add_argument(
        "--json", action="store_true", help="print the rows as JSON on stdout alone (the CSV's)"
    )
    p.add_argument("--format", choices=("png", "svg", "pdf"), default="png", help="figure type")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def add_parser(kinds: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``study height``."""
    p = add_verb(
        kinds,
        "height",
        run,
        help="the envelopes along a stride over shoulder heights (a figure and a CSV)",
        description="""\
Sweep the envelopes along a stride over shoulder heights: one panel per height at
--velocity (the thesis's heights 0.35-0.50 m, figs 4-10..4-17). Writes height_sweep.csv and
height_sweep.<format> into --out (existing files are replaced).""",
    )
    p.add_argument("--leg", default="front", help="front, rear, or a JSON file of Leg.to_dict()")
    add_list_option(
        p,
        "--heights",
        default=[0.35, 0.40, 0.45, 0.50],
        metavar="H,H,...",
        help="shoulder heights [m] (commas or spaces)",
    )
    add_velocity_option(p, "speed of the stride")
    add_output_options(p)


def report(args: argparse.Namespace, rows: list[dict[str, float]], csv: Path, fig: Path) -> None:
    """Print a sweep's rows as JSON (``--json``), or their count; then the files written."""
    if args.json:
        print_json(json_safe({"rows": rows, "csv": str(csv), "figure": str(fig)}))
    note(args, f"{len(rows)} rows; wrote {csv} and {fig}")


@reports_bad_input("study height")
def run(args: argparse.Namespace) -> int:
    """Run the height sweep: ``height_sweep.csv`` and the figure into ``--out``."""
    from ...studies import height_sweep

    fig, csv_path = figure_and_csv(args, "height_sweep")
    leg = load_leg(args.leg)
    speed(args.velocity)
    for h in args.heights:
        check_stride_height(leg, h, "--heights")
    st = height_sweep(
        leg,
        args.heights,
        velocity=args.velocity,
        figure_path=fig,
        csv_path=csv_path,
        progress=show_progress(args),
    )
    report(args, st.rows, csv_path, fig)
    return 0
