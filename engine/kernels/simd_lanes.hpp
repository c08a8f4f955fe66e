// The lane policy of kernel_bodies.hpp for one xsimd architecture. Included only by the per-ISA
// TUs (kernels_sse2.cpp, kernels_avx2.cpp, kernels_avx512.cpp); everything here is a member
// of a template on Arch, so the copies compiled with different -m flags never collide.
//
// Only primitives that round like IEEE single precision belong here: no xsimd::fma (fused on
// avx2), no rsqrt/reciprocal (approximate), no xsimd trig (its range reduction is non-template
// code that leaks across TUs, see docs/isa-dispatch.md).
#pragma once

#include <cstddef>
#include <cstdint>

#include <xsimd/xsimd.hpp>

namespace niff2::kernels {

template <class Arch>
struct SimdLanes {
  using V = xsimd::batch<float, Arch>;
  using M = xsimd::batch_bool<float, Arch>;
  using I = xsimd::batch<std::int32_t, Arch>;
  static constexpr std::size_t width = V::size;

  static V load(const float* p) { return V::load_unaligned(p); }
  static void store(float* p, const V& v) { v.store_unaligned(p); }
  static V gather(const float* base, const std::int32_t* index) {
    return V::gather(base, I::load_unaligned(index));
  }

  static V sqrt(const V& v) { return xsimd::sqrt(v); }  // correctly rounded on every ISA
  static V abs(const V& v) { return xsimd::abs(v); }
  // −v by flipping the sign bit: xsimd 8.1's unary minus is 0 − v on AVX-512, which makes −(+0)
  // +0 there and −0 on the other ISAs.
  static V neg(const V& v) { return v ^ V(-0.0f); }
  static V select(const M& m, const V& a, const V& b) { return xsimd::select(m, a, b); }
  static M mask_and(const M& a, const M& b) { return a & b; }
  static M mask_or(const M& a, const M& b) { return a | b; }
  static M mask_andnot(const M& a, const M& b) { return a & ~b; }  // a and not b

  // sincos fix-up: y holds the quadrant q in its low mantissa bits (see bodies::sincos).
  static void quadrant(const V& y, const V& sin_r, const V& cos_r, V& s, V& c) {
    const I q = xsimd::bitwise_cast<I>(y);
    const M swap = xsimd::to_float(q & I(1)) > V(0.5f);
    const V sin_sign = xsimd::bitwise_cast<V>((q & I(2)) << 30);
    const V cos_sign = xsimd::bitwise_cast<V>(((q + I(1)) & I(2)) << 30);
    s = xsimd::select(swap, cos_r, sin_r) ^ sin_sign;
    c = xsimd::select(swap, sin_r, cos_r) ^ cos_sign;
  }
};

}  // namespace niff2::kernels
