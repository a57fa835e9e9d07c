// The Envelope members and TableView::x called from a file compiled as a consumer may compile
// it: -O2 with fused multiply-adds allowed (-ffp-contract=fast; tests/cpp/CMakeLists.txt), and on
// x86-64 the functions built for CPUs with FMA (a target attribute, not -mfma, which would change
// Eigen's alignment and so the layout of the core's types in this file alone).
// test_envelope.cpp compares what these return with the core's unfused expressions, bit for bit.
#include "envelope_consumer_tu.hpp"

#if defined(__x86_64__) || defined(__i386__)
#define SPTEST_CONSUMER_FMA __attribute__((target("fma")))
#else
#define SPTEST_CONSUMER_FMA
#endif

namespace sptest::consumer {

bool fuses() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  return __builtin_cpu_supports("fma") != 0;  // this file's code needs the instruction
#else
  return true;  // aarch64, Armv8-M/v7-M with an FPU: the ISA always has fused multiply-add
#endif
}

SPTEST_CONSUMER_FMA double multiply_add(double a, double b, double c) noexcept { return a * b + c; }

SPTEST_CONSUMER_FMA Result evaluate(const strideplan::Envelope& e,
                                    const strideplan::Vec2& F) noexcept {
  Result r;
  r.tau = e.torques(F);
  r.inside = e.contains(F);
  r.margin = e.margin(F, &r.binding);
  return r;
}

SPTEST_CONSUMER_FMA double position(const strideplan::TableView& t, int i) noexcept {
  return t.x(i);
}

}  // namespace sptest::consumer
