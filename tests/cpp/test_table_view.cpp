// A table used in place (TableView over caller-owned bytes, table_io.hpp view_table) against the
// loaded EnvelopeTable of the same bytes: the same fields read where they lie, the misaligned
// buffer's own Status, the planner layout in caller memory (built there, or read in const memory
// after its bit-for-bit check), and plans identical bit for bit (on and between height rows, fast
// path and full capability, feasible and infeasible) on a synthetic table and on the shipped
// front-leg table, whose layout exported offline (cpp/examples/firmware/front_leg.splayout) the
// check accepts. Statuses of corrupt bytes: test_table_io.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <strideplan/strideplan.hpp>
#include <string>
#include <vector>

#include "../../cpp/src/detail/table_layout.hpp"
#include "table_writer.hpp"

using strideplan::Capacity;
using strideplan::EnvelopeTable;
using strideplan::Forces;
using strideplan::Planner;
using strideplan::PlanOptions;
using strideplan::PlanResult;
using strideplan::Status;
using strideplan::TableView;

namespace {

// Bytes at an 8-byte aligned address plus `shift` (as a linker places a const array).
struct Buffer {
  Buffer(const std::vector<std::uint8_t>& b, std::size_t at)
      : words((b.size() + at + 7) / 8 + 1, 0U), shift(at) {
    std::memcpy(data(), b.data(), b.size());
  }
  std::uint8_t* data() { return reinterpret_cast<std::uint8_t*>(words.data()) + shift; }
  std::vector<std::uint64_t> words;
  std::size_t shift;
};

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::vector<std::uint8_t> b;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return b;
  std::uint8_t chunk[4096];
  for (;;) {
    const std::size_t got = std::fread(chunk, 1, sizeof chunk, f);
    b.insert(b.end(), chunk, chunk + got);
    if (got < sizeof chunk) break;
  }
  std::fclose(f);
  return b;
}

template <class T>
bool same_bits(const T* a, const T* b, std::size_t n) {
  return std::memcmp(a, b, n * sizeof(T)) == 0;
}

// Everything a plan returns, compared bit for bit.
void check_same(const PlanResult& a, const PlanResult& b) {
  CHECK(a.feasible == b.feasible);
  CHECK(a.touchdown == b.touchdown);
  CHECK(same_bits(&a.touchdown_x, &b.touchdown_x, 1));
  CHECK(a.n_samples == b.n_samples);
  CHECK(a.n_positions == b.n_positions);
  CHECK(same_bits(&a.effort, &b.effort, 1));
  CHECK(a.n_tests == b.n_tests);
  const auto s = static_cast<std::size_t>(a.n_samples);
  if (a.feasible) {
    CHECK(same_bits(a.torques.data(), b.torques.data(), 2 * s));
    CHECK(same_bits(a.margins.data(), b.margins.data(), s));
    CHECK(std::memcmp(a.binding.data(), b.binding.data(), s * sizeof(a.binding[0])) == 0);
  }
  for (int i = 0; i < a.n_positions; ++i) {
    for (int j = 0; j < a.n_samples; ++j) CHECK(a.capability.at(i, j) == b.capability.at(i, j));
  }
}

// The planner layout attach_planner_layout() builds for `view`, as bytes (what export-c embeds).
std::vector<std::uint8_t> built_layout(const TableView& view) {
  TableView v = view;
  std::vector<double> layout(v.planner_layout_size());
  REQUIRE(strideplan::attach_planner_layout(v, layout.data(), layout.size()) == Status::Ok);
  std::vector<std::uint8_t> bytes(layout.size() * sizeof(double));
  std::memcpy(bytes.data(), layout.data(), bytes.size());
  return bytes;
}

// Plans on the loaded table, on a view whose layout the planner builds, on a view with the
// layout in caller memory, and on a view reading a const copy of that layout in place
// (view_planner_layout): every result identical.
void check_plans_identical(const std::vector<std::uint8_t>& file, double v) {
  EnvelopeTable table;
  REQUIRE(strideplan::load_table_from_memory(file.data(), file.size(), table) == Status::Ok);
  Buffer buf(file, 0);
  TableView view;
  REQUIRE(strideplan::view_table(buf.data(), file.size(), view) == Status::Ok);
  CHECK_FALSE(view.has_planner_layout());
  TableView attached = view;
  std::vector<double> layout(view.planner_layout_size());
  REQUIRE(strideplan::attach_planner_layout(attached, layout.data(), layout.size()) == Status::Ok);
  Buffer layout_copy(built_layout(view), 0);
  const std::uint8_t* const flash = layout_copy.data();  // read only from here on
  TableView in_place = view;
  REQUIRE(strideplan::view_planner_layout(in_place, flash, layout.size() * sizeof(double)) ==
          Status::Ok);
  CHECK(strideplan::detail::TableRows::array(in_place, 0, 0) ==
        reinterpret_cast<const double*>(flash));

  const int p = table.n_positions();
  const int s = p / 3;
  const Capacity cap{p, s};
  Planner on_table(table, cap), on_view(view, cap), on_attached(attached, cap);
  Planner on_const(in_place, cap);
  const Planner copied(on_view);  // reads its own copy of the layout
  Planner on_copy = copied;
  PlanResult ra(cap), rb(cap), rc(cap), rd(cap), re(cap);
  int feasible = 0;
  const int H = table.n_heights();
  for (int r = 0; r < H; ++r) {
    for (const double dh : {0.0, 0.37}) {
      if (r == H - 1 && dh > 0.0) continue;
      const double h = dh == 0.0 ? table.height(r)
                                 : table.height(r) + dh * (table.height(r + 1) - table.height(r));
      for (int k0 = 0; k0 + s <= p; k0 += 7) {
        // F_zf along touchdown k0 plus a push: feasible where the cells allow it.
        Forces f(s, 2);
        for (int j = 0; j < s; ++j) {
          strideplan::Envelope e;
          REQUIRE(table.envelope(h, k0 + j, v, 0, 0, 0, e) == Status::Ok);
          const double t = (j + 0.5) / s;
          f.row(j) << e.F_zf.x() + 0.1 * t, e.F_zf.y() + 30.0 * t * (1 - t) + 1.0;
        }
        for (const bool full : {false, true}) {
          const PlanOptions opt{full};
          const Status sa = on_table.plan(f, h, v, ra, opt);
          CHECK(on_view.plan(f, h, v, rb, opt) == sa);
          CHECK(on_attached.plan(f, h, v, rc, opt) == sa);
          CHECK(on_copy.plan(f, h, v, rd, opt) == sa);
          CHECK(on_const.plan(f, h, v, re, opt) == sa);
          check_same(ra, rb);
          check_same(ra, rc);
          check_same(ra, rd);
          check_same(ra, re);
          feasible += ra.feasible ? 1 : 0;
        }
      }
    }
  }
  CHECK(feasible > 0);  // the comparison covered the torque profile too
}

}  // namespace

TEST_CASE("the view reads every field where it lies, equal to the loaded table") {
  const auto file = sptest::write_table(sptest::synthetic_spec(3, 9, {4, 20}));
  EnvelopeTable t;
  REQUIRE(strideplan::load_table_from_memory(file.data(), file.size(), t) == Status::Ok);
  Buffer buf(file, 0);
  TableView v;
  REQUIRE(strideplan::view_table(buf.data(), file.size(), v) == Status::Ok);
  CHECK(v.n_heights() == t.n_heights());
  CHECK(v.n_positions() == t.n_positions());
  CHECK(v.file_size() == file.size());
  CHECK(v.bytes() == buf.data());
  for (const auto& [a, b] : {std::pair{v.x0(), t.x0()}, std::pair{v.dx(), t.dx()},
                             std::pair{v.v_min(), t.v_min()}, std::pair{v.v_max(), t.v_max()},
                             std::pair{v.ts_max(), t.ts_max()}, std::pair{v.tk_max(), t.tk_max()},
                             std::pair{v.mu(), t.mu()}, std::pair{v.gravity(), t.gravity()}}) {
    CHECK(same_bits(&a, &b, 1));
  }
  CHECK(same_bits(v.heights(), t.heights(), 3));
  CHECK(same_bits(v.coeffs(), t.coeffs(), 3 * 9 * 32));
  for (int r = 0; r < 3; ++r) {
    for (int i = 0; i < 9; ++i) CHECK(v.valid(r, i) == t.valid(r, i));
  }
  CHECK(std::string(v.leg_json_data(), v.leg_json_size()) == t.leg_json());
  CHECK(std::memcmp(v.leg_sha256_data(), t.leg_sha256().data(), 32) == 0);
  // in place: the pointers are into the caller's buffer
  const auto* c = reinterpret_cast<const std::uint8_t*>(v.coeffs());
  CHECK((c > buf.data() && c < buf.data() + file.size()));
  CHECK((v.leg_sha256_data() == buf.data() + 104));
  // The envelope of a general state is the same function of the same coefficients.
  strideplan::Envelope ea, eb;
  REQUIRE(t.envelope(0.43, 5, 3.0, 0.2, 1.0, -0.5, ea) == Status::Ok);
  REQUIRE(v.envelope(0.43, 5, 3.0, 0.2, 1.0, -0.5, eb) == Status::Ok);
  CHECK(same_bits(ea.F_za.data(), eb.F_za.data(), 2));
  CHECK(same_bits(ea.F_zf.data(), eb.F_zf.data(), 2));
  CHECK(same_bits(ea.T.data(), eb.T.data(), 4));
}

TEST_CASE("a buffer that is not 8-byte aligned -> ErrorTableMisaligned") {
  const auto file = sptest::write_table(sptest::synthetic_spec(2, 5));
  for (const std::size_t shift : {1U, 2U, 3U, 4U, 7U}) {
    Buffer buf(file, shift);
    TableView v;
    CHECK(strideplan::view_table(buf.data(), file.size(), v) == Status::ErrorTableMisaligned);
    CHECK_FALSE(v.loaded());
    EnvelopeTable t;  // the loader copies, so any alignment is fine there
    CHECK(strideplan::load_table_from_memory(buf.data(), file.size(), t) == Status::Ok);
  }
  // aligned: Ok; a null buffer is "no table bytes", as for the loader
  Buffer buf(file, 8);
  TableView v;
  CHECK(strideplan::view_table(buf.data(), file.size(), v) == Status::Ok);
  CHECK(strideplan::view_table(nullptr, 100, v) == Status::ErrorTableMagic);
  CHECK_FALSE(v.loaded());
  CHECK(std::string(strideplan::to_string(Status::ErrorTableMisaligned)).find("aligned") !=
        std::string::npos);
}

TEST_CASE("the view may sit in a larger region: bytes after file_size are not read") {
  auto file = sptest::write_table(sptest::synthetic_spec(2, 5));
  const std::size_t n = file.size();
  file.resize(n + 64, 0xEE);
  Buffer buf(file, 0);
  TableView v;
  CHECK(strideplan::view_table(buf.data(), file.size(), v) == Status::Ok);
  CHECK(v.file_size() == n);
}

TEST_CASE("attach_planner_layout: statuses, and the view unchanged on error") {
  const auto file = sptest::write_table(sptest::synthetic_spec(2, 5));
  Buffer buf(file, 0);
  TableView v;
  REQUIRE(strideplan::view_table(buf.data(), file.size(), v) == Status::Ok);
  std::vector<double> layout(v.planner_layout_size() + 1);
  TableView empty;
  CHECK(strideplan::attach_planner_layout(empty, layout.data(), layout.size()) ==
        Status::ErrorNoTable);
  CHECK(strideplan::attach_planner_layout(v, layout.data(), layout.size() - 2) ==
        Status::ErrorCapacity);
  CHECK(strideplan::attach_planner_layout(v, nullptr, layout.size()) == Status::ErrorCapacity);
  auto* odd = reinterpret_cast<double*>(reinterpret_cast<std::uint8_t*>(layout.data()) + 4);
  CHECK(strideplan::attach_planner_layout(v, odd, layout.size() - 1) ==
        Status::ErrorTableMisaligned);
  CHECK_FALSE(v.has_planner_layout());
  CHECK(strideplan::attach_planner_layout(v, layout.data(), layout.size()) == Status::Ok);
  CHECK(v.has_planner_layout());
  CHECK(strideplan::detail::TableRows::array(v, 0, 0) == layout.data());
}

TEST_CASE("view_planner_layout: statuses, the bit-for-bit check, and the view unchanged on error") {
  for (const bool v2 : {false, true}) {
    CAPTURE(v2);
    const auto spec = v2 ? sptest::synthetic_spec_v2(3, 9, {4}) : sptest::synthetic_spec(3, 9, {4});
    const auto file = sptest::write_table(spec);
    Buffer buf(file, 0);
    TableView v;
    REQUIRE(strideplan::view_table(buf.data(), file.size(), v) == Status::Ok);
    const std::vector<std::uint8_t> good = built_layout(v);
    const std::size_t n = good.size();
    REQUIRE(n == 8U * v.planner_layout_size());
    Buffer lay(good, 0);
    TableView empty;
    CHECK(strideplan::view_planner_layout(empty, lay.data(), n) == Status::ErrorNoTable);
    for (const std::size_t size : {n - 8U, n + 8U, n - 1U, std::size_t{0}}) {
      CHECK(strideplan::view_planner_layout(v, lay.data(), size) == Status::ErrorTableShape);
    }
    CHECK(strideplan::view_planner_layout(v, nullptr, n) == Status::ErrorTableShape);
    for (const std::size_t shift : {1U, 4U}) {
      Buffer odd(good, shift);
      CHECK(strideplan::view_planner_layout(v, odd.data(), n) == Status::ErrorTableMisaligned);
    }
    // One bit changed anywhere is refused: a value's lowest mantissa bit, a sign (0.0 and -0.0
    // compare equal as doubles, not as bits), the +inf of an unreachable cell's Zy, the padding.
    const std::size_t stride = strideplan::detail::TableRows::stride(v);
    REQUIRE_FALSE(v.valid(0, 4));
    const std::size_t offsets[] = {0U, n / 2U, n - 8U, 8U * (stride - 1U),
                                   8U * (strideplan::detail::kRowZy * stride + 4U)};
    for (const std::size_t off : offsets) {
      for (const std::uint8_t bit : {std::uint8_t{0x01}, std::uint8_t{0x80}}) {
        Buffer bad(good, 0);
        const std::size_t byte = off + (bit == 0x80 ? 7U : 0U);
        bad.data()[byte] = static_cast<std::uint8_t>(bad.data()[byte] ^ bit);
        CAPTURE(byte);
        CHECK(strideplan::view_planner_layout(v, bad.data(), n) == Status::ErrorTableChecksum);
      }
    }
    CHECK_FALSE(v.has_planner_layout());
    CHECK(strideplan::view_planner_layout(v, lay.data(), n) == Status::Ok);
    CHECK(strideplan::detail::TableRows::array(v, 0, 0) ==
          reinterpret_cast<const double*>(lay.data()));
    // A refused layout leaves an attached one in place.
    Buffer bad(good, 0);
    bad.data()[8] ^= 1U;
    CHECK(strideplan::view_planner_layout(v, bad.data(), n) == Status::ErrorTableChecksum);
    CHECK(strideplan::detail::TableRows::array(v, 0, 0) ==
          reinterpret_cast<const double*>(lay.data()));

    // The layout of another table of the same shape: one coefficient that enters it changed.
    auto other_spec = spec;
    other_spec.coeffs[strideplan::detail::kFzaP0x] += 0.5;
    const auto other_file = sptest::write_table(other_spec);
    Buffer other_buf(other_file, 0);
    TableView other;
    REQUIRE(strideplan::view_table(other_buf.data(), other_file.size(), other) == Status::Ok);
    REQUIRE(other.planner_layout_size() == v.planner_layout_size());
    CHECK(strideplan::view_planner_layout(other, lay.data(), n) == Status::ErrorTableChecksum);
    Buffer other_lay(built_layout(other), 0);
    CHECK(strideplan::view_planner_layout(v, other_lay.data(), n) == Status::ErrorTableChecksum);
    CHECK(strideplan::view_planner_layout(other, other_lay.data(), n) == Status::Ok);
  }
}

TEST_CASE("view_planner_layout accepts the front table's layout exported offline") {
  // cpp/examples/firmware/front_leg.splayout: written by `strideplan export-c --layout-bytes`
  // through the Python binding on x86-64; under qemu-aarch64 this checks it on another target.
  const auto file = read_file(STRIDEPLAN_TABLES_DIR "/front_leg.sptable");
  const auto exported =
      read_file(STRIDEPLAN_TABLES_DIR "/../cpp/examples/firmware/front_leg.splayout");
  REQUIRE_FALSE(file.empty());
  REQUIRE_FALSE(exported.empty());
  Buffer buf(file, 0), lay(exported, 0);
  TableView v;
  REQUIRE(strideplan::view_table(buf.data(), file.size(), v) == Status::Ok);
  CHECK(strideplan::view_planner_layout(v, lay.data(), exported.size()) == Status::Ok);
  CHECK(exported == built_layout(v));
  // The rear table has the front's shape (H = 7, P = 50): its layout has the size, not the bits.
  const auto rear_file = read_file(STRIDEPLAN_TABLES_DIR "/rear_leg.sptable");
  Buffer rear_buf(rear_file, 0);
  TableView rear;
  REQUIRE(strideplan::view_table(rear_buf.data(), rear_file.size(), rear) == Status::Ok);
  REQUIRE(rear.planner_layout_size() == v.planner_layout_size());
  Buffer rear_lay(built_layout(rear), 0);
  CHECK(strideplan::view_planner_layout(v, rear_lay.data(), exported.size()) ==
        Status::ErrorTableChecksum);
  CHECK(strideplan::view_planner_layout(rear, lay.data(), exported.size()) ==
        Status::ErrorTableChecksum);
}

TEST_CASE("copies and moves of a loaded table own their storage") {
  const auto file = sptest::write_table(sptest::synthetic_spec(3, 9));
  EnvelopeTable a;
  REQUIRE(strideplan::load_table_from_memory(file.data(), file.size(), a) == Status::Ok);
  EnvelopeTable b = a;
  CHECK(b.coeffs() != a.coeffs());
  CHECK(strideplan::detail::TableRows::array(b, 1, 2) !=
        strideplan::detail::TableRows::array(a, 1, 2));
  CHECK(same_bits(b.coeffs(), a.coeffs(), 3 * 9 * 32));
  CHECK(same_bits(strideplan::detail::TableRows::array(b, 0, 0),
                  strideplan::detail::TableRows::array(a, 0, 0), a.planner_layout_size()));
  CHECK(b.leg_json() == a.leg_json());
  const double* coeffs = b.coeffs();
  EnvelopeTable c = std::move(b);
  CHECK(c.coeffs() == coeffs);
  CHECK_FALSE(b.loaded());  // NOLINT(bugprone-use-after-move): moved-from is empty, documented
  a = EnvelopeTable{};
  CHECK(c.leg_json() == std::string(c.leg_json_data(), c.leg_json_size()));
  Planner planner(c, Capacity{9, 3});
  CHECK(planner.table().coeffs() == coeffs);
}

TEST_CASE("plans on a view equal plans on the loaded table, bit for bit (synthetic table)") {
  check_plans_identical(sptest::write_table(sptest::synthetic_spec(4, 40, {5, 41, 120})), 3.0);
}

TEST_CASE("plans on a view equal plans on the loaded table, bit for bit (front-leg table)") {
  const auto file = read_file(STRIDEPLAN_TABLES_DIR "/front_leg.sptable");
  if (file.empty()) {
    MESSAGE("tables/front_leg.sptable not found: skipped");
    return;
  }
  for (const double v : {2.0, 5.0}) check_plans_identical(file, v);
}

TEST_CASE("envelope(): a state whose points overflow is refused, never an Ok envelope of NaN") {
  const auto file = sptest::write_table(sptest::synthetic_spec(3, 9));
  EnvelopeTable t;
  REQUIRE(strideplan::load_table_from_memory(file.data(), file.size(), t) == Status::Ok);
  const auto finite = [](const strideplan::Envelope& e) {
    return e.F_za.allFinite() && e.F_zf.allFinite() && e.F_10.allFinite() && e.F_01.allFinite() &&
           e.T.allFinite() && e.Tinv.allFinite();
  };
  // {vx, vy, ax, ay, overflows}: vx^2 or vy^2 = inf (and inf - inf = NaN between terms of both
  // signs); accelerations of the largest double times coefficients of 0.01 to 0.08 stay finite,
  // and so do speeds of 1e150 (squares of 1e300).
  const double big = 1e200, top = std::numeric_limits<double>::max();
  const double states[][5] = {{big, 0, 0, 0, 1},  {0, big, 0, 0, 1},      {big, big, 0, 0, 1},
                              {-big, 0, 0, 0, 1}, {0, 0, top, 0, 0},      {0, 0, top, -top, 0},
                              {0, 0, 0, top, 0},  {1e150, 1e150, 0, 0, 0}};
  for (const auto& s : states) {
    for (const double h : {0.40, 0.43}) {  // on a row and between rows
      strideplan::Envelope e;
      const Status st = t.envelope(h, 4, s[0], s[1], s[2], s[3], e);
      CAPTURE(h);
      CAPTURE(s[0]);
      CAPTURE(s[1]);
      CAPTURE(s[2]);
      CHECK(st == (s[4] != 0.0 ? Status::ErrorInvalidArgument : Status::Ok));
      CHECK(finite(e));
      CHECK(e.valid == (st == Status::Ok));
      if (st != Status::Ok) CHECK(e.F_za.isZero());
    }
  }
  // An ordinary state is unchanged: Ok and finite.
  strideplan::Envelope e;
  CHECK(t.envelope(0.43, 4, 3.0, 0.2, 1.0, -0.5, e) == Status::Ok);
  CHECK((e.valid && finite(e)));
}

TEST_CASE("a speed whose sample interval dx / v overflows is out of range") {
  // A table answering from rest (v_min = 0, as the shipped tables): a denormal speed passed
  // `v > 0` and `v >= v_min`, and the stride's dt = dx / v was inf.
  sptest::TableSpec spec = sptest::synthetic_spec(3, 20);
  spec.v_min = 0.0;
  const auto file = sptest::write_table(spec);
  EnvelopeTable t;
  REQUIRE(strideplan::load_table_from_memory(file.data(), file.size(), t) == Status::Ok);
  Planner planner(t, Capacity{20, 3});
  PlanResult res(planner.capacity());
  Forces f(3, 2);
  f << 0.0, 5.0, 0.0, 5.0, 0.0, 5.0;
  strideplan::ConstraintRows rows(3);
  for (const double v : {5e-324, 1e-310, t.dx() / std::numeric_limits<double>::max() / 2}) {
    CAPTURE(v);
    CHECK(std::isinf(t.dx() / v));
    CHECK(planner.plan(f, 0.45, v, res) == Status::ErrorVelocityOutOfRange);
    CHECK(planner.constraints(2, 3, 0.45, v, rows) == Status::ErrorVelocityOutOfRange);
  }
  for (const double v : {1e-300, 0.5}) {  // dt finite: planned (speeds from rest stay valid)
    CAPTURE(v);
    CHECK(planner.plan(f, 0.45, v, res) == Status::Ok);
    CHECK(planner.constraints(2, 3, 0.45, v, rows) == Status::Ok);
  }
}
