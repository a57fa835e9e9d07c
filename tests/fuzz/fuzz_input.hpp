/// @file fuzz_input.hpp
/// What the fuzz targets share: a reader that turns the fuzzer's bytes into numbers (past the end
/// it yields zeros, so every input decodes), and the check that turns a broken invariant into a
/// crash libFuzzer records.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

/// Abort (a finding) when `cond` is false, saying which invariant broke.
#define FUZZ_CHECK(cond)                                                                \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      std::fprintf(stderr, "%s:%d: invariant broken: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                     \
    }                                                                                   \
  } while (false)

namespace spfuzz {

/// Sequential little-endian reader over the fuzzer's bytes.
class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size) noexcept : data_(data), size_(size) {}

  [[nodiscard]] bool empty() const noexcept { return pos_ >= size_; }

  std::uint8_t u8() noexcept { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint32_t u32() noexcept {
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(u8()) << (8 * k);
    return v;
  }
  /// Any binary64, NaN, infinities, subnormals and signed zeros included.
  double f64() noexcept {
    std::uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(u8()) << (8 * k);
    double d;
    std::memcpy(&d, &v, sizeof d);
    return d;
  }
  /// In [0, 1], 16 bits of resolution.
  double unit() noexcept {
    const auto lo = static_cast<unsigned>(u8());
    const auto hi = static_cast<unsigned>(u8());
    return static_cast<double>(lo | (hi << 8U)) / 65535.0;
  }
  /// A number of the given magnitude most of the time, any binary64 otherwise: a tag byte with
  /// its top bit set selects a raw f64, else a 16-bit signed fraction of `scale`. The fuzzer
  /// reaches both the physical range and the extremes.
  double num(double scale) noexcept {
    if ((u8() & 0x80U) != 0) return f64();
    return scale * (2.0 * unit() - 1.0);
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// Bit pattern of a double (NaN payloads and signed zeros compared exactly).
inline std::uint64_t bits(double d) noexcept {
  std::uint64_t u;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

}  // namespace spfuzz
