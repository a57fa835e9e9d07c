/// @file status.hpp
/// One status enum for every call of the core: >= 0 an outcome, < 0 an error (ruckig style).
#pragma once

#include <cstdint>

namespace strideplan {

/// Result of a core call. An infeasible touchdown is an outcome (`Ok`, see
/// `PlanResult::feasible`), not an error.
enum class Status : std::int8_t {
  Ok = 0,                        ///< call succeeded
  ErrorNonFiniteForce = -1,      ///< a demanded force sample is NaN or infinite
  ErrorHeightOutOfRange = -2,    ///< height not finite or outside the table's height rows
  ErrorVelocityOutOfRange = -3,  ///< speed not finite, not > 0, or outside [v_min, v_max]
  ErrorEmptyProfile = -4,        ///< zero force samples
  ErrorCapacity = -5,            ///< more samples (or positions) than the planner was built for
  ErrorTooManySamples = -6,      ///< more samples than the table has positions
  ErrorResultCapacity = -7,  ///< the PlanResult passed in is smaller than the planner's capacity
  ErrorNoTable = -8,         ///< the table is empty (never loaded)
  ErrorInvalidArgument =
      -9,                 ///< other bad argument (index out of range, non-finite state, bad limits)
  ErrorFileIO = -10,      ///< the table file cannot be opened or read
  ErrorTableMagic = -11,  ///< not a strideplan table (bad magic)
  ErrorTableVersion = -12,     ///< unsupported table format version
  ErrorTableTruncated = -13,   ///< fewer bytes than the header announces
  ErrorTableChecksum = -14,    ///< CRC-32 mismatch: the file is corrupt
  ErrorTableShape = -15,       ///< inconsistent sizes, grid or parameters, or a leg hash mismatch
  ErrorTableNonFinite = -16,   ///< a stored real is NaN or infinite
  ErrorTableMisaligned = -17,  ///< a buffer to use in place is not 8-byte aligned (or the host is
                               ///< big-endian): copy it with load_table_from_memory instead
  ErrorThermalInput = -20,     ///< thermal: bad current, time step or winding temperature
  ErrorTouchdownOutOfRange = -21,  ///< touchdown k < 0 or k + s > p (constraint rows)
  ErrorRowsCapacity = -22,         ///< the ConstraintRows passed in holds fewer samples than asked
  ErrorSupplyInvalid = -30,      ///< a supply parameter is not finite or not positive (supply.hpp)
  ErrorSupplyCurrent = -31,      ///< a drive's current limit implies more torque than its limit
  ErrorTableNoJointRates = -32,  ///< a supply limit needs a version-2 table (joint rates)
  ErrorLoadInvalid = -33,        ///< a structural load limit is not finite or not positive
};

/// Human-readable message for a status (static storage, never allocates).
[[nodiscard]] const char* to_string(Status s) noexcept;

/// True for the error values (< 0).
[[nodiscard]] constexpr bool is_error(Status s) noexcept { return static_cast<int>(s) < 0; }

}  // namespace strideplan
