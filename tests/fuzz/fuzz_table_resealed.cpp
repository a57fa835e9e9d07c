/// @file fuzz_table_resealed.cpp
/// libFuzzer target: the bytes as a table after recomputing what guards them (tables/README.md,
/// "Layout"): file_size kept when it lies inside the input (else the input's size rounded down
/// to 8 bytes), the leg SHA-256 over the L description bytes that end pad8(L) bytes before the
/// trailer, the CRC-32 of bytes [0, file_size - 8) at file_size - 8. A mutation then fails the
/// shape, finiteness or digest checks instead of the checksum, and what passes them is planned
/// on (table_oracle.hpp).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "../../cpp/src/detail/sha256.hpp"
#include "strideplan/table_io.hpp"
#include "table_oracle.hpp"

namespace {

std::uint64_t get_le(const std::uint8_t* p, int n) {
  std::uint64_t v = 0;
  for (int k = n - 1; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}
void put_le(std::uint8_t* p, std::uint64_t v, int n) {
  for (int k = 0; k < n; ++k) p[k] = static_cast<std::uint8_t>(v >> (8 * k));
}

void reseal(std::vector<std::uint8_t>& b) {
  constexpr std::size_t kHeader = strideplan::kTableHeaderBytes;
  if (b.size() < kHeader + 8) return;
  std::uint64_t fs = get_le(b.data() + 16, 8);
  if (fs < kHeader + 8 || fs > b.size()) {
    fs = b.size() / 8 * 8;
    put_le(b.data() + 16, fs, 8);
  }
  const std::size_t crc_at = static_cast<std::size_t>(fs) - 8;
  const std::uint64_t L = get_le(b.data() + 36, 4);
  const std::uint64_t padded = (L + 7) / 8 * 8;
  if (padded <= crc_at - kHeader) {
    const std::size_t json = crc_at - static_cast<std::size_t>(padded);
    const auto sha = strideplan::detail::sha256(b.data() + json, static_cast<std::size_t>(L));
    std::memcpy(b.data() + 104, sha.data(), sha.size());
  }
  put_le(b.data() + crc_at, strideplan::crc32(b.data(), crc_at), 4);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> b(data, data + size);
  reseal(b);
  spfuzz::check_table_bytes(b.data(), b.size());
  return 0;
}
