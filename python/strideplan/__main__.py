"""``strideplan`` / ``python -m strideplan``: the command-line interface.

Verbs: ``tabulate`` (the offline step), ``plan`` (plan a stride from a table), ``envelope``,
``forcemap``, ``study``, ``compare`` (design tools), ``thermal``, ``protraction``, ``hopper``,
``bench``. ``strideplan <verb> --help`` documents each.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .errors import StrideplanError
from .leg import Leg

# Optional verb modules, each with add_parser(subparsers) setting func=run.
_VERB_MODULES = (
    "cli_plan",
    "cli_validate",
    "cli_forcemap",
    "cli_thermal",
    "cli_protraction",
    "cli_hopper",
    "cli_bench",
)


def _floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected numbers separated by commas, got {text!r}"
        ) from None


def _add_tabulate(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "tabulate",
        help="tabulate a leg's SDFE coefficient sets into a .sptable (the offline step)",
        description="Tabulate the four SDFE points of a leg over shoulder heights and positions "
        "(thesis 5.2.2). The table answers any speed in [min, max] of --velocities exactly.",
    )
    p.add_argument("--leg", default="front", help="front, rear, or a JSON file of Leg.to_dict()")
    p.add_argument(
        "--heights",
        type=_floats,
        default=[0.35, 0.375, 0.40, 0.425, 0.45, 0.475, 0.50],
        help="shoulder heights [m], comma separated",
    )
    p.add_argument(
        "--velocities",
        type=_floats,
        default=[0.0, 15.0],
        help="speed range [m/s] (min and max of the list)",
    )
    p.add_argument(
        "--x",
        type=_floats,
        default=[-0.30, 0.30, 50],
        metavar="START,STOP,COUNT",
        help="position grid np.linspace(START, STOP, COUNT) [m]",
    )
    p.add_argument(
        "--limits",
        type=_floats,
        default=None,
        metavar="TS,TK",
        help="actuator torque limits [N m] (default: the leg's peak limits)",
    )
    p.add_argument("-o", "--output", type=Path, required=True, help="output .sptable path")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    p.set_defaults(func=_run_tabulate)


def load_leg(spec: str) -> Leg:
    """A leg from ``front``, ``rear`` or a JSON file of :meth:`Leg.to_dict`."""
    import json

    if spec == "front":
        return Leg.front()
    if spec == "rear":
        return Leg.rear()
    path = Path(spec)
    if not path.exists():
        raise StrideplanError(f"unknown leg {spec!r}: use 'front', 'rear' or a JSON file path")
    return Leg.from_dict(json.loads(path.read_text()))


def _run_tabulate(args: argparse.Namespace) -> int:
    from .tabulate import tabulate

    if len(args.x) != 3 or args.x[2] != int(args.x[2]) or args.x[2] < 2:
        raise StrideplanError("--x takes START,STOP,COUNT with an integer COUNT >= 2")
    leg = load_leg(args.leg)
    x = np.linspace(args.x[0], args.x[1], int(args.x[2]))
    if args.limits and len(args.limits) != 2:
        raise StrideplanError("--limits takes two values: TS,TK")
    limits = (args.limits[0], args.limits[1]) if args.limits else None
    table = tabulate(
        leg,
        heights=args.heights,
        velocities=args.velocities,
        x=x,
        limits=limits,
        progress=not args.no_progress,
    )
    path = table.save(args.output)
    print(f"wrote {path} ({path.stat().st_size} bytes): {table}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every available verb."""
    from . import __version__

    parser = argparse.ArgumentParser(prog="strideplan", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"strideplan {__version__}")
    sub = parser.add_subparsers(dest="verb", metavar="VERB")
    _add_tabulate(sub)
    for name in _VERB_MODULES:
        try:
            module = importlib.import_module(f".{name}", __package__)
        except ModuleNotFoundError as exc:
            if exc.name != f"{__package__}.{name}":
                raise
            continue
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``strideplan`` command."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args))
    except StrideplanError as exc:
        print(f"strideplan {args.verb}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head` and closed: not an error
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
