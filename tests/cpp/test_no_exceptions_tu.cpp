// Compiled with -fno-exceptions: every public header must build without exceptions, and the
// hot path must run in such a translation unit (firmware builds).
#include <strideplan/strideplan.hpp>

int main() {
  strideplan::EnvelopeTable table;  // never loaded
  strideplan::Planner planner(table, strideplan::Capacity{4, 4});
  strideplan::PlanResult out(planner.capacity());
  const double f[2] = {0.0, 100.0};
  const strideplan::Status st = planner.plan(f, 1, 0.45, 3.0, out);
  strideplan::Envelope env;
  const bool inside = env.contains(strideplan::Vec2(0.0, 1.0));
  return st == strideplan::Status::ErrorNoTable && !inside ? 0 : 1;
}
