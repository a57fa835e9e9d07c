"""``strideplan study height``: the envelopes along a stride over shoulder heights (thesis 4.2.2,
figs 4-10..4-17): one panel per height at ``--velocity``, ``height_sweep.csv`` and the figure into
``--out``."""

from __future__ import annotations

import argparse

from ..common import add_list_option, add_verb, load_leg, show_progress
from ..legs import (
    add_figure_and_csv_options,
    add_velocity_option,
    check_stride_height,
    figure_and_csv,
    report_rows,
    reports_bad_input,
    speed,
)

__all__ = ["add_parser", "run"]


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
    add_figure_and_csv_options(p)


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
    report_rows(args, st.rows, csv_path, fig)
    return 0
