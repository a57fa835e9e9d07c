// plan_embedded: a controller whose table is compiled into the image (strideplan_embed_table in
// CMake, or `strideplan export-c`): the const array is validated where it lies (view_table: no
// copy, no allocation) and planned on exactly as a table loaded from a file (thesis 5.2.3).
// Usage: plan_embedded [table.sptable]
//   with a file: also checks that the embedded bytes are the file's and that every plan on the
//   view equals the plan on the loaded file, bit for bit (exit 1 otherwise).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <strideplan/strideplan.hpp>
#include <vector>

#include "strideplan_table.h"  // generated: strideplan_table[], strideplan_table_size

namespace {

struct Stride {
  strideplan::Forces forces;
  double h, v;
};

// A parabolic vertical demand with a small fore-aft push, as plan_stride.cpp.
Stride stride_of(const strideplan::TableView& t, int cycle) {
  const int s = std::min(20, t.n_positions());
  Stride st{strideplan::Forces(s, 2), t.height(cycle % t.n_heights()),
            std::clamp(2.0 + 0.5 * (cycle % 5), t.v_min(), t.v_max())};
  const double peak = 60.0 + 60.0 * std::sin(2.0 * M_PI * cycle / 100.0);
  for (int j = 0; j < s; ++j) {
    const double u = (j + 0.5) / s;
    st.forces(j, 0) = 0.1 * peak * (2.0 * u - 1.0);
    st.forces(j, 1) = 4.0 * peak * u * (1.0 - u);
  }
  return st;
}

bool same(const strideplan::PlanResult& a, const strideplan::PlanResult& b) {
  const auto s = static_cast<std::size_t>(a.n_samples);
  return a.feasible == b.feasible && a.touchdown == b.touchdown && a.n_tests == b.n_tests &&
         std::memcmp(&a.effort, &b.effort, sizeof a.effort) == 0 &&
         (!a.feasible ||
          (std::memcmp(a.torques.data(), b.torques.data(), 2 * s * sizeof(double)) == 0 &&
           std::memcmp(a.margins.data(), b.margins.data(), s * sizeof(double)) == 0));
}

}  // namespace

int main(int argc, char** argv) {
  using namespace strideplan;
  TableView view;
  if (const Status st = view_table(strideplan_table, strideplan_table_size, view);
      st != Status::Ok) {
    return std::fprintf(stderr, "embedded table: %s\n", to_string(st)), 1;
  }
  Planner planner(view, Capacity{view.n_positions(), 64});
  PlanResult out(planner.capacity());
  EnvelopeTable file;
  if (argc >= 2) {
    if (const Status st = load_table(argv[1], file); st != Status::Ok) {
      return std::fprintf(stderr, "cannot load %s: %s\n", argv[1], to_string(st)), 1;
    }
    std::FILE* f = std::fopen(argv[1], "rb");
    std::vector<unsigned char> bytes(strideplan_table_size + 1);
    const std::size_t n = f != nullptr ? std::fread(bytes.data(), 1, bytes.size(), f) : 0;
    if (f != nullptr) std::fclose(f);
    if (n != strideplan_table_size ||
        std::memcmp(bytes.data(), strideplan_table, strideplan_table_size) != 0) {
      return std::fprintf(stderr, "the embedded bytes are not those of %s\n", argv[1]), 1;
    }
  }
  Planner on_file(file, Capacity{view.n_positions(), 64});
  PlanResult ref(on_file.capacity());
  int feasible = 0, identical = 0;
  for (int cycle = 0; cycle < 1000; ++cycle) {
    const Stride st = stride_of(view, cycle);
    if (const Status s = planner.plan(st.forces, st.h, st.v, out); s != Status::Ok) {
      return std::fprintf(stderr, "plan: %s\n", to_string(s)), 1;
    }
    feasible += out.feasible ? 1 : 0;
    if (argc >= 2) {
      if (on_file.plan(st.forces, st.h, st.v, ref) != Status::Ok || !same(out, ref)) {
        return std::fprintf(stderr, "cycle %d: the view and the file plan differently\n", cycle), 1;
      }
      ++identical;
    }
  }
  std::printf("embedded table: %zu bytes, %d heights x %d positions, read in place\n",
              view.file_size(), view.n_heights(), view.n_positions());
  std::printf("1000 cycles: %d feasible", feasible);
  if (argc >= 2) std::printf(", %d plans identical to the file's", identical);
  std::printf("\n");
  return 0;
}
