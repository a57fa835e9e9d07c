/// @file envelope_consumer_tu.hpp
/// Functions of envelope_consumer_tu.cpp, compiled with a consumer's floating-point flags
/// (fused multiply-adds allowed) for test_envelope.cpp.
#pragma once

#include <strideplan/strideplan.hpp>

namespace sptest::consumer {

/// True when this CPU runs the file's code (x86-64: it has FMA; other targets always).
[[nodiscard]] bool fuses() noexcept;

/// `a * b + c` as that file compiles it: one fused multiply-add where the target has one.
[[nodiscard]] double multiply_add(double a, double b, double c) noexcept;

/// Envelope::torques, contains and margin (with its binding constraint) of one force.
struct Result {
  strideplan::Vec2 tau = strideplan::Vec2::Zero();
  bool inside = false;
  double margin = 0.0;
  strideplan::Constraint binding = strideplan::Constraint::Unreachable;
};
[[nodiscard]] Result evaluate(const strideplan::Envelope& e, const strideplan::Vec2& F) noexcept;

/// TableView::x(i).
[[nodiscard]] double position(const strideplan::TableView& t, int i) noexcept;

}  // namespace sptest::consumer
