// Step 7 of compile: the hierarchy schedule and the IK chains' wiring (compile_steps.hpp).
//
// Invariant: the levels follow Scene::levels(), so a node's parent and targets are evaluated in
// an earlier level; within a level the batched nodes (no constraint, no IK, no billboard) run
// first as one SIMD pass, then the special nodes one by one. slot_linear_is_q[s] is set exactly
// when slot s's L equals its Q, which is what lets playback store only Q; kStateUnread exactly
// when no node reads the slot's state, which lets playback store only its world matrix.
#include <cstdint>
#include <vector>

#include "compile/compile_steps.hpp"

namespace niff2::compiler {

namespace {

bool is_special(const SceneNode& n) {
  if (n.ik != IkMode::kOrdinary) return true;
  if (n.billboard.enabled) return true;
  for (const ConstraintSlot& c : n.constraints)
    if (c.active()) return true;
  return false;
}

std::uint32_t parent_slot(const Layout& layout, const SlotAssignment& slots, const SceneNode& n) {
  return n.parent == kNoNode ? layout.root_slot() : slots.slot[n.parent];
}
std::int32_t slot_or_none(const SlotAssignment& slots, NodeId v) {
  return v == kNoNode ? kNoSlot : static_cast<std::int32_t>(slots.slot[v]);
}
std::int32_t active_target(const SlotAssignment& slots, const SceneNode& n, Constraint c) {
  const ConstraintSlot& cs = n.constraints[static_cast<std::size_t>(c)];
  return cs.active() ? slot_or_none(slots, cs.target) : kNoSlot;
}

// Whether a special node's L equals its Q (playback.cpp, evaluate.cpp): IK frames set L = Q,
// a parent frame copies the parent's, and an ordinary node has L = base · diag(c) with base
// = Q under a rotation constraint or L_p R otherwise.
bool special_linear_is_q(const SceneNode& n, std::uint8_t flags, bool parent_linear_is_q) {
  switch (n.ik) {
    case IkMode::kJoint0:
    case IkMode::kJoint1:
    case IkMode::kEffector:
    case IkMode::kRootFrame:
      return true;
    case IkMode::kParentFrame:
      return parent_linear_is_q;
    case IkMode::kOrdinary:
    default: {
      auto active = [&](Constraint c) {
        return n.constraints[static_cast<std::size_t>(c)].active();
      };
      if ((flags & kHasClassicalScale) != 0 || active(Constraint::kClassicalScale)) return false;
      const bool rotation_constraint = active(Constraint::kOrientation) ||
                                       active(Constraint::kDirection) ||
                                       active(Constraint::kUpVector) ||
                                       active(Constraint::kPreferredAxis) || n.billboard.enabled;
      return rotation_constraint || parent_linear_is_q;
    }
  }
}

}  // namespace

void build_schedule(const Scene& scene, const SlotAssignment& slots, Layout& layout) {
  layout.slot_linear_is_q.assign(layout.padded_slots + 1, 0);
  layout.slot_linear_is_q[layout.root_slot()] = 1;
  for (const SceneNode& n : scene.nodes())
    if (n.ik == IkMode::kOrdinary &&
        n.constraints[static_cast<std::size_t>(Constraint::kClassicalScale)].active())
      layout.needs_kappa = true;
  for (const std::vector<NodeId>& level : scene.levels()) {
    Level level_range;
    level_range.batched_begin = static_cast<std::uint32_t>(layout.batched.size());
    level_range.special_begin = static_cast<std::uint32_t>(layout.special.size());
    for (NodeId v : level) {
      const SceneNode& n = scene.node(v);
      const bool parent_linear_is_q = layout.slot_linear_is_q[parent_slot(layout, slots, n)] != 0;
      if (!is_special(n)) {
        const bool linear_is_q =
            parent_linear_is_q && (slots.spec[v].flags & kHasClassicalScale) == 0;
        layout.slot_linear_is_q[slots.slot[v]] = linear_is_q ? 1 : 0;
        layout.batched.push_back(
            {v, slots.slot[v], parent_slot(layout, slots, n),
             static_cast<std::uint8_t>(slots.spec[v].flags | (linear_is_q ? kLinearIsQ : 0) |
                                       (parent_linear_is_q ? kParentLinearIsQ : 0))});
        continue;
      }
      layout.slot_linear_is_q[slots.slot[v]] =
          special_linear_is_q(n, slots.spec[v].flags, parent_linear_is_q);
      SpecialNode special;
      special.node = v;
      special.slot = slots.slot[v];
      special.parent_slot = parent_slot(layout, slots, n);
      special.flags = slots.spec[v].flags;
      special.target.fill(kNoSlot);
      special.kind = n.ik;
      switch (n.ik) {
        case IkMode::kOrdinary:
          for (int c = 0; c < kConstraintCount; ++c)
            special.target[static_cast<std::size_t>(c)] =
                active_target(slots, n, static_cast<Constraint>(c));
          special.billboard = n.billboard.enabled;
          special.lookat_slot = slot_or_none(slots, n.billboard.lookat);
          special.upper_slot = slot_or_none(slots, n.billboard.upper);
          break;
        case IkMode::kJoint0:
        case IkMode::kJoint1:
        case IkMode::kEffector:
          special.chain = n.chain;
          break;
        case IkMode::kParentFrame:
        case IkMode::kRootFrame:
          break;
      }
      layout.special.push_back(special);
    }
    level_range.batched_end = static_cast<std::uint32_t>(layout.batched.size());
    level_range.special_end = static_cast<std::uint32_t>(layout.special.size());
    layout.levels.push_back(level_range);
  }
}

void build_chains(const Scene& scene, const SlotAssignment& slots, Layout& layout, ClipData& data) {
  for (const IkChain& c : scene.chains()) {
    ChainLayout wiring;
    ChainParams params;
    if (!c.broken && c.joint0 != kNoNode && c.effector != kNoNode) {
      const SceneNode& j0 = scene.node(c.joint0);
      const SceneNode& e = scene.node(c.effector);
      wiring.root_slot = slots.slot[c.chain_root];
      wiring.joint0_slot = slot_or_none(slots, c.joint0);
      wiring.joint1_slot = slot_or_none(slots, c.joint1);
      wiring.effector_slot = slot_or_none(slots, c.effector);
      wiring.effector_flags = slots.spec[c.effector].flags;
      wiring.goal_slot = active_target(slots, e, Constraint::kPosition);
      if (const std::int32_t up = active_target(slots, j0, Constraint::kUpVector); up != kNoSlot) {
        wiring.plane = PlaneSource::kUpVector;
        wiring.plane_slot = up;
      } else if (const std::int32_t pref = active_target(slots, j0, Constraint::kPreferredAxis);
                 pref != kNoSlot) {
        wiring.plane = PlaneSource::kPreferredAxis;
        wiring.plane_slot = pref;
      }
      wiring.joint0_scaled = (slots.spec[c.joint0].flags & kHasUniqueScale) != 0;
      const Joint& joint0 = scene.file(j0.ref.file).joints()->elements[j0.ref.index];
      params.length0 = joint0.length;
      for (std::size_t k = 0; k < 3; ++k) params.resplane[k] = joint0.resplane_axis[k];
      params.bend_down = (joint0.joint_type & kJointDown) != 0;
      if (c.joint1 != kNoNode) {
        const SceneNode& j1 = scene.node(c.joint1);
        wiring.joint1_scaled = (slots.spec[c.joint1].flags & kHasUniqueScale) != 0;
        params.length1 = scene.file(j1.ref.file).joints()->elements[j1.ref.index].length;
      }
    }
    layout.chains.push_back(wiring);
    data.chains.push_back(params);
  }
}

void mark_unread_states(Layout& layout) {
  std::vector<bool> read(layout.padded_slots + 1, false);
  auto mark = [&](std::int64_t slot) {
    if (slot >= 0) read[static_cast<std::size_t>(slot)] = true;
  };
  for (const BatchedNode& b : layout.batched) mark(b.parent_slot);
  for (const SpecialNode& n : layout.special) {
    mark(n.parent_slot);
    for (std::int32_t t : n.target) mark(t);
    mark(n.lookat_slot);
    mark(n.upper_slot);
  }
  for (const ChainLayout& c : layout.chains) {
    mark(c.root_slot);
    mark(c.joint0_slot);
    mark(c.joint1_slot);
    mark(c.effector_slot);
    mark(c.goal_slot);
    mark(c.plane_slot);
  }
  for (BatchedNode& b : layout.batched)
    if (!read[b.slot]) b.flags = static_cast<std::uint8_t>(b.flags | kStateUnread);
}

}  // namespace niff2::compiler
