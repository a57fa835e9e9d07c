/// @file bind_status.cpp
/// Status enum and its message table.
#include <pybind11/pybind11.h>

#include "strideplan/status.hpp"

namespace py = pybind11;
using strideplan::Status;

void bind_status(py::module_& m) {
  py::enum_<Status>(m, "Status", "Outcome (>= 0) or error (< 0) of a core call.")
      .value("Ok", Status::Ok)
      .value("ErrorNonFiniteForce", Status::ErrorNonFiniteForce)
      .value("ErrorHeightOutOfRange", Status::ErrorHeightOutOfRange)
      .value("ErrorVelocityOutOfRange", Status::ErrorVelocityOutOfRange)
      .value("ErrorEmptyProfile", Status::ErrorEmptyProfile)
      .value("ErrorCapacity", Status::ErrorCapacity)
      .value("ErrorTooManySamples", Status::ErrorTooManySamples)
      .value("ErrorResultCapacity", Status::ErrorResultCapacity)
      .value("ErrorNoTable", Status::ErrorNoTable)
      .value("ErrorInvalidArgument", Status::ErrorInvalidArgument)
      .value("ErrorFileIO", Status::ErrorFileIO)
      .value("ErrorTableMagic", Status::ErrorTableMagic)
      .value("ErrorTableVersion", Status::ErrorTableVersion)
      .value("ErrorTableTruncated", Status::ErrorTableTruncated)
      .value("ErrorTableChecksum", Status::ErrorTableChecksum)
      .value("ErrorTableShape", Status::ErrorTableShape)
      .value("ErrorTableNonFinite", Status::ErrorTableNonFinite)
      .value("ErrorTableMisaligned", Status::ErrorTableMisaligned)
      .value("ErrorThermalInput", Status::ErrorThermalInput)
      .value("ErrorTouchdownOutOfRange", Status::ErrorTouchdownOutOfRange)
      .value("ErrorRowsCapacity", Status::ErrorRowsCapacity)
      .value("ErrorSupplyInvalid", Status::ErrorSupplyInvalid)
      .value("ErrorSupplyCurrent", Status::ErrorSupplyCurrent)
      .value("ErrorTableNoJointRates", Status::ErrorTableNoJointRates)
      .value("ErrorLoadInvalid", Status::ErrorLoadInvalid);
  m.def("to_string", &strideplan::to_string, py::arg("status"), "Message of a status.");
}
