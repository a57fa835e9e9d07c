/// @file detail/crc32.hpp
/// Table-driven CRC-32 (zlib / IEEE 802.3, reflected polynomial 0xEDB88320). Not API.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace strideplan::detail {

/// The 256-entry lookup table, built at compile time.
[[nodiscard]] constexpr std::array<std::uint32_t, 256> make_crc32_table() noexcept {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    t[n] = c;
  }
  return t;
}

inline constexpr std::array<std::uint32_t, 256> kCrc32Table = make_crc32_table();

/// CRC-32 of `size` bytes, continuing `crc` (0 to start); equals zlib.crc32(data, crc).
[[nodiscard]] inline std::uint32_t crc32_update(std::uint32_t crc, const std::uint8_t* data,
                                                std::size_t size) noexcept {
  std::uint32_t c = crc ^ 0xFFFFFFFFU;
  for (std::size_t k = 0; k < size; ++k) c = kCrc32Table[(c ^ data[k]) & 0xFFU] ^ (c >> 8);
  return c ^ 0xFFFFFFFFU;
}

static_assert(kCrc32Table[1] == 0x77073096U, "CRC-32 table (zlib polynomial)");

}  // namespace strideplan::detail
