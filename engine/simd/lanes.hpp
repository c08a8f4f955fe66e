// The lane policies of the kernel bodies (kernels/kernel_bodies.hpp, crowd/crowd_bodies.hpp,
// crowd/special_*.hpp) for one xsimd architecture: SimdLanes (floats) and DoubleLanes (doubles).
// Included only by the per-ISA TUs (engine/simd/sse2/, avx2/, avx512/); the scalar TU has the same
// interface one value at a time. Everything here is a member of a template on Arch, so the
// copies compiled with different -m flags never collide (docs/isa-dispatch.md).
//
// Only primitives that round like IEEE arithmetic: loads, stores, compares, selects, shuffles,
// conversions, square roots, bit operations. No xsimd::fma (fused on avx2), no rsqrt or
// reciprocal (approximate), no xsimd trigonometry (its range reduction is non-template code that
// leaks across TUs). Transposes, masked and streaming stores and float/double conversions use the
// intrinsics directly (xsimd 8.1 has no transpose, and its batch::gather on avx512f is an
// element-by-element loop, which is why the engine loads whole records per lane instead of
// gathering fields).
#pragma once

#include <immintrin.h>

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include <xsimd/xsimd.hpp>

#include "compile/clip_data.hpp"
#include "reference/rule_bodies.hpp"

namespace niff2::simd {

template <class Arch>
struct SimdLanes {
  using V = xsimd::batch<float, Arch>;
  using M = xsimd::batch_bool<float, Arch>;
  using I = xsimd::batch<std::int32_t, Arch>;
  static constexpr std::size_t width = V::size;
  static constexpr bool kAvx512 = std::is_same_v<Arch, xsimd::avx512f>;
  static constexpr bool kAvx2 = std::is_same_v<Arch, xsimd::avx2>;
  static constexpr bool kSse2 = std::is_same_v<Arch, xsimd::sse2>;
  static_assert(kAvx512 || kAvx2 || kSse2, "SimdLanes: sse2, avx2 or avx512f");

  static V load(const float* p) { return V::load_unaligned(p); }
  static void store(float* p, const V& v) { v.store_unaligned(p); }

  // ---- arithmetic (kernels/kernel_bodies.hpp) ----

  static V sqrt(const V& v) { return xsimd::sqrt(v); }  // correctly rounded on every ISA
  static V abs(const V& v) { return xsimd::abs(v); }
  // −v by flipping the sign bit: xsimd 8.1's unary minus is 0 − v on AVX-512, which makes −(+0)
  // +0 there and −0 on the other ISAs.
  static V neg(const V& v) { return v ^ V(-0.0f); }
  static V select(const M& m, const V& a, const V& b) { return xsimd::select(m, a, b); }
  static M mask_and(const M& a, const M& b) { return a & b; }
  static M mask_or(const M& a, const M& b) { return a | b; }
  static M mask_andnot(const M& a, const M& b) { return a & ~b; }  // a and not b

  // sincos fix-up: y holds the quadrant q in its low mantissa bits (see kernels::detail::sincos).
  static void quadrant(const V& y, const V& sin_r, const V& cos_r, V& s, V& c) {
    const I q = xsimd::bitwise_cast<I>(y);
    const M swap = xsimd::to_float(q & I(1)) > V(0.5f);
    const V sin_sign = xsimd::bitwise_cast<V>((q & I(2)) << 30);
    const V cos_sign = xsimd::bitwise_cast<V>(((q + I(1)) & I(2)) << 30);
    s = xsimd::select(swap, cos_r, sin_r) ^ sin_sign;
    c = xsimd::select(swap, sin_r, cos_r) ^ cos_sign;
  }

  // ---- track sections and the hierarchy (crowd/crowd_bodies.hpp) ----

  // Whether lo <= t < hi on every lane l of the vector that is in use (lane0 + l < lanes).
  static bool all_within(const V& t, const V& lo, const V& hi, std::size_t lane0,
                         std::uint32_t lanes) {
    alignas(64) static constexpr float kLane[16] = {0, 1, 2,  3,  4,  5,  6,  7,
                                                    8, 9, 10, 11, 12, 13, 14, 15};
    const auto unused =
        V::load_aligned(kLane) + V(static_cast<float>(lane0)) >= V(static_cast<float>(lanes));
    return xsimd::all(((t >= lo) & (t < hi)) | unused);
  }
  // u > 0 ? u : 0, lane by lane.
  static V positive(const V& u) { return xsimd::select(u > V(0.0f), u, V(0.0f)); }
  // ---- transposes ----

  // In place: r[i] lane j becomes r[j] lane i, for a width × width block.
  static void transpose(V* r) {
    if constexpr (kAvx512) {
      __m512 a[16];
      __m512 t[16];
      for (int i = 0; i < 16; ++i) a[i] = r[i];
      for (int i = 0; i < 8; ++i) {
        t[2 * i] = _mm512_unpacklo_ps(a[2 * i], a[2 * i + 1]);
        t[2 * i + 1] = _mm512_unpackhi_ps(a[2 * i], a[2 * i + 1]);
      }
      for (int g = 0; g < 4; ++g) {
        a[4 * g] = _mm512_shuffle_ps(t[4 * g], t[4 * g + 2], 0x44);
        a[4 * g + 1] = _mm512_shuffle_ps(t[4 * g], t[4 * g + 2], 0xEE);
        a[4 * g + 2] = _mm512_shuffle_ps(t[4 * g + 1], t[4 * g + 3], 0x44);
        a[4 * g + 3] = _mm512_shuffle_ps(t[4 * g + 1], t[4 * g + 3], 0xEE);
      }
      // a[4g + k], 128-bit block j: column 4j + k of rows 4g .. 4g + 3.
      for (int k = 0; k < 4; ++k) {
        t[k] = _mm512_shuffle_f32x4(a[k], a[4 + k], 0x88);
        t[4 + k] = _mm512_shuffle_f32x4(a[k], a[4 + k], 0xDD);
        t[8 + k] = _mm512_shuffle_f32x4(a[8 + k], a[12 + k], 0x88);
        t[12 + k] = _mm512_shuffle_f32x4(a[8 + k], a[12 + k], 0xDD);
      }
      for (int k = 0; k < 4; ++k) {
        r[k] = V(_mm512_shuffle_f32x4(t[k], t[8 + k], 0x88));
        r[8 + k] = V(_mm512_shuffle_f32x4(t[k], t[8 + k], 0xDD));
        r[4 + k] = V(_mm512_shuffle_f32x4(t[4 + k], t[12 + k], 0x88));
        r[12 + k] = V(_mm512_shuffle_f32x4(t[4 + k], t[12 + k], 0xDD));
      }
    } else if constexpr (kAvx2) {
      __m256 t[8];
      __m256 s[8];
      for (int i = 0; i < 4; ++i) {
        t[2 * i] = _mm256_unpacklo_ps(r[2 * i], r[2 * i + 1]);
        t[2 * i + 1] = _mm256_unpackhi_ps(r[2 * i], r[2 * i + 1]);
      }
      for (int g = 0; g < 2; ++g) {
        s[4 * g] = _mm256_shuffle_ps(t[4 * g], t[4 * g + 2], 0x44);
        s[4 * g + 1] = _mm256_shuffle_ps(t[4 * g], t[4 * g + 2], 0xEE);
        s[4 * g + 2] = _mm256_shuffle_ps(t[4 * g + 1], t[4 * g + 3], 0x44);
        s[4 * g + 3] = _mm256_shuffle_ps(t[4 * g + 1], t[4 * g + 3], 0xEE);
      }
      for (int k = 0; k < 4; ++k) {
        r[k] = V(_mm256_permute2f128_ps(s[k], s[4 + k], 0x20));
        r[4 + k] = V(_mm256_permute2f128_ps(s[k], s[4 + k], 0x31));
      }
    } else {
      __m128 a0 = r[0], a1 = r[1], a2 = r[2], a3 = r[3];
      _MM_TRANSPOSE4_PS(a0, a1, a2, a3);
      r[0] = V(a0);
      r[1] = V(a1);
      r[2] = V(a2);
      r[3] = V(a3);
    }
  }

  // dst[q * plane_stride + l] = rows[l * row_stride + q] for l < kBlockLanes, q < K, in
  // width × width tiles (rows readable up to q = K − 1 + width).
  template <int K>
  static void transpose_rows(const float* rows, std::size_t row_stride, float* dst,
                             std::size_t plane_stride) {
    constexpr std::size_t L = compiler::kBlockLanes;
    for (std::size_t l0 = 0; l0 < L; l0 += width) {
      for (int q0 = 0; q0 < K; q0 += static_cast<int>(width)) {
        V r[width];
        for (std::size_t i = 0; i < width; ++i) r[i] = load(rows + (l0 + i) * row_stride + q0);
        transpose(r);
        for (int q = 0; q < static_cast<int>(width) && q0 + q < K; ++q)
          store(dst + static_cast<std::size_t>(q0 + q) * plane_stride + l0, r[q]);
      }
    }
  }

  // out[q] lane l = src[l][q] for q < K (K a multiple of 4, at most 16): the transpose of one
  // row of K floats a lane, reading exactly those K floats at each src[l].
  template <int K>
  static void load_lanes(const float* const* src, V* out) {
    for (int q0 = 0; q0 < K; q0 += static_cast<int>(width)) {
      const int n = static_cast<int>(width) < K - q0 ? static_cast<int>(width) : K - q0;
      V r[width];
      for (std::size_t l = 0; l < width; ++l) r[l] = load_quads(src[l] + q0, n);
      transpose(r);
      for (int q = 0; q < static_cast<int>(width) && q0 + q < K; ++q) out[q0 + q] = r[q];
    }
  }
  // The n floats at p (n a multiple of 4, at most width), the rest of the vector 0.
  static V load_quads(const float* p, int n) {
    if constexpr (kAvx512)
      return V(_mm512_maskz_loadu_ps(static_cast<__mmask16>((1u << n) - 1u), p));
    else if constexpr (kAvx2)
      return n == 8 ? load(p) : V(_mm256_insertf128_ps(_mm256_setzero_ps(), _mm_loadu_ps(p), 0));
    else
      return load(p);
  }

  // The first k lanes of v to p[0..k), leaving p[k..width) as it is.
  static void store_first(float* p, const V& v, int k) {
    if (k >= static_cast<int>(width)) {
      store(p, v);
    } else if constexpr (kAvx512) {
      _mm512_mask_storeu_ps(p, static_cast<__mmask16>((1u << k) - 1u), v);
    } else {
      alignas(64) static constexpr float kLane[16] = {0, 1, 2,  3,  4,  5,  6,  7,
                                                      8, 9, 10, 11, 12, 13, 14, 15};
      store(p, xsimd::select(V::load_aligned(kLane) < V(static_cast<float>(k)), v, load(p)));
    }
  }

  // dst[i] = c0[i] + u(c1[i] + u(c2[i] + u c3[i])) for i < M, with cp = c + p·M (or c0 only).
  // Reads whole vectors: up to width − 1 floats past c + 4M (record tables are padded).
  template <int M, bool Cubic>
  static void horner(const float* c, float u, float* dst) {
    const V uu(u);
    for (int i = 0; i < M; i += static_cast<int>(width)) {
      V v = load(c + i);
      if constexpr (Cubic)
        v = v + uu * (load(c + M + i) + uu * (load(c + 2 * M + i) + uu * load(c + 3 * M + i)));
      store_first(dst + i, v, M - i);
    }
  }

  // The same as horner() for M <= width, returned in a vector (lanes M.. unspecified).
  template <int M, bool Cubic>
  static V horner_vector(const float* c, float u) {
    const V uu(u);
    V v = load(c);
    if constexpr (Cubic) v = v + uu * (load(c + M) + uu * (load(c + 2 * M) + uu * load(c + 3 * M)));
    return v;
  }

  template <int N>
  static void copy(const float* src, float* dst) {
    for (int i = 0; i < N; ++i) dst[i] = src[i];
  }

  // Each lane l of w[0..15] is a column-major 4x4 matrix for lane l: stored at world[l] + offset
  // (with non-temporal stores when `stream`: then every world[l] + offset is 64-byte aligned).
  static void write_matrices(const V* w, float* const* world, std::size_t offset, bool stream) {
    for (std::size_t k0 = 0; k0 < 16; k0 += width) {
      V r[width];
      for (std::size_t k = 0; k < width; ++k) r[k] = w[k0 + k];
      transpose(r);
      if (stream) {
        for (std::size_t l = 0; l < width; ++l) stream_store(world[l] + offset + k0, r[l]);
      } else {
        for (std::size_t l = 0; l < width; ++l) store(world[l] + offset + k0, r[l]);
      }
    }
  }
  // The same matrices as 3×4 row-major (out[r * 4 + c] = w[c * 4 + r], r < 3) at world[l] +
  // offset, 12 floats a lane, with ordinary stores (playback.cpp stages 3×4 matrices and
  // streams them out whole lines at a time).
  static void write_rows(const V* w, float* const* world, std::size_t offset) {
    V m[16];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) m[r * 4 + c] = w[c * 4 + r];
    for (int k = 12; k < 16; ++k) m[k] = w[15];  // transposed along, never stored
    for (std::size_t k0 = 0; k0 < 12; k0 += width) {
      V r[width];
      for (std::size_t k = 0; k < width; ++k) r[k] = m[k0 + k];
      transpose(r);
      const int n = static_cast<int>(width < 12 - k0 ? width : 12 - k0);  // floats a lane
      for (std::size_t l = 0; l < width; ++l) store_quads(world[l] + offset + k0, r[l], n);
    }
  }
  // The first n floats of v (n a multiple of 4, at most width) to p, and nothing else: p + n may
  // be the next instance's matrices, written by another thread, or the end of the span.
  static void store_quads(float* p, const V& v, int n) {
    if constexpr (kAvx512)
      _mm512_mask_storeu_ps(p, static_cast<__mmask16>((1u << n) - 1u), v);
    else if constexpr (kAvx2)
      if (n == 8)
        store(p, v);
      else
        _mm_storeu_ps(p, _mm256_castps256_ps128(v));
    else
      store(p, v);
  }
  static void stream_store(float* p, const V& v) {
    if constexpr (kAvx512)
      _mm512_stream_ps(p, v);
    else if constexpr (kAvx2)
      _mm256_stream_ps(p, v);
    else
      _mm_stream_ps(p, v);
  }
  static void store_fence() { _mm_sfence(); }
};

// Doubles for the special nodes (special_block.hpp, special_nodes.hpp): the number policy of
// the rule bodies (reference/vector_bodies.hpp) plus loads and stores.
template <class Arch>
struct DoubleLanes {
  using D = xsimd::batch<double, Arch>;
  using M = xsimd::batch_bool<double, Arch>;
  static constexpr std::size_t width = D::size;
  static constexpr reference::detail::Angles kAngles = reference::detail::Angles::kFromCosine;
  static constexpr bool kAvx512 = std::is_same_v<Arch, xsimd::avx512f>;
  static constexpr bool kAvx2 = std::is_same_v<Arch, xsimd::avx2>;

  static D load(const double* p) { return D::load_unaligned(p); }
  static void store(double* p, const D& v) { v.store_unaligned(p); }
  // width floats ↔ width doubles (conversions round like static_cast).
  static D loadf(const float* p) {
    if constexpr (kAvx512)
      return D(_mm512_cvtps_pd(_mm256_loadu_ps(p)));
    else if constexpr (kAvx2)
      return D(_mm256_cvtps_pd(_mm_loadu_ps(p)));
    else
      return D(
          _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)))));
  }
  static void storef(float* p, const D& v) {
    if constexpr (kAvx512)
      _mm256_storeu_ps(p, _mm512_cvtpd_ps(v));
    else if constexpr (kAvx2)
      _mm_storeu_ps(p, _mm256_cvtpd_ps(v));
    else
      _mm_storel_pi(reinterpret_cast<__m64*>(p), _mm_cvtpd_ps(v));
  }
  // lo then hi as 2·width floats in one store.
  static void storef_pair(float* p, const D& lo, const D& hi) {
    if constexpr (kAvx512)
      _mm512_storeu_ps(p, _mm512_insertf32x8(_mm512_castps256_ps512(_mm512_cvtpd_ps(lo)),
                                             _mm512_cvtpd_ps(hi), 1));
    else if constexpr (kAvx2)
      _mm256_storeu_ps(p, _mm256_set_m128(_mm256_cvtpd_ps(hi), _mm256_cvtpd_ps(lo)));
    else
      _mm_storeu_ps(p, _mm_movelh_ps(_mm_cvtpd_ps(lo), _mm_cvtpd_ps(hi)));
  }
  static D sqrt(const D& v) { return xsimd::sqrt(v); }
  static D abs(const D& v) { return xsimd::abs(v); }
  static D select(const M& m, const D& a, const D& b) { return xsimd::select(m, a, b); }
  static M mask_or(const M& a, const M& b) { return a | b; }
  static M mask_andnot(const M& a, const M& b) { return a & ~b; }
  static M mask_not(const M& a) { return ~a; }
  // std::max(0.0, v), std::max(1.0, v), std::clamp(v, -1.0, 1.0), exactly.
  static D max0(const D& v) { return xsimd::select(D(0.0) < v, v, D(0.0)); }
  static D max(const D& lo, const D& v) { return xsimd::select(lo < v, v, lo); }
  static D clamp1(const D& v) {
    return xsimd::select(v < D(-1.0), D(-1.0), xsimd::select(D(1.0) < v, D(1.0), v));
  }
  // v rounded to float and back, as the block's state keeps it.
  static D kept(const D& v) {
    if constexpr (kAvx512)
      return D(_mm512_cvtps_pd(_mm512_cvtpd_ps(v)));
    else if constexpr (kAvx2)
      return D(_mm256_cvtps_pd(_mm256_cvtpd_ps(v)));
    else
      return D(_mm_cvtps_pd(_mm_cvtpd_ps(v)));
  }
};

}  // namespace niff2::simd
