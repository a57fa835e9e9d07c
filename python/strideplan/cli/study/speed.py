"""``strideplan study speed``: the envelopes along a stride over speeds (thesis 4.2.2, 5.1): one
panel per speed at ``--height``, the workspace force map's metrics and the maximum-speed
estimate; ``speed_sweep.csv`` and the figure into ``--out``."""

from __future__ import annotations

import argparse

from ..common import add_list_option, add_verb, finite_float, load_leg, show_progress
from ..legs import (
    add_figure_and_csv_options,
    check_stride_height,
    figure_and_csv,
    report_rows,
    reports_bad_input,
    speed,
)

__all__ = ["add_parser", "run"]


def add_parser(kinds: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``study speed``."""
    p = add_verb(
        kinds,
        "speed",
        run,
        help="the envelopes along a stride over speeds, with the force map's metrics",
        description="""\
Sweep the envelopes along a stride over speeds: one panel per speed at --height, with the
workspace force map's metrics (areas [N^2], F_by,max [N]) and the maximum-speed estimate
[m/s] per speed. Writes speed_sweep.csv and speed_sweep.<format> into --out (existing
files are replaced).""",
    )
    p.add_argument("--leg", default="front", help="front, rear, or a JSON file of Leg.to_dict()")
    add_list_option(
        p,
        "--velocities",
        default=[2.0, 5.0, 10.0, 15.0],
        metavar="V,V,...",
        help="speeds [m/s], > 0 (commas or spaces)",
    )
    p.add_argument("--height", type=finite_float, default=0.45, help="shoulder height [m]")
    add_figure_and_csv_options(p)


@reports_bad_input("study speed")
def run(args: argparse.Namespace) -> int:
    """Run the speed sweep: ``speed_sweep.csv`` and the figure into ``--out``."""
    from ...studies import speed_sweep

    fig, csv_path = figure_and_csv(args, "speed_sweep")
    leg = load_leg(args.leg)
    for v in args.velocities:
        speed(v, "--velocities")
    check_stride_height(leg, args.height)
    st = speed_sweep(
        leg,
        args.velocities,
        height=args.height,
        figure_path=fig,
        csv_path=csv_path,
        progress=show_progress(args),
    )
    report_rows(args, st.rows, csv_path, fig)
    return 0
