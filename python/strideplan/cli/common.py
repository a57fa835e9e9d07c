"""Shared by the verbs: registration, help layout, list options, the leg of ``--leg``, output
paths checked before the work, size limits, errors as one line on stderr (exit code 2), JSON."""

from __future__ import annotations

import argparse
import functools
import json
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from ..errors import SizeLimitError, StrideplanError
from ..forcemap import DEFAULT_VELOCITY  # the verbs' default speed, 5 m/s (its reason there)
from ..leg import Leg
from ..outputs import FIGURE_SUFFIXES, check_output, check_output_dir

__all__ = [
    "DEFAULT_VELOCITY",
    "FIGURE_HELP",
    "HelpFormatter",
    "Parser",
    "Run",
    "add_verb",
    "check_figure",
    "check_folder",
    "check_output_file",
    "check_size",
    "exit_2_on",
    "fail",
    "float_list",
    "join_list_values",
    "load_leg",
    "note",
    "print_json",
    "report_error",
]

Run = Callable[[argparse.Namespace], int]
"""A verb's ``func``: runs the verb on its parsed arguments and returns the exit code."""

#: Appended to the help of every figure option.
FIGURE_HELP = "(.png, .svg or .pdf; the folder must exist; an existing file is replaced)"


class Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line on stderr (exit code 2)."""

    def error(self, message: str) -> NoReturn:
        """Report a usage error in one line and exit with code 2."""
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Descriptions as written (paragraphs kept); each option's default appended to its help
    unless the help states it, the option is a flag, or it has no default."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if (
            "default" in text
            or default is None
            or default is argparse.SUPPRESS
            or isinstance(default, bool)
            or action.option_strings == []
            or (isinstance(default, (list, tuple)) and not default)
        ):
            return text
        if isinstance(default, (list, tuple)):
            sep = "," if action.type is float_list else " "
            shown = sep.join(f"{v:g}" if isinstance(v, float) else str(v) for v in default)
        else:
            shown = f"{default:g}" if isinstance(default, float) else str(default)
        return f"{text} (default: {shown.replace('%', '%%')})"


def add_verb(
    subparsers: argparse._SubParsersAction[argparse.ArgumentParser],
    name: str,
    run: Run,
    *,
    help: str,
    description: str,
) -> argparse.ArgumentParser:
    """Add the parser of the verb ``name``, which ``run`` runs; return it to add the options.

    ``help`` is the verb's line in the top-level help, ``description`` its own help's text
    (written for users: what the verb does, with units). Each option's default is appended to
    its help by :class:`HelpFormatter`.
    """
    parser = subparsers.add_parser(
        name, help=help, description=description, formatter_class=HelpFormatter
    )
    parser.set_defaults(func=run)
    return parser


def float_list(text: str) -> list[float]:
    """The type of list options: numbers separated by commas (or spaces), negatives allowed.

    A value starting with ``-`` is read as this option's value, not as another option
    (:func:`join_list_values`); ``--x=-0.3,0.3,50`` works as well.
    """
    try:
        values = [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected numbers separated by commas, got {text!r}"
        ) from None
    if not values:
        raise argparse.ArgumentTypeError("expected at least one number")
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected finite numbers, got {text!r}")
    return values


def _list_options(parser: argparse.ArgumentParser) -> set[str]:
    """Option strings (of ``parser`` and its verbs) whose values are :func:`float_list`."""
    found: set[str] = set()
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                found |= _list_options(sub)
        elif action.type is float_list:
            found.update(action.option_strings)
    return found


def _looks_numeric(text: str) -> bool:
    try:
        float_list(text)
    except argparse.ArgumentTypeError:
        return False
    return True


def join_list_values(parser: argparse.ArgumentParser, argv: Sequence[str]) -> list[str]:
    """``argv`` with ``--opt -1,2`` written as ``--opt=-1,2`` for the list options of ``parser``.

    argparse takes a value that starts with ``-`` for an option unless it is a plain negative
    number; a list option's value is a number list, so one that reads as numbers is joined to its
    option. (Options taking several values, such as ``--heights -0.1 0.2``, keep working: argparse
    accepts plain negative numbers.)
    """
    options = _list_options(parser)
    args = list(argv)
    out: list[str] = []
    i = 0
    while i < len(args):
        tok = args[i]
        if tok == "--":
            out.extend(args[i:])
            break
        nxt = args[i + 1] if i + 1 < len(args) else ""
        if tok in options and nxt.startswith("-") and _looks_numeric(nxt):
            out.append(f"{tok}={nxt}")
            i += 2
        else:
            out.append(tok)
            i += 1
    return out


def load_leg(spec: str) -> Leg:
    """A leg from ``front``, ``rear`` (the presets) or a JSON file of :meth:`Leg.to_dict`."""
    if spec == "front":
        return Leg.front()
    if spec == "rear":
        return Leg.rear()
    path = Path(spec)
    if not path.is_file():
        raise StrideplanError(f"unknown leg {spec!r}: use 'front', 'rear' or a JSON file path")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise StrideplanError(f"cannot read the leg file {spec!r}: {exc}") from exc
    except json.JSONDecodeError as exc:
        raise StrideplanError(
            f"the leg file {spec!r} is not JSON ({exc.msg} at line {exc.lineno}); "
            "write it with Leg.to_dict()"
        ) from exc
    try:
        return Leg.from_dict(data)
    except (StrideplanError, KeyError, TypeError, ValueError, AttributeError) as exc:
        raise StrideplanError(
            f"the leg file {spec!r} does not describe a leg ({exc}); write it with Leg.to_dict()"
        ) from exc


def check_figure(path: str | Path | None) -> Path | None:
    """A figure option's path checked before the work starts (suffix, existing folder)."""
    return None if path is None else check_output(path, FIGURE_SUFFIXES)


def check_output_file(path: str | Path) -> Path:
    """An output file's path checked before the work starts (existing folder, not a folder)."""
    return check_output(path)


def check_folder(path: str | Path) -> Path:
    """An output folder checked before the work starts (it must exist)."""
    return check_output_dir(path)


def check_size(what: str, count: int, limit: int, option: str) -> None:
    """Refuse work of ``count`` units above ``limit``: :class:`SizeLimitError` naming both and
    the option that raises the limit."""
    if count > limit:
        raise SizeLimitError(
            f"{what}: {count:,} exceeds the limit of {limit:,}; shrink the work, or raise the "
            f"limit with {option} if the memory and time allow it"
        )


def report_error(verb: str | None, message: object) -> int:
    """Print ``strideplan VERB: error: MESSAGE`` as one line on stderr; return 2."""
    text = " ".join(str(message).split())
    prog = f"strideplan {verb}" if verb else "strideplan"
    print(f"{prog}: error: {text}", file=sys.stderr)
    return 2


def fail(message: str, verb: str | None = None) -> int:
    """Report bad input as one line on stderr; return its exit code, 2."""
    return report_error(verb, message)


def note(args: argparse.Namespace, message: str) -> None:
    """A line about the run (files written, ...): on stdout, or on stderr under ``--json`` so
    stdout holds the JSON alone."""
    print(message, file=sys.stderr if getattr(args, "json", False) else sys.stdout)


def exit_2_on(*errors: type[Exception], verb: str) -> Callable[[Run], Run]:
    """Decorate a verb's ``func``: an exception in ``errors`` is reported by :func:`fail`.

    A :class:`StrideplanError` outside ``errors`` reaches :func:`strideplan.cli.main`, which
    reports it the same way (also exit 2).
    """

    def decorate(run: Run) -> Run:
        @functools.wraps(run)
        def run_reporting(args: argparse.Namespace) -> int:
            try:
                return run(args)
            except errors as exc:
                return fail(str(exc), verb)

        return run_reporting

    return decorate


def _finite(data: Any, where: str = "result") -> None:
    if isinstance(data, float) and not math.isfinite(data):
        raise StrideplanError(f"{where} is {data}: no finite result to report")
    if isinstance(data, dict):
        for k, v in data.items():
            _finite(v, str(k))
    elif isinstance(data, (list, tuple)):
        for v in data:
            _finite(v, where)


def print_json(data: Any) -> None:
    """Print ``data`` as indented JSON (the ``--json`` output); NaN and infinity are refused."""
    _finite(data)
    print(json.dumps(data, indent=2, allow_nan=False))
