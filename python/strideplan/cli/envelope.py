"""``strideplan envelope``: one state's force envelope, or the envelopes along a stride (thesis
4.2.2).

With ``--x`` the four SDFE points and the area of one state's envelope; without it a summary of
the envelopes along a stride. Either way the state used (leg, x or the stride, h, v, friction,
torque limits) is printed first, or is part of the ``--json`` output.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from ..errors import StrideplanError
from .common import FIGURE_HELP, add_verb, check_figure, finite_float, note, print_json
from .legs import (
    MAX_STATES,
    add_leg_options,
    add_velocity_option,
    check_stride_height,
    leg_with_overrides,
    reports_bad_input,
    speed,
)

__all__ = ["add_parser", "run"]

#: Fewest force-producing states a stride needs before its envelope summary means anything.
_MIN_STRIDE_STATES = 2
#: The four SDFE points printed (thesis 4.2.2).
_POINTS = ("F_zf", "F_za", "F_10", "F_01")
#: The vertical force [N] at which the stride summary reports the range of fore-aft force.
_FBY_PROBE = 500.0


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``envelope`` verb."""
    p = add_verb(
        subparsers,
        "envelope",
        run,
        help="one state's force envelope, or every envelope along a stride",
        description="""\
The body forces a leg can produce (its state dependent force production envelope, SDFE):
with --x, the four points F_zf, F_za, F_10, F_01 [N] and the area [N^2] of one state's
envelope (shoulder at (x, h) relative to the foot, moving forward at v); without --x, a
summary of the --n envelopes along a stride at --height: their angular spread seen from the
origin [deg] and the range of fore-aft force at a vertical force of 500 N [N]. The state
used (leg, x, h, v, friction, torque limits) is printed first.""",
    )
    add_leg_options(p)
    p.add_argument(
        "--x",
        type=finite_float,
        default=None,
        help="shoulder x relative to the foot [m] (negative: behind); omit for the whole stride",
    )
    p.add_argument("--height", type=finite_float, default=0.45, help="shoulder height [m]")
    add_velocity_option(p, bound=">= 0")
    p.add_argument("--n", type=int, default=50, help="states along the stride, >= 2")
    p.add_argument("--plot", default=None, help=f"save the figure {FIGURE_HELP}")
    p.add_argument(
        "--json", action="store_true", help="print the state and the envelope as JSON on stdout"
    )


@reports_bad_input("envelope")
def run(args: argparse.Namespace) -> int:
    """Print one SDFE's points (or the stride's envelope summary) and optionally plot it."""
    plot = check_figure(args.plot)
    v = speed(args.velocity, allow_zero=True)
    leg = leg_with_overrides(args)
    state: dict[str, Any] = {
        "leg": leg.name,
        "x": args.x,
        "height": args.height,
        "velocity": v,
        "friction": leg.friction,
        "torque_limits": list(leg.torque_limits),
    }
    limits = f"|tau| <= {leg.torque_limits[0]:g}, {leg.torque_limits[1]:g} N m"
    if args.x is not None:
        env = leg.envelope(args.x, args.height, v)
        points = {name: [float(c) for c in getattr(env, name)] for name in _POINTS}
        if args.json:
            print_json({**state, **points, "area": env.area()})
        else:
            print(
                f"state : {leg.name} leg, x = {args.x:g} m, h = {args.height:g} m, v = {v:g} m/s, "
                f"mu = {leg.friction:g}, {limits}"
            )
            for name, val in points.items():
                print(f"{name:5s} = ({val[0]:10.3f}, {val[1]:10.3f}) N")
            print(f"area  = {env.area():.6g} N^2")
        if plot is not None:
            from ..plot import plot_sdfe

            plot_sdfe(
                env,
                plot,
                title=f"SDFE at x = {args.x:g} m, h = {args.height:g} m, v = {v:g} m/s",
            )
            note(args, f"wrote {plot}")
        return 0
    return _stride(args, leg, state, limits, plot)


def _stride(
    args: argparse.Namespace, leg: Any, state: dict[str, Any], limits: str, plot: Any
) -> int:
    """The summary of the envelopes along the stride at ``--height``."""
    from .. import forcemap as fmod

    v = args.velocity
    if not 2 <= args.n <= MAX_STATES:
        raise StrideplanError(f"--n must be in [2, {MAX_STATES}] states, got {args.n}")
    check_stride_height(leg, args.height)
    envs = fmod.stride_envelopes(leg, args.height, v, n=args.n)
    nonempty = [e for e in envs if len(e.polygon())]
    if len(nonempty) < _MIN_STRIDE_STATES:
        raise StrideplanError(
            f"only {len(nonempty)} of the {len(envs)} states along the stride at "
            f"h = {args.height:g} m can produce a force; try another --height or --velocity"
        )
    lo, hi = fmod.fx_extent(envs, _FBY_PROBE)
    spread = math.degrees(fmod.cone_spread(envs))
    reaches = math.isfinite(lo) and math.isfinite(hi)
    if args.json:
        print_json(
            {
                **state,
                "n": len(envs),
                "cone_spread_deg": spread,
                "fby_probe": _FBY_PROBE,
                "fbx_range": [lo, hi] if reaches else None,
            }
        )
    else:
        print(
            f"state : {leg.name} leg, {len(envs)} states along the stride at h = "
            f"{args.height:g} m, v = {v:g} m/s, mu = {leg.friction:g}, {limits}"
        )
        print(f"cone spread {spread:.1f} deg")
        if reaches:
            print(f"F_bx range at F_by = {_FBY_PROBE:g} N: [{lo:.1f}, {hi:.1f}] N")
        else:
            print(f"F_bx range at F_by = {_FBY_PROBE:g} N: none (no envelope reaches it)")
    if plot is not None:
        from ..plot import plot_stride_envelopes

        plot_stride_envelopes(leg, args.height, v, plot, n=args.n)
        note(args, f"wrote {plot}")
    return 0
