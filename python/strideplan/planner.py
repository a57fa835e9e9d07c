"""Python face of the C++ stride planner (thesis 5.2.3-5.2.4).

:class:`Planner` loads a table into the C++ core once, validates each call's inputs with specific
exceptions (:mod:`strideplan.errors`), calls the allocation-free C++ planner (GIL released,
forces passed without a copy when they are C-contiguous float64) and returns a frozen
:class:`Plan` holding that call's own results (a planner may be shared by threads), made by the
binding in the same call (``_core.PlanMaker``).
:meth:`Planner.constraints` and :meth:`Plan.constraints` give the same envelopes as
halfspaces ``A F <= b`` per sample of a stride (thesis 5.2.2-5.2.3), for a model predictive
controller (:mod:`strideplan.constraints`).

A plan is a value: what it evaluates lazily (:attr:`Plan.capability`, :meth:`Plan.constraints`,
the default supply of :meth:`Plan.required_bus_voltage`) uses the planner's torque limits, supply
and load limit of its own call (kept with the plan, a few numbers), not the ones the planner has
when the plan is read.
"""

from __future__ import annotations

import copy
import operator
import os
import threading
from typing import TYPE_CHECKING, Any, NamedTuple, NoReturn, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core
from .envelope import CONSTRAINTS, Halfspaces, torque_limits
from .errors import (
    CapacityError,
    EmptyProfileError,
    HeightOutOfRangeError,
    InfeasiblePlanError,
    LoadLimitError,
    PlanOptionError,
    ShapeError,
    SizeLimitError,
    StrideplanError,
    TouchdownOutOfRangeError,
    VelocityOutOfRangeError,
    as_real,
    raise_for_status,
)
from .tabulate import SHIPPED_TABLES, Table, shipped_table

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from .supply import Supply

__all__ = ["Plan", "Planner"]

# Constraint names by their C++ value (strideplan::Constraint): the vocabulary of
# Envelope.margin and strideplan.constraints (snake_case of the C++ enumerators).
_CONSTRAINTS = CONSTRAINTS


class _Settings(NamedTuple):
    """A planner's settings at one call: the core's (torque limits, supply and load limits, a
    ``_core.PlannerSettings`` the lazy C++ calls take) and the Python :class:`Supply` they came
    from. The planner makes a new one whenever a setting changes; each plan keeps the current one
    (one reference, no copy per plan)."""

    core: Any
    supply: Supply | None


@runtime_checkable
class _TableBytes(Protocol):
    """Anything that serialises to a ``.sptable`` (e.g. :class:`strideplan.Table`)."""

    def to_bytes(self) -> bytes: ...


class Plan:
    """One planned stride, made by :meth:`Planner.plan`; immutable (assigning an attribute raises
    AttributeError).

    A plan compares equal only to itself (its arrays have no single truth value to compare by)
    and is hashable. ``copy.copy`` gives the plan itself, ``copy.deepcopy`` a plan with copies of
    the arrays made by the same planner; a plan cannot be pickled (it holds its planner, whose
    C++ table is not picklable): pickle the attributes you need.
    """

    # Public attributes and internals are slots, each with its docstring.
    __slots__ = {  # noqa: RUF023  # in the documented order (help(), the API page)
        "feasible": "Some touchdown keeps every force sample inside its SDFE.",
        "touchdown": "Index ``k`` into the table's x grid of the chosen touchdown, or None.",
        "touchdown_x": (
            "Shoulder position at touchdown ``x_k`` [m] (shoulder relative to the foot), or None."
        ),
        "torques": (
            "(s, 2) actuator torques (shoulder, knee) of the chosen stride [N m], or None."
        ),
        "effort": (
            "The thesis's summed ``e`` of the chosen stride (5.2.3), "
            "``e = 1 - (ts/ts_max)^2/2 - (tk/tk_max)^2/2`` per sample: 1 at zero torque, 0 with "
            "both torques at their limits, so a larger effort means less torque and the planner "
            "picks the feasible touchdown of largest effort; or None."
        ),
        "margins": "(s,) signed distance [N] of each sample to its SDFE boundary, or None.",
        "velocity": "Forward speed planned at [m/s].",
        "height": "Shoulder height planned at [m].",
        "dt": "Time between force samples ``dx / v`` [s].",
        "_capability": (
            "R once evaluated; before, the bytes of the forces as planned (what it is evaluated "
            "from on first access); None when planned with capability=False."
        ),
        "_codes": "The binding constraints' codes (strideplan::Constraint values), or None.",
        "_planner": "The Planner that made the plan: constraints(), joint_rates(), lazy R.",
        "_settings": (
            "The planner's limits, supply and load limit at this plan's call: what the lazy "
            "results use."
        ),
    }
    feasible: bool
    touchdown: int | None
    touchdown_x: float | None
    torques: NDArray[np.float64] | None
    effort: float | None
    margins: NDArray[np.float64] | None
    velocity: float
    height: float
    dt: float
    _capability: NDArray[np.bool_] | bytes | None
    _codes: bytes | None
    _planner: Planner
    _settings: _Settings

    def __init__(self) -> None:
        raise TypeError("a Plan is made by Planner.plan")

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"a Plan is immutable: cannot set {name!r}")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"a Plan is immutable: cannot delete {name!r}")

    def __reduce__(self) -> NoReturn:
        msg = (
            "a Plan cannot be pickled: it holds its Planner, whose C++ table is not picklable; "
            "pickle the attributes you need (e.g. plan.torques)"
        )
        raise TypeError(msg)

    def __copy__(self) -> Plan:
        return self

    def __deepcopy__(self, memo: dict[int, Any]) -> Plan:
        plan: Plan = _new_plan(Plan)
        for name in Plan.__slots__:
            value = getattr(self, name)
            # The planner is shared, not copied: it holds the loaded C++ table and workspace; the
            # settings are an immutable value.
            shared = name in ("_planner", "_settings")
            object.__setattr__(plan, name, value if shared else copy.deepcopy(value, memo))
        return plan

    @property
    def capability(self) -> NDArray[np.bool_] | None:
        """The (p, s) boolean capability matrix ``R`` (entry (i, j): sample j inside the SDFE at
        ``x_i``). Evaluated on first access by default (the plan itself uses the early-exit
        search), with the planner's limits, supply and load limit of this plan's call; None when
        planned with ``capability=False``."""
        cap = self._capability
        if type(cap) is bytes:  # the forces as planned: evaluate R once
            cap = self._planner._full_capability(
                cap, self.height, self.velocity, self._settings.core
            )
            object.__setattr__(self, "_capability", cap)
        return cap  # type: ignore[return-value]  # not bytes: evaluated above

    @property
    def binding(self) -> list[str] | None:
        """Name of the constraint giving each margin ("shoulder_torque", "knee_torque",
        "contact", "friction", "load": the names of ``Envelope.margin``), or None when
        infeasible."""
        if self._codes is None:
            return None
        return [_CONSTRAINTS[c] for c in self._codes]

    def __repr__(self) -> str:
        if not self.feasible:
            head = "Plan(feasible=False"
        else:
            head = (
                f"Plan(feasible=True, touchdown={self.touchdown}, "
                f"touchdown_x={self.touchdown_x:.4f}, effort={self.effort:.4f}"
            )
        s = "?" if self.torques is None else self.torques.shape[0]
        return (
            f"{head}, samples={s}, height={self.height}, velocity={self.velocity}, "
            f"dt={self.dt:.6g})"
        )

    def constraints(self) -> Halfspaces:
        """The SDFEs of the chosen stride as halfspaces: ``(A, b)``, ``A`` (s, m, 2), ``b`` (s, m),
        sample j inside iff ``A[j] @ F[j] <= b[j]`` (:meth:`Planner.constraints` at this plan's
        touchdown, height and speed, with the planner's limits, supply and load limit of this
        plan's call; rows :data:`strideplan.constraints.ROW_NAMES`).

        Raises:
            InfeasiblePlanError: the plan has no feasible touchdown.
        """
        if not self.feasible or self.touchdown is None or self.torques is None:
            msg = (
                "this plan is infeasible (no touchdown keeps every sample inside its SDFE), so "
                "it has no stride to constrain; call planner.constraints(k, n_samples, "
                "height=..., velocity=...) for a touchdown k of your choice"
            )
            raise InfeasiblePlanError(msg)
        return self._planner._constraints(
            self.touchdown, len(self.torques), self.height, self.velocity, self._settings.core
        )

    def joint_rates(self) -> NDArray[np.float64]:
        """Actuated joint rates (s, 2) [rad/s] of the chosen stride's samples (a version-2
        table: :meth:`Planner.joint_rates` at this plan's touchdown, height and speed).

        Raises:
            InfeasiblePlanError: the plan has no feasible touchdown.
            TableNoJointRatesError: the table has no joint rates (format version 1).
        """
        if not self.feasible or self.touchdown is None or self.torques is None:
            raise InfeasiblePlanError("this plan is infeasible: it has no stride and no rates")
        k = self.touchdown
        rates = self._planner.joint_rates(height=self.height, velocity=self.velocity)
        return rates[k : k + len(self.torques)]

    def required_bus_voltage(self, supply: Supply | None = None) -> float:
        """The lowest bus voltage [V] at which this stride (its touchdown and torques) stays
        within the drives: ``max |R i + k_e N qd|`` over samples and actuators
        (:func:`strideplan.supply.required_bus_voltage`), ``inf`` if a current limit is exceeded.
        ``supply`` defaults to the planner's at this plan's call.

        Raises:
            InfeasiblePlanError, TableNoJointRatesError: as :meth:`joint_rates`.
            StrideplanError: no supply given and the planner has none.
        """
        sup = self._settings.supply if supply is None else supply
        if sup is None:
            msg = "give a Supply (the planner had none for this plan) to compute a voltage"
            raise StrideplanError(msg)
        if not self.feasible or self.touchdown is None or self.torques is None:
            raise InfeasiblePlanError("this plan is infeasible: it has no stride and no rates")
        return self._planner._bus_voltage(
            sup, self.touchdown, self.torques, self.height, self.velocity
        )


# Why this form (bench/README.md has the figures): the binding (``_core.PlanMaker``) makes the
# Plan in the call that plans and stores each value at its slot's offset: no Python code runs per
# field, and attributes read as plain slots. It checks once that these slots are the ones it
# fills.
# object.__new__ skips Plan.__init__, which refuses (a Plan is made by Planner.plan only).
_new_plan: Any = object.__new__

#: Most force samples a planner may be sized for: far beyond any table's positions (a profile
#: has at most as many samples as the table has positions), and inside the C++ ``int``.
MAX_SAMPLES = 1 << 20


def _load_core_table(table: object) -> Any:
    """Load ``table`` (a Table-like object, a shipped table's name or a path) into the C++ core."""
    if isinstance(table, str) and table in SHIPPED_TABLES:
        table = shipped_table(table)
    if isinstance(table, (str, os.PathLike)):
        path = os.fspath(table)
        status, core = _core.load_table(path)
        if not os.path.exists(path):  # perhaps a misspelt shipped table's name
            raise_for_status(status, _core.to_string(status), path=path, shipped=SHIPPED_TABLES)
        raise_for_status(status, _core.to_string(status), path=path)
        return core
    if isinstance(table, (bytes, bytearray, memoryview)):
        data = bytes(table)
    elif isinstance(table, _TableBytes) and not isinstance(table, int):
        data = table.to_bytes()
    else:
        data = None
    if isinstance(data, bytes):
        status, core = _core.load_table_from_memory(data)
        raise_for_status(status, _core.to_string(status), table=type(table).__name__)
        return core
    msg = (
        "table must be a strideplan.Table, the bytes of a .sptable, a shipped table's name "
        f"({', '.join(map(repr, SHIPPED_TABLES))}) or a path to a .sptable, got "
        f"{type(table).__name__}"
    )
    raise TypeError(msg)


def _limits(limits: object) -> Any:
    """A ``_core.TorqueLimits`` from a TorqueLimits or a pair ``(ts_max, tk_max)``, checked to
    lie in the physical range (:data:`strideplan.envelope.TORQUE_LIMIT_RANGE`)."""
    if isinstance(limits, _core.TorqueLimits):
        limits = (limits.ts_max, limits.tk_max)
    return _core.TorqueLimits(*torque_limits(limits))


def _raise_status(code: int, **context: object) -> NoReturn:
    """Raise the error of the C++ ``Status`` ``code`` (a failed call's), with ``context``."""
    status = _core.Status(code)
    raise_for_status(status, _core.to_string(status), **context)
    raise AssertionError(f"{status!r} is not an error")  # the binding reports error codes only


class Planner:
    """Stride planner on the C++ core (thesis 5.2.3): touchdown of largest effort + torques.

    Args:
        table: a :class:`strideplan.Table` (anything with ``to_bytes()``), the bytes of a
            ``.sptable``, the name of a shipped table (``"front"``, ``"rear"``:
            :data:`strideplan.tabulate.SHIPPED_TABLES`, as ``strideplan plan --table front``),
            or a path to a ``.sptable`` (``"./front"`` for a file named like a shipped table).
        max_samples: most force samples per profile (sizes the workspace once).
        limits: actuator torque limits ``(ts_max, tk_max)`` [N m] overriding the table's, e.g. a
            thermal budget (:mod:`strideplan.thermal`); None uses the table's.
        supply: a :class:`strideplan.supply.Supply`: plan within the torques its drives make at
            each position's joint rates (back-EMF and bus voltage; a version-2 table), combined
            with ``limits``; None (default): no supply limit, plans unchanged.
        load_limit: structural load limit [N] on each sample's foot force along the leg,
            ``u . (F - F_zf)`` with ``u`` the unit vector from the foot to the shoulder of its
            state ``(x, h)`` (the leg's rated force, e.g.
            :data:`strideplan.envelope.RATED_LOAD_FRONT`; docs/structural-load.md); binds as
            ``"load"``. None (default): no load limit, plans unchanged bit for bit.
        between_rows: how a height strictly between the table's rows is answered: ``"blend"``
            (default) the linear blend of the two rows (tables/README.md; its measured error in
            docs/tables.md), or ``"exact"``: the row the leg's direct dynamics give at that height
            (:meth:`strideplan.tabulate.Table.exact_row`, tabulated on the first call at a height and kept
            for the last ``EXACT_ROWS`` (32) heights asked), so no plan, capability or constraint row
            admits a force the direct dynamics refuse (to float64 rounding, as on a row). Heights
            on a row are planned alike in both modes.

    Raises:
        TableFileError, TableMagicError, TableVersionError: the table cannot be loaded.
        TableTruncatedError, TableChecksumError, TableShapeError, TableNonFiniteError: the
            table cannot be loaded.
        InvalidArgumentError: ``limits`` outside the physical range
            :data:`strideplan.envelope.TORQUE_LIMIT_RANGE` (1e-6 to 1e6 N m).
        SizeLimitError: ``max_samples`` not an integer in ``[1, MAX_SAMPLES]``.
        TableNoJointRatesError, SupplyInputError, SupplyCurrentError: ``supply`` cannot be used.
        LoadLimitError: ``load_limit`` not a finite force > 0.
        PlanOptionError: ``between_rows`` is not ``"blend"`` or ``"exact"``.

    Threads: a planner may be shared by threads. Its calls take turns (a lock held for the C++
    work and the copying out of its results), so each :class:`Plan` is its own call's; the GIL
    is released during the C++ work, so planners on separate threads plan in parallel
    (docs/plan-a-stride.md, "Threads").
    """

    def __init__(
        self,
        table: object,
        *,
        max_samples: int = 64,
        limits: tuple[float, float] | Sequence[float] | None = None,
        supply: Supply | None = None,
        load_limit: float | None = None,
        between_rows: str = "blend",
    ) -> None:
        if between_rows not in _BETWEEN_ROWS:
            msg = f"between_rows must be 'blend' or 'exact', got {between_rows!r}"
            raise PlanOptionError(msg)
        try:
            n_samples = operator.index(max_samples)
        except TypeError:
            msg = f"max_samples must be an integer, got {type(max_samples).__name__}"
            raise SizeLimitError(msg) from None
        if not 1 <= n_samples <= MAX_SAMPLES:
            msg = (
                f"max_samples must be in [1, {MAX_SAMPLES}], got {max_samples}; a profile has at "
                "most as many samples as the table has positions"
            )
            raise SizeLimitError(msg)
        self._table = _load_core_table(table)
        self._capacity = _core.Capacity(self._table.n_positions, n_samples)
        if limits is None:
            self._core = _core.Planner(self._table, self._capacity)
        else:
            lim = _limits(limits)
            self._core = _core.Planner(self._table, self._capacity, lim)
        # Makes the Plan in the call that plans, into its own reused PlanResult.
        self._maker = _core.PlanMaker(self._core, Plan)
        self._make_plan: Callable[..., Plan] = self._maker.plan  # a builtin, bound once
        self._x = np.asarray(self._table.x)
        self._x.flags.writeable = False
        # Constraint rows for the longest stride the table holds (k + s <= p), sized once.
        self._rows = _core.ConstraintRows(int(self._table.n_positions))
        self._supply: Supply | None = None
        self._settings = _Settings(self._core.settings, None)
        # The last supply of _bus_voltage and its C++ Supply (made once per supply).
        self._bus_supply: tuple[Supply, Any] | None = None
        if supply is not None:
            self.set_supply(supply)
        if load_limit is not None:
            self.set_load_limit(load_limit)
        # "exact": the Python table (its leg and grid) and, by height, the planner answering each
        # of the last heights asked (the exact row's between rows, this one on a row).
        self._exact_rows: dict[float, Planner] | None = None
        if between_rows == "exact":
            self._source = Table._from_core(self._table)
            self._exact_lock = threading.Lock()
            self._exact_rows = {}
            self._make_plan = self._make_exact_plan

    @property
    def between_rows(self) -> str:
        """How heights between the table's rows are answered: ``"blend"`` or ``"exact"``."""
        return "blend" if self._exact_rows is None else "exact"

    def _answering(self, height: object) -> Planner:
        """The planner that answers ``height``: this one in the blend mode and on a row (or out
        of range, which it reports), else the planner of the exact row at that height."""
        rows = self._exact_rows
        if rows is None or type(height) is not float:
            return self
        planner = rows.get(height)
        if planner is not None:
            return planner
        status, _, w = self._table.locate_height(height)
        if status != _core.Status.Ok:
            return self
        if w == 0.0:
            planner = self
        else:
            planner = Planner(
                self._source.exact_row(height),
                max_samples=self.max_samples,
                limits=self.limits,
                supply=self._supply,
                load_limit=self.load_limit,
            )
        with self._exact_lock:  # threads sharing the planner change the dict one at a time
            while len(rows) >= EXACT_ROWS:  # the oldest first (a dict keeps insertion order)
                del rows[next(iter(rows))]
            rows[height] = planner
        return planner

    def _make_exact_plan(
        self,
        forces: object,
        height: object,
        velocity: object,
        capability: object,
        _planner: Planner,
        settings: _Settings,
    ) -> Plan:
        """The binding's plan call of the planner answering ``height`` (:meth:`_answering`),
        with that planner's settings: a plan between rows is its exact row's."""
        if type(height) is not float:
            raise TypeError("height: the checked path converts it")
        target = self._answering(height)
        if target is not self:
            settings = target._settings
        plan: Plan = target._maker.plan(forces, height, velocity, capability, target, settings)
        return plan

    def _settings_changed(self) -> None:
        """A new settings value for the plans from now on (those made before keep theirs); the
        exact rows' planners are made again with it."""
        self._settings = _Settings(self._core.settings, self._supply)
        if getattr(self, "_exact_rows", None):
            self._exact_rows = {}

    # ------------------------------------------------------------------ structural load limit
    @property
    def load_limit(self) -> float | None:
        """The structural load limit in use [N], or None."""
        load = float(self._core.load_limit)
        return None if load == float("inf") else load

    def set_load_limit(self, load: float | None) -> None:
        """Limit each sample's foot force along the leg ``u . d <= load`` [N] from the next plan
        on (the leg's rated force, docs/structural-load.md); None removes the limit.

        Raises:
            LoadLimitError: ``load`` is not a finite force > 0.
        """
        if load is None:
            self._core.clear_load_limit()
            self._settings_changed()
            return
        value = as_real(load, "load_limit", LoadLimitError)
        status = self._core.set_load_limit(value)
        raise_for_status(status, _core.to_string(status), load_limit=load)
        self._settings_changed()

    # ------------------------------------------------------------------ supply limit
    @property
    def supply(self) -> Supply | None:
        """The supply limit in use, or None."""
        return self._supply

    def set_supply(self, supply: Supply | None) -> None:
        """Use ``supply`` (a :class:`strideplan.supply.Supply`) from the next plan on; None
        removes the supply limit.

        Raises:
            TableNoJointRatesError: the table is format version 1 (no joint rates).
            SupplyInputError, SupplyCurrentError: a parameter the C++ core rejects.
        """
        if supply is None:
            self._core.clear_supply()
            self._supply = None
            self._settings_changed()
            return
        status = self._core.set_supply(supply.to_core())
        t = self._table
        raise_for_status(
            status,
            _core.to_string(status),
            format_version=int(t.format_version),
            bus_voltage=supply.bus_voltage,
            table_limits=(float(t.ts_max), float(t.tk_max)),
        )
        self._supply = supply
        self._settings_changed()

    def joint_rates(self, *, height: float, velocity: float) -> NDArray[np.float64]:
        """Actuated joint rates (p, 2) [rad/s] along the grid at ``height`` and forward speed
        ``velocity``: the table's rates per unit speed, rows blended as every coefficient
        (tables/README.md), times the speed; zeros at invalid cells.

        Raises:
            TableNoJointRatesError: the table is format version 1.
            HeightOutOfRangeError: ``height`` outside the table's rows.
        """
        h = as_real(height, "height [m]", HeightOutOfRangeError)
        v = as_real(velocity, "velocity [m/s]", VelocityOutOfRangeError)
        target = self._answering(h)
        if target is not self:
            return target.joint_rates(height=h, velocity=v)
        tab = self._table
        status, rates = tab.joint_rates(h, v)
        context: dict[str, object] = {"format_version": int(tab.format_version)}
        if status == _core.Status.ErrorHeightOutOfRange:
            context = {
                "height": h,
                "table_heights": (float(tab.heights[0]), float(tab.heights[-1])),
            }
        raise_for_status(status, _core.to_string(status), **context)
        rates_out: NDArray[np.float64] = rates
        return rates_out

    def _bus_voltage(
        self, supply: Supply, k: int, torques: NDArray[np.float64], h: float, v: float
    ) -> float:
        """:func:`strideplan.supply.required_bus_voltage` of ``torques`` (s, 2) at the joint
        rates of the stride at touchdown ``k`` (:meth:`joint_rates` rows ``k..k+s-1``), bit for
        bit: the C++ ``_core.stride_bus_voltage`` reads the table's rates at those positions
        only and applies the same formula."""
        cached = self._bus_supply
        if cached is None or (cached[0] is not supply and cached[0] != supply):
            cached = self._bus_supply = (supply, supply.to_core())
        status, volts = _core.stride_bus_voltage(self._table, cached[1], k, torques, h, v)
        if status != 0:  # a version-1 table: joint_rates raises the error naming the fix
            self.joint_rates(height=h, velocity=v)
            _raise_status(status)
        return float(volts)

    # ------------------------------------------------------------------ properties
    @property
    def table(self) -> Any:
        """The loaded ``_core.EnvelopeTable``."""
        return self._table

    @property
    def x(self) -> NDArray[np.float64]:
        """Shoulder positions of the table's grid (p,) [m]."""
        return self._x

    @property
    def heights(self) -> NDArray[np.float64]:
        """Height rows of the table [m]."""
        return np.asarray(self._table.heights)

    @property
    def v_min(self) -> float:
        """Lowest speed the table answers [m/s]."""
        return float(self._table.v_min)

    @property
    def v_max(self) -> float:
        """Highest speed the table answers [m/s]."""
        return float(self._table.v_max)

    @property
    def max_samples(self) -> int:
        """Most force samples per profile."""
        return int(self._capacity.samples)

    @property
    def limits(self) -> tuple[float, float]:
        """Torque limits in use ``(ts_max, tk_max)`` [N m]."""
        lim = self._core.limits
        return (float(lim.ts_max), float(lim.tk_max))

    def __repr__(self) -> str:
        return (
            f"Planner(positions={self._table.n_positions}, max_samples={self.max_samples}, "
            f"heights={self.heights.tolist()}, v=[{self.v_min}, {self.v_max}] m/s, "
            f"limits={self.limits}, kernel={self.kernel!r})"
        )

    @property
    def kernel(self) -> str:
        """The C++ inner-loop kernel chosen for this CPU: ``"avx2"`` or ``"baseline"``."""
        return str(self._core.kernel)

    # ------------------------------------------------------------------ planning
    def plan(
        self,
        forces: ArrayLike,
        *,
        height: float,
        velocity: float,
        capability: bool | None = None,
    ) -> Plan:
        """Plan one stride: the feasible touchdown of largest effort (least torque for the limits,
        :attr:`Plan.effort`) and its torques.

        Args:
            forces: (s, 2) demanded body forces ``(F_x, F_y)`` [N], one row per sample, sampled
                every ``dt = dx / velocity`` along the stride.
            height: shoulder height [m], on or between the table's rows.
            velocity: forward speed [m/s], > 0 and inside the table's range.
            capability: None (default): plan with the early-exit search only and evaluate the
                full (p, s) capability matrix on the first access of ``plan.capability`` (with
                this call's settings); True: evaluate it with the plan; False: never
                (``plan.capability`` is None). Only these three (a real bool, not ``1`` or
                ``np.True_``).

        Raises:
            PlanOptionError: ``capability`` is not True, False or None.
            ShapeError: ``forces`` is not a real numeric (s, 2) array.
            EmptyProfileError, CapacityError, TooManySamplesError: see :mod:`strideplan.errors`.
            HeightOutOfRangeError, VelocityOutOfRangeError, NonFiniteForceError: see
                :mod:`strideplan.errors`.
        """
        try:
            # The common case (float64 C-contiguous (s, 2) forces, float height and speed, a valid
            # capability) goes straight through: the binding takes nothing else and raises
            # TypeError for anything else, _core.PlanError for a failed plan. It makes the Plan
            # from its results copied out under the planner's lock: they are this call's own even
            # when threads share the planner.
            return self._make_plan(forces, height, velocity, capability, self, self._settings)
        except (TypeError, _core.PlanError):
            pass  # the inputs to check and convert, or the error to raise: the checked path's
        return self._plan_checked(forces, height, velocity, capability)

    def _plan_checked(
        self, forces: ArrayLike, height: object, velocity: object, capability: object
    ) -> Plan:
        """:meth:`plan` with its inputs checked and converted first, its errors raised with what
        to show with them (the binding refused them as they were, or the plan failed)."""
        h = height if type(height) is float else as_real(height, "height [m]")
        v = velocity if type(velocity) is float else as_real(velocity, "velocity [m/s]")
        if capability is not None and capability is not True and capability is not False:
            msg = (
                "capability must be True (the full matrix now), False (none) or None (on first "
                f"access), got {type(capability).__name__} {capability!r}; pass a real bool"
            )
            raise PlanOptionError(msg)
        f = _as_forces(forces)
        try:
            return self._make_plan(f, h, v, capability, self, self._settings)
        except _core.PlanError as exc:
            code = int(exc.args[0])
        status = _core.Status(code)
        if status.name == "ErrorCapacity":
            raise _capacity_error(f.shape[0], self.max_samples, int(self._table.n_positions))
        _raise_status(code, **_context(status, self, f, h, v))

    def _full_capability(
        self, forces: bytes, height: float, velocity: float, settings: Any
    ) -> NDArray[np.bool_]:
        """The full capability matrix of a profile this planner has planned once already (its
        bytes, as a lazy plan keeps them), with that plan's ``settings`` (a
        ``_core.PlannerSettings``; the planner's stay as they are)."""
        # Into the result plan() reuses: the binding copies the matrix out under the planner's
        # lock, so a thread sharing the planner never sees another call's entries.
        try:
            cap: NDArray[np.bool_] = self._maker.full_capability(forces, height, velocity, settings)
        except _core.PlanError as exc:
            code = int(exc.args[0])
        else:
            return cap
        _raise_status(code)

    def constraints(self, k: int, n_samples: int, *, height: float, velocity: float) -> Halfspaces:
        """The SDFEs of the stride at touchdown ``k`` as halfspaces (thesis 5.2.2-5.2.3).

        Sample j is at ``x[k + j]``; its rows are the ones :meth:`plan` tests there (same table
        rows, height blend, speed terms, torque limits, supply and load limit), so
        ``A[j] @ F[j] <= b[j]`` for every j is ``plan`` finding touchdown k feasible for ``F``,
        up to rounding and the contact row admitting ``d_y = 0``.

        Args:
            k: touchdown index, ``0 <= k <= p - n_samples``.
            n_samples: stride samples ``s >= 1``.
            height: shoulder height [m], on or between the table's rows.
            velocity: forward speed [m/s], > 0 and inside the table's range.

        Returns:
            ``(A, b)``: ``A`` (s, m, 2), ``b`` (s, m), always m = 8 rows named
            :data:`strideplan.constraints.ROW_NAMES` (also ``result.names``), the last
            ``"load"``: ``F_y <= F_zf,y + load_limit``, ``b = +inf`` without a load limit
            (docs/constraints.md).

        Raises:
            TypeError: ``k`` or ``n_samples`` is not an integer.
            EmptyProfileError, TouchdownOutOfRangeError: see :mod:`strideplan.errors` (also for
                integers beyond the core's ``int``).
            HeightOutOfRangeError, VelocityOutOfRangeError: see :mod:`strideplan.errors`.
        """
        kk = operator.index(k)
        s = operator.index(n_samples)
        lo, hi = _C_INT
        if not (lo <= kk <= hi and lo <= s <= hi):  # beyond the core's int: beyond every table
            if s < 1:
                raise EmptyProfileError(f"n_samples must be >= 1, got one below {lo}")
            msg = (
                f"need 0 <= k and k + n_samples <= {int(self._table.n_positions)} (the table's "
                f"positions), got an integer beyond [{lo}, {hi}]"
            )
            raise TouchdownOutOfRangeError(msg)
        h = as_real(height, "height [m]")
        v = as_real(velocity, "velocity [m/s]")
        return self._answering(h)._constraints(kk, s, h, v, None)

    def _constraints(self, k: int, s: int, h: float, v: float, settings: Any) -> Halfspaces:
        """:meth:`constraints` on checked numbers, with ``settings`` (a plan's
        ``_core.PlannerSettings``) or, for None, the planner's own."""
        code, A, b = self._core.constraints_arrays(k, s, h, v, self._rows, settings)
        if code < 0:
            status = _core.Status(code)
            tab = self._table
            context: dict[str, object] = {"k": k, "n_samples": s}
            if status.name == "ErrorHeightOutOfRange":
                context = {
                    "height": h,
                    "table_heights": (float(tab.heights[0]), float(tab.heights[-1])),
                }
            elif status.name == "ErrorVelocityOutOfRange":
                context = {"velocity": v, "table_speeds": (float(tab.v_min), float(tab.v_max))}
            else:
                context["positions"] = int(tab.n_positions)
            raise_for_status(status, _core.to_string(status), **context)
        return Halfspaces(A, b)


#: The modes of ``Planner(..., between_rows=)``.
_BETWEEN_ROWS = ("blend", "exact")
#: Most heights between rows whose exact rows a ``between_rows="exact"`` planner keeps.
EXACT_ROWS = 32

#: Range of the core's ``int`` (touchdown indices and sample counts).
_C_INT = (-(2**31), 2**31 - 1)


def _as_forces(forces: ArrayLike) -> NDArray[np.float64]:
    """``forces`` as a C-contiguous, aligned float64 (s, 2) array (copied only when needed)."""
    if (
        type(forces) is np.ndarray
        and forces.dtype == np.float64
        and forces.ndim == 2
        and forces.shape[1] == 2
        and forces.flags.c_contiguous
        and forces.flags.aligned
    ):
        return forces  # the common case, no copy and no further checks
    try:
        a = np.asarray(forces)
    except (TypeError, ValueError) as exc:
        msg = f"forces must be a numeric array of shape (s, 2), got {type(forces).__name__}"
        raise ShapeError(msg) from exc
    if a.dtype.kind not in "biuf":
        msg = (
            f"forces must be a real numeric array of shape (s, 2), got dtype {a.dtype}; "
            "pass float64 body forces [N]"
        )
        raise ShapeError(msg)
    if a.ndim != 2 or a.shape[1] != 2:
        msg = f"forces must have shape (s, 2) (one (F_x, F_y) row per sample), got shape {a.shape}"
        raise ShapeError(msg)
    if a.dtype != np.float64 or not a.flags.c_contiguous:
        a = np.ascontiguousarray(a, dtype=np.float64)
    if not a.flags.aligned:  # e.g. a view at an odd byte offset: ascontiguousarray keeps it
        a = a.copy()
    return a


def _capacity_error(samples: int, max_samples: int, positions: int) -> CapacityError:
    """The error of a profile longer than the planner's ``max_samples``, with the cap that holds:
    a larger ``max_samples`` helps only up to the table's positions (a stride of s samples spans
    s positions), beyond them the profile or the table must change."""
    head = f"{samples} force samples, more than this planner's max_samples={max_samples}"
    if samples <= positions:
        return CapacityError(
            f"{head}; build the Planner with max_samples >= {samples} (at most the table's "
            f"{positions} positions are usable: a stride of s samples spans s positions)"
        )
    return CapacityError(
        f"{head} and than the table's {positions} positions: a stride holds at most "
        f"{positions} samples on this table, so a larger max_samples cannot help; shorten the "
        f"profile to at most {positions} samples or tabulate a longer or finer x grid"
    )


def _context(
    status: Any, planner: Planner, f: NDArray[np.float64], h: float, v: float
) -> dict[str, object]:
    """What to show with an error: the offending values and the table's ranges."""
    name = getattr(status, "name", "")
    tab = planner.table
    heights = tab.heights
    if name == "ErrorHeightOutOfRange":
        return {"height": h, "table_heights": (float(heights[0]), float(heights[-1]))}
    if name == "ErrorVelocityOutOfRange":
        return {"velocity": v, "table_speeds": (float(tab.v_min), float(tab.v_max))}
    if name == "ErrorNonFiniteForce":
        bad = np.argwhere(~np.isfinite(f))
        return {"first_bad_sample": int(bad[0, 0]) if bad.size else None}
    if name in ("ErrorTooManySamples", "ErrorEmptyProfile"):
        return {
            "samples": int(f.shape[0]),
            "max_samples": planner.max_samples,
            "positions": int(tab.n_positions),
        }
    return {"height": h, "velocity": v}
