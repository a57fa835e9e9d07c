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

#include "../src/detail/table_layout.hpp"
#include "strideplan/table.hpp"
#include "strideplan/table_io.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using strideplan::Envelope;
using strideplan::EnvelopeTable;
using strideplan::HeightBlend;
using strideplan::Status;
using strideplan::TableView;

namespace {

py::array_t<double> copy_array(const double* data, std::initializer_list<py::ssize_t> shape) {
  py::array_t<double> a(shape);
  std::copy(data, data + a.size(), a.mutable_data());
  return a;
}

/// Coefficient k of cell i at the height of `hb`: the row's own on a row, else
/// `(1 - w) c_r + w c_{r+1}`, TableView::envelope's expression (tables/README.md, "Heights
/// between rows").
double blended(const TableView& t, const HeightBlend& hb, int i, int k) noexcept {
  const double* c0 = t.cell(hb.row, i);
  if (hb.w == 0.0) return c0[k];
  const double* c1 = t.cell(hb.row + 1, i);
  return (1.0 - hb.w) * c0[k] + hb.w * c1[k];
}

/// True when cell i is reachable at the height of `hb` (both rows' cells when between rows).
bool blended_valid(const TableView& t, const HeightBlend& hb, int i) noexcept {
  return t.valid(hb.row, i) && (hb.w == 0.0 || t.valid(hb.row + 1, i));
}

}  // namespace

void bind_table(py::module_& m) {
  m.attr("MIN_TORQUE_LIMIT") = strideplan::kMinTorqueLimit;
  m.attr("MAX_TORQUE_LIMIT") = strideplan::kMaxTorqueLimit;
  // The physical ranges of a table's fields (table_io.hpp; tables/README.md, step 8).
  m.attr("TABLE_MAX_LENGTH") = strideplan::kTableMaxLength;
  m.attr("TABLE_MIN_SPACING") = strideplan::kTableMinSpacing;
  m.attr("TABLE_MAX_SPEED") = strideplan::kTableMaxSpeed;
  m.attr("TABLE_MIN_FRICTION") = strideplan::kTableMinFriction;
  m.attr("TABLE_MAX_FRICTION") = strideplan::kTableMaxFriction;
  m.attr("TABLE_MAX_GRAVITY") = strideplan::kTableMaxGravity;
  m.attr("TABLE_MAX_COEFFICIENT") = strideplan::kTableMaxCoefficient;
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
      .def_property_readonly(
          "leg_json_bytes",
          [](const EnvelopeTable& t) { return py::bytes(t.leg_json_data(), t.leg_json_size()); },
          "The leg description's bytes as stored (UTF-8 JSON, not decoded).")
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
                               return copy_array(t.coeffs(),
                                                 {t.n_heights(), t.n_positions(), t.n_coeffs()});
                             })
      .def_property_readonly("format_version", &EnvelopeTable::format_version)
      .def_property_readonly("has_joint_rates", &EnvelopeTable::has_joint_rates)
      .def(
          "locate_height",
          [](const EnvelopeTable& t, double height) {
            HeightBlend hb;
            const Status st = t.locate_height(height, hb);
            return py::make_tuple(st, hb.row, hb.w);
          },
          "height"_a,
          "(Status, row, w): use row alone (w == 0) or blend (1-w) row + w (row+1) for the "
          "height [m] (tables/README.md, \"Heights between rows\").")
      .def(
          "cells",
          [](const EnvelopeTable& t, double height) {
            HeightBlend hb;
            const Status st = t.locate_height(height, hb);
            const int p = st == Status::Ok ? t.n_positions() : 0;
            const int nc = t.n_coeffs();
            py::array_t<double> coeffs({p, nc});
            py::array_t<bool> valid(p);
            auto c = coeffs.mutable_unchecked<2>();
            auto ok = valid.mutable_unchecked<1>();
            for (int i = 0; i < p; ++i) {
              ok(i) = blended_valid(t, hb, i);
              for (int k = 0; k < nc; ++k) c(i, k) = blended(t, hb, i, k);
            }
            return py::make_tuple(st, coeffs, valid);
          },
          "height"_a,
          "(Status, coeffs (P, NC), valid (P,)): every cell's coefficients at the height [m], "
          "rows blended as in envelope(); valid where the cells of both rows are.")
      .def(
          "joint_rates",
          [](const EnvelopeTable& t, double height, double velocity) {
            HeightBlend hb;
            Status st =
                t.has_joint_rates() ? t.locate_height(height, hb) : Status::ErrorTableNoJointRates;
            const int p = st == Status::Ok ? t.n_positions() : 0;
            py::array_t<double> rates({p, 2});
            auto r = rates.mutable_unchecked<2>();
            for (int i = 0; i < p; ++i) {
              const bool ok = blended_valid(t, hb, i);
              for (int a = 0; a < 2; ++a) {
                r(i, a) = ok ? blended(t, hb, i, strideplan::kCellCoeffs + a) * velocity : 0.0;
              }
            }
            return py::make_tuple(st, rates);
          },
          "height"_a, "velocity"_a,
          "(Status, rates (P, 2)): actuated joint rates [rad/s] along the grid on the stride "
          "primitive at the height [m] and forward speed [m/s]: a version-2 table's rates per "
          "unit speed, rows blended as every coefficient, times the speed; zeros at invalid "
          "cells. ErrorTableNoJointRates for a version-1 table.")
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
      // A str, bytes or os.PathLike, encoded by os.fsencode as the file system spells it (a
      // name that is not UTF-8 comes back to its own bytes; a NUL byte is kept, to be refused).
      [](const py::object& name) {
        const std::string path = py::bytes(py::module_::import("os").attr("fsencode")(name));
        auto t = std::make_shared<EnvelopeTable>();
        // A name with a NUL names no file: c_str() would open the file its prefix names.
        if (path.find('\0') != std::string::npos) return std::make_pair(Status::ErrorFileIO, t);
        Status st;
        {
          py::gil_scoped_release release;
          st = strideplan::load_table(path.c_str(), *t);
        }
        return std::make_pair(st, t);
      },
      "path"_a,
      "Load a .sptable file (a str, bytes or os.PathLike path): (Status, EnvelopeTable). Never "
      "raises on bad files; a path with a NUL byte is ErrorFileIO.");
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
      "planner_layout",
      [](const EnvelopeTable& t) {
        // A loaded table always carries its layout, built by the core at load time.
        if (!t.loaded()) return py::bytes();
        const double* rows = strideplan::detail::TableRows::array(t, 0, 0);
        return py::bytes(reinterpret_cast<const char*>(rows),
                         t.planner_layout_size() * sizeof(double));
      },
      "table"_a,
      "The table's planner layout as the core builds it (attach_planner_layout): "
      "8 * planner_layout_size() bytes of doubles in host order (little-endian on every target "
      "view_planner_layout accepts), what export-c --layout embeds; b'' for an empty table.");
  m.def(
      "crc32",
      [](const py::bytes& data, std::uint32_t crc) {
        const std::string_view view = data;
        return strideplan::crc32(reinterpret_cast<const std::uint8_t*>(view.data()), view.size(),
                                 crc);
      },
      "data"_a, "crc"_a = 0U, "CRC-32 (zlib polynomial) as used by the table format.");
}
