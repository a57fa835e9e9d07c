"""``strideplan`` / ``python -m strideplan``: the command-line interface.

Verbs: ``tabulate`` (the offline step), ``plan`` (plan a stride from a table), ``validate`` (plan,
verify and simulate a stride), ``envelope``, ``forcemap``, ``study``, ``compare`` (design tools),
``thermal``, ``protraction``, ``hopper``, ``export-c`` (a table as a C++ header for firmware).
``strideplan <verb> --help`` documents each. Benchmarks
are not a verb: ``bench/run.sh`` runs them.

Each verb module's ``add_parser(subparsers)`` registers its verbs, with ``func`` set to the
function that runs the verb and returns the exit code; :func:`main` dispatches to it.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from .. import __version__
from ..errors import StrideplanError
from . import export_c, forcemap, hopper, plan, protraction, tabulate, thermal, validate

__all__ = ["build_parser", "main"]

# In the order of the help's verb list.
_ADD_PARSERS = (
    tabulate.add_parser,
    plan.add_parser,
    validate.add_parser,
    forcemap.add_parser,
    thermal.add_parser,
    protraction.add_parser,
    hopper.add_parser,
    export_c.add_parser,
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every verb."""
    parser = argparse.ArgumentParser(prog="strideplan", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"strideplan {__version__}")
    sub = parser.add_subparsers(dest="verb", metavar="VERB")
    for add_parser in _ADD_PARSERS:
        add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``strideplan`` command: run one verb, return its exit code."""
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
