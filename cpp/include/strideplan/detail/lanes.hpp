/// @file detail/lanes.hpp
/// Four-lane double vectors for the planner's inner loop (not API). With GCC/Clang these are
/// generic vector extensions, lowered to SSE2 pairs on baseline x86-64, AVX with -mavx, NEON on
/// ARM (as pairs of 2-lane vectors; one 4-lane register when __AVX__ is on); elsewhere (or with
/// STRIDEPLAN_PORTABLE_LANES) a plain struct with the same semantics.
/// Lane arithmetic is IEEE per lane, so results equal the scalar expressions bit for bit.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

#if (defined(__GNUC__) || defined(__clang__)) && !defined(STRIDEPLAN_PORTABLE_LANES)
#define STRIDEPLAN_VECTOR_LANES 1
#endif

// The x86 shuffles, square roots and conversions through the SSE2/AVX intrinsics, which GCC and
// Clang both provide (their __builtin_ia32_* names differ).
#if defined(STRIDEPLAN_VECTOR_LANES) && defined(__SSE2__)
#include <immintrin.h>
#endif

// The lane types differ by ISA: an inline namespace per ISA keeps translation units compiled
// for different ISAs (planner_kernels_base.cpp, planner_kernels_avx2.cpp) from sharing inline
// definitions (one definition rule).
#if defined(STRIDEPLAN_VECTOR_LANES) && defined(__AVX__)
#define STRIDEPLAN_LANES_ABI lanes_avx
#elif defined(STRIDEPLAN_VECTOR_LANES)
#define STRIDEPLAN_LANES_ABI lanes_v2
#else
#define STRIDEPLAN_LANES_ABI lanes_portable
#endif

namespace strideplan::detail {
inline namespace STRIDEPLAN_LANES_ABI {

#if defined(STRIDEPLAN_VECTOR_LANES) && defined(__AVX__)

// With AVX (e.g. -march=native on a controller) four lanes are one native register.
using V4 = double __attribute__((vector_size(32)));
using M4 = decltype(V4{} < V4{});
using MaskLane = std::remove_cv_t<std::remove_reference_t<decltype(M4{}[0])>>;

[[nodiscard]] inline V4 load4(const double* p) noexcept {
  V4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
[[nodiscard]] inline V4 splat(double x) noexcept { return V4{x, x, x, x}; }
[[nodiscard]] inline V4 bits_and(V4 x, M4 m) noexcept {
  M4 b;
  std::memcpy(&b, &x, sizeof b);
  b &= m;
  std::memcpy(&x, &b, sizeof x);
  return x;
}
[[nodiscard]] inline V4 vabs(V4 x) noexcept {
  constexpr auto kMag = static_cast<MaskLane>(0x7FFFFFFFFFFFFFFFLL);
  return bits_and(x, M4{kMag, kMag, kMag, kMag});
}
[[nodiscard]] inline V4 vsqrt(V4 x) noexcept { return _mm256_sqrt_pd(x); }
/// a where m, else b (bitwise).
[[nodiscard]] inline V4 select(M4 m, V4 a, V4 b) noexcept {
  M4 ai, bi;
  std::memcpy(&ai, &a, sizeof ai);
  std::memcpy(&bi, &b, sizeof bi);
  const M4 r = (ai & m) | (bi & ~m);
  V4 out;
  std::memcpy(&out, &r, sizeof out);
  return out;
}
/// (x0, y0, x1, y1, x2, y2, x3, y3) at p into x = (x0..x3), y = (y0..y3) (AVX, no AVX2 needed).
inline void deinterleave4(const double* p, V4& x, V4& y) noexcept {
  const V4 a = load4(p), b = load4(p + 4);
  const V4 lo = _mm256_permute2f128_pd(a, b, 0x20);  // x0 y0 x2 y2
  const V4 hi = _mm256_permute2f128_pd(a, b, 0x31);  // x1 y1 x3 y3
  x = _mm256_unpacklo_pd(lo, hi);
  y = _mm256_unpackhi_pd(lo, hi);
}
/// x, y to p as (x0, y0, x1, y1, x2, y2, x3, y3): deinterleave4's inverse.
inline void interleave4(double* p, V4 x, V4 y) noexcept {
  const V4 lo = _mm256_unpacklo_pd(x, y);             // x0 y0 x2 y2
  const V4 hi = _mm256_unpackhi_pd(x, y);             // x1 y1 x3 y3
  const V4 a = _mm256_permute2f128_pd(lo, hi, 0x20);  // x0 y0 x1 y1
  const V4 b = _mm256_permute2f128_pd(lo, hi, 0x31);  // x2 y2 x3 y3
  std::memcpy(p, &a, sizeof a);
  std::memcpy(p + 4, &b, sizeof b);
}
[[nodiscard]] inline V4 vdiv(V4 a, V4 b) noexcept { return a / b; }
[[nodiscard]] inline V4 clear_lanes(V4 v, M4 mask) noexcept { return bits_and(v, ~mask); }
[[nodiscard]] inline V4 keep_lanes(V4 v, M4 mask) noexcept { return bits_and(v, mask); }
[[nodiscard]] inline unsigned lane_bits(M4 m) noexcept {
  return static_cast<unsigned>(_mm256_movemask_pd((V4)m));
}

#elif defined(STRIDEPLAN_VECTOR_LANES)

// Two-lane vectors map one to one onto SSE2 / NEON registers (wider generic vectors are
// lowered lane by lane for comparisons on baseline x86-64); four lanes are a pair of them.
using V2 = double __attribute__((vector_size(16)));
using M2 = decltype(V2{} < V2{});
using MaskLane = std::remove_cv_t<std::remove_reference_t<decltype(M2{}[0])>>;

/// Four lane masks (all bits set = true).
struct M4 {
  M2 lo, hi;
  [[nodiscard]] MaskLane operator[](int u) const noexcept { return u < 2 ? lo[u] : hi[u - 2]; }
  friend M4 operator&(M4 a, M4 b) noexcept { return {a.lo & b.lo, a.hi & b.hi}; }
  M4& operator|=(M4 b) noexcept {
    lo |= b.lo;
    hi |= b.hi;
    return *this;
  }
};

/// Four doubles.
struct V4 {
  V2 lo, hi;
  [[nodiscard]] double operator[](int u) const noexcept { return u < 2 ? lo[u] : hi[u - 2]; }
  friend V4 operator+(V4 a, V4 b) noexcept { return {a.lo + b.lo, a.hi + b.hi}; }
  friend V4 operator-(V4 a, V4 b) noexcept { return {a.lo - b.lo, a.hi - b.hi}; }
  friend V4 operator*(V4 a, V4 b) noexcept { return {a.lo * b.lo, a.hi * b.hi}; }
  friend V4 operator-(V4 a) noexcept { return {-a.lo, -a.hi}; }
  friend M4 operator<=(V4 a, V4 b) noexcept { return {a.lo <= b.lo, a.hi <= b.hi}; }
  friend M4 operator>(V4 a, V4 b) noexcept { return {a.lo > b.lo, a.hi > b.hi}; }
  V4& operator+=(V4 b) noexcept {
    lo += b.lo;
    hi += b.hi;
    return *this;
  }
};

[[nodiscard]] inline V4 load4(const double* p) noexcept {
  V4 v;
  std::memcpy(&v.lo, p, sizeof v.lo);
  std::memcpy(&v.hi, p + 2, sizeof v.hi);
  return v;
}
[[nodiscard]] inline V4 splat(double x) noexcept { return {V2{x, x}, V2{x, x}}; }
[[nodiscard]] inline V2 bits_and(V2 x, M2 m) noexcept {
  M2 b;
  std::memcpy(&b, &x, sizeof b);
  b &= m;
  std::memcpy(&x, &b, sizeof x);
  return x;
}
[[nodiscard]] inline V4 vabs(V4 x) noexcept {
  constexpr auto kMag = static_cast<MaskLane>(0x7FFFFFFFFFFFFFFFLL);
  const M2 mag{kMag, kMag};
  return {bits_and(x.lo, mag), bits_and(x.hi, mag)};
}
/// Lane-wise IEEE square root and division (correctly rounded, as the scalar ones).
[[nodiscard]] inline V4 vsqrt(V4 x) noexcept {
#ifdef __SSE2__
  return {_mm_sqrt_pd(x.lo), _mm_sqrt_pd(x.hi)};
#else
  return {V2{std::sqrt(x.lo[0]), std::sqrt(x.lo[1])}, V2{std::sqrt(x.hi[0]), std::sqrt(x.hi[1])}};
#endif
}
[[nodiscard]] inline V4 vdiv(V4 a, V4 b) noexcept { return {a.lo / b.lo, a.hi / b.hi}; }
/// a where m, else b (bitwise).
[[nodiscard]] inline V2 select2(M2 m, V2 a, V2 b) noexcept {
  M2 ai, bi;
  std::memcpy(&ai, &a, sizeof ai);
  std::memcpy(&bi, &b, sizeof bi);
  const M2 r = (ai & m) | (bi & ~m);
  V2 out;
  std::memcpy(&out, &r, sizeof out);
  return out;
}
[[nodiscard]] inline V4 select(M4 m, V4 a, V4 b) noexcept {
  return {select2(m.lo, a.lo, b.lo), select2(m.hi, a.hi, b.hi)};
}
/// (x0, y0, x1, y1, x2, y2, x3, y3) at p into x = (x0..x3), y = (y0..y3).
inline void deinterleave4(const double* p, V4& x, V4& y) noexcept {
#ifdef __SSE2__
  V2 q[4];
  std::memcpy(q, p, sizeof q);
  x = {_mm_unpacklo_pd(q[0], q[1]), _mm_unpacklo_pd(q[2], q[3])};
  y = {_mm_unpackhi_pd(q[0], q[1]), _mm_unpackhi_pd(q[2], q[3])};
#else
  x = {V2{p[0], p[2]}, V2{p[4], p[6]}};
  y = {V2{p[1], p[3]}, V2{p[5], p[7]}};
#endif
}
/// x, y to p as (x0, y0, x1, y1, x2, y2, x3, y3): deinterleave4's inverse.
inline void interleave4(double* p, V4 x, V4 y) noexcept {
#ifdef __SSE2__
  const V2 q[4] = {_mm_unpacklo_pd(x.lo, y.lo), _mm_unpackhi_pd(x.lo, y.lo),
                   _mm_unpacklo_pd(x.hi, y.hi), _mm_unpackhi_pd(x.hi, y.hi)};
#else
  const V2 q[4] = {V2{x.lo[0], y.lo[0]}, V2{x.lo[1], y.lo[1]}, V2{x.hi[0], y.hi[0]},
                   V2{x.hi[1], y.hi[1]}};
#endif
  std::memcpy(p, q, sizeof q);
}
/// v with the lanes of `mask` set to +0.
[[nodiscard]] inline V4 clear_lanes(V4 v, M4 mask) noexcept {
  return {bits_and(v.lo, ~mask.lo), bits_and(v.hi, ~mask.hi)};
}
/// v with the lanes outside `mask` set to +0.
[[nodiscard]] inline V4 keep_lanes(V4 v, M4 mask) noexcept {
  return {bits_and(v.lo, mask.lo), bits_and(v.hi, mask.hi)};
}
/// Bit u set when lane u of m is true.
[[nodiscard]] inline unsigned lane_bits(M4 m) noexcept {
#ifdef __SSE2__
  // movmskpd: the sign bits of the two lanes (a vector cast reinterprets the bits)
  return static_cast<unsigned>(_mm_movemask_pd((V2)m.lo)) |
         (static_cast<unsigned>(_mm_movemask_pd((V2)m.hi)) << 2);
#else
  return static_cast<unsigned>((m.lo[0] & 1) | ((m.lo[1] & 1) << 1) | ((m.hi[0] & 1) << 2) |
                               ((m.hi[1] & 1) << 3));
#endif
}

#else  // portable lanes

/// Four lane masks (all bits set = true).
struct M4 {
  std::int64_t v[4];
  std::int64_t operator[](int u) const noexcept { return v[u]; }
  std::int64_t& operator[](int u) noexcept { return v[u]; }
  friend M4 operator&(M4 a, M4 b) noexcept {
    return {{a.v[0] & b.v[0], a.v[1] & b.v[1], a.v[2] & b.v[2], a.v[3] & b.v[3]}};
  }
  M4& operator|=(M4 b) noexcept {
    for (int u = 0; u < 4; ++u) v[u] |= b.v[u];
    return *this;
  }
};
/// Four doubles.
struct V4 {
  double v[4];
  double operator[](int u) const noexcept { return v[u]; }
#define STRIDEPLAN_LANE_OP(op)                                                         \
  friend V4 operator op(V4 a, V4 b) noexcept {                                         \
    return {{a.v[0] op b.v[0], a.v[1] op b.v[1], a.v[2] op b.v[2], a.v[3] op b.v[3]}}; \
  }
  STRIDEPLAN_LANE_OP(+)
  STRIDEPLAN_LANE_OP(-)
  STRIDEPLAN_LANE_OP(*)
#undef STRIDEPLAN_LANE_OP
  friend V4 operator-(V4 a) noexcept { return {{-a.v[0], -a.v[1], -a.v[2], -a.v[3]}}; }
#define STRIDEPLAN_LANE_CMP(op)                                     \
  friend M4 operator op(V4 a, V4 b) noexcept {                      \
    M4 m{};                                                         \
    for (int u = 0; u < 4; ++u) m.v[u] = a.v[u] op b.v[u] ? -1 : 0; \
    return m;                                                       \
  }
  STRIDEPLAN_LANE_CMP(<=)
  STRIDEPLAN_LANE_CMP(>)
#undef STRIDEPLAN_LANE_CMP
  V4& operator+=(V4 b) noexcept {
    for (int u = 0; u < 4; ++u) v[u] += b.v[u];
    return *this;
  }
};

[[nodiscard]] inline V4 load4(const double* p) noexcept { return {{p[0], p[1], p[2], p[3]}}; }
[[nodiscard]] inline V4 splat(double x) noexcept { return {{x, x, x, x}}; }
[[nodiscard]] inline V4 vabs(V4 x) noexcept {
  for (double& d : x.v) d = std::fabs(d);
  return x;
}
[[nodiscard]] inline V4 vsqrt(V4 x) noexcept {
  for (double& d : x.v) d = std::sqrt(d);
  return x;
}
[[nodiscard]] inline V4 vdiv(V4 a, V4 b) noexcept {
  for (int u = 0; u < 4; ++u) a.v[u] /= b.v[u];
  return a;
}
[[nodiscard]] inline V4 select(M4 m, V4 a, V4 b) noexcept {
  for (int u = 0; u < 4; ++u) a.v[u] = m.v[u] != 0 ? a.v[u] : b.v[u];
  return a;
}
inline void deinterleave4(const double* p, V4& x, V4& y) noexcept {
  for (int u = 0; u < 4; ++u) {
    x.v[u] = p[2 * u];
    y.v[u] = p[2 * u + 1];
  }
}
inline void interleave4(double* p, V4 x, V4 y) noexcept {
  for (int u = 0; u < 4; ++u) {
    p[2 * u] = x.v[u];
    p[2 * u + 1] = y.v[u];
  }
}
[[nodiscard]] inline V4 clear_lanes(V4 v, M4 mask) noexcept {
  for (int u = 0; u < 4; ++u) v.v[u] = mask.v[u] != 0 ? 0.0 : v.v[u];
  return v;
}
[[nodiscard]] inline V4 keep_lanes(V4 v, M4 mask) noexcept {
  for (int u = 0; u < 4; ++u) v.v[u] = mask.v[u] != 0 ? v.v[u] : 0.0;
  return v;
}
[[nodiscard]] inline unsigned lane_bits(M4 m) noexcept {
  unsigned b = 0;
  for (int u = 0; u < 4; ++u) b |= (m.v[u] != 0 ? 1U : 0U) << u;
  return b;
}

#endif

static_assert(sizeof(V4) == 4 * sizeof(double) && sizeof(M4) == 4 * sizeof(double),
              "lane types are four 8-byte lanes (the planner stores them with memcpy)");

/// Lanes 0..n-1 true (n clamped to 0..4): a table row, the same bits on every lane type.
[[nodiscard]] inline M4 head_mask(int n) noexcept {
  static constexpr std::int64_t kHead[5][4] = {
      {0, 0, 0, 0}, {-1, 0, 0, 0}, {-1, -1, 0, 0}, {-1, -1, -1, 0}, {-1, -1, -1, -1}};
  M4 m;
  std::memcpy(&m, kHead[n < 0 ? 0 : (n > 4 ? 4 : n)], sizeof m);
  return m;
}

/// The four lanes truncated to int8 into out[0..3] (values that fit: codes).
inline void store_int8x4(std::int8_t* out, V4 v) noexcept {
#if defined(STRIDEPLAN_VECTOR_LANES) && defined(__AVX__)
  const __m128i i = _mm256_cvttpd_epi32(v);
#elif defined(STRIDEPLAN_VECTOR_LANES) && defined(__SSE2__)
  const __m128i i = _mm_unpacklo_epi64(_mm_cvttpd_epi32(v.lo), _mm_cvttpd_epi32(v.hi));
#endif
#if defined(STRIDEPLAN_VECTOR_LANES) && defined(__SSE2__)
  const __m128i b = _mm_packs_epi16(_mm_packs_epi32(i, i), i);  // bytes 0..3: the four lanes
  const int word = _mm_cvtsi128_si32(b);
  std::memcpy(out, &word, sizeof word);
#else
  for (int u = 0; u < 4; ++u) out[u] = static_cast<std::int8_t>(v[u]);
#endif
}

/// The four lanes truncated to int32 into out[0..3] (values that fit: counts).
inline void store_int4(std::int32_t* out, V4 v) noexcept {
#if defined(STRIDEPLAN_VECTOR_LANES) && defined(__AVX__)
  const auto i = _mm256_cvttpd_epi32(v);
  std::memcpy(out, &i, 4 * sizeof(std::int32_t));
#elif defined(STRIDEPLAN_VECTOR_LANES) && defined(__SSE2__)
  const auto lo = _mm_cvttpd_epi32(v.lo);  // two ints in the low half
  const auto hi = _mm_cvttpd_epi32(v.hi);
  std::memcpy(out, &lo, 2 * sizeof(std::int32_t));
  std::memcpy(out + 2, &hi, 2 * sizeof(std::int32_t));
#else
  for (int u = 0; u < 4; ++u) out[u] = static_cast<std::int32_t>(v[u]);
#endif
}

}  // namespace STRIDEPLAN_LANES_ABI
}  // namespace strideplan::detail
