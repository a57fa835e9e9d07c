/// @file status.cpp
/// The status message table (OSQP style): one static string per enumerator.
#include "strideplan/status.hpp"

namespace strideplan {

const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::Ok:
      return "ok";
    case Status::ErrorNonFiniteForce:
      return "a force sample is NaN or infinite";
    case Status::ErrorHeightOutOfRange:
      return "height is not finite or outside the table's heights";
    case Status::ErrorVelocityOutOfRange:
      return "velocity is not finite, not positive, or outside the table's speed range";
    case Status::ErrorEmptyProfile:
      return "the force profile has no samples";
    case Status::ErrorCapacity:
      return "more samples or positions than the planner's capacity";
    case Status::ErrorTooManySamples:
      return "more force samples than the table has positions";
    case Status::ErrorResultCapacity:
      return "the PlanResult is smaller than the planner's capacity";
    case Status::ErrorNoTable:
      return "the table is empty (not loaded)";
    case Status::ErrorInvalidArgument:
      return "invalid argument";
    case Status::ErrorFileIO:
      return "the table file cannot be opened or read";
    case Status::ErrorTableMagic:
      return "not a strideplan table (bad magic bytes)";
    case Status::ErrorTableVersion:
      return "unsupported table format version";
    case Status::ErrorTableTruncated:
      return "the table file is truncated";
    case Status::ErrorTableChecksum:
      return "table checksum mismatch: the file is corrupt";
    case Status::ErrorTableShape:
      return "inconsistent table (sizes, grid or parameters in the header, or a leg description "
             "that does not match its SHA-256)";
    case Status::ErrorTableNonFinite:
      return "the table holds a NaN or infinite value";
    case Status::ErrorTableMisaligned:
      return "the table buffer is not 8-byte aligned (or the host is big-endian), so it cannot be "
             "read in place; align it (alignas(8)) or load a copy";
    case Status::ErrorThermalInput:
      return "thermal input is invalid: a non-finite or negative current or time step, or a "
             "winding temperature outside [-50, 155] C";
    case Status::ErrorTouchdownOutOfRange:
      return "touchdown index out of range: need 0 <= k and k + samples <= the table's positions";
    case Status::ErrorRowsCapacity:
      return "the ConstraintRows is smaller than the number of samples asked for";
    case Status::ErrorSupplyInvalid:
      return "a supply parameter is not finite or not positive (bus voltage, torque and back-EMF "
             "constants, resistance, gear ratio and current limit > 0; friction >= 0)";
    case Status::ErrorSupplyCurrent:
      return "a drive's current limit implies a larger torque (gear ratio x kt x i_max) than the "
             "table's torque limit";
    case Status::ErrorTableNoJointRates:
      return "a supply limit needs the joint rates of a version-2 table";
    case Status::ErrorLoadInvalid:
      return "a structural load limit must be finite and positive [N]";
  }
  return "unknown status";
}

}  // namespace strideplan
