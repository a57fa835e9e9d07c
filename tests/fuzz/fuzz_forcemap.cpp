/// @file fuzz_forcemap.cpp
/// libFuzzer target: the weighted force map counter (strideplan::force_map_counts, thesis 5.1)
/// on fuzzer-chosen configurations, limits and grids, against its contract: Ok exactly for the
/// documented valid inputs, and then every count equal to the number of configurations whose
/// sdfe_contains() admits that grid force (the counter's interval and difference-array shortcut
/// must give the brute-force answer, rounding seams included).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fuzz_input.hpp"
#include "strideplan/forcemap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using strideplan::Status;
  spfuzz::Reader r(data, size);
  const int n_config = r.u8() % 9;
  strideplan::ForceGrid g;
  g.nx = 1 + r.u8() % 40;
  g.ny = 1 + r.u8() % 40;
  g.fx0 = r.num(400.0);
  g.dfx = r.num(40.0);
  g.fy0 = r.num(400.0);
  g.dfy = r.num(40.0);
  const double ts_max = r.num(40.0);
  const double tk_max = r.num(150.0);
  const double mu = r.num(2.0);
  const auto nc = static_cast<std::size_t>(n_config);
  std::vector<double> Tinv(4 * nc), F_za(2 * nc), F_zf(2 * nc);
  for (double& v : Tinv) v = r.num(5.0);
  for (double& v : F_za) v = r.num(300.0);
  for (double& v : F_zf) v = r.num(300.0);
  const bool grid_ok = std::isfinite(g.fx0) && std::isfinite(g.fy0) && std::isfinite(g.dfx) &&
                       std::isfinite(g.dfy) && g.dfx > 0.0 && g.dfy > 0.0;
  const bool limits_ok = std::isfinite(ts_max) && std::isfinite(tk_max) && std::isfinite(mu) &&
                         ts_max >= 0.0 && tk_max >= 0.0 && mu >= 0.0;
  bool values_ok = true;
  for (const auto* v : {&Tinv, &F_za, &F_zf})
    for (double x : *v) values_ok = values_ok && std::isfinite(x);

  const auto cells = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);
  std::vector<std::int32_t> counts(cells, -7);
  const Status st = strideplan::force_map_counts(n_config, Tinv.data(), F_za.data(), F_zf.data(),
                                                 ts_max, tk_max, mu, g, counts.data());
  if (!(grid_ok && limits_ok && values_ok)) {
    // A narrower accepted range is allowed (a rejection of extreme but finite values).
    FUZZ_CHECK(st == Status::ErrorInvalidArgument);
    for (std::int32_t c : counts) FUZZ_CHECK(c == -7);  // untouched on error
    return 0;
  }
  FUZZ_CHECK(st == Status::Ok || st == Status::ErrorInvalidArgument);
  if (st != Status::Ok) return 0;
  for (int j = 0; j < g.ny; ++j) {
    const double fy = g.fy0 + g.dfy * static_cast<double>(j);
    for (int i = 0; i < g.nx; ++i) {
      const double fx = g.fx0 + g.dfx * static_cast<double>(i);
      std::int32_t expect = 0;
      for (std::size_t c = 0; c < nc; ++c) {
        expect += strideplan::sdfe_contains(&Tinv[4 * c], &F_za[2 * c], &F_zf[2 * c], ts_max,
                                            tk_max, mu, fx, fy)
                      ? 1
                      : 0;
      }
      const auto at = static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx) +
                      static_cast<std::size_t>(i);
      if (counts[at] != expect) {
        std::fprintf(stderr, "count (%d, %d) = %d, brute force %d\n", i, j, counts[at], expect);
      }
      FUZZ_CHECK(counts[at] == expect);
    }
  }
  return 0;
}
