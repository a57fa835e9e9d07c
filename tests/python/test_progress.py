"""The ``progress=`` argument of the long calls (strideplan.progress): a callable gets every step,
``True`` draws a tqdm bar on stderr or, without tqdm, writes one line per step there, ``False``
writes nothing, and anything else is refused."""

from __future__ import annotations

import signal
import sys
from importlib.util import find_spec

import numpy as np
import pytest

import strideplan as sp
from strideplan import studies
from strideplan.errors import InvalidArgumentError
from strideplan.progress import Progress, track


def test_a_callable_gets_every_step_and_the_total() -> None:
    calls: list[tuple[int, int]] = []
    with Progress(lambda d, n: calls.append((d, n)), 3, "work") as bar:
        for _ in range(3):
            bar.step()
    assert calls == [(1, 3), (2, 3), (3, 3)]


def test_without_tqdm_true_writes_one_line_per_step_on_stderr(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "tqdm", None)  # `import tqdm` now raises ImportError
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    assert list(track("abc", True, "letters", "letter")) == ["a", "b", "c"]
    out = capsys.readouterr()
    assert out.out == ""
    assert out.err.splitlines() == [
        "letters: 1/3 letter",
        "letters: 2/3 letter",
        "letters: 3/3 letter",
    ]


def test_with_tqdm_true_draws_a_bar_on_stderr(capsys: pytest.CaptureFixture[str]) -> None:
    assert find_spec("tqdm") is not None, "the test extras install tqdm"
    with Progress(True, 2, "bar test", "row") as bar:
        bar.step(2, note="all done")
    err = capsys.readouterr().err
    assert "bar test" in err
    assert "2/2" in err


def test_false_writes_nothing(capsys: pytest.CaptureFixture[str]) -> None:
    assert list(track(range(4), False, "quiet")) == [0, 1, 2, 3]
    assert capsys.readouterr() == ("", "")


@pytest.mark.parametrize("bad", ["yes", 1, 0.5])
def test_anything_else_is_refused(bad: object) -> None:
    with pytest.raises(InvalidArgumentError, match="progress must be True, False or a callable"):
        Progress(bad, 1, "x")


def test_tabulate_reports_its_rows() -> None:
    calls: list[tuple[int, int]] = []
    table = sp.tabulate(
        sp.Leg.front(),
        np.linspace(0.40, 0.50, 9),
        [0.0, 5.0],
        np.linspace(-0.3, 0.3, 1024),  # 4 rows of 1024 cells per batch
        progress=lambda d, n: calls.append((d, n)),
    )
    assert calls == [(4, 9), (8, 9), (9, 9)]
    quiet = sp.tabulate(
        sp.Leg.front(), np.linspace(0.40, 0.50, 9), [0.0, 5.0], np.linspace(-0.3, 0.3, 1024)
    )
    np.testing.assert_array_equal(table.coeffs, quiet.coeffs)  # batching changes no bit


def test_a_study_reports_its_designs() -> None:
    calls: list[tuple[int, int]] = []
    leg = sp.Leg.front()
    studies.compare_designs(
        leg,
        studies.add_point_mass(leg, 0.1),
        n_configs=30,
        grid=(40, 40),
        progress=lambda d, n: calls.append((d, n)),
    )
    assert calls == [(1, 2), (2, 2)]


def test_a_ctrl_c_an_import_swallowed_is_raised_at_the_next_step() -> None:
    """The command line's Ctrl-C handler as a verb's import meets it: the interrupt comes out of
    an extension module's import as an ImportError, which the importing code catches as a
    missing optional module. The verb's next step raises it again (it ran to its end before)."""
    from strideplan.cli import _CtrlC

    # Python's handler, as in a terminal (a background job inherits SIGINT ignored).
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with _CtrlC() as ctrl_c:
            try:
                try:
                    signal.raise_signal(signal.SIGINT)
                except KeyboardInterrupt as exc:
                    raise ImportError("interrupted while loading") from exc
            except ImportError:
                pass  # an optional module's fallback
            assert ctrl_c.seen
            with Progress(False, 3, "work") as bar:
                with pytest.raises(KeyboardInterrupt):
                    bar.step()
                assert bar.done == 0
        with Progress(False, 2, "work") as bar:  # after the verb: steps count again
            bar.step()
            bar.step()
        assert bar.done == 2
    finally:
        signal.signal(signal.SIGINT, before)
