// The lane policy of crowd_bodies.hpp for one xsimd architecture. Included only by the per-ISA
// TUs (crowd_sse2.cpp, crowd_avx2.cpp, crowd_avx512.cpp); everything here is a member of a
// template on Arch, so the copies compiled with different -m flags never collide.
//
// Only exact primitives: loads, stores, gathers, compares, selects, shuffles. No xsimd::fma, no
// rsqrt or reciprocal, no xsimd math functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include <xsimd/xsimd.hpp>

#include "compile/clip_data.hpp"

namespace niff2::engine {

template <class Arch>
struct CrowdLanes {
  using V = xsimd::batch<float, Arch>;
  using I = xsimd::batch<std::int32_t, Arch>;
  using MF = xsimd::batch_bool<float, Arch>;
  using MI = xsimd::batch_bool<std::int32_t, Arch>;
  static constexpr std::size_t width = V::size;

  static V load(const float* p) { return V::load_unaligned(p); }
  static void store(float* p, const V& v) { v.store_unaligned(p); }
  static I loadi(const std::int32_t* p) { return I::load_unaligned(p); }
  static V gather(const float* base, const I& index) { return V::gather(base, index); }
  static MF fmask(const MI& m) { return xsimd::bool_cast(m); }
  static MF mask_or(const MF& a, const MF& b) { return a | b; }
  static MF mask_and(const MF& a, const MF& b) { return a & b; }
  static bool all(const MF& m) { return xsimd::all(m); }
  static V select(const MF& m, const V& a, const V& b) { return xsimd::select(m, a, b); }

  // dst[i * kBlockLanes + l] = lanes[l][src + i] for a 16 x 16 tile.
  static void transpose_tile(const float* const* lanes, std::size_t src, float* dst) {
    constexpr std::size_t L = kBlockLanes;
    for (std::size_t i = 0; i < L; ++i)
      for (std::size_t l = 0; l < L; ++l) dst[i * L + l] = lanes[l][src + i];
  }

  // Each lane l of w[0..15] is a column-major 4x4 matrix for lane l: stored at world[l] + offset.
  static void write_matrices(const V* w, float* const* world, std::size_t offset) {
    alignas(64) float stage[16][width];
    for (std::size_t k = 0; k < 16; ++k) w[k].store_aligned(stage[k]);
    for (std::size_t l = 0; l < width; ++l) {
      float* out = world[l] + offset;
      for (std::size_t k = 0; k < 16; ++k) out[k] = stage[k][l];
    }
  }
};

}  // namespace niff2::engine
