// Compile-time proof that the hot path cannot throw: static_assert(noexcept(...))
// on plan (both overloads), the envelope test, lookup and loaders. The companion TU
// test_no_exceptions_tu.cpp builds the umbrella header with -fno-exceptions.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <strideplan/strideplan.hpp>
#include <utility>

using namespace strideplan;

// std::declval: the operands are never evaluated, only the calls' noexcept-ness is. Arguments are
// passed as the exact parameter types: building an Eigen::Ref from a matrix is Eigen's (not
// noexcept-declared, but allocation-free for a matching layout: see test_no_alloc.cpp).
#define SP_DECL(T) std::declval<T>()

static_assert(noexcept(SP_DECL(Planner&).plan(SP_DECL(const Eigen::Ref<const Forces>&), 0.45, 3.0,
                                              SP_DECL(PlanResult&))));
static_assert(noexcept(SP_DECL(Planner&).plan(SP_DECL(const Eigen::Ref<const Forces>&), 0.45, 3.0,
                                              SP_DECL(PlanResult&), PlanOptions{true})));
static_assert(noexcept(SP_DECL(Planner&).plan(static_cast<const double*>(nullptr), 0, 0.45, 3.0,
                                              SP_DECL(PlanResult&))));
static_assert(noexcept(SP_DECL(Planner&).set_limits(TorqueLimits{1.0, 1.0})));
static_assert(noexcept(SP_DECL(Planner&).capacity()));
static_assert(noexcept(SP_DECL(const Envelope&).contains(SP_DECL(const Vec2&))));
static_assert(noexcept(SP_DECL(const Envelope&).torques(SP_DECL(const Vec2&))));
static_assert(noexcept(SP_DECL(const Envelope&).margin(SP_DECL(const Vec2&))));
static_assert(noexcept(
    SP_DECL(const Envelope&).margin(SP_DECL(const Vec2&), static_cast<Constraint*>(nullptr))));
static_assert(noexcept(
    SP_DECL(const EnvelopeTable&).envelope(0.45, 0, 1.0, 0.0, 0.0, 0.0, SP_DECL(Envelope&))));
static_assert(noexcept(SP_DECL(const EnvelopeTable&).locate_height(0.45, SP_DECL(HeightBlend&))));
static_assert(noexcept(load_table("x", std::declval<EnvelopeTable&>())));
static_assert(noexcept(load_table_from_memory(nullptr, 0, std::declval<EnvelopeTable&>())));
static_assert(noexcept(crc32(nullptr, 0)));
static_assert(noexcept(to_string(Status::Ok)));
static_assert(noexcept(SP_DECL(PlanResult&).capability.at(0, 0)));

TEST_CASE("noexcept is checked at compile time") {
  // The static_asserts above are the test; this keeps ctest's view of the executable honest.
  CHECK(std::is_nothrow_move_constructible_v<EnvelopeTable>);
  CHECK(std::is_nothrow_move_assignable_v<EnvelopeTable>);
}
