// The special nodes of a block (constraints, billboards, IK, root and parent frames), all lanes at
// once in double precision: engine/reference/evaluate.cpp's ordinary(), joint0(), joint1() and
// effector() on the block's double lanes (special_block.hpp), with the rules themselves (the §3
// composition with the §4 constraints, the aim frame of §4.2, the two-bone solve of §6) shared
// with the reference (reference/rule_bodies.hpp). Which constraints and links a node has is
// structure (Layout), so those choices are branches; everything data-dependent inside the rules is
// a select.
//
// P is a lane policy of doubles (special_block.hpp); every function here is a template on it
// (ODR rule of crowd_bodies.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include "crowd/special_block.hpp"
#include "reference/rule_bodies.hpp"

namespace niff2::crowd::detail {

using reference::detail::ConstraintTargets;
using reference::detail::LocalInputs;
using reference::detail::TwoBoneInput;
using reference::detail::TwoBoneSolution;

// evaluate.cpp ordinary(): the node's inputs and its active targets from the block, composed by
// the shared rule body.
template <class P>
NodeState<P> ordinary(const LaneChunk<P>& lanes, const SpecialNode& special) {
  auto target = [&](Constraint c) { return special.target[static_cast<std::size_t>(c)]; };
  auto target_slot = [&](Constraint c) { return static_cast<std::uint32_t>(target(c)); };
  LocalInputs<P> local;
  local.t = lanes.input3(special.flags, kHasTranslation, kPlaneT, special.slot, 0.0);
  local.R = lanes.local_rotation(special.flags, special.slot);
  local.u = lanes.input3(special.flags, kHasUniqueScale, kPlaneScale, special.slot, 1.0);
  local.c = lanes.input3(special.flags, kHasClassicalScale, kPlaneScale, special.slot, 1.0);

  ConstraintTargets<P> targets;
  targets.has_position = target(Constraint::kPosition) != kNoSlot;
  if (targets.has_position) targets.position = lanes.read_position(target(Constraint::kPosition));
  targets.has_orientation = target(Constraint::kOrientation) != kNoSlot;
  if (targets.has_orientation)
    targets.orientation = lanes.read(target_slot(Constraint::kOrientation)).Q;
  const Constraint kAims[3] = {Constraint::kDirection, Constraint::kUpVector,
                               Constraint::kPreferredAxis};
  for (int axis = 0; axis < 3; ++axis) {
    targets.has_aim[axis] = target(kAims[axis]) != kNoSlot;
    if (targets.has_aim[axis]) targets.aim_target[axis] = lanes.read_position(target(kAims[axis]));
  }
  targets.billboard = special.billboard;
  targets.has_lookat = special.lookat_slot != kNoSlot;
  if (targets.has_lookat) targets.lookat = lanes.read_position(special.lookat_slot);
  targets.has_upper = special.upper_slot != kNoSlot;
  if (targets.has_upper) targets.upper = lanes.read_position(special.upper_slot);
  targets.has_unique_scale = target(Constraint::kUniqueScale) != kNoSlot;
  if (targets.has_unique_scale)
    targets.unique_scale = lanes.read(target_slot(Constraint::kUniqueScale)).sigma;
  targets.has_classical_scale = target(Constraint::kClassicalScale) != kNoSlot;
  if (targets.has_classical_scale)
    targets.classical_scale = lanes.read(target_slot(Constraint::kClassicalScale)).kappa;
  return constrained_state(lanes.read(special.parent_slot), local, targets);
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
                        ? lanes.input3(kHasUniqueScale, kHasUniqueScale, kPlaneScale,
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
      s1 = lanes.input3(kHasUniqueScale, kHasUniqueScale, kPlaneScale,
                        static_cast<std::uint32_t>(chain.joint1_slot), 1.0);
    in.length1 = P::max0(numbers.length1 * s1.v[0]);
  }
  // Goal: the Effector's PositionConstraint target, else its own translation as a world position.
  in.goal = chain.goal_slot != kNoSlot
                ? lanes.read_position(chain.goal_slot)
                : lanes.input3(chain.effector_flags, kHasTranslation, kPlaneT,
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
    case IkMode::kOrdinary:
      return ordinary(lanes, special);
    case IkMode::kJoint0:
      return joint0(lanes, special, args.layout->chains[special.chain]);
    case IkMode::kJoint1:
      return chain_tail(lanes, special.chain, false);
    case IkMode::kEffector: {
      NodeState<P> s = chain_tail(lanes, special.chain, true);
      s.Q = s.L = mul(s.Q, lanes.local_rotation(special.flags, special.slot));
      return s;
    }
    case IkMode::kParentFrame:  // §8.21
      return lanes.read(special.parent_slot);
    case IkMode::kRootFrame:  // §8.21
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

}  // namespace niff2::crowd::detail
