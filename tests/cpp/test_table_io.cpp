// Cross-validates the C++ table reader (cpp/src/table_io.cpp) against an independent writer
// (table_writer.hpp, own bitwise CRC-32) and tables/README.md: round trip of every field, and
// every Status the loaders can return, from memory buffers and files.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <future>
#include <limits>
#include <strideplan/strideplan.hpp>
#include <string>
#include <vector>

#include "../../cpp/src/detail/sha256.hpp"
#include "../../cpp/src/detail/table_layout.hpp"
#include "table_writer.hpp"

using strideplan::EnvelopeTable;
using strideplan::Status;

namespace {

// The bytes of b at an 8-byte aligned address (a std::vector<uint8_t> promises no alignment).
struct Aligned {
  explicit Aligned(const std::vector<std::uint8_t>& b) : words((b.size() + 7) / 8 + 1, 0U) {
    if (!b.empty()) std::memcpy(words.data(), b.data(), b.size());
  }
  [[nodiscard]] const std::uint8_t* data() const {
    return reinterpret_cast<const std::uint8_t*>(words.data());
  }
  std::vector<std::uint64_t> words;
};

Status load(const std::vector<std::uint8_t>& b, EnvelopeTable& t) {
  return strideplan::load_table_from_memory(b.data(), b.size(), t);
}
// Loads b, and checks that the in-place view of the same bytes gives the same Status (every
// corruption below goes through here).
Status load(const std::vector<std::uint8_t>& b) {
  EnvelopeTable t;
  const Status st = load(b, t);
  CHECK(t.loaded() == (st == Status::Ok));  // left empty on every error
  const Aligned a(b);
  strideplan::TableView v;
  CHECK(strideplan::view_table(a.data(), b.size(), v) == st);
  CHECK(v.loaded() == (st == Status::Ok));
  return st;
}
std::vector<std::uint8_t> good() { return sptest::write_table(sptest::synthetic_spec(3, 7, {4})); }
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

TEST_CASE("crc32 matches the zlib check value and the test writer") {
  const std::string s = "123456789";
  const auto* p = reinterpret_cast<const std::uint8_t*>(s.data());
  CHECK(strideplan::crc32(p, s.size()) == 0xCBF43926U);
  CHECK(sptest::crc32_bitwise(p, s.size()) == 0xCBF43926U);
  CHECK(strideplan::crc32(p + 4, 5, strideplan::crc32(p, 4)) == 0xCBF43926U);  // continuation
  CHECK(strideplan::crc32(nullptr, 0) == 0U);
}

TEST_CASE("round trip: every field of the file is read back") {
  const sptest::TableSpec spec = sptest::synthetic_spec(3, 7, {4, 15});
  const auto bytes = sptest::write_table(spec);
  EnvelopeTable t;
  REQUIRE(load(bytes, t) == Status::Ok);
  REQUIRE(t.loaded());
  CHECK(t.n_heights() == 3);
  CHECK(t.n_positions() == 7);
  CHECK(t.x0() == spec.x0);
  CHECK(t.dx() == spec.dx);
  CHECK(t.x(6) == doctest::Approx(spec.x0 + 6 * spec.dx).epsilon(1e-15));
  CHECK(t.v_min() == spec.v_min);
  CHECK(t.v_max() == spec.v_max);
  CHECK(t.ts_max() == spec.ts_max);
  CHECK(t.tk_max() == spec.tk_max);
  CHECK(t.mu() == spec.mu);
  CHECK(t.gravity() == spec.gravity);
  CHECK(t.leg_json() == spec.leg_json);
  for (int r = 0; r < 3; ++r) CHECK(t.height(r) == spec.heights[static_cast<std::size_t>(r)]);
  for (int r = 0; r < 3; ++r) {
    for (int i = 0; i < 7; ++i) {
      const auto cell = static_cast<std::size_t>(r * 7 + i);
      CHECK(t.valid(r, i) == (spec.valid[cell] == 1));
      for (int k = 0; k < 32; ++k) {
        CHECK(t.cell(r, i)[k] == spec.coeffs[cell * 32 + static_cast<std::size_t>(k)]);
      }
      // planner layout: Tinv copied, F_zf,P0 kept, unreachable cells marked by Zy = +inf
      CHECK(strideplan::detail::TableRows::array(t, r, strideplan::detail::kRowT01)[i] ==
            (t.valid(r, i) ? t.cell(r, i)[1] : 0.0));
      CHECK(strideplan::detail::TableRows::array(t, r, strideplan::detail::kRowZy)[i] ==
            (t.valid(r, i) ? t.cell(r, i)[9] : std::numeric_limits<double>::infinity()));
    }
  }
  CHECK_FALSE(t.valid(0, 4));
  CHECK_FALSE(t.valid(2, 1));
}

TEST_CASE("trailing bytes after file_size are ignored in memory (view and copy)") {
  auto b = good();
  b.push_back(0xAB);
  b.push_back(0xCD);
  CHECK(load(b) == Status::Ok);
}

TEST_CASE("a file longer than its file_size is rejected -> ErrorTableShape") {
  const std::string path = "strideplan_test_table_io_trailing.sptable";
  auto b = good();
  for (const std::size_t extra : {std::size_t{1}, std::size_t{8}, std::size_t{4096}}) {
    auto m = b;
    m.resize(b.size() + extra, 0U);
    std::FILE* f = std::fopen(path.c_str(), "wb");
    REQUIRE(f != nullptr);
    REQUIRE(std::fwrite(m.data(), 1, m.size(), f) == m.size());
    std::fclose(f);
    EnvelopeTable t;
    CHECK(strideplan::load_table(path.c_str(), t) == Status::ErrorTableShape);
    CHECK_FALSE(t.loaded());
  }
  // the other checks keep their place: a bad CRC is still a checksum error
  auto m = b;
  m[200] ^= 0x01;
  m.push_back(0);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  REQUIRE(f != nullptr);
  REQUIRE(std::fwrite(m.data(), 1, m.size(), f) == m.size());
  std::fclose(f);
  EnvelopeTable t;
  CHECK(strideplan::load_table(path.c_str(), t) == Status::ErrorTableChecksum);
  std::remove(path.c_str());
}

TEST_CASE("step 1: size and magic -> ErrorTableMagic") {
  auto b = good();
  EnvelopeTable t;
  CHECK(strideplan::load_table_from_memory(nullptr, 0, t) == Status::ErrorTableMagic);
  CHECK(strideplan::load_table_from_memory(nullptr, 500, t) == Status::ErrorTableMagic);
  CHECK(load(std::vector<std::uint8_t>{}) == Status::ErrorTableMagic);
  CHECK(load(std::vector<std::uint8_t>(b.begin(), b.begin() + 135)) == Status::ErrorTableMagic);
  auto m = b;
  m[0] = 'X';
  CHECK(load(m) == Status::ErrorTableMagic);
  m = b;
  m[7] = '1';  // the NUL of "SPTABLE\0"
  CHECK(load(m) == Status::ErrorTableMagic);
}

TEST_CASE("step 2: format version -> ErrorTableVersion") {
  for (std::uint32_t v : {0U, 3U, 0xFFFFFFFFU}) {
    sptest::TableSpec s = sptest::synthetic_spec(2, 5);
    s.version = v;
    CHECK(load(sptest::write_table(s)) == Status::ErrorTableVersion);
  }
}

TEST_CASE("step 3: fewer bytes than file_size -> ErrorTableTruncated") {
  const auto b = good();
  for (std::size_t cut : {std::size_t{1}, std::size_t{8}, b.size() / 2, b.size() - 136}) {
    CHECK(load(std::vector<std::uint8_t>(b.begin(), b.end() - static_cast<long>(cut))) ==
          Status::ErrorTableTruncated);
  }
  auto m = b;
  sptest::put_u64(m, 16, std::numeric_limits<std::uint64_t>::max());
  CHECK(load(m) == Status::ErrorTableTruncated);
}

TEST_CASE("step 5: CRC-32 -> ErrorTableChecksum") {
  const auto b = good();
  for (std::size_t at : {std::size_t{40}, std::size_t{140}, b.size() / 2, b.size() - 9}) {
    auto m = b;
    m[at] ^= 0x01;
    CHECK(load(m) == Status::ErrorTableChecksum);
  }
  auto m = b;
  m[b.size() - 8] ^= 0x80;  // the stored CRC itself
  CHECK(load(m) == Status::ErrorTableChecksum);
}

TEST_CASE("steps 4, 6, 8: shape -> ErrorTableShape") {
  using Spec = sptest::TableSpec;
  auto shape = [](void (*edit)(Spec&)) {
    Spec s = sptest::synthetic_spec(3, 6);
    edit(s);
    return load(sptest::write_table(s));
  };
  CHECK(shape([](Spec& s) { s.flags = 1; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.n_coeffs = 31; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.dx = 0.0; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.dx = -0.01; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.heights[2] = s.heights[1]; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.heights[0] = 0.9; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.v_min = -1.0; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.v_max = 0.5; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.ts_max = 0.0; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.tk_max = -3.0; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.mu = 0.0; }) == Status::ErrorTableShape);
  // Torque limits outside the physical range (types.hpp): a denormal or a 1e200 limit made the
  // planner's effort 0 * inf.
  CHECK(shape([](Spec& s) { s.ts_max = 5e-324; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.tk_max = 1e200; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.ts_max = strideplan::kMaxTorqueLimit * 1.000001; }) ==
        Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.ts_max = strideplan::kMinTorqueLimit; }) == Status::Ok);
  CHECK(shape([](Spec& s) { s.valid[3] = 2; }) == Status::ErrorTableShape);
  // Every field in its physical range (table_io.hpp): just outside is refused, the edge is not.
  // Outside, a grid position or v^2 term was inf (touchdown_x = inf on a feasible plan), and a
  // friction of 1e200 made every margin 0 (sqrt(1 + mu^2) = inf).
  CHECK(shape([](Spec& s) { s.dx = 0.99e-6; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.dx = 5e-324; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.dx = strideplan::kTableMinSpacing; }) == Status::Ok);
  CHECK(shape([](Spec& s) { s.x0 = 1e308; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.x0 = -100.5; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.dx = 1e308; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.dx = 21.0; }) == Status::ErrorTableShape);  // x_5 = 104.75 m
  CHECK(shape([](Spec& s) {
          s.x0 = -strideplan::kTableMaxLength;
          s.dx = 40.0;  // x_5 = 100 m exactly
        }) == Status::Ok);
  CHECK(shape([](Spec& s) { s.v_max = 1e300; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.v_max = strideplan::kTableMaxSpeed * 1.000001; }) ==
        Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.v_max = strideplan::kTableMaxSpeed; }) == Status::Ok);
  CHECK(shape([](Spec& s) { s.v_min = -0.0; }) == Status::Ok);
  CHECK(shape([](Spec& s) { s.mu = 1e200; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.mu = 10.5; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.mu = 5e-324; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.mu = strideplan::kTableMaxFriction; }) == Status::Ok);
  CHECK(shape([](Spec& s) { s.mu = strideplan::kTableMinFriction; }) == Status::Ok);
  CHECK(shape([](Spec& s) { s.gravity = -9.81; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.gravity = 1e6; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.gravity = 0.0; }) == Status::Ok);
  CHECK(shape([](Spec& s) { s.heights = {0.4, 0.45, 1e200}; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.heights = {-1e200, 0.45, 0.5}; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.heights = {-100.0, 0.0, 100.0}; }) == Status::Ok);
  CHECK(shape([](Spec& s) { s.coeffs[40] = 1e13; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.coeffs.back() = -1e300; }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) {
          s.valid[0] = 0;  // an invalid cell's coefficients too
          s.coeffs[3] = 1e200;
        }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) { s.coeffs[40] = strideplan::kTableMaxCoefficient; }) == Status::Ok);
  // Sizes: H = 0, P = 1 (the writer lays out what it is given; the sizes then disagree or are
  // too small), and a file_size that is self-consistent but not the one H, P, L give.
  CHECK(shape([](Spec& s) {
          s.heights.clear();
          s.valid.clear();
          s.coeffs.clear();
        }) == Status::ErrorTableShape);
  CHECK(shape([](Spec& s) {
          s.positions = 1;
          s.valid.resize(3);
          s.coeffs.resize(3 * 32);
        }) == Status::ErrorTableShape);
  auto b = good();
  sptest::put_u32(b, 24, 4);  // H = 4 with the bytes of H = 3
  sptest::reseal(b);
  CHECK(load(b) == Status::ErrorTableShape);
  b = good();
  sptest::put_u32(b, 36, 200);  // leg_json_bytes beyond the section
  sptest::reseal(b);
  CHECK(load(b) == Status::ErrorTableShape);
  b = good();
  sptest::put_u32(b, 28, 0xFFFFFFFFU);  // absurd P must not overflow the size arithmetic
  sptest::reseal(b);
  CHECK(load(b) == Status::ErrorTableShape);
  b = good();  // file_size too small to hold the CRC
  b.resize(140);
  sptest::put_u64(b, 16, 140);
  CHECK(load(b) == Status::ErrorTableShape);
}

TEST_CASE("step 7: a NaN/inf real -> ErrorTableNonFinite") {
  using Spec = sptest::TableSpec;
  auto nonfinite = [](void (*edit)(Spec&)) {
    Spec s = sptest::synthetic_spec(3, 6);
    edit(s);
    return load(sptest::write_table(s));
  };
  CHECK(nonfinite([](Spec& s) { s.coeffs[77] = kNaN; }) == Status::ErrorTableNonFinite);
  CHECK(nonfinite([](Spec& s) { s.coeffs.back() = -kInf; }) == Status::ErrorTableNonFinite);
  CHECK(nonfinite([](Spec& s) { s.heights[1] = kNaN; }) == Status::ErrorTableNonFinite);
  CHECK(nonfinite([](Spec& s) { s.x0 = kInf; }) == Status::ErrorTableNonFinite);
  CHECK(nonfinite([](Spec& s) { s.dx = kNaN; }) == Status::ErrorTableNonFinite);
  CHECK(nonfinite([](Spec& s) { s.v_max = kInf; }) == Status::ErrorTableNonFinite);
  CHECK(nonfinite([](Spec& s) { s.mu = kNaN; }) == Status::ErrorTableNonFinite);
  CHECK(nonfinite([](Spec& s) { s.gravity = kNaN; }) == Status::ErrorTableNonFinite);
  // Step 7 (finite) comes before step 8 (parameters): a NaN x0 beside a negative dx is
  // non-finite, whichever field a reader looks at first.
  CHECK(nonfinite([](Spec& s) {
          s.x0 = kNaN;
          s.dx = -1.0;
        }) == Status::ErrorTableNonFinite);
  CHECK(nonfinite([](Spec& s) {
          s.ts_max = -1.0;
          s.coeffs[5] = kInf;
        }) == Status::ErrorTableNonFinite);
  // an invalid cell's coefficients are reals too
  CHECK(nonfinite([](Spec& s) {
          s.valid[0] = 0;
          s.coeffs[0] = kNaN;
        }) == Status::ErrorTableNonFinite);
}

TEST_CASE("load_table from a file: Ok, ErrorFileIO, and the memory statuses") {
  const std::string path = "strideplan_test_table_io.sptable";
  const auto b = good();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  REQUIRE(f != nullptr);
  REQUIRE(std::fwrite(b.data(), 1, b.size(), f) == b.size());
  std::fclose(f);
  EnvelopeTable t;
  CHECK(strideplan::load_table(path.c_str(), t) == Status::Ok);
  CHECK(t.n_positions() == 7);
  CHECK(strideplan::load_table("/nonexistent/dir/x.sptable", t) == Status::ErrorFileIO);
  CHECK_FALSE(t.loaded());
  CHECK(strideplan::load_table(nullptr, t) == Status::ErrorFileIO);
  CHECK(strideplan::load_table(".", t) == Status::ErrorFileIO);  // a directory
  f = std::fopen(path.c_str(), "wb");
  REQUIRE(f != nullptr);
  REQUIRE(std::fwrite(b.data(), 1, 100, f) == 100);
  std::fclose(f);
  CHECK(strideplan::load_table(path.c_str(), t) == Status::ErrorTableMagic);
  std::remove(path.c_str());
}

namespace {
void write_file(const std::string& path, const std::vector<std::uint8_t>& b) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  REQUIRE(f != nullptr);
  // An empty vector's data() may be null, which fwrite must not be given.
  if (!b.empty()) REQUIRE(std::fwrite(b.data(), 1, b.size(), f) == b.size());
  std::fclose(f);
}
// Peak resident memory of this process [KiB] (Linux's unit of ru_maxrss).
long peak_kib() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss;
}
}  // namespace

TEST_CASE("load_table reads the header, then at most file_size + 1 bytes of a huge file") {
  // A sparse 1 GiB file (cheap to make): a good table, then zeros. It is rejected for its
  // trailing bytes (step 6) after reading file_size + 1 of them, not the gigabyte; a gigabyte of
  // zeros is judged on its header (magic), a header announcing 2^64 - 1 bytes reads to the
  // file's end only (truncated). Memory is the peak so far (ru_maxrss): this case comes before
  // the /dev/zero one.
  const std::string path = "strideplan_test_table_io_huge.sptable";
  constexpr off_t kGiB = off_t{1} << 30;
  const long before = peak_kib();
  write_file(path, good());
  REQUIRE(::truncate(path.c_str(), kGiB) == 0);
  EnvelopeTable t;
  CHECK(strideplan::load_table(path.c_str(), t) == Status::ErrorTableShape);
  write_file(path, {});
  REQUIRE(::truncate(path.c_str(), kGiB) == 0);
  CHECK(strideplan::load_table(path.c_str(), t) == Status::ErrorTableMagic);
  auto b = good();
  sptest::put_u64(b, 16, std::numeric_limits<std::uint64_t>::max());
  write_file(path, b);
  CHECK(strideplan::load_table(path.c_str(), t) == Status::ErrorTableTruncated);
  CHECK_FALSE(t.loaded());
  CHECK(peak_kib() - before < 64 * 1024);  // far below the 1 GiB a whole read costs
  std::remove(path.c_str());
}

TEST_CASE("load_table reads a FIFO, a device or a directory never: ErrorFileIO at once") {
  // A FIFO with a writer that never writes: a reader that waits for its end waits forever. The
  // test's own end (O_RDWR, Linux) is the writer; if the load has not answered in 10 s the end
  // is closed, so the load sees the FIFO's end and returns (the check then fails, not hangs).
  const std::string fifo = "strideplan_test_table_io.fifo";
  std::remove(fifo.c_str());
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const int writer = ::open(fifo.c_str(), O_RDWR | O_NONBLOCK);
  REQUIRE(writer >= 0);
  auto pending = std::async(std::launch::async, [&fifo] {
    EnvelopeTable t;
    return strideplan::load_table(fifo.c_str(), t);
  });
  const bool answered = pending.wait_for(std::chrono::seconds(10)) == std::future_status::ready;
  CHECK(answered);
  ::close(writer);
  CHECK(pending.get() == Status::ErrorFileIO);
  // Without a writer at all (a plain open would block in open() itself).
  auto alone = std::async(std::launch::async, [&fifo] {
    EnvelopeTable t;
    return strideplan::load_table(fifo.c_str(), t);
  });
  if (alone.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
    // A writer that opens and closes lets the blocked open return and the read see the end.
    const int unblock = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (unblock >= 0) ::close(unblock);
    FAIL_CHECK("load_table blocked on a FIFO without a writer");
  }
  CHECK(alone.get() == Status::ErrorFileIO);
  std::remove(fifo.c_str());
  // /dev/zero never ends: refused before any byte is read, so memory stays as it was.
  const long before = peak_kib();
  EnvelopeTable t;
  CHECK(strideplan::load_table("/dev/zero", t) == Status::ErrorFileIO);
  CHECK(peak_kib() - before < 16 * 1024);
  CHECK(strideplan::load_table("/dev/null", t) == Status::ErrorFileIO);
  CHECK_FALSE(t.loaded());
}

TEST_CASE("a failed load empties a previously loaded table") {
  EnvelopeTable t;
  REQUIRE(load(good(), t) == Status::Ok);
  auto b = good();
  b[200] ^= 0xFF;
  CHECK(load(b, t) == Status::ErrorTableChecksum);
  CHECK_FALSE(t.loaded());
  CHECK(t.n_positions() == 0);
}

namespace {
std::string hex(const std::array<std::uint8_t, 32>& d) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (const std::uint8_t b : d) {
    out += digits[b >> 4];
    out += digits[b & 15];
  }
  return out;
}
std::string sha_hex(const std::string& m) {
  return hex(strideplan::detail::sha256(reinterpret_cast<const std::uint8_t*>(m.data()), m.size()));
}
}  // namespace

TEST_CASE("SHA-256 of the leg description: FIPS 180-4 examples and every padding case") {
  // FIPS 180-4 / NIST examples.
  CHECK(sha_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(sha_hex(std::string(1000000, 'a')) ==
        "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // One or two padding blocks around the 55/56 and 63/64-byte boundaries (Python hashlib).
  CHECK(sha_hex(std::string(55, 'x')) ==
        "d5e285683cd4efc02d021a5c62014694958901005d6f71e89e0989fac77e4072");
  CHECK(sha_hex(std::string(56, 'x')) ==
        "04c26261370ee7541549d16dee320c723e3fd14671e66a099afe0a377c16888e");
  CHECK(sha_hex(std::string(63, 'x')) ==
        "75220b47218278e656f2013bb8f0c455a25eaf01e86c64924e9d48d89776d6f2");
  CHECK(sha_hex(std::string(64, 'x')) ==
        "7ce100971f64e7001e8fe5a51973ecdfe1ced42befe7ee8d5fd6219506b5393c");
  CHECK(sha_hex(std::string(119, 'x')) ==
        "000b48d4edf0fa7bee3c6236ecd2785baa5db4eeb8bb54341b029e0d9fa5fb0c");
  CHECK(sha_hex(std::string(120, 'x')) ==
        "13f05a0b594787f5ecd315edc96141bd3243203d1b7d4f0836f37308b276ba98");
}

TEST_CASE("step 9: a leg description that does not match its SHA-256 -> ErrorTableShape") {
  using Spec = sptest::TableSpec;
  Spec ok = sptest::synthetic_spec(3, 7, {4});
  CHECK(load(sptest::write_table(ok)) == Status::Ok);
  Spec zeros = ok;
  zeros.sha_of_json = false;  // an all-zero hash
  CHECK(load(sptest::write_table(zeros)) == Status::ErrorTableShape);
  // The description edited after tabulation (the CRC recomputed, so only the hash can tell).
  Spec edited = ok;
  edited.sha_of_json = false;
  const auto original = strideplan::detail::sha256(
      reinterpret_cast<const std::uint8_t*>(ok.leg_json.data()), ok.leg_json.size());
  std::memcpy(edited.sha, original.data(), 32);
  CHECK(load(sptest::write_table(edited)) == Status::Ok);  // same JSON, its own hash
  edited.leg_json = "{\"name\": \"synthetjc\"}";
  CHECK(load(sptest::write_table(edited)) == Status::ErrorTableShape);
}
