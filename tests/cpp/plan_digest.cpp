/// @file plan_digest.cpp
/// Plans the benchmark's demand cases (tests/cpp/bench_demands.txt, the case-file format of
/// bench/cpp/bench_plan.cpp) and prints every bit of every result (plan_digest.hpp), so that
/// builds for different machines can be compared with diff: ctest runs it natively and, in a
/// cross build, under the emulator (tests/cross/run.sh). Then the envelopes of each table
/// (write_envelopes): its halfspaces, torques, contains and margin, evaluated in this file, which
/// is compiled as a consumer would compile it (tests/cpp/CMakeLists.txt: fused multiply-adds
/// allowed), so that inline arithmetic in the installed headers would show as a difference.
///
/// Usage: strideplan_plan_digest CASES [ROOT] [--full]   (relative table paths are taken from
///        ROOT, by default the current directory; --full: every envelope's bits, not hashes).
///        Exit status 0, or 2 on unreadable input.
#include "plan_digest.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <strideplan/strideplan.hpp>
#include <string>
#include <vector>

namespace {

struct Demand {
  double h = 0, v = 0;
  std::vector<double> f;  // s x 2, row-major
};
struct Case {
  std::string name, table;
  int s = 0;
  std::vector<Demand> demands;
};

bool read_cases(const std::string& path, std::vector<Case>& out) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "case") {
      Case c;
      int p = 0, n = 0;
      if (!(ls >> c.name >> c.table >> p >> c.s >> n)) return false;
      out.push_back(c);
    } else if (tag == "demand" && !out.empty()) {
      Demand d;
      ls >> d.h >> d.v;
      double x = 0;
      while (ls >> x) d.f.push_back(x);  // strtod: correctly rounded, the same on every libc
      if (static_cast<int>(d.f.size()) != 2 * out.back().s) return false;
      out.back().demands.push_back(std::move(d));
    } else {
      return false;
    }
  }
  return !out.empty();
}

}  // namespace

int main(int argc, char** argv) {
  namespace sp = strideplan;
  const bool full = argc > 3 && std::string(argv[3]) == "--full";
  if (argc < 2 || (argc > 3 && !full)) {
    return std::fprintf(stderr, "usage: %s CASES [ROOT] [--full]\n", argv[0]), 2;
  }
  const std::string root = argc > 2 ? std::string(argv[2]) + "/" : std::string();
  std::vector<Case> cases;
  if (!read_cases(argv[1], cases)) return std::fprintf(stderr, "cannot read %s\n", argv[1]), 2;
  const auto put = [](const char* line) { std::printf("%s\n", line); };
  std::vector<std::string> tables;  // the envelope lines of each table go after all plans
  std::vector<std::string> names;
  for (const Case& c : cases) {
    sp::EnvelopeTable table;
    const std::string path = c.table[0] == '/' ? c.table : root + c.table;
    if (const sp::Status st = sp::load_table(path.c_str(), table); st != sp::Status::Ok) {
      return std::fprintf(stderr, "cannot load %s: %s\n", path.c_str(), sp::to_string(st)), 2;
    }
    sp::Planner planner(table, sp::Capacity{table.n_positions(), c.s});
    sp::PlanResult out(planner.capacity());
    for (std::size_t d = 0; d < c.demands.size(); ++d) {
      const Demand& dm = c.demands[d];
      const sp::Status st = planner.plan(dm.f.data(), c.s, dm.h, dm.v, out);
      strideplan_digest::write_plan(put, c.name.c_str(), static_cast<int>(d), st, out);
    }
    if (planner.set_load_limit(strideplan_digest::kDigestLoadLimit) != sp::Status::Ok) return 2;
    const std::string loaded = c.name + "_load";
    for (std::size_t d = 0; d < c.demands.size(); ++d) {
      const Demand& dm = c.demands[d];
      const sp::Status st = planner.plan(dm.f.data(), c.s, dm.h, dm.v, out);
      strideplan_digest::write_plan(put, loaded.c_str(), static_cast<int>(d), st, out);
    }
    if (std::find(tables.begin(), tables.end(), path) == tables.end()) {
      tables.push_back(path);
      names.push_back(c.name);
    }
  }
  for (std::size_t k = 0; k < tables.size(); ++k) {
    sp::EnvelopeTable table;
    if (sp::load_table(tables[k].c_str(), table) != sp::Status::Ok) return 2;  // loaded above
    strideplan_digest::write_envelopes(put, names[k].c_str(), table, full);
  }
  return 0;
}
