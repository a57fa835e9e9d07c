/// @file detail/byte_io.hpp
/// Little-endian reads from unaligned bytes, independent of the host's byte order. Not API.
#pragma once

#include <cstdint>
#include <cstring>

namespace strideplan::detail {

[[nodiscard]] inline std::uint32_t read_u32le(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

[[nodiscard]] inline std::uint64_t read_u64le(const std::uint8_t* p) noexcept {
  return static_cast<std::uint64_t>(read_u32le(p)) |
         (static_cast<std::uint64_t>(read_u32le(p + 4)) << 32);
}

[[nodiscard]] inline double read_f64le(const std::uint8_t* p) noexcept {
  const std::uint64_t u = read_u64le(p);
  double d;
  static_assert(sizeof d == sizeof u, "IEEE-754 binary64 double");
  std::memcpy(&d, &u, sizeof d);
  return d;
}

}  // namespace strideplan::detail
