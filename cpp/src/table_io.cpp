/// @file table_io.cpp
/// Reader of `.sptable` format versions 1 and 2 (tables/README.md): every check a Status, no
/// exception escapes (allocation failures included).
#include "strideplan/table_io.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include "detail/byte_io.hpp"
#include "detail/crc32.hpp"
#include "detail/sha256.hpp"
#include "detail/table_layout.hpp"

// POSIX hosts open a table file without blocking and read it only if it is a regular file; other
// targets (bare-metal newlib, Windows) use <cstdio> alone.
#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#define STRIDEPLAN_POSIX_FILES 1
#else
#define STRIDEPLAN_POSIX_FILES 0
#endif

// Allocation failures become ErrorFileIO where C++ exceptions exist. Built without them
// (-fno-exceptions, e.g. firmware), there is nothing to catch: an allocation that fails ends the
// program (operator new cannot return), which at init time is the only choice left anyway.
#ifdef __cpp_exceptions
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

// Where the sections of a checked table lie (tables/README.md, "Layout"), and its header reals.
struct Layout {
  std::uint64_t file_size = 0, n_heights = 0, n_positions = 0, n_coeffs = 0, leg_bytes = 0;
  std::uint64_t off_valid = 0, off_coeffs = 0, off_json = 0;
  double x0 = 0, dx = 0, v_min = 0, v_max = 0, ts_max = 0, tk_max = 0, mu = 0, gravity = 0;
};

#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__) && \
    __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
constexpr bool kHostLittleEndian = false;
#else
constexpr bool kHostLittleEndian = true;
#endif

struct TableAccess {
  // Steps 1 and 2 of check(): they read the header alone.
  static Status check_head(const std::uint8_t* d, std::size_t n) noexcept {
    // 1. at least a header, then magic
    if (d == nullptr || n < kTableHeaderBytes || std::memcmp(d, kMagic, sizeof kMagic) != 0) {
      return Status::ErrorTableMagic;
    }
    // 2. version
    const std::uint32_t version = read_u32le(d + kOffVersion);
    if (version < kTableFormatVersionMin || version > kTableFormatVersion) {
      return Status::ErrorTableVersion;
    }
    return Status::Ok;
  }

  // Every check of tables/README.md ("Checks a reader must make"), in its numbered order, on
  // bytes of any alignment (byte_io.hpp). `exact`: the buffer is a whole file, which must hold
  // file_size bytes and no more (step 6).
  static Status check(const std::uint8_t* d, std::size_t n, bool exact, Layout& out) noexcept {
    // 1, 2. magic and version
    if (const Status head = check_head(d, n); head != Status::Ok) return head;
    const std::uint32_t version = read_u32le(d + kOffVersion);
    // 3. the bytes announced are present
    const std::uint64_t file_size = read_u64le(d + kOffFileSize);
    if (file_size > static_cast<std::uint64_t>(n)) return Status::ErrorTableTruncated;
    // 4. room for a header and the CRC trailer
    if (file_size < kTableHeaderBytes + 8U) return Status::ErrorTableShape;
    const std::size_t crc_at = static_cast<std::size_t>(file_size) - 8U;
    // 5. checksum
    if (crc32_update(0, d, crc_at) != read_u32le(d + crc_at)) return Status::ErrorTableChecksum;
    // 6. structure: flags, sizes, file_size from them (and of the whole file)
    const std::uint32_t flags = read_u32le(d + kOffFlags);
    const std::uint64_t H = read_u32le(d + kOffH);
    const std::uint64_t P = read_u32le(d + kOffP);
    const std::uint64_t NC = read_u32le(d + kOffNC);
    const std::uint64_t L = read_u32le(d + kOffL);
    const auto nc_of_version =
        static_cast<std::uint64_t>(version == 1U ? kCellCoeffs : kCellCoeffsV2);
    if (flags != 0U || H < 1U || P < 2U || NC != nc_of_version) {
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
    // A file longer than its header says is a wrong or damaged file (a memory region may be
    // larger than the table it holds).
    if (exact && file_size != static_cast<std::uint64_t>(n)) return Status::ErrorTableShape;

    // 7. every real finite
    Layout lay;
    lay.x0 = read_f64le(d + kOffX0);
    lay.dx = read_f64le(d + kOffDx);
    lay.v_min = read_f64le(d + kOffVmin);
    lay.v_max = read_f64le(d + kOffVmax);
    lay.ts_max = read_f64le(d + kOffTs);
    lay.tk_max = read_f64le(d + kOffTk);
    lay.mu = read_f64le(d + kOffMu);
    lay.gravity = read_f64le(d + kOffG);
    const double header_reals[] = {lay.x0,     lay.dx,     lay.v_min, lay.v_max,
                                   lay.ts_max, lay.tk_max, lay.mu,    lay.gravity};
    for (const double v : header_reals) {
      if (!std::isfinite(v)) return Status::ErrorTableNonFinite;
    }
    // The heights and coefficients are read once: finite here, and whether they lie in their
    // ranges (heights strictly increasing) noted for step 8.
    bool arrays_in_range = true;
    for (std::uint64_t r = 0; r < H; ++r) {
      const double h = read_f64le(d + kTableHeaderBytes + 8U * r);
      if (!std::isfinite(h)) return Status::ErrorTableNonFinite;
      arrays_in_range = arrays_in_range && std::fabs(h) <= kTableMaxLength &&
                        (r == 0U || h > read_f64le(d + kTableHeaderBytes + 8U * (r - 1U)));
    }
    for (std::uint64_t k = 0; k < NC * cells; ++k) {
      const double c = read_f64le(d + off_coeffs + 8U * k);
      if (!std::isfinite(c)) return Status::ErrorTableNonFinite;
      arrays_in_range = arrays_in_range && std::fabs(c) <= kTableMaxCoefficient;
    }
    // 8. parameters in their physical ranges (table_io.hpp, types.hpp): the position grid's
    // spacing and ends (x_{P-1} as TableView::x computes it), speeds, torque limits, friction,
    // gravity; the heights and coefficients (above); valid bytes 0 or 1
    const double x_last = lay.x0 + static_cast<double>(P - 1U) * lay.dx;
    const double ranges[][3] = {{lay.dx, kTableMinSpacing, std::numeric_limits<double>::max()},
                                {lay.x0, -kTableMaxLength, kTableMaxLength},
                                {x_last, -kTableMaxLength, kTableMaxLength},
                                {lay.v_min, 0.0, lay.v_max},
                                {lay.v_max, 0.0, kTableMaxSpeed},
                                {lay.ts_max, kMinTorqueLimit, kMaxTorqueLimit},
                                {lay.tk_max, kMinTorqueLimit, kMaxTorqueLimit},
                                {lay.mu, kTableMinFriction, kTableMaxFriction},
                                {lay.gravity, 0.0, kTableMaxGravity}};
    for (const auto& r : ranges) {
      const bool inside = r[0] >= r[1] && r[0] <= r[2];  // false for NaN
      if (!inside) return Status::ErrorTableShape;
    }
    if (!arrays_in_range) return Status::ErrorTableShape;
    for (std::uint64_t k = 0; k < cells; ++k) {
      if (d[off_valid + k] > 1U) return Status::ErrorTableShape;
    }
    // 9. the leg description matches its SHA-256 (a table made for another leg than it says)
    const std::array<std::uint8_t, 32> sha =
        detail::sha256(d + off_json, static_cast<std::size_t>(L));
    if (std::memcmp(sha.data(), d + kOffSha, sha.size()) != 0) return Status::ErrorTableShape;

    lay.file_size = file_size;
    lay.n_heights = H;
    lay.n_positions = P;
    lay.n_coeffs = NC;
    lay.leg_bytes = L;
    lay.off_valid = off_valid;
    lay.off_coeffs = off_coeffs;
    lay.off_json = off_json;
    out = lay;
    return Status::Ok;
  }

  // A view over checked bytes `d` (8-byte aligned, f64 fields in host order), no layout.
  static void set_view(TableView& v, const std::uint8_t* d, const Layout& lay) noexcept {
    v = TableView{};
    v.n_heights_ = static_cast<int>(lay.n_heights);
    v.n_positions_ = static_cast<int>(lay.n_positions);
    v.n_coeffs_ = static_cast<int>(lay.n_coeffs);
    v.x0_ = lay.x0;
    v.dx_ = lay.dx;
    v.v_min_ = lay.v_min;
    v.v_max_ = lay.v_max;
    v.ts_max_ = lay.ts_max;
    v.tk_max_ = lay.tk_max;
    v.mu_ = lay.mu;
    v.gravity_ = lay.gravity;
    v.row_stride_ = (static_cast<std::size_t>(lay.n_positions) + 3U) / 4U * 4U + 4U;
    // The format puts every f64 field at a multiple of 8 from the start (tables/README.md).
    v.heights_ = reinterpret_cast<const Scalar*>(d + kTableHeaderBytes);
    v.valid_ = d + lay.off_valid;
    v.coeffs_ = reinterpret_cast<const Scalar*>(d + lay.off_coeffs);
    v.leg_json_ = reinterpret_cast<const char*>(d + lay.off_json);
    v.leg_json_size_ = static_cast<std::size_t>(lay.leg_bytes);
    v.sha_ = d + kOffSha;
    v.bytes_ = d;
    v.file_size_ = static_cast<std::size_t>(lay.file_size);
  }

  // The planner layout's entries of cell k = r * P + i: its value in each of the n_arrays()
  // arrays (RowArray, RowArrayV2 order) into `e`.
  static void cell_entries(const TableView& t, std::size_t k, Scalar* e) noexcept {
    const auto n_arrays = static_cast<std::size_t>(t.n_arrays());
    std::fill(e, e + n_arrays, 0.0);
    if (t.valid_[k] == 0) {
      e[kRowZy] = std::numeric_limits<Scalar>::infinity();
      return;
    }
    const Scalar* c = t.coeffs_ + k * static_cast<std::size_t>(t.n_coeffs_);
    e[kRowT00] = c[kTinv00];
    e[kRowT01] = c[kTinv01];
    e[kRowT10] = c[kTinv10];
    e[kRowT11] = c[kTinv11];
    e[kRowC0] = -(c[kTinv00] * c[kFzaP0x] + c[kTinv01] * c[kFzaP0y]);
    e[kRowC1] = -(c[kTinv10] * c[kFzaP0x] + c[kTinv11] * c[kFzaP0y]);
    e[kRowC0xx] = -(c[kTinv00] * c[kFzaPxxX] + c[kTinv01] * c[kFzaPxxY]);
    e[kRowC1xx] = -(c[kTinv10] * c[kFzaPxxX] + c[kTinv11] * c[kFzaPxxY]);
    e[kRowZx] = c[kFzfP0x];
    e[kRowZy] = c[kFzfP0y];
    e[kRowZxxx] = c[kFzfPxxX];
    e[kRowZyxx] = c[kFzfPxxY];
    e[kRowFax] = c[kFzaP0x];
    e[kRowFay] = c[kFzaP0y];
    e[kRowFaxx] = c[kFzaPxxX];
    e[kRowFayxx] = c[kFzaPxxY];
    if (t.has_joint_rates()) {
      e[kRowRateS] = c[kCellCoeffs];
      e[kRowRateK] = c[kCellCoeffs + 1];
    }
  }

  // Visits every double of the planner layout of `t` once, row by row, with its value:
  // `f(offset, value)` returns false to stop (then so does each_entry). Positions past P are
  // the arrays' zero padding.
  template <class F>
  static bool each_entry(const TableView& t, F&& f) noexcept {
    const auto n_arrays = static_cast<std::size_t>(t.n_arrays());
    const auto nh = static_cast<std::size_t>(t.n_heights_);
    const auto np = static_cast<std::size_t>(t.n_positions_);
    const std::size_t stride = t.row_stride_;
    Scalar e[kRowArraysV2];
    for (std::size_t r = 0; r < nh; ++r) {
      const std::size_t row = r * n_arrays * stride;
      for (std::size_t i = 0; i < stride; ++i) {
        if (i < np) {
          cell_entries(t, r * np + i, e);
        } else {
          std::fill(e, e + n_arrays, 0.0);
        }
        for (std::size_t a = 0; a < n_arrays; ++a) {
          if (!f(row + a * stride + i, e[a])) return false;
        }
      }
    }
    return true;
  }

  // The planner layout of every row into `out` (planner_layout_size() doubles).
  static void build_rows(const TableView& t, Scalar* out) noexcept {
    each_entry(t, [out](std::size_t at, Scalar v) noexcept {
      out[at] = v;
      return true;
    });
  }

  // True when the `planner_layout_size()` doubles at `rows` are, bit for bit, the planner layout
  // build_rows() writes for `t` (padding included: the kernels' 4-wide loads read it).
  static bool same_rows(const TableView& t, const Scalar* rows) noexcept {
    static_assert(sizeof(Scalar) == sizeof(std::uint64_t), "a Scalar is a 64-bit double");
    return each_entry(t, [rows](std::size_t at, Scalar v) noexcept {
      std::uint64_t stored = 0;  // the patterns, not the values: -0.0 != 0.0, NaN == NaN
      std::uint64_t built = 0;
      std::memcpy(&stored, rows + at, sizeof stored);
      std::memcpy(&built, &v, sizeof built);
      return stored == built;
    });
  }

  static void set_rows(TableView& v, const Scalar* rows) noexcept { v.rows_ = rows; }

  // An owned copy of checked bytes: f64 fields decoded to host order, so the view reads them in
  // place on any host (may throw std::bad_alloc; the caller catches).
  static void fill(const std::uint8_t* d, const Layout& lay, EnvelopeTable& t) {
    const auto n = static_cast<std::size_t>(lay.file_size);
    t.storage_.assign(n / 8U, 0.0);  // file_size is a multiple of 8
    auto* dst = reinterpret_cast<std::uint8_t*>(t.storage_.data());
    std::memcpy(dst, d, n);
    const auto decode = [&](std::uint64_t off, std::uint64_t count) noexcept {
      for (std::uint64_t k = 0; k < count; ++k) {
        const double v = read_f64le(d + off + 8U * k);
        std::memcpy(dst + off + 8U * k, &v, sizeof v);
      }
    };
    decode(kTableHeaderBytes, lay.n_heights);
    decode(lay.off_coeffs, lay.n_heights * lay.n_positions * lay.n_coeffs);
    set_view(t, dst, lay);
    t.layout_.assign(t.planner_layout_size(), 0.0);
    build_rows(t, t.layout_.data());
    t.rows_ = t.layout_.data();
    t.leg_json_str_.assign(t.leg_json_, t.leg_json_size_);
    std::memcpy(t.sha_arr_.data(), d + kOffSha, t.sha_arr_.size());
  }

  // After copying `src` into `dst`: point dst's view at dst's own storage.
  static void rebase(EnvelopeTable& dst, const EnvelopeTable& src) noexcept {
    if (!src.loaded()) {
      static_cast<TableView&>(dst) = TableView{};
      return;
    }
    const auto* from = reinterpret_cast<const std::uint8_t*>(src.storage_.data());
    const auto* to = reinterpret_cast<const std::uint8_t*>(dst.storage_.data());
    const auto moved = [&](const auto* p) noexcept {
      using T = std::remove_pointer_t<decltype(p)>;
      return reinterpret_cast<T*>(to + (reinterpret_cast<const std::uint8_t*>(p) - from));
    };
    dst.heights_ = moved(src.heights_);
    dst.valid_ = moved(src.valid_);
    dst.coeffs_ = moved(src.coeffs_);
    dst.leg_json_ = moved(src.leg_json_);
    dst.sha_ = moved(src.sha_);
    dst.bytes_ = to;
    dst.rows_ = dst.layout_.data();
  }

  static void copy(EnvelopeTable& dst, const EnvelopeTable& src) {
    dst.storage_ = src.storage_;
    dst.layout_ = src.layout_;
    dst.leg_json_str_ = src.leg_json_str_;
    dst.sha_arr_ = src.sha_arr_;
    static_cast<TableView&>(dst) = static_cast<const TableView&>(src);
    rebase(dst, src);
  }

  static void move(EnvelopeTable& dst, EnvelopeTable& src) noexcept {
    // The vectors hand their buffers over, so the view's pointers stay valid.
    dst.storage_ = std::move(src.storage_);
    dst.layout_ = std::move(src.layout_);
    dst.leg_json_str_ = std::move(src.leg_json_str_);
    dst.sha_arr_ = src.sha_arr_;
    static_cast<TableView&>(dst) = static_cast<const TableView&>(src);
    static_cast<TableView&>(src) = TableView{};
    src.storage_.clear();
    src.layout_.clear();
    src.leg_json_str_.clear();
  }
};

}  // namespace detail

EnvelopeTable::EnvelopeTable(const EnvelopeTable& other) : TableView(other) {
  detail::TableAccess::copy(*this, other);
}
EnvelopeTable::EnvelopeTable(EnvelopeTable&& other) noexcept {
  detail::TableAccess::move(*this, other);
}
EnvelopeTable& EnvelopeTable::operator=(const EnvelopeTable& other) {
  if (this != &other) detail::TableAccess::copy(*this, other);
  return *this;
}
EnvelopeTable& EnvelopeTable::operator=(EnvelopeTable&& other) noexcept {
  if (this != &other) detail::TableAccess::move(*this, other);
  return *this;
}

namespace {

Status load_bytes(const std::uint8_t* data, std::size_t size, bool exact,
                  EnvelopeTable& out) noexcept {
  out = EnvelopeTable{};
  detail::Layout lay;
  const Status st = detail::TableAccess::check(data, size, exact, lay);
  if (st != Status::Ok) return st;
  STRIDEPLAN_TRY {
    EnvelopeTable t;
    detail::TableAccess::fill(data, lay, t);
    out = std::move(t);
    return Status::Ok;
  }
  STRIDEPLAN_CATCH_ALL {  // std::bad_alloc, std::length_error: nothing may escape
    out = EnvelopeTable{};
    return Status::ErrorFileIO;
  }
}

}  // namespace

Status load_table_from_memory(const std::uint8_t* data, std::size_t size,
                              EnvelopeTable& out) noexcept {
  return load_bytes(data, size, false, out);
}

Status view_table(const std::uint8_t* data, std::size_t size, TableView& out) noexcept {
  out = TableView{};
  if (!detail::kHostLittleEndian ||
      reinterpret_cast<std::uintptr_t>(data) % kTableAlignment != 0U) {
    return Status::ErrorTableMisaligned;
  }
  detail::Layout lay;
  const Status st = detail::TableAccess::check(data, size, false, lay);
  if (st == Status::Ok) detail::TableAccess::set_view(out, data, lay);
  return st;
}

Status attach_planner_layout(TableView& view, Scalar* buffer, std::size_t size) noexcept {
  if (!view.loaded()) return Status::ErrorNoTable;
  if (buffer == nullptr || size < view.planner_layout_size()) return Status::ErrorCapacity;
  if (reinterpret_cast<std::uintptr_t>(buffer) % kTableAlignment != 0U) {
    return Status::ErrorTableMisaligned;
  }
  detail::TableAccess::build_rows(view, buffer);
  detail::TableAccess::set_rows(view, buffer);
  return Status::Ok;
}

Status view_planner_layout(TableView& view, const std::uint8_t* data, std::size_t size) noexcept {
  if (!view.loaded()) return Status::ErrorNoTable;
  if (data == nullptr || size != view.planner_layout_size() * sizeof(Scalar)) {
    return Status::ErrorTableShape;
  }
  if (!detail::kHostLittleEndian ||
      reinterpret_cast<std::uintptr_t>(data) % kTableAlignment != 0U) {
    return Status::ErrorTableMisaligned;
  }
  // The doubles are read where they lie, as view_table reads the table's f64 fields.
  const auto* rows = reinterpret_cast<const Scalar*>(data);
  if (!detail::TableAccess::same_rows(view, rows)) return Status::ErrorTableChecksum;
  detail::TableAccess::set_rows(view, rows);
  return Status::Ok;
}

namespace {

// A table file open for reading. On POSIX hosts it is opened without blocking (a FIFO without a
// writer would block the open) and kept only if it is a regular file: a FIFO, a device such as
// /dev/zero (which never ends) or a directory is not a table file.
class TableFile {
 public:
  explicit TableFile(const char* path) noexcept {
#if STRIDEPLAN_POSIX_FILES
    fd_ = ::open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    struct stat st{};
    if (fd_ >= 0 && (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode))) {
      ::close(fd_);
      fd_ = -1;
    }
#else
    f_ = std::fopen(path, "rb");
#endif
  }
  TableFile(const TableFile&) = delete;
  TableFile& operator=(const TableFile&) = delete;
  ~TableFile() {
#if STRIDEPLAN_POSIX_FILES
    if (fd_ >= 0) ::close(fd_);
#else
    if (f_ != nullptr) std::fclose(f_);
#endif
  }

  [[nodiscard]] bool is_open() const noexcept {
#if STRIDEPLAN_POSIX_FILES
    return fd_ >= 0;
#else
    return f_ != nullptr;
#endif
  }

  // Read up to `n` bytes to `dst`; `got` the bytes read (fewer than n at the end of the file).
  // False on a read error.
  [[nodiscard]] bool read(std::uint8_t* dst, std::size_t n, std::size_t& got) const noexcept {
    got = 0;
#if STRIDEPLAN_POSIX_FILES
    while (got < n) {
      const ::ssize_t r = ::read(fd_, dst + got, n - got);
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) return false;
      if (r == 0) break;
      got += static_cast<std::size_t>(r);
    }
    return true;
#else
    got = std::fread(dst, 1, n, f_);
    return std::ferror(f_) == 0;
#endif
  }

 private:
#if STRIDEPLAN_POSIX_FILES
  int fd_ = -1;
#else
  std::FILE* f_ = nullptr;
#endif
};

// Append up to `n` bytes of `f` to `bytes`, in chunks (the vector grows with what the file
// holds, not with what its header claims). False on a read error.
bool read_more(TableFile& f, std::vector<std::uint8_t>& bytes, std::size_t n) {
  constexpr std::size_t kChunk = std::size_t{1} << 16;
  while (n > 0U) {
    const std::size_t want = std::min(n, kChunk);
    const std::size_t at = bytes.size();
    bytes.resize(at + want);
    std::size_t got = 0;
    if (!f.read(bytes.data() + at, want, got)) return false;
    bytes.resize(at + got);
    if (got < want) break;  // end of the file
    n -= got;
  }
  return true;
}

}  // namespace

Status load_table(const char* path, EnvelopeTable& out) noexcept {
  out = EnvelopeTable{};
  if (path == nullptr) return Status::ErrorFileIO;
  TableFile f(path);
  if (!f.is_open()) return Status::ErrorFileIO;
  STRIDEPLAN_TRY {
    // The header first: a file that is no table of a known version is judged on it alone
    // (steps 1 and 2). Then at most file_size bytes in all, and one more, which tells a file
    // longer than its table (step 6) without reading the rest of it.
    std::vector<std::uint8_t> bytes;
    if (!read_more(f, bytes, kTableHeaderBytes)) return Status::ErrorFileIO;
    if (const Status head = detail::TableAccess::check_head(bytes.data(), bytes.size());
        head != Status::Ok) {
      return head;
    }
    const std::uint64_t file_size = detail::read_u64le(bytes.data() + detail::kOffFileSize);
    constexpr auto kMax = static_cast<std::uint64_t>(std::numeric_limits<std::size_t>::max());
    const std::uint64_t rest = file_size > kTableHeaderBytes ? file_size - kTableHeaderBytes : 0U;
    const std::size_t more =
        rest >= kMax ? static_cast<std::size_t>(kMax) : static_cast<std::size_t>(rest) + 1U;
    if (!read_more(f, bytes, more)) return Status::ErrorFileIO;
    return load_bytes(bytes.data(), bytes.size(), true, out);
  }
  STRIDEPLAN_CATCH_ALL {  // std::bad_alloc: nothing may escape
    out = EnvelopeTable{};
    return Status::ErrorFileIO;
  }
}

}  // namespace strideplan
