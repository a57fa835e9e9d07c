"""``strideplan`` / ``python -m strideplan``: the command-line interface.

Verbs: ``tabulate`` (the offline step), ``plan`` (plan a stride from a table), ``validate`` (plan,
verify and simulate a stride), ``envelope``, ``forcemap``, ``study``, ``compare`` (design tools),
``thermal``, ``protraction``, ``hopper``, ``export-c`` (a table as a C++ header for firmware),
``sweep`` (a design-space sweep on Dask).
``strideplan <verb> --help`` documents each. Benchmarks
are not a verb: ``bench/run.sh`` runs them. Top-level ``--cmake-dir`` and ``--include-dir`` print
where the wheel's C++ package lies (:mod:`strideplan.commands`), as ``--version`` prints and exits.

Each verb module's ``add_parser(subparsers)`` registers its verbs, with ``func`` set to the
function that runs the verb and returns the exit code; :func:`main` dispatches to it.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, cast

from .. import __version__, commands
from ..errors import StrideplanError
from . import export_c, forcemap, hopper, plan, protraction, sweep, tabulate, thermal, validate
from .common import HelpFormatter, Parser, join_list_values, report_error

__all__ = ["build_parser", "main"]

_DESCRIPTION = """\
Real-time stride planning for legged robots from state dependent force production envelopes.

Start with "strideplan plan" (a stride planned from the shipped front-leg table); each verb's
--help says what it does, with units. SI units throughout (m, s, N, N m); angles in degrees.
Exit codes: 0 done, 1 a negative answer (infeasible stride, failed check), 2 bad input.
List options take numbers separated by commas, negatives included: --x -0.3,0.3,50 or
--x=-0.3,0.3,50."""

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
    sweep.add_parser,
)


class _PrintPath(argparse.Action):
    """An option that prints a directory of the installed C++ package and exits 0 (as
    ``--version``); one line on stderr and exit code 2 if the package holds none."""

    def __init__(self, option_strings: list[str], dest: str, get: Callable[[], Path], **kw: Any):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kw)
        self.get = get

    def __call__(self, parser: argparse.ArgumentParser, *_: object) -> None:
        try:
            path = self.get()
        except FileNotFoundError as exc:
            parser.exit(report_error(None, exc))
        print(path)
        parser.exit(0)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every verb."""
    parser = Parser(prog="strideplan", description=_DESCRIPTION, formatter_class=HelpFormatter)
    parser.add_argument("--version", action="version", version=f"strideplan {__version__}")
    parser.add_argument(
        "--cmake-dir",
        action=_PrintPath,
        get=commands.get_cmake_dir,
        help="print the directory of the C++ package's strideplanConfig.cmake and exit; "
        'pass it to CMake: -DCMAKE_PREFIX_PATH="$(strideplan --cmake-dir)" (README "C++ usage")',
    )
    parser.add_argument(
        "--include-dir",
        action=_PrintPath,
        get=commands.get_include,
        help="print the directory of the C++ headers (strideplan/strideplan.hpp) and exit",
    )
    # The verbs' parsers are Parsers too (argparse makes them of the top parser's class).
    sub = cast(
        "argparse._SubParsersAction[argparse.ArgumentParser]",
        parser.add_subparsers(dest="verb", metavar="VERB"),
    )
    for add_parser in _ADD_PARSERS:
        add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``strideplan`` command: run one verb, return its exit code.

    Exit codes: 0 done, 1 the answer is negative (an infeasible stride, a failed check), 2 bad
    input (one line on stderr).
    """
    parser = build_parser()
    args, extra = parser.parse_known_args(
        join_list_values(parser, sys.argv[1:] if argv is None else argv)
    )
    if extra:  # reported by the verb's parser, whose usage the user needs
        verbs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        target = verbs.choices.get(args.verb, parser) if args.verb else parser
        target.error(f"unrecognized arguments: {' '.join(extra)}")
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args))
    except StrideplanError as exc:
        return report_error(args.verb, exc)
    except BrokenPipeError:  # output piped into `head` and closed: not an error
        sys.stderr.close()
        return 0
