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

template <class L, TrackClass C>
void section(const SectionArgs& a) {
  using V = typename L::V;
  using I = typename L::I;
  constexpr std::size_t W = L::width;
  constexpr int M = class_components(C);
  constexpr bool kCubic = class_cubic(C);
  constexpr int kStride = class_stride(C);
  const float* rec = a.records;
  const V t(a.t);
  const V zero(0.0f);
  for (std::uint32_t j = 0; j < a.count; j += static_cast<std::uint32_t>(W)) {
    const std::uint32_t n =
        a.count - j < static_cast<std::uint32_t>(W) ? a.count - j : static_cast<std::uint32_t>(W);
    alignas(64) std::int32_t cur[W];
    alignas(64) std::int32_t fst[W];
    alignas(64) std::int32_t lst[W];
    for (std::uint32_t l = 0; l < W; ++l) {  // a tail repeats its last track (valid reads)
      const std::uint32_t k = j + (l < n ? l : n - 1);
      cur[l] = a.cursor[k];
      fst[l] = a.first[k];
      lst[l] = a.last[k];
    }
    I off = L::loadi(cur);
    V k0 = L::gather(rec, off);
    {
      const I vf = L::loadi(fst);
      const I vl = L::loadi(lst);
      const V k1 = L::gather(rec, off + I(kStride));
      const auto lo_ok = L::mask_or(t >= k0, L::fmask(off == vf));
      const auto hi_ok = L::mask_or(t < k1, L::fmask(off == vl));
      if (!L::all(L::mask_and(lo_ok, hi_ok))) {
        for (std::uint32_t l = 0; l < n; ++l) {
          cur[l] = seek_segment(rec, kStride, fst[l], lst[l], cur[l], a.t);
          a.cursor[j + l] = cur[l];
        }
        for (std::uint32_t l = n; l < W; ++l) cur[l] = cur[n - 1];
        off = L::loadi(cur);
        k0 = L::gather(rec, off);
      }
    }
    V u = t - k0;
    u = L::select(u > zero, u, zero);  // t before the first key: the first key's value
    alignas(64) float stage[M + 3][W];
    for (int c = 0; c < M; ++c) {
      const V c0 = L::gather(rec, off + I(1 + c));
      V v = c0;
      if constexpr (kCubic) {
        const V c1 = L::gather(rec, off + I(1 + M + c));
        const V c2 = L::gather(rec, off + I(1 + 2 * M + c));
        const V c3 = L::gather(rec, off + I(1 + 3 * M + c));
        v = c0 + u * (c1 + u * (c2 + u * c3));
      }
      if (n == W)
        L::store(a.out[c] + j, v);
      else
        L::store(stage[c], v);
      if constexpr (C == TrackClass::kAxis) {
        if (c < 3) {
          if (n == W)
            L::store(a.key_axis[c] + j, c0);
          else
            L::store(stage[M + c], c0);
        }
      }
    }
    if (n != W) {
      for (int c = 0; c < M; ++c) std::memcpy(a.out[c] + j, stage[c], n * sizeof(float));
      if constexpr (C == TrackClass::kAxis)
        for (int c = 0; c < 3; ++c) std::memcpy(a.key_axis[c] + j, stage[M + c], n * sizeof(float));
    }
  }
}

// ---- lanes → block -----------------------------------------------------------------------------

// Plain element copy; the SIMD policies provide faster tile transposes (L::transpose_tile).
template <class L>
void transpose(const TransposeArgs& a) {
  const std::uint32_t sp = a.padded_slots;
  for (int q = 0; q < kInputPlanes; ++q) {
    if ((a.used_planes & (1u << q)) == 0) continue;
    for (std::uint32_t s = 0; s < sp; s += kSlotPadding) {
      const std::size_t src = static_cast<std::size_t>(q) * sp + s;
      float* dst = a.block + src * kBlockLanes;
      L::transpose_tile(a.lanes, src, dst);
    }
  }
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
        V rm[9];
        for (int k = 0; k < 9; ++k) rm[k] = L::load(rot(k, lane));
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
          const V cc = L::load(in(kPlaneC + c, lane));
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
        sigma[k] = (b.flags & kHasU) ? s_p[k] * L::load(in(kPlaneU + k, lane)) : s_p[k];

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
      L::write_matrices(w, a.world + lane, static_cast<std::size_t>(b.node) * 16);
    }
  }
}

// ---- table ------------------------------------------------------------------------------------

template <class L>
constexpr CrowdKernelTable make_table(kernels::Isa isa) {
  return CrowdKernelTable{isa,
                          {&section<L, TrackClass::kAngle>, &section<L, TrackClass::kVec3>,
                           &section<L, TrackClass::kAxis>, &section<L, TrackClass::kOxy>,
                           &section<L, TrackClass::kNiff1Key>, &section<L, TrackClass::kNiff1Hold>},
                          &transpose<L>,
                          &hierarchy<L>};
}

}  // namespace niff2::engine::bodies
