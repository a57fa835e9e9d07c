"""
strideplan C++ core (real-time envelope test, capability matrix, planner)
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['CONSTRAINT_ROWS', 'COPPER_ALPHA', 'Capacity', 'Constraint', 'ConstraintRow', 'ConstraintRows', 'Envelope', 'EnvelopeTable', 'HT05001_REFERENCE_TEMPERATURE', 'MAX_CURRENT', 'MAX_TORQUE_LIMIT', 'MIN_TORQUE_LIMIT', 'MotorDrive', 'PlanError', 'PlanMaker', 'PlanOptions', 'PlanResult', 'PlanarChain', 'Planner', 'PlannerSettings', 'RATED_LOAD_FRONT', 'RATED_LOAD_REAR', 'SUPPLY_CURRENT_TOLERANCE', 'Status', 'Supply', 'TABLE_MAX_COEFFICIENT', 'TABLE_MAX_FRICTION', 'TABLE_MAX_GRAVITY', 'TABLE_MAX_LENGTH', 'TABLE_MAX_SPEED', 'TABLE_MIN_FRICTION', 'TABLE_MIN_SPACING', 'ThermalEstimator', 'TorqueLimits', 'WINDING_TEMPERATURE_MAX', 'WINDING_TEMPERATURE_MIN', 'chain_dynamics', 'chain_point', 'constraint_of', 'crc32', 'force_map_counts', 'halfspaces', 'leg_axis', 'load_table', 'load_table_from_memory', 'planner_layout', 'sdfe_contains', 'sdfe_margins', 'sdfe_torques', 'stance_coefficients', 'stance_ik_two_link', 'stance_sdfe', 'stride_bus_voltage', 'supply_at_winding_temperature', 'supply_bounds', 'to_string', 'torque_interval']
class Status:
    """
    Outcome (>= 0) or error (< 0) of a core call.
    
    Members:
    
      Ok
    
      ErrorNonFiniteForce
    
      ErrorHeightOutOfRange
    
      ErrorVelocityOutOfRange
    
      ErrorEmptyProfile
    
      ErrorCapacity
    
      ErrorTooManySamples
    
      ErrorResultCapacity
    
      ErrorNoTable
    
      ErrorInvalidArgument
    
      ErrorFileIO
    
      ErrorTableMagic
    
      ErrorTableVersion
    
      ErrorTableTruncated
    
      ErrorTableChecksum
    
      ErrorTableShape
    
      ErrorTableNonFinite
    
      ErrorTableMisaligned
    
      ErrorThermalInput
    
      ErrorTouchdownOutOfRange
    
      ErrorRowsCapacity
    
      ErrorSupplyInvalid
    
      ErrorSupplyCurrent
    
      ErrorTableNoJointRates
    
      ErrorLoadInvalid
    """
    ErrorCapacity: typing.ClassVar[Status]
    ErrorEmptyProfile: typing.ClassVar[Status]
    ErrorFileIO: typing.ClassVar[Status]
    ErrorHeightOutOfRange: typing.ClassVar[Status]
    ErrorInvalidArgument: typing.ClassVar[Status]
    ErrorLoadInvalid: typing.ClassVar[Status]
    ErrorNoTable: typing.ClassVar[Status]
    ErrorNonFiniteForce: typing.ClassVar[Status]
    ErrorResultCapacity: typing.ClassVar[Status]
    ErrorRowsCapacity: typing.ClassVar[Status]
    ErrorSupplyCurrent: typing.ClassVar[Status]
    ErrorSupplyInvalid: typing.ClassVar[Status]
    ErrorTableChecksum: typing.ClassVar[Status]
    ErrorTableMagic: typing.ClassVar[Status]
    ErrorTableMisaligned: typing.ClassVar[Status]
    ErrorTableNoJointRates: typing.ClassVar[Status]
    ErrorTableNonFinite: typing.ClassVar[Status]
    ErrorTableShape: typing.ClassVar[Status]
    ErrorTableTruncated: typing.ClassVar[Status]
    ErrorTableVersion: typing.ClassVar[Status]
    ErrorThermalInput: typing.ClassVar[Status]
    ErrorTooManySamples: typing.ClassVar[Status]
    ErrorTouchdownOutOfRange: typing.ClassVar[Status]
    ErrorVelocityOutOfRange: typing.ClassVar[Status]
    Ok: typing.ClassVar[Status]
    __members__: typing.ClassVar[dict[str, Status]]
    @typing.overload
    def __eq__(self, other: Status) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Status) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Constraint:
    """
    SDFE constraint that limits a force most.
    
    Members:
    
      ShoulderTorque
    
      KneeTorque
    
      Contact
    
      Friction
    
      Unreachable
    
      Load
    """
    Contact: typing.ClassVar[Constraint]
    Friction: typing.ClassVar[Constraint]
    KneeTorque: typing.ClassVar[Constraint]
    Load: typing.ClassVar[Constraint]
    ShoulderTorque: typing.ClassVar[Constraint]
    Unreachable: typing.ClassVar[Constraint]
    __members__: typing.ClassVar[dict[str, Constraint]]
    @typing.overload
    def __eq__(self, other: Constraint) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Constraint) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Envelope:
    """
    SDFE of one shoulder state (thesis 5.2.2): F_zf, F_za, F_10, F_01 [N], T, Tinv, torque limits [N m], friction mu; valid=False if unreachable.
    """
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def contains(self, F: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> bool:
        """
        True when body force F [N] is inside the SDFE (thesis 5.2.3 test order).
        """
    def margin(self, F: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> tuple[float, Constraint]:
        """
        (signed margin [N], binding Constraint) of body force F.
        """
    def torques(self, F: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        Actuator torques (shoulder, knee) [N m] for body force F [N] (thesis 5.2.4).
        """
    @property
    def F_01(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        Body force with tau = (0, 1) N m [N].
        """
    @F_01.setter
    def F_01(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def F_10(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        Body force with tau = (1, 0) N m [N].
        """
    @F_10.setter
    def F_10(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def F_za(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        Body force with zero actuator torque [N].
        """
    @F_za.setter
    def F_za(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def F_zf(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        Body force with zero foot force [N].
        """
    @F_zf.setter
    def F_zf(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def T(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 2]"]:
        """
        Torque -> body force map (eq. 5.1).
        """
    @T.setter
    def T(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 2]"]) -> None:
        ...
    @property
    def Tinv(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 2]"]:
        """
        Body force -> torque map.
        """
    @Tinv.setter
    def Tinv(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 2]"]) -> None:
        ...
    @property
    def axis(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        Unit vector along the leg, foot to shoulder (leg_axis(x, h)).
        """
    @axis.setter
    def axis(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def load_max(self) -> float:
        """
        Structural load limit on the foot force along the leg, axis . d [N] (inf: none).
        """
    @load_max.setter
    def load_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mu(self) -> float:
        """
        Friction coefficient.
        """
    @mu.setter
    def mu(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tk_max(self) -> float:
        """
        Knee torque limit [N m].
        """
    @tk_max.setter
    def tk_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ts_max(self) -> float:
        """
        Shoulder torque limit [N m].
        """
    @ts_max.setter
    def ts_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def valid(self) -> bool:
        """
        False when the state is unreachable.
        """
    @valid.setter
    def valid(self, arg0: bool) -> None:
        ...
class ConstraintRow:
    """
    One row of an SDFE's halfspaces A F <= b (thesis 5.2.2).
    
    Members:
    
      ShoulderTorqueMax
    
      ShoulderTorqueMin
    
      KneeTorqueMax
    
      KneeTorqueMin
    
      Contact
    
      FrictionForward
    
      FrictionBackward
    
      Load
    """
    Contact: typing.ClassVar[ConstraintRow]
    FrictionBackward: typing.ClassVar[ConstraintRow]
    FrictionForward: typing.ClassVar[ConstraintRow]
    KneeTorqueMax: typing.ClassVar[ConstraintRow]
    KneeTorqueMin: typing.ClassVar[ConstraintRow]
    Load: typing.ClassVar[ConstraintRow]
    ShoulderTorqueMax: typing.ClassVar[ConstraintRow]
    ShoulderTorqueMin: typing.ClassVar[ConstraintRow]
    __members__: typing.ClassVar[dict[str, ConstraintRow]]
    @typing.overload
    def __eq__(self, other: ConstraintRow) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ConstraintRow) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ConstraintRows:
    """
    Caller-owned halfspaces of a stride's samples (copies out).
    """
    def __init__(self, max_samples: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def A(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (s, m, 2) row normals of the last fill.
        """
    @property
    def b(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (s, m) right-hand sides of the last fill.
        """
    @property
    def capacity(self) -> int:
        ...
    @property
    def n_samples(self) -> int:
        ...
    @property
    def touchdown(self) -> int:
        ...
class TorqueLimits:
    """
    Actuator torque limits [N m].
    """
    @typing.overload
    def __init__(self) -> None:
        ...
    @typing.overload
    def __init__(self, ts_max: typing.SupportsFloat | typing.SupportsIndex, tk_max: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def tk_max(self) -> float:
        ...
    @tk_max.setter
    def tk_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ts_max(self) -> float:
        ...
    @ts_max.setter
    def ts_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class EnvelopeTable:
    """
    A loaded .sptable: SDFE coefficient sets over heights x positions.
    """
    def __init__(self) -> None:
        ...
    def cells(self, height: typing.SupportsFloat | typing.SupportsIndex) -> tuple[Status, numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.bool]]:
        """
        (Status, coeffs (P, NC), valid (P,)): every cell's coefficients at the height [m], rows blended as in envelope(); valid where the cells of both rows are.
        """
    def envelope(self, height: typing.SupportsFloat | typing.SupportsIndex, i: typing.SupportsInt | typing.SupportsIndex, vx: typing.SupportsFloat | typing.SupportsIndex = 0.0, vy: typing.SupportsFloat | typing.SupportsIndex = 0.0, ax: typing.SupportsFloat | typing.SupportsIndex = 0.0, ay: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> tuple[Status, Envelope]:
        """
        (Status, Envelope) of the state at height [m], position index i, shoulder velocity (vx, vy) [m/s] and acceleration (ax, ay) [m/s^2] (thesis 5.2.2).
        """
    def joint_rates(self, height: typing.SupportsFloat | typing.SupportsIndex, velocity: typing.SupportsFloat | typing.SupportsIndex) -> tuple[Status, numpy.typing.NDArray[numpy.float64]]:
        """
        (Status, rates (P, 2)): actuated joint rates [rad/s] along the grid on the stride primitive at the height [m] and forward speed [m/s]: a version-2 table's rates per unit speed, rows blended as every coefficient, times the speed; zeros at invalid cells. ErrorTableNoJointRates for a version-1 table.
        """
    def locate_height(self, height: typing.SupportsFloat | typing.SupportsIndex) -> tuple[Status, int, float]:
        """
        (Status, row, w): use row alone (w == 0) or blend (1-w) row + w (row+1) for the height [m] (tables/README.md, "Heights between rows").
        """
    @property
    def coeffs(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def dx(self) -> float:
        """
        Position spacing [m].
        """
    @property
    def format_version(self) -> int:
        ...
    @property
    def gravity(self) -> float:
        """
        [m/s^2]
        """
    @property
    def has_joint_rates(self) -> bool:
        ...
    @property
    def heights(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def leg_json(self) -> str:
        ...
    @property
    def leg_json_bytes(self) -> bytes:
        """
        The leg description's bytes as stored (UTF-8 JSON, not decoded).
        """
    @property
    def leg_sha256(self) -> bytes:
        ...
    @property
    def limits(self) -> TorqueLimits:
        ...
    @property
    def loaded(self) -> bool:
        ...
    @property
    def mu(self) -> float:
        ...
    @property
    def n_heights(self) -> int:
        ...
    @property
    def n_positions(self) -> int:
        ...
    @property
    def tk_max(self) -> float:
        """
        [N m]
        """
    @property
    def ts_max(self) -> float:
        """
        [N m]
        """
    @property
    def v_max(self) -> float:
        """
        [m/s]
        """
    @property
    def v_min(self) -> float:
        """
        [m/s]
        """
    @property
    def valid(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    @property
    def x(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def x0(self) -> float:
        """
        First shoulder position [m].
        """
class MotorDrive:
    """
    One actuator's motor, gear and drive (supply.hpp).
    """
    def __init__(self, kt: typing.SupportsFloat | typing.SupportsIndex, ke: typing.SupportsFloat | typing.SupportsIndex, resistance: typing.SupportsFloat | typing.SupportsIndex, gear_ratio: typing.SupportsFloat | typing.SupportsIndex, i_max: typing.SupportsFloat | typing.SupportsIndex, friction: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    @property
    def friction(self) -> float:
        ...
    @friction.setter
    def friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gear_ratio(self) -> float:
        ...
    @gear_ratio.setter
    def gear_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def i_max(self) -> float:
        ...
    @i_max.setter
    def i_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ke(self) -> float:
        ...
    @ke.setter
    def ke(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kt(self) -> float:
        ...
    @kt.setter
    def kt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def resistance(self) -> float:
        ...
    @resistance.setter
    def resistance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Supply:
    """
    Bus voltage and both actuators' drives (supply.hpp).
    """
    knee: MotorDrive
    shoulder: MotorDrive
    def __init__(self, bus_voltage: typing.SupportsFloat | typing.SupportsIndex, shoulder: MotorDrive, knee: MotorDrive) -> None:
        ...
    @property
    def bus_voltage(self) -> float:
        ...
    @bus_voltage.setter
    def bus_voltage(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Capacity:
    """
    Sizes of a planner's workspace and results.
    """
    @typing.overload
    def __init__(self) -> None:
        ...
    @typing.overload
    def __init__(self, positions: typing.SupportsInt | typing.SupportsIndex, samples: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def positions(self) -> int:
        ...
    @positions.setter
    def positions(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def samples(self) -> int:
        ...
    @samples.setter
    def samples(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class PlanOptions:
    """
    Options of Planner.plan.
    """
    full_capability: bool
    @typing.overload
    def __init__(self) -> None:
        ...
    @typing.overload
    def __init__(self, full_capability: bool) -> None:
        ...
class PlanResult:
    """
    Caller-owned result of Planner.plan (copies out).
    """
    def __init__(self, capacity: Capacity) -> None:
        ...
    @property
    def binding(self) -> list[Constraint]:
        ...
    @property
    def binding_codes(self) -> numpy.typing.NDArray[numpy.int8]:
        ...
    @property
    def capability(self) -> numpy.typing.NDArray[numpy.uint8]:
        ...
    @property
    def capacity(self) -> Capacity:
        ...
    @property
    def effort(self) -> float:
        ...
    @property
    def feasible(self) -> bool:
        ...
    @property
    def margins(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def n_positions(self) -> int:
        ...
    @property
    def n_samples(self) -> int:
        ...
    @property
    def n_tests(self) -> int:
        ...
    @property
    def torques(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def touchdown(self) -> int:
        ...
    @property
    def touchdown_x(self) -> float:
        ...
class PlannerSettings:
    """
    A planner's torque limits, supply limit and load limit as one value (Planner.settings): plan or write rows later with the settings of now.
    """
    @property
    def has_supply(self) -> bool:
        ...
    @property
    def limits(self) -> TorqueLimits:
        ...
    @property
    def load_limit(self) -> float:
        ...
class Planner:
    """
    Stride planner over one EnvelopeTable (thesis 5.2.3). Safe to share between threads: calls on one planner take turns (a mutex), calls on different planners run in parallel (plan releases the GIL).
    """
    @typing.overload
    def __init__(self, table: EnvelopeTable, capacity: Capacity) -> None:
        ...
    @typing.overload
    def __init__(self, table: EnvelopeTable, capacity: Capacity, limits: TorqueLimits) -> None:
        ...
    def clear_load_limit(self) -> None:
        ...
    def clear_supply(self) -> None:
        ...
    def constraints(self, k: typing.SupportsInt | typing.SupportsIndex, n_samples: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex, velocity: typing.SupportsFloat | typing.SupportsIndex, out: ConstraintRows) -> Status:
        """
        Halfspaces A F <= b of samples 0..s-1 of the stride at touchdown k (sample j at x_{k+j}) into `out`, the numbers plan() tests (thesis 5.2.2-5.2.3). Returns a Status; never throws.
        """
    def constraints_arrays(self, k: typing.SupportsInt | typing.SupportsIndex, n_samples: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex, velocity: typing.SupportsFloat | typing.SupportsIndex, out: ConstraintRows, settings: PlannerSettings | None = None) -> tuple:
        """
        constraints() and its rows in one call: (status as int, A (s, m, 2), b (s, m)); s = 0 on error. settings: kept settings (Planner.settings) instead of those in use.
        """
    def plan(self, forces: numpy.ndarray, height: typing.SupportsFloat | typing.SupportsIndex, velocity: typing.SupportsFloat | typing.SupportsIndex, out: PlanResult, opt: PlanOptions = ...) -> Status:
        """
        Feasible touchdown of largest effort (least torque for the limits) and its torque profile (thesis 5.2.3-5.2.4) into `out`, the GIL released. forces: C-contiguous float64 (s, 2) [N]. Returns a Status; never throws. Calls on one planner take turns; `out` belongs to the caller.
        """
    def plan_unpacked(self, forces: numpy.ndarray, height: typing.SupportsFloat | typing.SupportsIndex, velocity: typing.SupportsFloat | typing.SupportsIndex, out: PlanResult, opt: PlanOptions = ...) -> tuple:
        """
        plan() and its results in one call, copied out before the next call on this planner may start (the GIL released for the C++ work): (status as int, feasible, touchdown, touchdown_x, effort, torques (s, 2), margins (s,), binding codes as bytes (these three None unless feasible), then with opt.full_capability the capability matrix as a (p, s) bool mask (true: Feasible), else the bytes of forces; None on error).
        """
    def reset_limits(self) -> None:
        ...
    def set_limits(self, limits: TorqueLimits) -> Status:
        ...
    def set_load_limit(self, load: typing.SupportsFloat | typing.SupportsIndex) -> Status:
        """
        Add the structural load limit along the leg u . (F - F_zf) <= load [N] (u the unit vector from the foot to the shoulder of each position's state); returns a Status.
        """
    def set_supply(self, supply: Supply) -> Status:
        """
        Add the supply limit (needs a version-2 table); returns a Status.
        """
    @property
    def capacity(self) -> Capacity:
        ...
    @property
    def has_supply(self) -> bool:
        ...
    @property
    def kernel(self) -> str:
        """
        Inner-loop kernel chosen for this CPU: 'avx2' or 'baseline'.
        """
    @property
    def limits(self) -> TorqueLimits:
        ...
    @property
    def load_limit(self) -> float:
        ...
    @property
    def settings(self) -> PlannerSettings:
        """
        A copy of the settings in use (torque, supply and load limits).
        """
class PlanError(Exception):
    """
    A failed plan of PlanMaker: args[0] is its Status as an int.
    """
class PlanMaker:
    """
    Makes the Python Plan records of one Planner in the call that plans (its own PlanResult; calls take turns with the planner's).
    """
    def __init__(self, planner: typing.Any, plan_type: typing.Any) -> None:
        ...
    def full_capability(self, forces: bytes, height: typing.SupportsFloat | typing.SupportsIndex, velocity: typing.SupportsFloat | typing.SupportsIndex, settings: PlannerSettings) -> typing.Any:
        """
        The (p, s) bool capability mask (true: Feasible) of a lazy Plan's forces (its bytes) with kept settings; PlanError when the plan fails.
        """
    @property
    def plan(self) -> typing.Any:
        """
        The callable plan(forces, height, velocity, capability, owner, settings): a Plan of forces (C-contiguous float64 (s, 2) [N]) at height and velocity [m, m/s; floats] with the settings in use, capability True (the full matrix), False (none) or None (the bytes of forces, for a first read), owner and settings stored as given; TypeError for any other input, PlanError when the plan fails. A builtin taking its arguments as they are (no pybind11 dispatch): bind it once.
        """
class ThermalEstimator:
    """
    Online winding temperature, one time constant model (thesis 4.1, eq. 4.2). Updates return a Status; never throw.
    """
    def __init__(self, C: typing.SupportsFloat | typing.SupportsIndex, H: typing.SupportsFloat | typing.SupportsIndex, R: typing.SupportsFloat | typing.SupportsIndex, T_ambient: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def reset(self, temperature: typing.SupportsFloat | typing.SupportsIndex) -> Status:
        ...
    @typing.overload
    def update(self, current: typing.SupportsFloat | typing.SupportsIndex) -> Status:
        """
        Fixed-period step with current [A] held over dt.
        """
    @typing.overload
    def update(self, current: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex) -> Status:
        """
        Variable-period step [A], [s].
        """
    @property
    def C(self) -> float:
        ...
    @property
    def H(self) -> float:
        ...
    @property
    def R(self) -> float:
        ...
    @property
    def T_ambient(self) -> float:
        ...
    @property
    def decay(self) -> float:
        ...
    @property
    def dt(self) -> float:
        ...
    @property
    def rise(self) -> float:
        ...
    @property
    def temperature(self) -> float:
        ...
    @property
    def valid(self) -> bool:
        ...
class PlanarChain:
    """
    A planar serial chain for the offline dynamics (see strideplan.chain.Chain); kinds: 0 revolute, 1 prismatic.
    """
    def __init__(self, kinds: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], axis_angle: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], length: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], com: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], mass: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], inertia: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], armature: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], gravity: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def n(self) -> int:
        ...
def chain_dynamics(chain: PlanarChain, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple:
    """
    (Status, M (N, n, n), gravity torques (N, n), qd^T H qd (R, N, n)) for q (N, n) and qd (R, N, n): R rate blocks over the same configurations (eq. 4.27, 4.28, 4.30).
    """
def chain_point(chain: PlanarChain, link: typing.SupportsInt | typing.SupportsIndex, offset: typing.SupportsFloat | typing.SupportsIndex, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple:
    """
    (Status, position (N, 2), J (N, 2, n), J-dot qd (R, N, 2)) of the point `offset` along `link` for q (N, n) and qd (R, N, n).
    """
def constraint_of(row: ConstraintRow) -> Constraint:
    """
    The SDFE constraint (Constraint) a halfspace row comes from.
    """
def crc32(data: bytes, crc: typing.SupportsInt | typing.SupportsIndex = 0) -> int:
    """
    CRC-32 (zlib polynomial) as used by the table format.
    """
def force_map_counts(Tinv: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], F_za: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], F_zf: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], ts_max: typing.SupportsFloat | typing.SupportsIndex, tk_max: typing.SupportsFloat | typing.SupportsIndex, mu: typing.SupportsFloat | typing.SupportsIndex, fx0: typing.SupportsFloat | typing.SupportsIndex, dfx: typing.SupportsFloat | typing.SupportsIndex, nx: typing.SupportsInt | typing.SupportsIndex, fy0: typing.SupportsFloat | typing.SupportsIndex, dfy: typing.SupportsFloat | typing.SupportsIndex, ny: typing.SupportsInt | typing.SupportsIndex, load_max: typing.SupportsFloat | typing.SupportsIndex = ..., axis: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> tuple:
    """
    Weighted force map (thesis 5.1, fig 5-4): (Status, counts (ny, nx) int32), counts[j, i] = configurations whose SDFE contains (fx0 + i dfx, fy0 + j dfy), with the load limit along the leg u . d <= load_max (inf: none; axis (n, 2) the unit vectors u, needed with a limit). Tinv (n, 2, 2) or (n, 4) row-major, F_za and F_zf (n, 2). Never throws on bad values: returns a Status.
    """
def halfspaces(envelope: Envelope) -> tuple[Status, numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
    """
    (Status, A (8, 2), b (8,)): the SDFE of one state as A F <= b, one row per ConstraintRow (thesis 5.2.2), the load row b = +inf without a load limit; an unreachable state gives A = 0, b = -1.
    """
def leg_axis(x: typing.SupportsFloat | typing.SupportsIndex, h: typing.SupportsFloat | typing.SupportsIndex) -> tuple[float, float]:
    """
    Unit vector (ux, uy) along the leg of the stance state with the shoulder at (x, h) relative to the foot: (x, h) / sqrt(x^2 + h^2), foot to shoulder.
    """
def load_table(path: typing.Any) -> tuple[Status, EnvelopeTable]:
    """
    Load a .sptable file (a str, bytes or os.PathLike path): (Status, EnvelopeTable). Never raises on bad files; a path with a NUL byte is ErrorFileIO.
    """
def load_table_from_memory(data: bytes) -> tuple[Status, EnvelopeTable]:
    """
    Load a table from bytes: (Status, EnvelopeTable). Never raises on bad bytes.
    """
def planner_layout(table: EnvelopeTable) -> bytes:
    """
    The table's planner layout as the core builds it (attach_planner_layout): 8 * planner_layout_size() bytes of doubles in host order (little-endian on every target view_planner_layout accepts), what export-c --layout embeds; b'' for an empty table.
    """
def sdfe_contains(F: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], F_zf: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], F_za: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], Tinv: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], ts_max: typing.SupportsFloat | typing.SupportsIndex, tk_max: typing.SupportsFloat | typing.SupportsIndex, mu: typing.SupportsFloat | typing.SupportsIndex, load_max: typing.SupportsFloat | typing.SupportsIndex = ..., lo: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, hi: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, axis: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> numpy.typing.NDArray[numpy.bool]:
    """
    Whether n body forces F (n, 2) [N] are inside their SDFEs (n,): Envelope.contains of each force's state (F_zf, F_za (m, 2), Tinv (m, 2, 2), m = n or 1; thesis 5.2.3); with lo, hi (m, 2) [N m] the torque test is lo <= tau <= hi per actuator instead (detail::sdfe_inside_interval, a supply limit). axis (m, 2): the unit vectors along the leg of the load limit axis . d <= load_max (needed with a finite load_max).
    """
def sdfe_margins(F: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], F_zf: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], F_za: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], Tinv: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], ts_max: typing.SupportsFloat | typing.SupportsIndex, tk_max: typing.SupportsFloat | typing.SupportsIndex, mu: typing.SupportsFloat | typing.SupportsIndex, load_max: typing.SupportsFloat | typing.SupportsIndex = ..., axis: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int8]]:
    """
    (margin (n,) [N], binding constraint codes (n,) int8): Envelope.margin of each of n body forces F (n, 2) in its state's SDFE (F_zf, F_za (m, 2), Tinv (m, 2, 2), m = n or 1; axis (m, 2) as in sdfe_contains).
    """
def sdfe_torques(F: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], F_za: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], Tinv: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
    """
    Actuator torques (n, 2) [N m] of n body forces F (n, 2) [N]: Envelope.torques of each force's state, Tinv (m, 2, 2), F_za (m, 2), m = n or 1 (one state for all) (eq. 5.2).
    """
def stance_coefficients(chain: PlanarChain, coupling: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], link: typing.SupportsInt | typing.SupportsIndex, offset: typing.SupportsFloat | typing.SupportsIndex, drive_inertia: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], valid: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8]) -> tuple:
    """
    A table's cell coefficients (Status, coeffs (N, 32)) of configurations q (N, n), valid (N) uint8: six basis states per configuration (tables/README.md cell layout); invalid configurations give zeros.
    """
def stance_ik_two_link(chain: PlanarChain, coupling: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], link: typing.SupportsInt | typing.SupportsIndex, offset: typing.SupportsFloat | typing.SupportsIndex, knee_link: typing.SupportsInt | typing.SupportsIndex, l1: typing.SupportsFloat | typing.SupportsIndex, l2: typing.SupportsFloat | typing.SupportsIndex, knee_direction: typing.SupportsInt | typing.SupportsIndex, limits: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], singularity_tol: typing.SupportsFloat | typing.SupportsIndex, target: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple:
    """
    Closed-form stance IK of a two-link-equivalent leg: (Status, u (n, 2), valid (n) bool) for foot targets (n, 2) relative to the shoulder; limits (2, 2) rows (lo, hi).
    """
def stance_sdfe(chain: PlanarChain, coupling: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], link: typing.SupportsInt | typing.SupportsIndex, offset: typing.SupportsFloat | typing.SupportsIndex, drive_inertia: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], valid: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], sd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], sdd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple:
    """
    SDFE parameters of stance states: (Status, ud, udd, F_zf, F_za, tau_zf (R, N, 2), T, Tinv, jac_u (N, 2, 2)) for configurations q (N, n), valid (N) uint8, shoulder velocity sd and acceleration sdd (R, N, 2); coupling B (n, 4), foot at `offset` along `link`. Invalid configurations give zeros.
    """
def stride_bus_voltage(table: EnvelopeTable, supply: Supply, k: typing.SupportsInt | typing.SupportsIndex, torques: numpy.ndarray, height: typing.SupportsFloat | typing.SupportsIndex, velocity: typing.SupportsFloat | typing.SupportsIndex) -> tuple:
    """
    (status as int, volts): strideplan.supply.required_bus_voltage of torques (s, 2) (C-contiguous float64 [N m]) at the table's joint rates of positions k..k+s-1 at the height [m] and speed [m/s], bit for bit; NaN volts unless the status is Ok.
    """
def supply_at_winding_temperature(reference: Supply, shoulder_temperature: typing.SupportsFloat | typing.SupportsIndex, knee_temperature: typing.SupportsFloat | typing.SupportsIndex, reference_temperature: typing.SupportsFloat | typing.SupportsIndex = 23.6, alpha: typing.SupportsFloat | typing.SupportsIndex = 0.00393) -> tuple[Status, Supply]:
    """
    (Status, Supply): the supply with each winding's resistance at its temperature [deg C], R_ref (1 + alpha (T - T_ref)) (thesis eq. 4.1); the reference itself on error.
    """
def supply_bounds(supply: Supply, limits: TorqueLimits) -> tuple[Status, tuple, tuple]:
    """
    (status, shoulder, knee): each actuator's interval constants (ic, av, kv, b) = (N kt i_max, N kt V_bus / R, b + N^2 kt ke / R, b).
    """
def to_string(status: Status) -> str:
    """
    Message of a status.
    """
def torque_interval(supply: Supply, table_limits: TorqueLimits, limits: TorqueLimits, rates: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[Status, numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
    """
    (status, lo (n, 2), hi (n, 2)) [N m]: each actuator's torque interval at joint rates (n, 2) [rad/s] within the torque limits in use, the supply checked against the table's limits (supply_bounds, then detail::drive_interval per actuator; empty where lo > hi).
    """
CONSTRAINT_ROWS: int = 8
COPPER_ALPHA: float = 0.00393
HT05001_REFERENCE_TEMPERATURE: float = 23.6
MAX_CURRENT: float = 1000000.0
MAX_TORQUE_LIMIT: float = 1000000.0
MIN_TORQUE_LIMIT: float = 1e-06
RATED_LOAD_FRONT: float = 1000.0
RATED_LOAD_REAR: float = 1250.0
SUPPLY_CURRENT_TOLERANCE: float = 0.001
TABLE_MAX_COEFFICIENT: float = 1000000000000.0
TABLE_MAX_FRICTION: float = 10.0
TABLE_MAX_GRAVITY: float = 100.0
TABLE_MAX_LENGTH: float = 100.0
TABLE_MAX_SPEED: float = 1000.0
TABLE_MIN_FRICTION: float = 0.001
TABLE_MIN_SPACING: float = 1e-06
WINDING_TEMPERATURE_MAX: float = 155.0
WINDING_TEMPERATURE_MIN: float = -50.0
__version__: str = '0.1.0'
