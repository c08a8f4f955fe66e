// The crowd kernels, written once for every ISA (crowd_kernels.hpp).
//
// Each kernel is a template on a lane policy L (ScalarLanes in crowd_scalar.cpp, SimdLanes<Arch>
// in crowd_lanes.hpp) supplying the float vector V, the int32 vector I, their masks and a few
// primitives. The arithmetic is spelled out here once, in a fixed order, without fused
// multiply-add, so every instantiation rounds identically on every lane.
//
// ODR (docs/isa-dispatch.md): included by TUs built with different -m flags, so everything here
// is a template whose arguments name the lane policy; no non-template inline functions and no
// std:: templates instantiated on plain types (std::min<float>, std::lower_bound, ...).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "crowd/crowd_kernels.hpp"

namespace niff2::engine::bodies {

// ---- track sections ----------------------------------------------------------------------------

// Track by track: a scalar check of the cursor's record (lo <= t < hi), a search only when it
// is stale, then the record's m components as vectors: value = c0 + u(c1 + u(c2 + u c3)).
template <class L, TrackClass C>
void section(const SectionArgs& a) {
  constexpr int M = class_components(C);
  constexpr bool kCubic = class_cubic(C);
  constexpr int kStride = class_stride(C);
  const float t = a.t;
  for (std::uint32_t j = 0; j < a.count; ++j) {
    std::int32_t off = a.cursor[j];
    const float* r = a.records + off;
    if (!(t >= r[kRecordLo] && t < r[kRecordHi])) {  // crossed a key, or jumped
      off = seek_segment(a.records, kStride, a.first[j], a.last[j], off, t);
      a.cursor[j] = off;
      r = a.records + off;
    }
    float u = t - r[kRecordKey];
    u = u > 0.0f ? u : 0.0f;  // t before the first key: the first key's value
    float* row = a.rows + static_cast<std::size_t>(j) * kInputPlanes;
    L::template horner<M, kCubic>(r + kRecordCoef, u, row + a.plane);
    if constexpr (C == TrackClass::kAxis)  // key i's axis: c0 of the axis components
      L::template copy<3>(r + kRecordCoef, row + kPlaneAux + 4);
  }
}

// ---- lanes → block -----------------------------------------------------------------------------

template <class L>
void transpose(const TransposeArgs& a) {
  const std::size_t sp = a.padded_slots;
  for (std::size_t s = 0; s < sp; ++s)
    L::transpose_tile(a.lanes, s * kInputPlanes, a.block + s * kBlockLanes, sp * kBlockLanes);
}

// ---- hierarchy (SEMANTICS §3) ------------------------------------------------------------------

template <class L>
void hierarchy(const HierarchyArgs& a) {
  using V = typename L::V;
  constexpr std::size_t W = L::width;
  constexpr std::size_t kLanes = kBlockLanes;
  const std::size_t sp = a.padded_slots;
  const V one(1.0f);
  for (std::size_t i = 0; i < a.count; ++i) {
    const BatchedNode& b = a.nodes[i];
    const float* parent = a.state + static_cast<std::size_t>(b.parent_slot) * kStateFloats * kLanes;
    float* own = a.state + static_cast<std::size_t>(b.slot) * kStateFloats * kLanes;
    auto in = [&](int q, std::size_t lane) {
      return a.in + (static_cast<std::size_t>(q) * sp + b.slot) * kLanes + lane;
    };
    auto rot = [&](int r, std::size_t lane) {
      return a.rot + (static_cast<std::size_t>(r) * sp + b.slot) * kLanes + lane;
    };
    for (std::size_t lane = 0; lane < kLanes; lane += W) {
      auto ps = [&](int k) {
        return L::load(parent + static_cast<std::size_t>(k) * kLanes + lane);
      };
      V p_p[3], q_p[9], l_p[9], s_p[3], k_p[3];
      for (int k = 0; k < 3; ++k) p_p[k] = ps(kStateP + k);
      for (int k = 0; k < 9; ++k) q_p[k] = ps(kStateQ + k);
      for (int k = 0; k < 9; ++k) l_p[k] = ps(kStateL + k);
      for (int k = 0; k < 3; ++k) s_p[k] = ps(kStateSigma + k);
      for (int k = 0; k < 3; ++k) k_p[k] = ps(kStateKappa + k);

      // p = W_p · t = L_p (σ_p ⊙ t) + p_p
      V p[3] = {p_p[0], p_p[1], p_p[2]};
      if (b.flags & kHasT) {
        V st[3];
        for (int k = 0; k < 3; ++k) st[k] = s_p[k] * L::load(in(kPlaneT + k, lane));
        for (int r = 0; r < 3; ++r)
          p[r] = ((l_p[r] * st[0] + l_p[3 + r] * st[1]) + l_p[6 + r] * st[2]) + p_p[r];
      }
      // Q = Q_p R, base = L_p R
      V q[9], base[9];
      if (b.flags & kHasR) {
        // + 0 turns -0 into +0: the Euler kernel's -sin(0) is -0 on sse2/avx2 but +0 on avx512
        // (xsimd 8.1 negates as 0 - x there), and a zero's sign would reach the matrices.
        V rm[9];
        for (int k = 0; k < 9; ++k) rm[k] = L::load(rot(k, lane)) + V(0.0f);
        for (int c = 0; c < 3; ++c) {
          for (int r = 0; r < 3; ++r) {
            q[c * 3 + r] =
                (q_p[r] * rm[c * 3] + q_p[3 + r] * rm[c * 3 + 1]) + q_p[6 + r] * rm[c * 3 + 2];
            base[c * 3 + r] =
                (l_p[r] * rm[c * 3] + l_p[3 + r] * rm[c * 3 + 1]) + l_p[6 + r] * rm[c * 3 + 2];
          }
        }
      } else {
        for (int k = 0; k < 9; ++k) {
          q[k] = q_p[k];
          base[k] = l_p[k];
        }
      }
      // L = base · diag(c), κ = κ_p ⊙ c
      V lm[9], kappa[3];
      if (b.flags & kHasC) {
        for (int c = 0; c < 3; ++c) {
          const V cc = L::load(in(kPlaneScale + c, lane));
          for (int r = 0; r < 3; ++r) lm[c * 3 + r] = base[c * 3 + r] * cc;
          kappa[c] = k_p[c] * cc;
        }
      } else {
        for (int k = 0; k < 9; ++k) lm[k] = base[k];
        for (int k = 0; k < 3; ++k) kappa[k] = k_p[k];
      }
      // σ = σ_p ⊙ u
      V sigma[3];
      for (int k = 0; k < 3; ++k)
        sigma[k] = (b.flags & kHasU) ? s_p[k] * L::load(in(kPlaneScale + k, lane)) : s_p[k];

      auto put = [&](int k, const V& v) {
        L::store(own + static_cast<std::size_t>(k) * kLanes + lane, v);
      };
      for (int k = 0; k < 3; ++k) put(kStateP + k, p[k]);
      for (int k = 0; k < 9; ++k) put(kStateQ + k, q[k]);
      for (int k = 0; k < 9; ++k) put(kStateL + k, lm[k]);
      for (int k = 0; k < 3; ++k) put(kStateSigma + k, sigma[k]);
      for (int k = 0; k < 3; ++k) put(kStateKappa + k, kappa[k]);

      // W = [L diag(σ) | p], column-major 4x4, written to each lane's matrices.
      V w[16];
      for (int c = 0; c < 3; ++c) {
        for (int r = 0; r < 3; ++r) w[c * 4 + r] = lm[c * 3 + r] * sigma[c];
        w[c * 4 + 3] = V(0.0f);
      }
      for (int r = 0; r < 3; ++r) w[12 + r] = p[r];
      w[15] = one;
      L::write_matrices(w, a.world + lane, static_cast<std::size_t>(b.node) * 16, a.stream);
    }
  }
  if (a.stream) L::store_fence();
}

// ---- table ------------------------------------------------------------------------------------

template <class L>
constexpr CrowdKernelTable make_table(kernels::Isa isa) {
  return CrowdKernelTable{isa,
                          {&section<L, TrackClass::kScalar>, &section<L, TrackClass::kVec3>,
                           &section<L, TrackClass::kAxis>, &section<L, TrackClass::kVec6>,
                           &section<L, TrackClass::kVec9>, &section<L, TrackClass::kHold9>},
                          &transpose<L>,
                          &hierarchy<L>};
}

}  // namespace niff2::engine::bodies
