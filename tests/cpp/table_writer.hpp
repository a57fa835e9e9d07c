/// @file table_writer.hpp
/// A small, independent writer of `.sptable` format version 1 (tables/README.md) for the C++
/// tests, plus a synthetic but physically shaped table (affine torque map per cell, F_za/F_zf
/// with v^2 and general-state terms). Shares no code with the core (own CRC-32, own layout).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "../../cpp/src/detail/sha256.hpp"

namespace sptest {

/// Everything a table file holds.
struct TableSpec {
  std::uint32_t version = 1;
  std::uint32_t flags = 0;
  std::uint32_t n_coeffs = 32;
  std::vector<double> heights;
  int positions = 0;
  double x0 = -0.25, dx = 0.01, v_min = 1.0, v_max = 15.0;
  double ts_max = 23.2, tk_max = 134.56, mu = 0.9, gravity = 9.81;
  std::vector<std::uint8_t> valid;  // H*P
  std::vector<double> coeffs;       // H*P*32
  std::string leg_json = "{\"name\": \"synthetic\"}";
  bool sha_of_json = true;  // header's leg_sha256 = SHA-256 of leg_json (false: write `sha`)
  std::uint8_t sha[32] = {};
};

/// Bitwise CRC-32 (zlib), deliberately not table-driven so it is independent of the core's.
inline std::uint32_t crc32_bitwise(const std::uint8_t* d, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFU;
  for (std::size_t k = 0; k < n; ++k) {
    c ^= d[k];
    for (int b = 0; b < 8; ++b) c = (c >> 1) ^ (0xEDB88320U & (0U - (c & 1U)));
  }
  return c ^ 0xFFFFFFFFU;
}

inline std::size_t pad8(std::size_t n) { return (n + 7) / 8 * 8; }

inline void put_u32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int k = 0; k < 4; ++k)
    b[at + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(v >> (8 * k));
}
inline void put_u64(std::vector<std::uint8_t>& b, std::size_t at, std::uint64_t v) {
  for (int k = 0; k < 8; ++k)
    b[at + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(v >> (8 * k));
}
inline void put_f64(std::vector<std::uint8_t>& b, std::size_t at, double v) {
  std::uint64_t u;
  std::memcpy(&u, &v, 8);
  put_u64(b, at, u);
}
inline std::uint64_t get_u64(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int k = 7; k >= 0; --k) v = (v << 8) | b[at + static_cast<std::size_t>(k)];
  return v;
}

/// Offsets of the sections for a spec (tables/README.md "Layout").
struct Offsets {
  std::size_t valid, coeffs, json, crc, size;
};
inline Offsets offsets(std::size_t H, std::size_t P, std::size_t L, std::size_t NC = 32) {
  Offsets o{};
  o.valid = 136 + 8 * H;
  o.coeffs = o.valid + pad8(H * P);
  o.json = o.coeffs + 8 * H * P * NC;
  o.crc = o.json + pad8(L);
  o.size = o.crc + 8;
  return o;
}

/// Recompute the CRC-32 at file_size - 8 (after a deliberate edit of the bytes).
inline void reseal(std::vector<std::uint8_t>& b) {
  const auto fs = static_cast<std::size_t>(get_u64(b, 16));
  put_u32(b, fs - 8, crc32_bitwise(b.data(), fs - 8));
}

/// Serialise a spec.
inline std::vector<std::uint8_t> write_table(const TableSpec& s) {
  const std::size_t H = s.heights.size(), P = static_cast<std::size_t>(s.positions);
  // Cells as many doubles as the spec's coefficients hold (32, or 34 for version 2), whatever
  // n_coeffs the header claims.
  const std::size_t NC = H * P > 0 ? s.coeffs.size() / (H * P) : 32;
  const Offsets o = offsets(H, P, s.leg_json.size(), NC);
  std::vector<std::uint8_t> b(o.size, 0);
  const char magic[8] = {'S', 'P', 'T', 'A', 'B', 'L', 'E', '\0'};
  std::memcpy(b.data(), magic, 8);
  put_u32(b, 8, s.version);
  put_u32(b, 12, s.flags);
  put_u64(b, 16, o.size);
  put_u32(b, 24, static_cast<std::uint32_t>(H));
  put_u32(b, 28, static_cast<std::uint32_t>(P));
  put_u32(b, 32, s.n_coeffs);
  put_u32(b, 36, static_cast<std::uint32_t>(s.leg_json.size()));
  const double reals[8] = {s.x0, s.dx, s.v_min, s.v_max, s.ts_max, s.tk_max, s.mu, s.gravity};
  for (std::size_t k = 0; k < 8; ++k) put_f64(b, 40 + 8 * k, reals[k]);
  if (s.sha_of_json) {
    const auto digest = strideplan::detail::sha256(
        reinterpret_cast<const std::uint8_t*>(s.leg_json.data()), s.leg_json.size());
    std::memcpy(b.data() + 104, digest.data(), 32);
  } else {
    std::memcpy(b.data() + 104, s.sha, 32);
  }
  for (std::size_t r = 0; r < H; ++r) put_f64(b, 136 + 8 * r, s.heights[r]);
  for (std::size_t k = 0; k < H * P; ++k) b[o.valid + k] = s.valid[k];
  for (std::size_t k = 0; k < H * P * NC; ++k) put_f64(b, o.coeffs + 8 * k, s.coeffs[k]);
  std::memcpy(b.data() + o.json, s.leg_json.data(), s.leg_json.size());
  put_u32(b, o.crc, crc32_bitwise(b.data(), o.crc));
  return b;
}

/// A synthetic table: H rows, P positions. Per cell a well-conditioned T (rotation * scale,
/// varying with x and h), Tinv = T^-1, F_za and F_zf with P0, v^2 and general-state terms of
/// realistic size. Cells listed in `holes` (r*P + i) are invalid (all zeros).
inline TableSpec synthetic_spec(int H = 3, int P = 50, std::vector<int> holes = {}) {
  TableSpec s;
  s.positions = P;
  s.dx = 0.5 / (P - 1);
  for (int r = 0; r < H; ++r) s.heights.push_back(0.40 + 0.05 * r);
  const auto NP = static_cast<std::size_t>(H * P);
  s.valid.assign(NP, 1);
  s.coeffs.assign(NP * 32, 0.0);
  for (int r = 0; r < H; ++r) {
    for (int i = 0; i < P; ++i) {
      const std::size_t cell = static_cast<std::size_t>(r * P + i);
      double* c = &s.coeffs[cell * 32];
      const double x = s.x0 + i * s.dx, h = s.heights[static_cast<std::size_t>(r)];
      // T maps torques [N m] to body force [N]: columns ~ 1/lever arm.
      const double th = 0.6 * x / 0.25 + 0.3 * (h - 0.45) / 0.05;
      const double sc = 1.0 / (0.25 + 0.3 * std::fabs(x) + 0.2 * (h - 0.40));
      const double T00 = -sc * std::cos(th) * 1.6, T01 = -sc * std::sin(th) * 0.3;
      const double T10 = sc * std::sin(th) * 1.6 + 0.8, T11 = -sc * std::cos(th) * 1.1;
      const double det = T00 * T11 - T01 * T10;
      c[0] = T11 / det;
      c[1] = -T01 / det;
      c[2] = -T10 / det;
      c[3] = T00 / det;
      c[12] = T00;
      c[13] = T01;
      c[14] = T10;
      c[15] = T11;
      c[4] = -2.0 - 8.0 * x;  // F_za P0
      c[5] = -9.0 + 3.0 * (h - 0.45);
      c[6] = -0.15 - 0.2 * x;  // F_za P_xx
      c[7] = -0.05 + 0.3 * x;
      c[8] = -1.0 - 4.0 * x;  // F_zf P0
      c[9] = -4.0 + 2.0 * x;
      c[10] = -0.3 - 0.5 * x;  // F_zf P_xx
      c[11] = 0.01 + 0.2 * x;
      for (int k = 16; k < 32; ++k) c[k] = 0.01 * (k - 23) + 0.1 * x - 0.2 * (h - 0.45);
    }
  }
  for (const int hole : holes) {
    s.valid[static_cast<std::size_t>(hole)] = 0;
    for (int k = 0; k < 32; ++k)
      s.coeffs[static_cast<std::size_t>(hole) * 32 + static_cast<std::size_t>(k)] = 0.0;
  }
  return s;
}

/// The synthetic table in format version 2: each cell's 32 coefficients, then joint rates per
/// unit speed g_s, g_k [rad/m] of realistic size (a 0.5 m leg: ~2 rad/m at the shoulder, ~4 at
/// the knee, varying with x and h); zeros in invalid cells.
inline TableSpec synthetic_spec_v2(int H = 3, int P = 50, std::vector<int> holes = {}) {
  TableSpec v1 = synthetic_spec(H, P, holes);
  TableSpec s = v1;
  s.version = 2;
  s.n_coeffs = 34;
  const auto NP = static_cast<std::size_t>(H * P);
  s.coeffs.assign(NP * 34, 0.0);
  for (std::size_t cell = 0; cell < NP; ++cell) {
    for (std::size_t k = 0; k < 32; ++k) s.coeffs[cell * 34 + k] = v1.coeffs[cell * 32 + k];
    if (s.valid[cell] == 0) continue;
    const double x = s.x0 + static_cast<double>(cell % static_cast<std::size_t>(P)) * s.dx;
    const double h = s.heights[cell / static_cast<std::size_t>(P)];
    s.coeffs[cell * 34 + 32] = -2.0 - 1.5 * x + 2.0 * (h - 0.45);
    s.coeffs[cell * 34 + 33] = 4.0 * x + 1.0 - 3.0 * (h - 0.45);
  }
  return s;
}

}  // namespace sptest
