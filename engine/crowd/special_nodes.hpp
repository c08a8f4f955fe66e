// The special nodes of a block (constraints, billboards, IK, root and parent frames), all lanes at
// once in double precision: engine/reference/evaluate.cpp's ordinary(), joint0(), joint1() and
// effector() on the block's double lanes (special_block.hpp), with the rules themselves, the aim
// frame of §4.2 and the two-bone solve of §6, shared with the reference
// (reference/rule_bodies.hpp). Which constraints and links a node has is structure (Layout), so
// those choices are branches; everything data-dependent inside the rules is a select.
//
// P is a lane policy of doubles (special_block.hpp); every function here is a template on it
// (ODR rule of crowd_bodies.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include "crowd/special_block.hpp"
#include "reference/rule_bodies.hpp"

namespace niff2::engine::special {

using reference::bodies::AimInput;
using reference::bodies::TwoBoneInput;
using reference::bodies::TwoBoneSolution;

// §3 composition with the §4 constraints in the order position, rotation, scale, and the §8.6
// billboard frame.
template <class P>
NodeState<P> ordinary(const LaneChunk<P>& lanes, const SpecialNode& special) {
  using D = typename P::D;
  auto target = [&](Constraint c) { return special.target[static_cast<std::size_t>(c)]; };
  const NodeState<P> parent = lanes.read(special.parent_slot);
  const Vec<P> t = lanes.input3(special.flags, kHasT, kPlaneT, special.slot, 0.0);
  const Mat<P> r_loc = lanes.local_rotation(special.flags, special.slot);
  const Vec<P> u = lanes.input3(special.flags, kHasU, kPlaneScale, special.slot, 1.0);
  const Vec<P> c = lanes.input3(special.flags, kHasC, kPlaneScale, special.slot, 1.0);
  NodeState<P> s;
  s.p = add(mul(parent.L, hadamard(parent.sigma, t)), parent.p);
  if (target(Constraint::kPosition) != kNoSlot)
    s.p = lanes.read_position(target(Constraint::kPosition));

  // Rotation (§4.2): a constraint frame R_cns gives Q = R_cns·R_loc, L = Q·diag(c).
  bool constrained = true;
  Mat<P> r_cns;
  if (target(Constraint::kOrientation) != kNoSlot) {
    r_cns = lanes.read(static_cast<std::uint32_t>(target(Constraint::kOrientation))).Q;
  } else {
    // In priority order Direction (aims X) > UpVector (Y) > PreferredAxis (Z); a third is
    // ignored (rotation-constraint-conflict).
    const Constraint kAims[3] = {Constraint::kDirection, Constraint::kUpVector,
                                 Constraint::kPreferredAxis};
    AimInput<P> aim;
    int aims = 0;
    for (int axis = 0; axis < 3 && aims < 2; ++axis) {
      const std::int32_t slot = target(kAims[axis]);
      if (slot == kNoSlot) continue;
      if (aims == 0) {
        aim.primary = axis;
        aim.primary_target = lanes.read_position(slot);
      } else {
        aim.secondary = axis;
        aim.secondary_target = lanes.read_position(slot);
      }
      ++aims;
    }
    if (aims > 0) {
      r_cns = aim_frame(aim, s.p, parent.Q);
    } else if (special.billboard) {  // §8.6: row Z | Y, or Z | none without the upper Obj
      aim.primary = 2;
      aim.primary_target_valid = special.lookat_slot != kNoSlot;
      if (aim.primary_target_valid) aim.primary_target = lanes.read_position(special.lookat_slot);
      if (special.upper_slot != kNoSlot) {
        aim.secondary = 1;
        aim.secondary_target = lanes.read_position(special.upper_slot);
      }
      r_cns = aim_frame(aim, s.p, parent.Q);
    } else {
      constrained = false;
    }
  }
  Mat<P> base;  // L before the node's own classical scale
  if (constrained) {
    s.Q = mul(r_cns, r_loc);
    base = s.Q;  // classical shear from the ancestors is dropped
  } else {
    s.Q = mul(parent.Q, r_loc);
    base = mul(parent.L, r_loc);
  }
  s.L = mul_diagonal(base, c);

  // Scale.
  s.sigma = hadamard(parent.sigma, u);
  s.kappa = hadamard(parent.kappa, c);
  if (target(Constraint::kUniqueScale) != kNoSlot)
    s.sigma = lanes.read(static_cast<std::uint32_t>(target(Constraint::kUniqueScale))).sigma;
  if (target(Constraint::kClassicalScale) != kNoSlot) {
    const NodeState<P> scale_target =
        lanes.read(static_cast<std::uint32_t>(target(Constraint::kClassicalScale)));
    const D zero(0.0), one(1.0);
    Vec<P> ratio;
    for (int i = 0; i < 3; ++i) {
      const auto z = parent.kappa.v[i] == zero;
      ratio.v[i] =
          P::select(z, zero, scale_target.kappa.v[i] / P::select(z, one, parent.kappa.v[i]));
    }
    s.L = mul_diagonal(base, ratio);
    s.kappa = scale_target.kappa;  // §8.14, also where κ_p has a 0
  }
  return s;
}

// §6, evaluate.cpp joint0(): the whole chain is solved when its Joint0 comes up; keeps what
// Joint1 and the Effector need in the chain scratch.
template <class P>
NodeState<P> joint0(const LaneChunk<P>& lanes, const SpecialNode& special,
                    const ChainLayout& chain) {
  using D = typename P::D;
  const D one(1.0);
  const std::uint32_t index = special.chain;
  const NodeState<P> root = lanes.read(chain.root_slot);
  const ChainNumbers<P> numbers = lanes.chain_numbers(index);
  // s_k of §6: the Joint's UniqueScale where the compiler found it keyed, else (1, 1, 1).
  const Vec<P> ones{{one, one, one}};
  const Vec<P> s0 = chain.joint0_scaled
                        ? lanes.input3(kHasU, kHasU, kPlaneScale,
                                       static_cast<std::uint32_t>(chain.joint0_slot), 1.0)
                        : ones;
  Vec<P> s1 = ones;

  TwoBoneInput<P> in{};
  in.root_position = root.p;
  in.root_rotation = root.Q;
  in.length0 = P::max0(numbers.length0 * s0.v[0]);
  in.length1 = D(0.0);  // one-joint chain: Joint1 has length 0
  if (chain.joint1_slot != kNoSlot) {
    if (chain.joint1_scaled)
      s1 = lanes.input3(kHasU, kHasU, kPlaneScale, static_cast<std::uint32_t>(chain.joint1_slot),
                        1.0);
    in.length1 = P::max0(numbers.length1 * s1.v[0]);
  }
  // Goal: the Effector's PositionConstraint target, else its own translation as a world position.
  in.goal = chain.goal_slot != kNoSlot
                ? lanes.read_position(chain.goal_slot)
                : lanes.input3(chain.effector_flags, kHasT, kPlaneT,
                               static_cast<std::uint32_t>(chain.effector_slot), 0.0);
  in.plane = chain.plane;
  if (chain.plane != reference::PlaneSource::kRootZ)
    in.plane_target = lanes.read_position(chain.plane_slot);
  in.resplane_y = numbers.resplane_y;
  in.resplane_z = numbers.resplane_z;
  in.bend_sign = numbers.bend_sign;
  const TwoBoneSolution<P> solved = solve_two_bone(in);

  for (int k = 0; k < 3; ++k) {
    lanes.put_chain(index, kChainKnee + k, solved.joint1_position.v[k]);
    lanes.put_chain(index, kChainTip + k, solved.tip.v[k]);
    lanes.put_chain(index, kChainScale0 + k, s0.v[k]);
    lanes.put_chain(index, kChainScale1 + k, s1.v[k]);
    lanes.put_chain(index, kChainRootSigma + k, root.sigma.v[k]);
    lanes.put_chain(index, kChainRootKappa + k, root.kappa.v[k]);
  }
  for (int k = 0; k < 9; ++k)
    lanes.put_chain(index, kChainRotation1 + k, solved.joint1_rotation.m[k]);

  NodeState<P> out;
  out.p = solved.joint0_position;
  out.Q = out.L = solved.joint0_rotation;
  out.sigma = hadamard(root.sigma, s0);
  out.kappa = root.kappa;
  return out;
}

// evaluate.cpp joint1() (at the knee) and effector() (at the tip, before its own rotation).
template <class P>
NodeState<P> chain_tail(const LaneChunk<P>& lanes, std::uint32_t index, bool tip) {
  NodeState<P> out;
  Vec<P> s0, s1, root_sigma;
  for (int k = 0; k < 3; ++k) {
    out.p.v[k] = lanes.get_chain(index, (tip ? kChainTip : kChainKnee) + k);
    s0.v[k] = lanes.get_chain(index, kChainScale0 + k);
    s1.v[k] = lanes.get_chain(index, kChainScale1 + k);
    root_sigma.v[k] = lanes.get_chain(index, kChainRootSigma + k);
    out.kappa.v[k] = lanes.get_chain(index, kChainRootKappa + k);
  }
  for (int k = 0; k < 9; ++k) out.Q.m[k] = lanes.get_chain(index, kChainRotation1 + k);
  out.L = out.Q;
  out.sigma = hadamard(hadamard(root_sigma, s0), s1);
  return out;
}

template <class P>
NodeState<P> evaluate(const LaneChunk<P>& lanes, const SpecialArgs& args,
                      const SpecialNode& special) {
  switch (special.kind) {
    case SpecialKind::kOrdinary:
      return ordinary(lanes, special);
    case SpecialKind::kJoint0:
      return joint0(lanes, special, args.layout->chains[special.chain]);
    case SpecialKind::kJoint1:
      return chain_tail(lanes, special.chain, false);
    case SpecialKind::kEffector: {
      NodeState<P> s = chain_tail(lanes, special.chain, true);
      s.Q = s.L = mul(s.Q, lanes.local_rotation(special.flags, special.slot));
      return s;
    }
    case SpecialKind::kParentFrame:  // §8.21
      return lanes.read(special.parent_slot);
    case SpecialKind::kRootFrame:  // §8.21
    default: {
      NodeState<P> s;
      const typename P::D zero(0.0), one(1.0);
      for (int k = 0; k < 3; ++k) s.p.v[k] = zero;
      for (int k = 0; k < 9; ++k) s.Q.m[k] = s.L.m[k] = (k % 4 == 0) ? one : zero;
      for (int k = 0; k < 3; ++k) s.sigma.v[k] = s.kappa.v[k] = one;
      return s;
    }
  }
}

// The kernel table's `special` entry: one special node for every lane in use, a chunk of
// P::width lanes at a time.
template <class P>
void node(const SpecialArgs& args) {
  constexpr std::size_t kWidth = P::width;
  constexpr std::size_t kChunks = kBlockLanes / kWidth;
  const SpecialNode& special = *args.node;
  NodeState<P> chunk[kChunks];
  std::size_t count = 0;  // chunks holding lanes in use
  for (std::size_t lane = 0; lane < args.lanes; lane += kWidth, ++count) {
    const LaneChunk<P> lanes(args, lane);
    chunk[count] = evaluate(lanes, args, special);
    lanes.write_world(special.node, chunk[count]);
  }
  write_states(args, special.slot, chunk, count);
}

}  // namespace niff2::engine::special
