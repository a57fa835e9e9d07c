/// @file table_io.hpp
/// Reading `.sptable` files (format versions 1 and 2, tables/README.md): loading into an
/// EnvelopeTable (init time: may allocate) or validating a TableView in place (no allocation).
/// Never throws; every failed check of "Checks a reader must make" returns its own Status.
#pragma once

#include <cstddef>
#include <cstdint>

#include "strideplan/status.hpp"
#include "strideplan/table.hpp"

namespace strideplan {

/// Newest format version this reader understands (it reads versions 1 and 2).
inline constexpr std::uint32_t kTableFormatVersion = 2;
/// Oldest format version this reader understands.
inline constexpr std::uint32_t kTableFormatVersionMin = 1;
/// Size of the fixed header [bytes].
inline constexpr std::size_t kTableHeaderBytes = 136;

/// Physical ranges of a table's fields (tables/README.md, step 8; the `TABLE_*` constants of
/// `strideplan.tabulate` in Python). A leg's workspace, speeds and forces lie far inside them, and
/// inside them the planner's arithmetic stays finite: a grid position, `v^2` term or friction cone
/// `sqrt(1 + mu^2)` of `inf` made results of `inf` or margins of 0. The torque limits have theirs
/// in types.hpp (kMinTorqueLimit, kMaxTorqueLimit).
/// Largest |x0|, |x_{P-1}| (the ends of the position grid) and |height| of a row [m].
inline constexpr double kTableMaxLength = 100.0;
/// Smallest position spacing dx [m].
inline constexpr double kTableMinSpacing = 1e-6;
/// Largest v_max [m/s] (v_min lies in [0, v_max]).
inline constexpr double kTableMaxSpeed = 1e3;
/// Smallest friction coefficient mu [-].
inline constexpr double kTableMinFriction = 1e-3;
/// Largest friction coefficient mu [-].
inline constexpr double kTableMaxFriction = 10.0;
/// Largest gravity [m/s^2] (gravity lies in [0, kTableMaxGravity]).
inline constexpr double kTableMaxGravity = 100.0;
/// Largest |coefficient| of a cell (forces [N], their speed and acceleration terms, T, Tinv,
/// joint rates; SI units).
inline constexpr double kTableMaxCoefficient = 1e12;

/// Load a table from a file. The file must hold exactly `file_size` bytes: trailing bytes mean a
/// wrong or damaged file (ErrorTableShape, step 6; tables/README.md). It reads the header first,
/// then, if its magic and version are a table's, at most `file_size` bytes and one more (which
/// tells a longer file): a huge file costs no more than the table it announces. On POSIX hosts
/// only a regular file is read: a FIFO, device or directory gives ErrorFileIO at once (opened
/// without blocking, so a FIFO without a writer does not hang and /dev/zero is not read).
/// \param[in] path file name (NUL-terminated; a name with an embedded NUL must be refused by the
///            caller that holds its length, as the Python binding does)
/// \param[out] out the table; left empty (`loaded() == false`) on any error
/// \return Ok, ErrorFileIO (cannot open or read it, not a regular file, out of memory), or one
///         of the errors of load_table_from_memory()
[[nodiscard]] Status load_table(const char* path, EnvelopeTable& out) noexcept;

/// Load a table from a memory buffer (a copy is made: the buffer may be freed afterwards).
/// Checks, in the numbered order of tables/README.md (the Python reader's order): 1. at least
/// 136 bytes and the magic (ErrorTableMagic), 2. format version (ErrorTableVersion), 3.
/// file_size bytes present (ErrorTableTruncated), 4. file_size room for a header and the CRC
/// (ErrorTableShape), 5. CRC-32 (ErrorTableChecksum), 6. structure: flags, sizes, file_size
/// (ErrorTableShape), 7. finite reals (ErrorTableNonFinite), 8. parameters in their physical
/// ranges (kTableMaxLength and the other constants above): the x grid, speeds, torque limits in
/// [kMinTorqueLimit, kMaxTorqueLimit], friction, gravity, heights increasing, coefficients,
/// valid bytes (ErrorTableShape), 9. the leg JSON against its stored SHA-256 (ErrorTableShape: the
/// CRC-32 guards corruption, the digest a description edited after tabulation). Bytes after
/// file_size are ignored. Out of memory gives ErrorFileIO.
/// \param[in] data the bytes (no alignment needed)
/// \param[in] size number of bytes available at data
/// \param[out] out the table; left empty on any error
[[nodiscard]] Status load_table_from_memory(const std::uint8_t* data, std::size_t size,
                                            EnvelopeTable& out) noexcept;

/// Validate a table where it lies and read it in place (flash, a memory-mapped file, a static
/// array): every check of load_table_from_memory(), in the same order with the same Status for
/// the same bytes, after one more: `data` must be aligned to kTableAlignment (8) bytes, since the
/// f64 fields are read where they are, and the host little-endian (ErrorTableMisaligned). No
/// copy, no allocation, bounded loops. The buffer may be a larger region (bytes after file_size
/// are not read); it must outlive the view, and every Planner over it, unchanged. The view has
/// no planner layout: attach_planner_layout() gives it one in caller memory,
/// view_planner_layout() one in read-only memory, else a Planner builds one in its workspace.
/// \param[in] data the table's first byte, 8-byte aligned
/// \param[in] size bytes available at data
/// \param[out] out the view; left empty on any error
[[nodiscard]] Status view_table(const std::uint8_t* data, std::size_t size,
                                TableView& out) noexcept;

/// Build the planner layout of `view` (the per-row arrays the Planner reads each call, derived
/// from the cells' stride-primitive coefficients) in caller memory and attach it, e.g. a static
/// array shared by several planners. No allocation.
/// \param[in,out] view a validated view
/// \param[out] buffer `view.planner_layout_size()` doubles or more, 8-byte aligned (any Scalar
///             array is); written once here, then only read, so it must outlive the view
/// \param[in] size doubles available at buffer
/// \return Ok, ErrorNoTable (empty view), ErrorCapacity (buffer too small), or
///         ErrorTableMisaligned (buffer not 8-byte aligned); the view is unchanged on error
[[nodiscard]] Status attach_planner_layout(TableView& view, Scalar* buffer,
                                           std::size_t size) noexcept;

/// Attach a planner layout that lies in read-only memory (flash, a const array, a memory-mapped
/// file): the bytes `strideplan export-c --layout` or `strideplan_embed_table(... LAYOUT ...)`
/// embed next to the table (docs/embedded.md), which are the `planner_layout_size()` doubles
/// attach_planner_layout() would write, little-endian. The view then only reads them: no copy, no
/// allocation, no RAM for the layout. They are accepted only if they are, bit for bit, the
/// layout this view's table gives: every double (the arrays' padding included) is compared with
/// the one attach_planner_layout() computes, in the same arithmetic, so a layout of another
/// table, of another build of the layout, damaged or stale bytes are refused, and a Planner plans
/// the same bits on it as on the built one. The check costs what building does (the front table:
/// 350 cells), once, at init.
/// \param[in,out] view a validated view
/// \param[in] data the layout's first byte, 8-byte aligned; it must outlive the view and every
///            Planner over it, unchanged
/// \param[in] size bytes at data: exactly `8 * view.planner_layout_size()`
/// \return Ok, ErrorNoTable (empty view), ErrorTableShape (data null or size not the layout's),
///         ErrorTableMisaligned (data not 8-byte aligned, or the host not little-endian), or
///         ErrorTableChecksum (the bytes are not this table's layout); the view is unchanged on
///         error
[[nodiscard]] Status view_planner_layout(TableView& view, const std::uint8_t* data,
                                         std::size_t size) noexcept;

/// CRC-32 (zlib / IEEE 802.3, reflected 0xEDB88320, init and final xor 0xFFFFFFFF) of a buffer;
/// `crc` continues a previous result (0 to start).
[[nodiscard]] std::uint32_t crc32(const std::uint8_t* data, std::size_t size,
                                  std::uint32_t crc = 0) noexcept;

}  // namespace strideplan
