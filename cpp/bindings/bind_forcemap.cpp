/// @file bind_forcemap.cpp
/// force_map_counts (thesis 5.1, fig 5-4): numpy in, (Status, int32 counts) out; shapes checked
/// here, everything else in the core. The Python wrapper is strideplan/forcemap.py.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <limits>
#include <optional>

#include "strideplan/forcemap.hpp"

namespace py = pybind11;
using strideplan::ForceGrid;
using strideplan::Status;

namespace {
using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;

bool rows_of(const Doubles& a, py::ssize_t n, py::ssize_t width) {
  if (a.ndim() == 2) return a.shape(0) == n && a.shape(1) == width;
  if (a.ndim() == 3 && width == 4) return a.shape(0) == n && a.shape(1) == 2 && a.shape(2) == 2;
  return false;
}
}  // namespace

void bind_forcemap(py::module_& m) {
  m.def(
      "force_map_counts",
      [](const Doubles& Tinv, const Doubles& F_za, const Doubles& F_zf, double ts_max,
         double tk_max, double mu, double fx0, double dfx, int nx, double fy0, double dfy, int ny,
         double load_max, const std::optional<Doubles>& axis) -> py::tuple {
        py::array_t<std::int32_t> counts(
            {static_cast<py::ssize_t>(ny > 0 ? ny : 0), static_cast<py::ssize_t>(nx > 0 ? nx : 0)});
        const py::ssize_t n = Tinv.ndim() >= 1 ? Tinv.shape(0) : -1;
        if (n < 0 || n > INT32_MAX || !rows_of(Tinv, n, 4) || !rows_of(F_za, n, 2) ||
            !rows_of(F_zf, n, 2) || (axis && !rows_of(*axis, n, 2)) || nx < 1 || ny < 1)
          return py::make_tuple(Status::ErrorInvalidArgument, counts);
        const ForceGrid grid{fx0, dfx, nx, fy0, dfy, ny};
        Status s;
        {
          py::gil_scoped_release release;
          s = strideplan::force_map_counts(
              static_cast<int>(n), Tinv.data(), F_za.data(), F_zf.data(), ts_max, tk_max, mu, grid,
              counts.mutable_data(), load_max, axis ? axis->data() : nullptr);
        }
        return py::make_tuple(s, counts);
      },
      py::arg("Tinv"), py::arg("F_za"), py::arg("F_zf"), py::arg("ts_max"), py::arg("tk_max"),
      py::arg("mu"), py::arg("fx0"), py::arg("dfx"), py::arg("nx"), py::arg("fy0"), py::arg("dfy"),
      py::arg("ny"), py::arg("load_max") = std::numeric_limits<double>::infinity(),
      py::arg("axis") = py::none(),
      "Weighted force map (thesis 5.1, fig 5-4): (Status, counts (ny, nx) int32), counts[j, i] = "
      "configurations whose SDFE contains (fx0 + i dfx, fy0 + j dfy), with the load limit "
      "along the leg u . d <= load_max (inf: none; axis (n, 2) the unit vectors u, needed with "
      "a limit). Tinv (n, 2, 2) or (n, 4) row-major, F_za and F_zf (n, 2). Never throws on bad "
      "values: returns a Status.");
}
