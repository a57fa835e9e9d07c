/// @file plan_digest.hpp
/// Every bit of a plan() result as stable text, so that results from different machines
/// (x86-64, aarch64 under qemu-user, the Cortex-M7 firmware under qemu-system-arm) compare with
/// diff. Doubles are written as the 16 hex digits of their IEEE bits, integers in decimal; no
/// formatted I/O (the firmware has none), no allocation.
///
/// Lines of one plan (`NAME` the case name, or `NAME_load` under kDigestLoadLimit, `D` the demand
/// index):
///   NAME D status=N feasible=0|1 touchdown=K x=HEX effort=HEX tests=N
///   NAME D band peak=J passed=N,N,...          (samples passed per touchdown, p - s + 1 counts)
///   NAME D j=J ts=HEX tk=HEX margin=HEX binding=N   (per sample, when feasible)
///
/// Lines of a table's envelopes (write_envelopes; NAME the first case on that table):
///   sdfe NAME x hash=HEX                     (TableView::x of every position)
///   sdfe NAME h=K q=Q valid=N envelope=HEX halfspaces=HEX torques=HEX margins=HEX
///        decisions=HEX inside=N              (per height K and state set Q: hashes of the bits)
/// or, `full`, the bits themselves (to find which ones differ): one line per position, three
/// per envelope:
///   sdfe NAME x i=I x=HEX
///   sdfe NAME h=K q=Q i=I envelope status=N valid=0|1 HEX...   (F_zf F_za F_10 F_01 T Tinv axis)
///   sdfe NAME h=K q=Q i=I halfspaces status=N HEX...           (A_r0 A_r1 b_r per row)
///   sdfe NAME h=K q=Q i=I forces ts=HEX tk=HEX margin=HEX binding=N inside=0|1 ...
/// write_envelopes is a template: it is compiled with the flags of the file that includes it,
/// which CI chooses as a consumer's (fused multiply-adds allowed), so every Envelope member and
/// TableView accessor it calls is checked as a controller would build it.
#pragma once

#include <cstdint>
#include <cstring>
#include <limits>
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
    return hex(b);
  }
  /// A 64-bit value as 16 hex digits.
  Line& hex(std::uint64_t b) noexcept {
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

/// FNV-1a over the 64-bit patterns of values (integer arithmetic: the same on every target).
class Hash {
 public:
  void add(std::uint64_t v) noexcept {
    for (int k = 0; k < 8; ++k, v >>= 8U) {
      h_ ^= v & 0xFFU;
      h_ *= 0x100000001B3ULL;
    }
  }
  void add(double x) noexcept {
    std::uint64_t b = 0;
    std::memcpy(&b, &x, sizeof b);
    add(b);
  }
  [[nodiscard]] std::uint64_t value() const noexcept { return h_; }

 private:
  std::uint64_t h_ = 0xCBF29CE484222325ULL;
};

/// The load limit along the leg [N] of the second pass over every case's demands (lines
/// `NAME_load D ...`): it binds in about half the benchmark's strides and makes the others
/// infeasible, so the load row's paths in the kernels are checked on every target too.
inline constexpr double kDigestLoadLimit = 600.0;

/// Shoulder states (velocity, acceleration) of write_envelopes, within every shipped table's
/// speed range [m/s, m/s^2]; the third with the front leg's rated load as the load limit.
struct EnvelopeState {
  double vx, vy, ax, ay, load_max;
};
inline constexpr EnvelopeState kEnvelopeStates[3] = {
    {1.5, 0.0, 0.0, 0.0, std::numeric_limits<double>::infinity()},
    {4.0, -0.3, 2.5, -6.0, std::numeric_limits<double>::infinity()},
    {9.0, 0.8, -4.0, 3.0, strideplan::kRatedLoadFront},
};
/// Offsets [N] from F_zf of the forces each envelope is asked about: inside and outside the
/// torque box, friction cone and load limit of the shipped legs.
inline constexpr double kForceOffsets[4][2] = {
    {0.0, 100.0}, {60.0, 400.0}, {-150.0, 800.0}, {10.0, 1500.0}};

/// Writes the lines of every envelope of `t` (TableView::envelope at each row height and each
/// midpoint between rows, every position, the three kEnvelopeStates: 3 P (2 H - 1) envelopes),
/// each with its halfspaces (constraints.hpp) and, for the four forces F_zf + kForceOffsets, its
/// torques, contains and margin with the binding constraint; and TableView::x of every position.
/// `full`: three lines per envelope with every bit instead of one hashed line per height and
/// state set.
template <class Put>
void write_envelopes(Put&& put, const char* name, const strideplan::TableView& t, bool full) {
  namespace sp = strideplan;
  {
    Hash hx;
    for (int i = 0; i < t.n_positions(); ++i) {
      hx.add(t.x(i));
      Line l;
      if (full) put(l.str("sdfe ").str(name).str(" x i=").num(i).str(" x=").bits(t.x(i)).c_str());
    }
    Line l;
    if (!full) put(l.str("sdfe ").str(name).str(" x hash=").hex(hx.value()).c_str());
  }
  const int nh = 2 * t.n_heights() - 1;
  for (int k = 0; k < nh; ++k) {
    // Row k / 2, or the midpoint of rows k / 2 and k / 2 + 1 (a sum, then a product: nothing a
    // multiply-add could fuse).
    const double h = k % 2 == 0 ? t.height(k / 2) : 0.5 * (t.height(k / 2) + t.height(k / 2 + 1));
    for (int q = 0; q < 3; ++q) {
      const EnvelopeState& st = kEnvelopeStates[q];
      Hash he, hh, ht, hm, hd;
      int valid = 0, inside = 0;
      for (int i = 0; i < t.n_positions(); ++i) {
        sp::Envelope e;
        const sp::Status se = t.envelope(h, i, st.vx, st.vy, st.ax, st.ay, e);
        e.load_max = st.load_max;
        valid += e.valid ? 1 : 0;
        // --full: the envelope, its halfspaces and its forces, one line each.
        Line le, lh, lt;
        const auto head = [&](Line& l, const char* what) -> Line& {
          return l.str("sdfe ").str(name).str(" h=").num(k).str(" q=").num(q).str(" i=").num(i).str(
              what);
        };
        he.add(static_cast<std::uint64_t>(static_cast<int>(se)) << 1U |
               static_cast<std::uint64_t>(e.valid ? 1 : 0));
        if (full)
          head(le, " envelope status=").num(static_cast<int>(se)).str(" valid=").num(e.valid);
        const sp::Scalar fields[18] = {
            e.F_zf.x(),   e.F_zf.y(),   e.F_za.x(),   e.F_za.y(),   e.F_10.x(), e.F_10.y(),
            e.F_01.x(),   e.F_01.y(),   e.T(0, 0),    e.T(0, 1),    e.T(1, 0),  e.T(1, 1),
            e.Tinv(0, 0), e.Tinv(0, 1), e.Tinv(1, 0), e.Tinv(1, 1), e.axis.x(), e.axis.y()};
        for (const sp::Scalar f : fields) {
          he.add(f);
          if (full) le.str(" ").bits(f);
        }
        sp::Halfspaces hs;
        const sp::Status sh = sp::halfspaces(e, hs);
        hh.add(static_cast<std::uint64_t>(static_cast<int>(sh)));
        if (full) head(lh, " halfspaces status=").num(static_cast<int>(sh));
        for (int r = 0; r < sp::kConstraintRows; ++r) {
          const sp::Scalar row[3] = {hs.A(r, 0), hs.A(r, 1), hs.b(r)};
          for (const sp::Scalar v : row) {
            hh.add(v);
            if (full) lh.str(" ").bits(v);
          }
        }
        if (full) head(lt, " forces");
        for (const auto& o : kForceOffsets) {
          const sp::Vec2 F(e.F_zf.x() + o[0], e.F_zf.y() + o[1]);
          const sp::Vec2 tau = e.torques(F);
          const bool in = e.contains(F);
          sp::Constraint b = sp::Constraint::Unreachable;
          const sp::Scalar m = e.margin(F, &b);
          ht.add(tau.x());
          ht.add(tau.y());
          hm.add(m);
          hd.add(static_cast<std::uint64_t>(static_cast<int>(b)) << 1U |
                 static_cast<std::uint64_t>(in ? 1 : 0));
          inside += in ? 1 : 0;
          if (full) {
            lt.str(" ts=").bits(tau.x()).str(" tk=").bits(tau.y()).str(" margin=").bits(m);
            lt.str(" binding=").num(static_cast<int>(b)).str(" inside=").num(in ? 1 : 0);
          }
        }
        if (full) {
          put(le.c_str());
          put(lh.c_str());
          put(lt.c_str());
        }
      }
      if (full) continue;
      Line l;
      l.str("sdfe ").str(name).str(" h=").num(k).str(" q=").num(q).str(" valid=").num(valid);
      l.str(" envelope=").hex(he.value()).str(" halfspaces=").hex(hh.value());
      l.str(" torques=").hex(ht.value()).str(" margins=").hex(hm.value());
      l.str(" decisions=").hex(hd.value()).str(" inside=").num(inside);
      put(l.c_str());
    }
  }
}

}  // namespace strideplan_digest
