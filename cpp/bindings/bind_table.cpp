/// @file bind_table.cpp
/// EnvelopeTable and the loaders; statuses are returned, never raised (errors.py maps them).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "strideplan/table.hpp"
#include "strideplan/table_io.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using strideplan::Envelope;
using strideplan::EnvelopeTable;
using strideplan::Status;

namespace {

py::array_t<double> copy_array(const double* data, std::initializer_list<py::ssize_t> shape) {
  py::array_t<double> a(shape);
  std::copy(data, data + a.size(), a.mutable_data());
  return a;
}

}  // namespace

void bind_table(py::module_& m) {
  m.attr("MIN_TORQUE_LIMIT") = strideplan::kMinTorqueLimit;
  m.attr("MAX_TORQUE_LIMIT") = strideplan::kMaxTorqueLimit;
  py::class_<strideplan::TorqueLimits>(m, "TorqueLimits", "Actuator torque limits [N m].")
      .def(py::init<>())
      .def(py::init([](double ts_max, double tk_max) {
             return strideplan::TorqueLimits{ts_max, tk_max};
           }),
           "ts_max"_a, "tk_max"_a)
      .def_readwrite("ts_max", &strideplan::TorqueLimits::ts_max)
      .def_readwrite("tk_max", &strideplan::TorqueLimits::tk_max)
      .def("__repr__", [](const strideplan::TorqueLimits& l) {
        return py::str("TorqueLimits(ts_max={!r}, tk_max={!r})").format(l.ts_max, l.tk_max);
      });

  py::class_<EnvelopeTable, std::shared_ptr<EnvelopeTable>>(
      m, "EnvelopeTable", "A loaded .sptable: SDFE coefficient sets over heights x positions.")
      .def(py::init<>())
      .def_property_readonly("loaded", &EnvelopeTable::loaded)
      .def_property_readonly("n_heights", &EnvelopeTable::n_heights)
      .def_property_readonly("n_positions", &EnvelopeTable::n_positions)
      .def_property_readonly("x0", &EnvelopeTable::x0, "First shoulder position [m].")
      .def_property_readonly("dx", &EnvelopeTable::dx, "Position spacing [m].")
      .def_property_readonly("v_min", &EnvelopeTable::v_min, "[m/s]")
      .def_property_readonly("v_max", &EnvelopeTable::v_max, "[m/s]")
      .def_property_readonly("ts_max", &EnvelopeTable::ts_max, "[N m]")
      .def_property_readonly("tk_max", &EnvelopeTable::tk_max, "[N m]")
      .def_property_readonly("mu", &EnvelopeTable::mu)
      .def_property_readonly("gravity", &EnvelopeTable::gravity, "[m/s^2]")
      .def_property_readonly("limits", &EnvelopeTable::limits)
      .def_property_readonly("leg_json", &EnvelopeTable::leg_json)
      .def_property_readonly("leg_sha256",
                             [](const EnvelopeTable& t) {
                               return py::bytes(
                                   reinterpret_cast<const char*>(t.leg_sha256().data()), 32);
                             })
      .def_property_readonly(
          "heights",
          [](const EnvelopeTable& t) { return copy_array(t.heights(), {t.n_heights()}); })
      .def_property_readonly("x",
                             [](const EnvelopeTable& t) {
                               py::array_t<double> a(t.n_positions());
                               auto v = a.mutable_unchecked<1>();
                               for (int i = 0; i < t.n_positions(); ++i) v(i) = t.x(i);
                               return a;
                             })
      .def_property_readonly("valid",
                             [](const EnvelopeTable& t) {
                               py::array_t<bool> a({t.n_heights(), t.n_positions()});
                               auto v = a.mutable_unchecked<2>();
                               for (int r = 0; r < t.n_heights(); ++r) {
                                 for (int i = 0; i < t.n_positions(); ++i) v(r, i) = t.valid(r, i);
                               }
                               return a;
                             })
      .def_property_readonly("coeffs",
                             [](const EnvelopeTable& t) {
                               return copy_array(t.coeffs(), {t.n_heights(), t.n_positions(),
                                                              strideplan::kCellCoeffs});
                             })
      .def(
          "envelope",
          [](const EnvelopeTable& t, double height, int i, double vx, double vy, double ax,
             double ay) {
            Envelope e;
            const Status st = t.envelope(height, i, vx, vy, ax, ay, e);
            return std::make_pair(st, e);
          },
          "height"_a, "i"_a, "vx"_a = 0.0, "vy"_a = 0.0, "ax"_a = 0.0, "ay"_a = 0.0,
          "(Status, Envelope) of the state at height [m], position index i, shoulder velocity "
          "(vx, vy) [m/s] and acceleration (ax, ay) [m/s^2] (thesis 5.2.2).");

  m.def(
      "load_table",
      [](const std::string& path) {
        auto t = std::make_shared<EnvelopeTable>();
        Status st;
        {
          py::gil_scoped_release release;
          st = strideplan::load_table(path.c_str(), *t);
        }
        return std::make_pair(st, t);
      },
      "path"_a, "Load a .sptable file: (Status, EnvelopeTable). Never raises on bad files.");
  m.def(
      "load_table_from_memory",
      [](const py::bytes& data) {
        auto t = std::make_shared<EnvelopeTable>();
        const std::string_view view = data;
        const Status st = strideplan::load_table_from_memory(
            reinterpret_cast<const std::uint8_t*>(view.data()), view.size(), *t);
        return std::make_pair(st, t);
      },
      "data"_a, "Load a table from bytes: (Status, EnvelopeTable). Never raises on bad bytes.");
  m.def(
      "crc32",
      [](const py::bytes& data, std::uint32_t crc) {
        const std::string_view view = data;
        return strideplan::crc32(reinterpret_cast<const std::uint8_t*>(view.data()), view.size(),
                                 crc);
      },
      "data"_a, "crc"_a = 0U, "CRC-32 (zlib polynomial) as used by the table format.");
}
