/// @file table_io.hpp
/// Loading `.sptable` files (format version 1, tables/README.md). Init time: may allocate, never
/// throws; every failed check of "Checks a reader must make" returns its own Status.
#pragma once

#include <cstddef>
#include <cstdint>

#include "strideplan/status.hpp"
#include "strideplan/table.hpp"

namespace strideplan {

/// Format version this reader understands.
inline constexpr std::uint32_t kTableFormatVersion = 1;
/// Size of the fixed header [bytes].
inline constexpr std::size_t kTableHeaderBytes = 136;

/// Load a table from a file.
/// \param[in] path file name (NUL-terminated)
/// \param[out] out the table; left empty (`loaded() == false`) on any error
/// \return Ok, ErrorFileIO, or one of the errors of load_table_from_memory()
[[nodiscard]] Status load_table(const char* path, EnvelopeTable& out) noexcept;

/// Load a table from a memory buffer (firmware without a file system). Checks, in this order:
/// at least 136 bytes and the magic (ErrorTableMagic), format version (ErrorTableVersion),
/// file_size bytes present (ErrorTableTruncated), CRC-32 (ErrorTableChecksum), shape
/// (ErrorTableShape; parameter checks such as dx > 0 judge finite values only), finite reals
/// (ErrorTableNonFinite), the leg JSON against its stored SHA-256 (ErrorTableShape: the CRC-32
/// guards corruption, the digest a description edited after tabulation). Bytes after file_size
/// are ignored. Out of memory gives ErrorFileIO.
/// \param[in] data the bytes (no alignment needed)
/// \param[in] size number of bytes available at data
/// \param[out] out the table; left empty on any error
[[nodiscard]] Status load_table_from_memory(const std::uint8_t* data, std::size_t size,
                                            EnvelopeTable& out) noexcept;

/// CRC-32 (zlib / IEEE 802.3, reflected 0xEDB88320, init and final xor 0xFFFFFFFF) of a buffer;
/// `crc` continues a previous result (0 to start).
[[nodiscard]] std::uint32_t crc32(const std::uint8_t* data, std::size_t size,
                                  std::uint32_t crc = 0) noexcept;

}  // namespace strideplan
