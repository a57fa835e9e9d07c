/// @file fixtures.hpp
/// Shared doctest fixtures of the C++ tests: a table loaded from a TableSpec (table_writer.hpp),
/// an arch-shaped stride demand and a skewed envelope with closed-form corners. Include after
/// doctest.h.
#pragma once

#include <doctest/doctest.h>

#include <cstdint>
#include <strideplan/strideplan.hpp>
#include <vector>

#include "table_writer.hpp"

namespace sptest {

/// The table `spec` describes, loaded from memory (REQUIREs that it loads).
inline strideplan::EnvelopeTable loaded(const TableSpec& spec) {
  const std::vector<std::uint8_t> bytes = write_table(spec);
  strideplan::EnvelopeTable t;
  REQUIRE(strideplan::load_table_from_memory(bytes.data(), bytes.size(), t) ==
          strideplan::Status::Ok);
  return t;
}

/// s samples of a stance demand: F_y an arch from 10 N to peak + 10 N and back, F_x from -0.2 peak
/// to +0.2 peak (braking, then propulsion) [N].
inline strideplan::Forces arch_demand(int s, double peak) {
  strideplan::Forces f(s, 2);
  for (int j = 0; j < s; ++j) {
    const double u = static_cast<double>(j) / (s - 1);
    f(j, 0) = 0.2 * peak * (2.0 * u - 1.0);
    f(j, 1) = peak * 4.0 * u * (1.0 - u) + 10.0;
  }
  return f;
}

/// A valid envelope with a skewed T (no symmetry to hide a transposed index) and the thesis's
/// torque limits and friction coefficient.
inline strideplan::Envelope skew_envelope() {
  strideplan::Envelope e;
  e.T << -4.0, 0.5, 1.5, -3.0;
  e.Tinv = e.T.inverse();
  e.F_za = strideplan::Vec2(-3.0, -11.0);
  e.F_zf = strideplan::Vec2(-1.0, -2.0);
  e.F_10 = e.F_za + e.T.col(0);
  e.F_01 = e.F_za + e.T.col(1);
  e.ts_max = 23.2;
  e.tk_max = 134.56;
  e.mu = 0.9;
  e.valid = true;
  return e;
}

}  // namespace sptest
