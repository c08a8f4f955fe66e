// Block access for the special nodes (special_nodes.hpp): a node's state, inputs and chain
// numbers read from a block's planes as double vectors, one block lane a vector lane, and the
// results written back (world matrices, node states, the solved chains' scratch).
//
// P is a lane policy of doubles (DoubleLanes<Arch> in simd/lanes.hpp, ScalarDoubles in
// simd/scalar/implementation.cpp): the number policy of reference/vector_bodies.hpp plus loads and
// stores (load, store, loadf, storef, storef_pair) and max0(v) = std::max(0.0, v). Everything here
// is a template on it (ODR rule of crowd_bodies.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include "crowd/crowd_kernels.hpp"
#include "reference/rule_bodies.hpp"

namespace niff2::crowd::detail {

using reference::detail::Mat;
using reference::detail::NodeState;
using reference::detail::Vec;

// Doubles kept per lane for a solved chain (Joint1 and the Effector read them), at these offsets.
inline constexpr int kChainKnee = 0;        // k (3)
inline constexpr int kChainTip = 3;         // q (3)
inline constexpr int kChainRotation1 = 6;   // R1 (9)
inline constexpr int kChainScale0 = 15;     // s0 (3)
inline constexpr int kChainScale1 = 18;     // s1 (3)
inline constexpr int kChainRootSigma = 21;  // σ_C (3)
inline constexpr int kChainRootKappa = 24;  // κ_C (3)
inline constexpr int kChainDoubles = 27;

// A chain's numbers from each lane's clip (ChainParams).
template <class P>
struct ChainNumbers {
  typename P::D length0, length1;        // joint lengths
  typename P::D resplane_y, resplane_z;  // Joint0's resplane_axis (ay, az)
  typename P::D bend_sign;               // +1 UP, −1 DOWN
};

// P::width consecutive lanes of a block, from `first_lane`.
template <class P>
class LaneChunk {
 public:
  using D = typename P::D;
  static constexpr std::size_t kWidth = P::width;

  LaneChunk(const SpecialArgs& args, std::size_t first_lane) : args_(args), lane_(first_lane) {}

  D state(std::uint32_t slot, int k) const {
    return P::loadf(args_.state +
                    (static_cast<std::size_t>(slot) * kStateFloats + static_cast<std::size_t>(k)) *
                        kBlockLanes +
                    lane_);
  }
  D input(std::uint32_t slot, int plane) const {
    return P::loadf(args_.in +
                    (static_cast<std::size_t>(plane) * args_.plane_slots + slot) * kBlockLanes +
                    lane_);
  }
  D rotation(std::uint32_t slot, int plane) const {
    return P::loadf(args_.rot +
                    (static_cast<std::size_t>(plane) * args_.plane_slots + slot) * kBlockLanes +
                    lane_);
  }
  bool linear_is_q(std::uint32_t slot) const { return args_.layout->slot_linear_is_q[slot] != 0; }

  NodeState<P> read(std::uint32_t slot) const {
    NodeState<P> s;
    const int linear = linear_is_q(slot) ? kStateQ : kStateL;
    for (int k = 0; k < 3; ++k) s.p.v[k] = state(slot, kStateP + k);
    for (int k = 0; k < 9; ++k) s.Q.m[k] = state(slot, kStateQ + k);
    for (int k = 0; k < 9; ++k) s.L.m[k] = state(slot, linear + k);
    for (int k = 0; k < 3; ++k) s.sigma.v[k] = state(slot, kStateSigma + k);
    const D one(1.0);
    for (int k = 0; k < 3; ++k) s.kappa.v[k] = args_.kappa ? state(slot, kStateKappa + k) : one;
    return s;
  }
  Vec<P> read_position(std::int32_t slot) const {
    const auto s = static_cast<std::uint32_t>(slot);
    return {{state(s, kStateP), state(s, kStateP + 1), state(s, kStateP + 2)}};
  }
  // Input planes first_plane .. first_plane + 2 where `flags` has `flag`, else (fallback, ...).
  Vec<P> input3(std::uint8_t flags, std::uint8_t flag, int first_plane, std::uint32_t slot,
                double fallback) const {
    if ((flags & flag) == 0) return {{D(fallback), D(fallback), D(fallback)}};
    return {{input(slot, first_plane), input(slot, first_plane + 1), input(slot, first_plane + 2)}};
  }
  Mat<P> local_rotation(std::uint8_t flags, std::uint32_t slot) const {
    Mat<P> r;
    const D zero(0.0), one(1.0);
    for (int k = 0; k < 9; ++k)  // + 0: one sign of zero on every ISA (detail::hierarchy)
      r.m[k] = (flags & kHasRotation) ? rotation(slot, k) + zero : ((k % 4 == 0) ? one : zero);
    return r;
  }

  // This chunk's world matrices W = [L diag(σ) | p].
  void write_world(std::uint32_t node, const NodeState<P>& s) const {
    alignas(64) float w[16][kWidth];
    for (int c = 0; c < 3; ++c) {
      for (int r = 0; r < 3; ++r) P::storef(w[c * 4 + r], s.L.m[c * 3 + r] * s.sigma.v[c]);
      P::storef(w[c * 4 + 3], D(0.0));
    }
    for (int r = 0; r < 3; ++r) P::storef(w[12 + r], s.p.v[r]);
    P::storef(w[15], D(1.0));
    for (std::size_t l = 0; l < kWidth; ++l) {
      if (args_.rows) {
        float* out = args_.world[lane_ + l] + static_cast<std::size_t>(node) * 12;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 4; ++c) out[r * 4 + c] = w[c * 4 + r][l];
      } else {
        float* out = args_.world[lane_ + l] + static_cast<std::size_t>(node) * 16;
        for (int k = 0; k < 16; ++k) out[k] = w[k][l];
      }
    }
  }

  // Each lane's clip has its own chain numbers.
  ChainNumbers<P> chain_numbers(std::uint32_t chain) const {
    alignas(64) double length0[kWidth], length1[kWidth], resplane_y[kWidth], resplane_z[kWidth],
        bend_sign[kWidth];
    for (std::size_t l = 0; l < kWidth; ++l) {
      const ChainParams& params = args_.chain_params[lane_ + l][chain];
      length0[l] = static_cast<double>(params.length0);
      length1[l] = static_cast<double>(params.length1);
      resplane_y[l] = static_cast<double>(params.resplane[1]);
      resplane_z[l] = static_cast<double>(params.resplane[2]);
      bend_sign[l] = params.bend_down ? -1.0 : 1.0;
    }
    return {P::load(length0), P::load(length1), P::load(resplane_y), P::load(resplane_z),
            P::load(bend_sign)};
  }
  void put_chain(std::uint32_t chain, int k, const D& v) const {
    P::store(chain_scratch(chain, k), v);
  }
  D get_chain(std::uint32_t chain, int k) const { return P::load(chain_scratch(chain, k)); }

 private:
  double* chain_scratch(std::uint32_t chain, int k) const {
    return args_.chain_scratch +
           (static_cast<std::size_t>(chain) * kChainDoubles + static_cast<std::size_t>(k)) *
               kBlockLanes +
           lane_;
  }

  const SpecialArgs& args_;
  std::size_t lane_;
};

// The node's state for two consecutive chunks in one store of 2·width floats a state entry: the
// hierarchy kernel reads 2·width-float vectors, and a load spanning two narrower stores cannot be
// forwarded from them (it would wait for both to reach the cache).
template <class P>
void write_states(const SpecialArgs& args, std::uint32_t slot, const NodeState<P>* chunk,
                  std::size_t count) {
  constexpr std::size_t kWidth = P::width;
  float* base = args.state + static_cast<std::size_t>(slot) * kStateFloats * kBlockLanes;
  const bool linear_is_q = args.layout->slot_linear_is_q[slot] != 0;
  for (std::size_t c = 0; c < count; c += 2) {
    const NodeState<P>& x = chunk[c];
    const NodeState<P>& y = chunk[c + 1 < count ? c + 1 : c];
    float* at = base + c * kWidth;
    auto put = [&](int k, const typename P::D& u, const typename P::D& v) {
      P::storef_pair(at + static_cast<std::size_t>(k) * kBlockLanes, u, v);
    };
    for (int k = 0; k < 3; ++k) put(kStateP + k, x.p.v[k], y.p.v[k]);
    for (int k = 0; k < 9; ++k) put(kStateQ + k, x.Q.m[k], y.Q.m[k]);
    if (!linear_is_q)
      for (int k = 0; k < 9; ++k) put(kStateL + k, x.L.m[k], y.L.m[k]);
    for (int k = 0; k < 3; ++k) put(kStateSigma + k, x.sigma.v[k], y.sigma.v[k]);
    if (args.kappa)
      for (int k = 0; k < 3; ++k) put(kStateKappa + k, x.kappa.v[k], y.kappa.v[k]);
  }
}

}  // namespace niff2::crowd::detail
