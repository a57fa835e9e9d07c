"""The command line's number options, option by option.

Checked: every list option (of every verb and study kind) reads a comma list and the same numbers
separated by spaces alike, negatives included (``--opt -1,2`` and ``--opt=-1,2``), and a list of
the wrong length is a usage error naming the expected count; every number option refuses nan and
infinity saying it must be a finite number (none is a plain ``float``); the options the README
names take comma lists.
"""

from __future__ import annotations

import argparse

import pytest

from strideplan.cli import build_parser, main
from strideplan.cli.common import ListAction, finite_float, join_list_values

#: What a command needs besides the option under test to parse.
REQUIRED = {"tabulate": ["-o", "t.sptable"], "export-c": ["t.sptable", "-o", "t.h"], "sweep": ["c"]}


def _commands() -> dict[str, argparse.ArgumentParser]:
    """Every command's parser: ``"plan"``, ..., ``"study mpc"``, ..."""

    def subs(p: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
        act = next((a for a in p._actions if isinstance(a, argparse._SubParsersAction)), None)
        return {} if act is None else dict(act.choices)

    verbs = subs(build_parser())
    return {**verbs, **{f"study {k}": p for k, p in subs(verbs["study"]).items()}}


def _actions(kind: type | object) -> list[tuple[str, argparse.Action]]:
    return [
        (cmd, a)
        for cmd, p in sorted(_commands().items())
        for a in p._actions
        if (isinstance(a, kind) if isinstance(kind, type) else a.type is kind)
    ]


LIST_OPTIONS = _actions(ListAction)
NUMBER_OPTIONS = _actions(finite_float)


def _parse(cmd: str, *argv: str) -> argparse.Namespace:
    parser = build_parser()
    words = [*cmd.split(), *REQUIRED.get(cmd.split(maxsplit=1)[0], []), *argv]
    return parser.parse_args(join_list_values(parser, words))


def _values(action: ListAction) -> list[float]:
    n = action.count or 2
    return (
        [float(i + 2) for i in range(n)] if action.integer else [-0.5 + 0.25 * i for i in range(n)]
    )


def _text(v: float) -> str:
    return f"{v:g}"


@pytest.mark.parametrize(
    ("cmd", "action"), LIST_OPTIONS, ids=[f"{c} {a.option_strings[0]}" for c, a in LIST_OPTIONS]
)
def test_list_option_reads_commas_and_spaces(cmd: str, action: ListAction) -> None:
    opt = action.option_strings[-1]
    want = _values(action)
    commas = ",".join(map(_text, want))
    for argv in ([opt, commas], [f"{opt}={commas}"], [opt, *map(_text, want)]):
        got = getattr(_parse(cmd, *argv), action.dest)
        assert got == want, argv
        assert all(isinstance(v, int) for v in got) == action.integer


@pytest.mark.parametrize(
    ("cmd", "action"),
    [(c, a) for c, a in LIST_OPTIONS if a.count is not None],
    ids=[f"{c} {a.option_strings[0]}" for c, a in LIST_OPTIONS if a.count is not None],
)
def test_list_of_the_wrong_length_is_a_usage_error(
    capsys: pytest.CaptureFixture[str], cmd: str, action: ListAction
) -> None:
    assert action.count is not None
    argv = [*cmd.split(), *REQUIRED.get(cmd.split(maxsplit=1)[0], [])]
    argv += [action.option_strings[-1], ",".join(["1"] * (action.count + 1))]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1
    assert f"expected {action.count} numbers" in err


@pytest.mark.parametrize(
    ("cmd", "action"),
    NUMBER_OPTIONS,
    ids=[f"{c} {a.option_strings[0]}" for c, a in NUMBER_OPTIONS],
)
@pytest.mark.parametrize("bad", ["nan", "inf", "-inf"])
def test_number_options_refuse_non_finite_values(
    capsys: pytest.CaptureFixture[str], cmd: str, action: argparse.Action, bad: str
) -> None:
    argv = [
        *cmd.split(),
        *REQUIRED.get(cmd.split(maxsplit=1)[0], []),
        action.option_strings[-1],
        bad,
    ]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1
    assert f"must be a finite number, got '{bad}'" in err


def test_no_number_option_is_a_plain_float() -> None:
    """Every float option goes through finite_float, so nan never reaches a range check."""
    plain = [
        (c, a.option_strings) for c, p in _commands().items() for a in p._actions if a.type is float
    ]
    assert plain == []
    assert len(NUMBER_OPTIONS) > 40  # the validator is in use, not bypassed


def test_negative_numbers_are_values() -> None:
    args = _parse("envelope", "--x", "-1e-2", "--velocity", "-2")
    assert (args.x, args.velocity) == (-0.01, -2.0)
    assert _parse("tabulate", "--x", "-0.3,0.3,50").x == [-0.3, 0.3, 50.0]


@pytest.mark.parametrize(
    ("cmd", "argv", "dest", "want"),
    [
        ("study mpc", ["--speeds", "2,5"], "speeds", [2.0, 5.0]),
        ("study mpc", ["--replay", "3,4"], "replay", [3.0, 4.0]),
        ("study mpc", ["--replay"], "replay", []),
        ("study voltage", ["--speeds", "2,3.5"], "speeds", [2.0, 3.5]),
        ("forcemap", ["--grid", "100,100"], "grid", [100, 100]),
        ("forcemap", ["--grid", "100", "120"], "grid", [100, 120]),
        ("plan", ["--gait", "30,1,0.2,2.5"], "gait", [30.0, 1.0, 0.2, 2.5]),
        ("plan", ["--drag", "1.2", "-1e-1", "0.1"], "drag", [1.2, -0.1, 0.1]),
        ("study height", ["--heights", "0.4,0.45", "0.5"], "heights", [0.4, 0.45, 0.5]),
        ("hopper", ["--disturbance", "mass,velocity"], "disturbance", [["mass", "velocity"]]),
    ],
)
def test_the_readme_lists_take_commas(cmd: str, argv: list[str], dest: str, want: object) -> None:
    assert getattr(_parse(cmd, *argv), dest) == want
