"""Shared by the verbs: registration, the leg of ``--leg``, exit code 2 on bad input, JSON output."""

from __future__ import annotations

import argparse
import functools
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..errors import StrideplanError
from ..leg import Leg

__all__ = ["Run", "add_verb", "exit_2_on", "fail", "load_leg", "print_json"]

Run = Callable[[argparse.Namespace], int]
"""A verb's ``func``: runs the verb on its parsed arguments and returns the exit code."""


def add_verb(
    subparsers: argparse._SubParsersAction[argparse.ArgumentParser],
    name: str,
    run: Run,
    *,
    help: str,
    description: str | None = None,
    formatter_class: type[argparse.HelpFormatter] = argparse.ArgumentDefaultsHelpFormatter,
) -> argparse.ArgumentParser:
    """Add the parser of the verb ``name``, which ``run`` runs; return it to add the options.

    ``help`` is the verb's line in the top-level help, ``description`` its own help's text. The
    default formatter appends each option's default to its help.
    """
    parser = subparsers.add_parser(
        name, help=help, description=description, formatter_class=formatter_class
    )
    parser.set_defaults(func=run)
    return parser


def load_leg(spec: str) -> Leg:
    """A leg from ``front``, ``rear`` (the presets) or a JSON file of :meth:`Leg.to_dict`."""
    if spec == "front":
        return Leg.front()
    if spec == "rear":
        return Leg.rear()
    path = Path(spec)
    if not path.is_file():
        raise StrideplanError(f"unknown leg {spec!r}: use 'front', 'rear' or a JSON file path")
    return Leg.from_dict(json.loads(path.read_text()))


def fail(message: str) -> int:
    """Report bad input on stdout; return its exit code, 2."""
    print(message)
    return 2


def exit_2_on(*errors: type[Exception], prefix: str) -> Callable[[Run], Run]:
    """Decorate a verb's ``func``: an exception in ``errors`` is reported by :func:`fail`.

    The message is ``prefix`` followed by the exception's. A :class:`StrideplanError` outside
    ``errors`` reaches :func:`strideplan.cli.main`, which reports it on stderr (also exit 2).
    """

    def decorate(run: Run) -> Run:
        @functools.wraps(run)
        def run_reporting(args: argparse.Namespace) -> int:
            try:
                return run(args)
            except errors as exc:
                return fail(f"{prefix}{exc}")

        return run_reporting

    return decorate


def print_json(data: Any) -> None:
    """Print ``data`` as indented JSON (the ``--json`` output)."""
    print(json.dumps(data, indent=2))
