"""Shared by the verbs: registration, help layout, number and list options, the leg of ``--leg``,
output paths checked before the work, optional extras, size limits, errors as one line on stderr
(exit code 2), JSON.

The module imports no optional dependency and no study module: every verb module registers its
parser with these helpers and imports its library modules when it runs.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from .._extras import has_module, require_extra
from ..errors import OutputPathError, SizeLimitError, StrideplanError
from ..forcemap import DEFAULT_VELOCITY  # the verbs' default speed, 5 m/s (its reason there)
from ..leg import Leg
from ..outputs import FIGURE_SUFFIXES, check_output, check_output_dir

__all__ = [
    "DEFAULT_VELOCITY",
    "FIGURE_HELP",
    "HelpFormatter",
    "ListAction",
    "Parser",
    "Run",
    "add_list_option",
    "add_verb",
    "check_figure",
    "check_folder",
    "check_output_file",
    "check_size",
    "exit_2_on",
    "fail",
    "finite_float",
    "join_list_values",
    "json_safe",
    "keep_existing",
    "load_leg",
    "note",
    "number_list",
    "print_json",
    "report_error",
    "require_figures",
    "show_progress",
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
            sep = "," if isinstance(action, ListAction) else " "
            shown = sep.join(f"{v:g}" if isinstance(v, float) else str(v) for v in default)
        else:
            shown = f"{default:g}" if isinstance(default, float) else str(default)
        return f"{text} (default: {shown.replace('%', '%%')})"

    def _format_args(self, action: argparse.Action, default_metavar: str) -> str:
        """A list option's values as its one metavar (``--x START,STOP,COUNT``), not as
        argparse's ``X [X ...]`` for several values."""
        if isinstance(action, ListAction):
            (metavar,) = self._metavar_formatter(action, default_metavar)(1)
            return f"[{metavar}]" if action.allow_empty else str(metavar)
        return super()._format_args(action, default_metavar)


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


def finite_float(text: str) -> float:
    """The type of number options: a finite number (``nan`` and ``inf`` are refused here, so
    no later check reports them as out of some range)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def number_list(text: str, *, integer: bool = False) -> list[float]:
    """The one parser of list options: numbers separated by commas (or spaces), negatives
    allowed, each finite (whole numbers for ``integer``).

    A value starting with ``-`` is read as the option's value, not as another option
    (:func:`join_list_values`); ``--x=-0.3,0.3,50`` works as well.
    """
    try:
        values = [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected numbers separated by commas, got {text!r}"
        ) from None
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected finite numbers, got {text!r}")
    if integer and not all(v == int(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected whole numbers, got {text!r}")
    return values


class ListAction(argparse.Action):
    """A list option: one or more values (``--x -0.3,0.3,50`` or ``--x -0.3 0.3 50``), each read
    by :func:`number_list`, stored as one flat list (of ints for ``integer``), of ``count``
    numbers when given, at least one unless ``allow_empty``."""

    def __init__(
        self,
        option_strings: list[str],
        dest: str,
        *,
        count: int | None = None,
        integer: bool = False,
        allow_empty: bool = False,
        **kw: Any,
    ) -> None:
        super().__init__(option_strings, dest, nargs="*" if allow_empty else "+", **kw)
        self.count = count
        self.integer = integer
        self.allow_empty = allow_empty

    def __call__(
        self,
        _parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: str | Sequence[Any] | None,
        _option_string: str | None = None,
    ) -> None:
        texts = [values] if isinstance(values, str) else list(values or [])
        try:
            numbers = [v for text in texts for v in number_list(text, integer=self.integer)]
        except argparse.ArgumentTypeError as exc:
            raise argparse.ArgumentError(self, str(exc)) from None
        if self.count is not None and len(numbers) != self.count:
            shown = self.metavar if isinstance(self.metavar, str) else f"{self.count} numbers"
            raise argparse.ArgumentError(
                self, f"expected {self.count} numbers {shown}, got {len(numbers)}"
            )
        if not numbers and not self.allow_empty:
            raise argparse.ArgumentError(self, "expected at least one number")
        setattr(namespace, self.dest, [int(v) for v in numbers] if self.integer else numbers)


def add_list_option(
    p: argparse.ArgumentParser | argparse._ArgumentGroup,
    *flags: str,
    count: int | None = None,
    integer: bool = False,
    allow_empty: bool = False,
    **kw: Any,
) -> argparse.Action:
    """Add a list option (:class:`ListAction`): numbers separated by commas or spaces."""
    return p.add_argument(
        *flags, action=ListAction, count=count, integer=integer, allow_empty=allow_empty, **kw
    )


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _looks_numeric(text: str) -> bool:
    """Whether ``text`` reads as numbers (nan and inf included: their option's type refuses
    them with the reason)."""
    parts = text.replace(",", " ").split()
    try:
        for v in parts:
            float(v)
    except ValueError:
        return False
    return bool(parts)


def join_list_values(parser: argparse.ArgumentParser, argv: Sequence[str]) -> list[str]:
    """``argv`` with the values of number options joined to their option, ``--opt -1,2`` and
    ``--opt -1 2`` written as ``--opt=-1,2``, for the verb (and study kind) being parsed.

    argparse takes a value that starts with ``-`` for an option unless it is a plain negative
    number (``-1e-3`` and ``-0.3,0.3`` are not); the values of a number option read as numbers,
    so the ones that do are joined to it: every following one for a list option
    (:class:`ListAction`), the next one for a number option (:func:`finite_float`).
    """
    current = parser
    args = list(argv)
    out: list[str] = []
    i = 0
    while i < len(args):
        tok = args[i]
        if tok == "--":
            out.extend(args[i:])
            break
        subs = _subparsers(current)
        if tok in subs:  # a verb or a study kind: its own options from here on
            current = subs[tok]
            out.append(tok)
            i += 1
            continue
        action = next((a for a in current._actions if tok in a.option_strings), None)
        i += 1
        if isinstance(action, ListAction) or (action is not None and action.type is finite_float):
            values: list[str] = []
            while i < len(args) and _looks_numeric(args[i]):
                values.append(args[i])
                i += 1
                if not isinstance(action, ListAction):
                    break
            out.append(f"{tok}={','.join(values)}" if values else tok)
        else:
            out.append(tok)
    return out


def load_leg(spec: str, option: str = "--leg") -> Leg:
    """A leg from ``front``, ``rear`` (the presets) or a JSON file of :meth:`Leg.to_dict`;
    ``option`` names the option in the messages."""
    if spec == "front":
        return Leg.front()
    if spec == "rear":
        return Leg.rear()
    path = Path(spec)
    if not path.is_file():
        if path.suffix.lower() == ".json" or "/" in spec or path.exists():
            what = "is a folder" if path.is_dir() else "does not exist"
            raise StrideplanError(
                f"{option}: the leg file {spec!r} {what}; give 'front', 'rear' or the path of "
                "a JSON file written by Leg.to_dict()"
            )
        raise StrideplanError(
            f"{option}: unknown leg {spec!r}: use 'front', 'rear' or a JSON file path"
        )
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


def check_figure(path: str | Path | None, option: str = "--plot") -> Path | None:
    """A figure option's path checked before the work starts (suffix, existing folder, the plot
    extra installed)."""
    if path is None:
        return None
    checked = check_output(path, FIGURE_SUFFIXES)
    require_figures(option)
    return checked


def require_figures(needed_by: str = "--plot") -> None:
    """Refuse, before the work, a figure without matplotlib (the ``plot`` extra):
    :class:`~strideplan.errors.MissingExtraError` naming ``needed_by`` and the extra."""
    require_extra("plot", "matplotlib", needed_by=needed_by)


def show_progress(args: argparse.Namespace) -> bool:
    """Whether to draw a progress bar: not ``--no-progress``, and tqdm installed (without it the
    verb runs without a bar)."""
    return not getattr(args, "no_progress", False) and has_module("tqdm")


def check_output_file(path: str | Path) -> Path:
    """An output file's path checked before the work starts (existing folder, not a folder)."""
    return check_output(path)


def keep_existing(path: Path, force: bool, option: str) -> None:
    """Refuse, before the work, to replace an existing output file unless ``force`` (the verb's
    ``--force``): :class:`OutputPathError` naming the file, ``--force`` and ``option``, the
    setting that chose the path."""
    if path.exists() and not force:
        raise OutputPathError(
            f"{str(path)!r} exists; pass --force to replace it, or choose another {option} path"
        )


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


def json_safe(value: Any) -> Any:
    """``value`` with every NaN and infinity (no such result: a speed past the search range, a
    friction ratio without a vertical force) as None, for :func:`print_json`."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    return value


def print_json(data: Any) -> None:
    """Print ``data`` as indented JSON (the ``--json`` output); NaN and infinity are refused."""
    _finite(data)
    print(json.dumps(data, indent=2, allow_nan=False))
