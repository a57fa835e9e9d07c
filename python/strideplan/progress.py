"""Progress of the library's long calls: what their ``progress=`` argument means.

``progress`` is one of

* ``False`` or ``None``: nothing is shown;
* ``True``: a tqdm bar on stderr when tqdm is installed (the ``plot``, ``studies`` and ``sweep``
  extras bring it), otherwise one line per step on stderr, ``desc: done/total unit``;
* a callable ``progress(done, total)``: called after each step with the steps done and the total.

:class:`Progress` is the one implementation the long calls share (``tabulate``, the design
studies, the protraction optimiser).
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable, Iterator
from types import TracebackType
from typing import Any, TypeVar, final

from .errors import InvalidArgumentError

__all__ = [
    "Progress",
    "ProgressArg",
    "ProgressCallback",
    "check_progress",
    "set_interrupt_seen",
    "track",
]

#: A callable ``progress(done, total)``: called after each step.
ProgressCallback = Callable[[int, int], object]
#: What a ``progress=`` argument accepts (module docstring).
ProgressArg = bool | None | ProgressCallback

T = TypeVar("T")

# A Ctrl-C the command line has seen (strideplan.cli sets it while its verb runs). An interrupt
# that lands in an import comes out as an ImportError, which the importing code may catch as a
# missing optional module: the interrupt is then lost and the verb would run to its end. Every
# step of a long call raises it again instead.
_interrupt_seen = False


def set_interrupt_seen(seen: bool) -> None:
    """Mark a Ctrl-C as seen (``True``: every :meth:`Progress.step` raises ``KeyboardInterrupt``
    until it is cleared with ``False``). Used by the command line's Ctrl-C handler."""
    global _interrupt_seen  # noqa: PLW0603 - one flag per process, as the signal handler is
    _interrupt_seen = seen


def check_progress(progress: object) -> ProgressArg:
    """``progress`` if it is a bool, None or a callable (module docstring), else raise.

    Raises:
        InvalidArgumentError: anything else.
    """
    if progress is None or isinstance(progress, bool) or callable(progress):
        return progress
    msg = (
        f"progress must be True, False or a callable progress(done, total), got "
        f"{type(progress).__name__} {progress!r}"
    )
    raise InvalidArgumentError(msg)


@final
class Progress:
    """Reports the steps of one long call as its ``progress`` argument asks (module docstring).

    Args:
        progress: the call's ``progress`` argument.
        total: the number of steps.
        desc: what is being done, e.g. ``"tabulate front"``.
        unit: the name of one step, e.g. ``"row"``.

    Use as a context manager (the bar is closed on exit) and call :meth:`step` after each step.

    Raises:
        InvalidArgumentError: ``progress`` is not a bool, None or a callable.
    """

    def __init__(self, progress: object, total: int, desc: str, unit: str = "step") -> None:
        self._progress = check_progress(progress)
        self.total = int(total)
        self.desc = desc
        self.unit = unit
        self.done = 0
        self._bar: Any = None
        if self._progress is True:
            try:
                from tqdm.auto import tqdm
            except ImportError:
                pass
            else:
                self._bar = tqdm(total=self.total, desc=desc, unit=unit, leave=False)

    def step(self, n: int = 1, note: str = "") -> None:
        """Record ``n`` more steps done; ``note`` (e.g. ``"v = 5 m/s"``) is shown with them.

        Raises:
            KeyboardInterrupt: a Ctrl-C the command line saw was lost on its way (see
                :func:`set_interrupt_seen`).
        """
        if _interrupt_seen:
            raise KeyboardInterrupt
        self.done += n
        if self._bar is not None:
            self._bar.update(n)
            if note:
                self._bar.set_postfix_str(note)
        elif self._progress is True:
            extra = f" ({note})" if note else ""
            print(
                f"{self.desc}: {self.done}/{self.total} {self.unit}{extra}",
                file=sys.stderr,
                flush=True,
            )
        elif callable(self._progress):
            self._progress(self.done, self.total)

    def close(self) -> None:
        """Close the bar (if any)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def track(items: Iterable[T], progress: object, desc: str, unit: str = "step") -> Iterator[T]:
    """``items`` one by one, each counted as a step of :class:`Progress` once it is done."""
    seq = list(items)
    with Progress(progress, len(seq), desc, unit) as bar:
        for item in seq:
            yield item
            bar.step()
