/// @file plan_digest.hpp
/// Every bit of a plan() result as stable text, so that results from different machines
/// (x86-64, aarch64 under qemu-user, the Cortex-M7 firmware under qemu-system-arm) compare with
/// diff. Doubles are written as the 16 hex digits of their IEEE bits, integers in decimal; no
/// formatted I/O (the firmware has none), no allocation.
///
/// Lines of one plan (`NAME` the case name, `D` the demand index):
///   NAME D status=N feasible=0|1 touchdown=K x=HEX effort=HEX tests=N
///   NAME D band peak=J passed=N,N,...          (samples passed per touchdown, p - s + 1 counts)
///   NAME D j=J ts=HEX tk=HEX margin=HEX binding=N   (per sample, when feasible)
#pragma once

#include <cstdint>
#include <cstring>
#include <strideplan/strideplan.hpp>

namespace strideplan_digest {

/// Appends text to a fixed line buffer (silently truncates past its size).
class Line {
 public:
  Line& str(const char* s) noexcept {
    while (*s != '\0' && n_ + 1 < sizeof buf_) buf_[n_++] = *s++;
    buf_[n_] = '\0';
    return *this;
  }
  Line& num(long long v) noexcept {
    char tmp[24];
    int k = 0;
    unsigned long long u =
        v < 0 ? 0ULL - static_cast<unsigned long long>(v) : static_cast<unsigned long long>(v);
    do {
      tmp[k++] = static_cast<char>('0' + static_cast<int>(u % 10U));
      u /= 10U;
    } while (u != 0U);
    if (v < 0) tmp[k++] = '-';
    char out[24];
    for (int i = 0; i < k; ++i) out[i] = tmp[k - 1 - i];
    out[k] = '\0';
    return str(out);
  }
  /// The IEEE-754 bits of x, 16 hex digits, most significant first.
  Line& bits(double x) noexcept {
    std::uint64_t b = 0;
    std::memcpy(&b, &x, sizeof b);
    char out[17];
    for (int i = 15; i >= 0; --i, b >>= 4U) out[i] = "0123456789abcdef"[b & 0xFU];
    out[16] = '\0';
    return str(out);
  }
  [[nodiscard]] const char* c_str() const noexcept { return buf_; }

 private:
  char buf_[1024] = {};
  std::size_t n_ = 0;
};

/// Writes the lines of one plan through `put(const char* line)` (no newline in `line`).
template <class Put>
void write_plan(Put&& put, const char* name, int demand, strideplan::Status st,
                const strideplan::PlanResult& r) {
  const auto head = [&](Line& l) -> Line& { return l.str(name).str(" ").num(demand).str(" "); };
  {
    Line l;
    head(l).str("status=").num(static_cast<int>(st)).str(" feasible=").num(r.feasible ? 1 : 0);
    l.str(" touchdown=").num(r.touchdown).str(" x=").bits(r.touchdown_x);
    l.str(" effort=").bits(r.effort).str(" tests=").num(r.n_tests);
    put(l.c_str());
  }
  const strideplan::CapabilityMatrix& R = r.capability;
  if (st == strideplan::Status::Ok && R.layout() == strideplan::CapabilityLayout::Band) {
    Line l;
    head(l).str("band peak=").num(R.band_peak()).str(" passed=");
    for (int k = 0; k <= R.positions() - R.samples(); ++k) {
      l.str(k == 0 ? "" : ",").num(R.band_passed()[k]);
    }
    put(l.c_str());
  }
  if (!r.feasible) return;
  for (int j = 0; j < r.n_samples; ++j) {
    Line l;
    head(l).str("j=").num(j).str(" ts=").bits(r.torques(j, 0)).str(" tk=").bits(r.torques(j, 1));
    l.str(" margin=")
        .bits(r.margins[j])
        .str(" binding=")
        .num(static_cast<int>(r.binding[static_cast<std::size_t>(j)]));
    put(l.c_str());
  }
}

}  // namespace strideplan_digest
