/// @file table_io.cpp
/// Reader of `.sptable` format version 1 (tables/README.md): every check a Status, no exception
/// escapes (allocation failures included).
#include "strideplan/table_io.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <new>
#include <utility>
#include <vector>

#include "strideplan/detail/byte_io.hpp"
#include "strideplan/detail/crc32.hpp"
#include "strideplan/detail/sha256.hpp"

// Allocation failures become ErrorFileIO where C++ exceptions exist. Built without them
// (-fno-exceptions, e.g. firmware), there is nothing to catch: an allocation that fails ends the
// program (operator new cannot return), which at init time is the only choice left anyway.
#if defined(__cpp_exceptions)
#define STRIDEPLAN_TRY try
#define STRIDEPLAN_CATCH_ALL catch (...)
#else
#define STRIDEPLAN_TRY if (true)
#define STRIDEPLAN_CATCH_ALL else
#endif

namespace strideplan {

std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc) noexcept {
  return detail::crc32_update(crc, data, size);
}

namespace detail {

namespace {

constexpr std::uint8_t kMagic[8] = {0x53, 0x50, 0x54, 0x41, 0x42, 0x4C, 0x45, 0x00};

constexpr std::uint64_t pad8(std::uint64_t n) noexcept { return (n + 7U) / 8U * 8U; }

// Header offsets (tables/README.md, "Layout").
constexpr std::size_t kOffVersion = 8, kOffFlags = 12, kOffFileSize = 16, kOffH = 24, kOffP = 28,
                      kOffNC = 32, kOffL = 36, kOffX0 = 40, kOffDx = 48, kOffVmin = 56,
                      kOffVmax = 64, kOffTs = 72, kOffTk = 80, kOffMu = 88, kOffG = 96,
                      kOffSha = 104;

}  // namespace

struct TableAccess {
  // The planner layout (detail::RowArray) of every row.
  static void build_rows(EnvelopeTable& t, std::size_t nh, std::size_t np) {
    constexpr auto kN = static_cast<std::size_t>(kRowArrays);
    constexpr auto kC = static_cast<std::size_t>(kCellCoeffs);
    t.row_stride_ = (np + 3U) / 4U * 4U + 4U;
    t.rows_.assign(nh * kN * t.row_stride_, 0.0);
    for (std::size_t r = 0; r < nh; ++r) {
      Scalar* row = t.rows_.data() + r * kN * t.row_stride_;
      const auto arr = [&](int a) { return row + static_cast<std::size_t>(a) * t.row_stride_; };
      for (std::size_t i = 0; i < np; ++i) {
        const Scalar* c = t.coeffs_.data() + (r * np + i) * kC;
        if (t.valid_[r * np + i] == 0) {
          arr(kRowZy)[i] = std::numeric_limits<Scalar>::infinity();
          continue;
        }
        arr(kRowT00)[i] = c[kTinv00];
        arr(kRowT01)[i] = c[kTinv01];
        arr(kRowT10)[i] = c[kTinv10];
        arr(kRowT11)[i] = c[kTinv11];
        arr(kRowC0)[i] = -(c[kTinv00] * c[kFzaP0x] + c[kTinv01] * c[kFzaP0y]);
        arr(kRowC1)[i] = -(c[kTinv10] * c[kFzaP0x] + c[kTinv11] * c[kFzaP0y]);
        arr(kRowC0xx)[i] = -(c[kTinv00] * c[kFzaPxxX] + c[kTinv01] * c[kFzaPxxY]);
        arr(kRowC1xx)[i] = -(c[kTinv10] * c[kFzaPxxX] + c[kTinv11] * c[kFzaPxxY]);
        arr(kRowZx)[i] = c[kFzfP0x];
        arr(kRowZy)[i] = c[kFzfP0y];
        arr(kRowZxxx)[i] = c[kFzfPxxX];
        arr(kRowZyxx)[i] = c[kFzfPxxY];
        arr(kRowFax)[i] = c[kFzaP0x];
        arr(kRowFay)[i] = c[kFzaP0y];
        arr(kRowFaxx)[i] = c[kFzaPxxX];
        arr(kRowFayxx)[i] = c[kFzaPxxY];
      }
    }
  }

  static Status parse(const std::uint8_t* d, std::size_t n, EnvelopeTable& t) {
    // 1. at least a header, then magic
    if (d == nullptr) n = 0;
    if (n < kTableHeaderBytes || std::memcmp(d, kMagic, sizeof kMagic) != 0) {
      return Status::ErrorTableMagic;
    }
    // 2. version
    if (read_u32le(d + kOffVersion) != kTableFormatVersion) return Status::ErrorTableVersion;
    // 3. the bytes announced are present
    const std::uint64_t file_size = read_u64le(d + kOffFileSize);
    if (file_size > static_cast<std::uint64_t>(n)) return Status::ErrorTableTruncated;
    if (file_size < kTableHeaderBytes + 8U) return Status::ErrorTableShape;  // no room for the CRC
    const std::size_t crc_at = static_cast<std::size_t>(file_size) - 8U;
    // 4. checksum
    if (crc32_update(0, d, crc_at) != read_u32le(d + crc_at)) return Status::ErrorTableChecksum;
    // 5. shape
    const std::uint32_t flags = read_u32le(d + kOffFlags);
    const std::uint64_t H = read_u32le(d + kOffH);
    const std::uint64_t P = read_u32le(d + kOffP);
    const std::uint64_t NC = read_u32le(d + kOffNC);
    const std::uint64_t L = read_u32le(d + kOffL);
    if (flags != 0U || H < 1U || P < 2U || NC != static_cast<std::uint64_t>(kCellCoeffs)) {
      return Status::ErrorTableShape;
    }
    // Bound every factor by file_size first so the size arithmetic cannot overflow.
    constexpr auto kIntMax = static_cast<std::uint64_t>(std::numeric_limits<int>::max());
    if (H > file_size / 8U || P > file_size || H > file_size / P || L > file_size || H > kIntMax ||
        P > kIntMax || H * P > file_size / (8U * NC)) {
      return Status::ErrorTableShape;
    }
    const std::uint64_t cells = H * P;
    const std::uint64_t off_valid = kTableHeaderBytes + 8U * H;
    const std::uint64_t off_coeffs = off_valid + pad8(cells);
    const std::uint64_t off_json = off_coeffs + 8U * NC * cells;
    const std::uint64_t off_crc = off_json + pad8(L);
    if (off_crc + 8U != file_size) return Status::ErrorTableShape;

    const double x0 = read_f64le(d + kOffX0);
    const double dx = read_f64le(d + kOffDx);
    const double v_min = read_f64le(d + kOffVmin);
    const double v_max = read_f64le(d + kOffVmax);
    const double ts_max = read_f64le(d + kOffTs);
    const double tk_max = read_f64le(d + kOffTk);
    const double mu = read_f64le(d + kOffMu);
    const double gravity = read_f64le(d + kOffG);
    // Parameter checks only judge finite values: NaN/inf is reported by check 6 as non-finite
    // (as strideplan.load_table does in Python).
    const auto bad = [](bool violated, std::initializer_list<double> vals) noexcept {
      for (const double v : vals) {
        if (!std::isfinite(v)) return false;
      }
      return violated;
    };
    if (bad(dx <= 0.0, {dx}) || bad(v_min < 0.0, {v_min}) || bad(v_max < v_min, {v_min, v_max}) ||
        bad(ts_max <= 0.0, {ts_max}) || bad(tk_max <= 0.0, {tk_max}) || bad(mu <= 0.0, {mu})) {
      return Status::ErrorTableShape;
    }
    for (std::uint64_t r = 0; r + 1U < H; ++r) {
      const double lo = read_f64le(d + kTableHeaderBytes + 8U * r);
      const double hi = read_f64le(d + kTableHeaderBytes + 8U * (r + 1U));
      if (bad(hi <= lo, {lo, hi})) return Status::ErrorTableShape;
    }
    for (std::uint64_t k = 0; k < cells; ++k) {
      if (d[off_valid + k] > 1U) return Status::ErrorTableShape;
    }
    // 6. every real finite
    const double header_reals[] = {x0, dx, v_min, v_max, ts_max, tk_max, mu, gravity};
    for (const double v : header_reals) {
      if (!std::isfinite(v)) return Status::ErrorTableNonFinite;
    }
    for (std::uint64_t r = 0; r < H; ++r) {
      if (!std::isfinite(read_f64le(d + kTableHeaderBytes + 8U * r))) {
        return Status::ErrorTableNonFinite;
      }
    }
    for (std::uint64_t k = 0; k < NC * cells; ++k) {
      if (!std::isfinite(read_f64le(d + off_coeffs + 8U * k))) return Status::ErrorTableNonFinite;
    }
    // 7. the leg description matches its SHA-256 (a table made for another leg than it says)
    const std::array<std::uint8_t, 32> sha =
        detail::sha256(d + off_json, static_cast<std::size_t>(L));
    if (std::memcmp(sha.data(), d + kOffSha, sha.size()) != 0) return Status::ErrorTableShape;

    // Fill (may throw std::bad_alloc; the caller catches).
    const auto nh = static_cast<std::size_t>(H);
    const auto np = static_cast<std::size_t>(P);
    const auto ncell = static_cast<std::size_t>(cells);
    t.n_heights_ = static_cast<int>(H);
    t.n_positions_ = static_cast<int>(P);
    t.x0_ = x0;
    t.dx_ = dx;
    t.v_min_ = v_min;
    t.v_max_ = v_max;
    t.ts_max_ = ts_max;
    t.tk_max_ = tk_max;
    t.mu_ = mu;
    t.gravity_ = gravity;
    t.heights_.resize(nh);
    for (std::size_t r = 0; r < nh; ++r) t.heights_[r] = read_f64le(d + kTableHeaderBytes + 8U * r);
    t.valid_.assign(d + off_valid, d + off_valid + ncell);
    t.coeffs_.resize(ncell * static_cast<std::size_t>(kCellCoeffs));
    for (std::size_t k = 0; k < t.coeffs_.size(); ++k) {
      t.coeffs_[k] = read_f64le(d + off_coeffs + 8U * k);
    }
    build_rows(t, nh, np);
    t.leg_json_.assign(reinterpret_cast<const char*>(d + off_json), static_cast<std::size_t>(L));
    std::memcpy(t.sha_.data(), d + kOffSha, t.sha_.size());
    return Status::Ok;
  }
};

}  // namespace detail

Status load_table_from_memory(const std::uint8_t* data, std::size_t size,
                              EnvelopeTable& out) noexcept {
  out = EnvelopeTable{};
  STRIDEPLAN_TRY {
    EnvelopeTable t;
    const Status st = detail::TableAccess::parse(data, size, t);
    if (st == Status::Ok) out = std::move(t);
    return st;
  }
  STRIDEPLAN_CATCH_ALL {  // std::bad_alloc, std::length_error: nothing may escape
    out = EnvelopeTable{};
    return Status::ErrorFileIO;
  }
}

Status load_table(const char* path, EnvelopeTable& out) noexcept {
  out = EnvelopeTable{};
  if (path == nullptr) return Status::ErrorFileIO;
  std::FILE* f = std::fopen(path, "rb");
  if (f == nullptr) return Status::ErrorFileIO;
  Status st = Status::ErrorFileIO;
  STRIDEPLAN_TRY {
    std::vector<std::uint8_t> bytes;
    std::uint8_t chunk[1 << 14];
    for (;;) {
      const std::size_t got = std::fread(chunk, 1, sizeof chunk, f);
      bytes.insert(bytes.end(), chunk, chunk + got);
      if (got < sizeof chunk) break;
    }
    if (std::ferror(f) == 0) st = load_table_from_memory(bytes.data(), bytes.size(), out);
  }
  STRIDEPLAN_CATCH_ALL { st = Status::ErrorFileIO; }
  std::fclose(f);
  return st;
}

}  // namespace strideplan
