// The skinning-palette kernel (PaletteArgs in crowd_kernels.hpp), written once for every ISA.
//
// A template on a lane policy L (ScalarLanes in simd/scalar/implementation.cpp, SimdLanes<Arch>
// in simd/lanes.hpp), like the bodies of crowd_bodies.hpp: L::width nodes at a time, one node a
// vector lane. The lanes' 3×4 matrices are transposed into 12 vectors (L::load_lanes), multiplied
// by the inverse rest matrices (already one component a row of 16 nodes, crowd/palette.hpp), and
// written by the hierarchy's own matrix stores (L::write_matrices, L::write_rows) with one
// pointer a node. The arithmetic is spelled out once, in a fixed order, without fused
// multiply-add, so every instantiation rounds identically.
//
// ODR (docs/isa-dispatch.md): included by TUs built with different -m flags, so everything here is
// a template on the lane policy.
#pragma once

#include <cstddef>
#include <cstdint>

#include "crowd/crowd_kernels.hpp"

namespace niff2::crowd::detail {

template <class L>
void palette(const PaletteArgs& a) {
  using V = typename L::V;
  constexpr std::size_t W = L::width;
  static_assert(kPaletteGroup % W == 0, "a vector of nodes lies in one group");
  const V zero(0.0f);
  const V one(1.0f);
  const bool rows = a.rows, stream = a.stream;
  const std::size_t out_floats = rows ? 12 : 16;
  const std::size_t nodes = a.nodes;
  alignas(64) float spare[W * 16];  // where the lanes past the last node write
  for (std::size_t n0 = 0; n0 < nodes; n0 += W) {
    const std::size_t m = nodes - n0 < W ? nodes - n0 : W;
    const float* src[W];
    float* dst[W];
    for (std::size_t l = 0; l < W; ++l) {
      src[l] = a.world + (n0 + (l < m ? l : 0)) * 12;
      const bool written = l < m && (a.written == nullptr || a.written[n0 + l] != 0);
      dst[l] = written ? a.out + (n0 + l) * out_floats : spare + l * 16;
    }
    V w[12];  // w[r * 4 + c]: W[r][c] of the nodes
    L::template load_lanes<12>(src, w);
    const float* b =
        a.rest_inverse + (n0 / kPaletteGroup) * kPaletteGroup * 12 + n0 % kPaletteGroup;
    V p[16];  // column-major: p[c * 4 + r]
    for (int c = 0; c < 4; ++c) {
      const V b0 = L::load(b + static_cast<std::size_t>(c) * kPaletteGroup);
      const V b1 = L::load(b + static_cast<std::size_t>(4 + c) * kPaletteGroup);
      const V b2 = L::load(b + static_cast<std::size_t>(8 + c) * kPaletteGroup);
      for (int r = 0; r < 3; ++r) {
        V v = (w[r * 4] * b0 + w[r * 4 + 1] * b1) + w[r * 4 + 2] * b2;
        if (c == 3) v = v + w[r * 4 + 3];
        p[c * 4 + r] = v;
      }
      p[c * 4 + 3] = c == 3 ? one : zero;
    }
    if (rows)
      L::write_rows(p, dst, 0);
    else
      L::write_matrices(p, dst, 0, stream);
  }
  if (stream) L::store_fence();
}

}  // namespace niff2::crowd::detail
