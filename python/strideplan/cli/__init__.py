"""``strideplan`` / ``python -m strideplan``: the command-line interface.

Verbs: ``tabulate`` (the offline step), ``plan`` (plan a stride from a table), ``validate`` (plan,
verify and simulate a stride), ``envelope``, ``forcemap``, ``study`` (``height``, ``speed``,
``mpc``, ``top-speed``, ``voltage``), ``compare`` (design tools), ``thermal``, ``protraction``,
``hopper``, ``export-c`` (a table as a C++ header for firmware), ``sweep`` (a design-space sweep
on Dask), ``simulate`` (a controller on the half quadruped in MuJoCo, closed loop).
``strideplan <verb> --help`` documents each. Benchmarks are not a verb: ``bench/run.sh`` runs
them. Top-level ``--cmake-dir`` and ``--include-dir`` print where the wheel's C++ package lies
(:mod:`strideplan.commands`), as ``--version`` prints and exits.

One module per verb (``study``: a subpackage, one module per kind). Each verb module's
``add_parser(subparsers)`` registers its verb, with ``func`` set to the function that runs the
verb and returns the exit code; :func:`main` dispatches to it. Registering imports no optional
dependency and no study module: each verb imports its library modules, and checks its optional
extras (:func:`strideplan._extras.require_extra`), when it runs, so ``--help`` and ``--version``
stay quick and a numpy-only install plans, tabulates and prints envelopes.

Exit codes: 0 done, 1 a negative answer, 2 bad input or a missing extra (one line on stderr),
130 interrupted (Ctrl-C; one line on stderr).
"""

from __future__ import annotations

import _thread
import argparse
import signal
import sys
import threading
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, cast, final

from .. import __version__, commands
from ..errors import StrideplanError
from ..progress import set_interrupt_seen
from . import (
    compare,
    envelope,
    export_c,
    forcemap,
    hopper,
    plan,
    protraction,
    simulate,
    study,
    sweep,
    tabulate,
    thermal,
    validate,
)
from .common import HelpFormatter, Parser, join_list_values, report_error

__all__ = ["build_parser", "main"]

_DESCRIPTION = """\
Real-time stride planning for legged robots from state dependent force production envelopes.

Start with "strideplan plan" (a stride planned from the shipped front-leg table); each verb's
--help says what it does, with units. SI units throughout (m, s, N, N m); angles in degrees.
Exit codes: 0 done, 1 a negative answer (infeasible stride, failed check), 2 bad input or a
missing extra (the line names it: pip install ".[EXTRA]"), 130 interrupted.
List options take numbers separated by commas, negatives included: --x -0.3,0.3,50 or
--x=-0.3,0.3,50."""

# In the order of the help's verb list.
_ADD_PARSERS = (
    tabulate.add_parser,
    plan.add_parser,
    validate.add_parser,
    envelope.add_parser,
    forcemap.add_parser,
    study.add_parser,
    compare.add_parser,
    thermal.add_parser,
    protraction.add_parser,
    hopper.add_parser,
    export_c.add_parser,
    sweep.add_parser,
    simulate.add_parser,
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
    """Entry point of the ``strideplan`` command: run one verb, return its exit code (also for
    ``--help``, ``--version`` and usage errors, which argparse ends with ``SystemExit``).

    Exit codes: 0 done, 1 the answer is negative (an infeasible stride, a failed check), 2 bad
    input or a missing extra (one line on stderr), 130 interrupted by Ctrl-C (one line on
    stderr, no traceback).
    """
    verb: str | None = None
    with _CtrlC() as ctrl_c:
        try:
            parser = build_parser()
            args, extra = parser.parse_known_args(
                join_list_values(parser, sys.argv[1:] if argv is None else argv)
            )
            verb = _verb_name(args)
            if extra:  # reported by the verb's parser, whose usage the user needs
                _innermost(parser, args).error(f"unrecognized arguments: {' '.join(extra)}")
            if not getattr(args, "func", None):
                parser.print_help()
                return 2
            return int(args.func(args))
        except KeyboardInterrupt:
            return _interrupted(verb)
        except StrideplanError as exc:
            return _interrupted(verb) if ctrl_c.seen else report_error(verb, exc)
        except BrokenPipeError:  # output piped into `head` and closed: not an error
            sys.stderr.close()
            return 0
        except SystemExit as exc:  # argparse's --help, --version and usage errors (one line)
            return exc.code if isinstance(exc.code, int) else 2
        except Exception:
            if ctrl_c.seen:  # the interrupt arrived in an import, which reports it as another error
                return _interrupted(verb)
            raise


def _interrupted(verb: str | None) -> int:
    """Report Ctrl-C in one line on stderr; return its exit code, 130."""
    sys.stdout.flush()
    prog = f"strideplan {verb}" if verb else "strideplan"
    print(f"{prog}: interrupted", file=sys.stderr)
    return 130


@final
class _CtrlC:
    """Ctrl-C while :func:`main` runs, delivered as ``KeyboardInterrupt`` and remembered.

    Python drops an interrupt that lands in a finalizer (``__del__``, a weakref or GC callback:
    "Exception ignored in ..."): the unraisable hook sends it again, to the main thread, once the
    finalizer is done. An interrupt that lands in the import of an extension module comes out as
    an ``ImportError``; :attr:`seen` tells :func:`main` it was Ctrl-C, and where the importing
    code caught that error (an optional module's fallback) the next step of the long call raises
    it again (:func:`strideplan.progress.set_interrupt_seen`). Installed only in the main thread,
    over Python's default handler (an ignored SIGINT stays ignored); restored on exit.
    """

    def __init__(self) -> None:
        self.seen = False
        self._installed = False
        self._hook = sys.unraisablehook

    def __enter__(self) -> _CtrlC:
        if (
            threading.current_thread() is threading.main_thread()
            and signal.getsignal(signal.SIGINT) is signal.default_int_handler
        ):
            signal.signal(signal.SIGINT, self._on_sigint)
            sys.unraisablehook = self._unraisable
            self._installed = True
        return self

    def __exit__(self, *_: object) -> None:
        if self._installed:
            signal.signal(signal.SIGINT, signal.default_int_handler)
            sys.unraisablehook = self._hook
            set_interrupt_seen(False)

    def _on_sigint(self, _signum: int, _frame: object) -> None:
        self.seen = True
        set_interrupt_seen(True)  # raised again at the next step if an import swallows it
        raise KeyboardInterrupt

    def _unraisable(self, unraisable: Any) -> None:
        if isinstance(unraisable.exc_value, KeyboardInterrupt):
            _thread.interrupt_main()  # raised again in the main thread, outside the finalizer
        else:
            self._hook(unraisable)


def _verb_name(args: argparse.Namespace) -> str | None:
    """``VERB`` or ``study KIND``: the name of the command in messages."""
    verb = getattr(args, "verb", None)
    kind = getattr(args, "kind", None)
    return f"{verb} {kind}" if verb and kind and verb == "study" else verb


def _innermost(
    parser: argparse.ArgumentParser, args: argparse.Namespace
) -> argparse.ArgumentParser:
    """The parser of the verb (and study kind) in ``args``, else ``parser``."""
    for dest in ("verb", "kind"):
        name = getattr(args, dest, None)
        subs = next((a for a in parser._actions if isinstance(a, argparse._SubParsersAction)), None)
        if name is None or subs is None or name not in subs.choices:
            break
        parser = subs.choices[name]
    return parser
