// Step 7 of compile (compile/schedule.cpp): the levels put every node after what it depends on
// (SEMANTICS §5, Scene::dependencies), plain nodes are batched and the rest special, L = Q is
// claimed only where the reference's L equals its Q, a node's state is marked unread exactly when
// no dependency reads it, and the IK wiring is the biped's documented rig (content/biped.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "biped.hpp"
#include "compile/compile_steps.hpp"
#include "crowd_rigs.hpp"
#include "generate.hpp"
#include "model_builder.hpp"

namespace niff2::compiler {
namespace {

struct Scheduled {
  Layout layout;
  ClipData data;
  SlotAssignment slots;
  std::vector<int> level;  // per node
};

Scheduled schedule(const Scene& scene) {
  Scheduled s;
  s.slots = assign_slots(scene, s.layout);
  build_schedule(scene, s.slots, s.layout);
  build_chains(scene, s.slots, s.layout, s.data);
  mark_unread_states(s.layout);
  s.level.assign(scene.nodes().size(), -1);
  for (std::size_t l = 0; l < s.layout.levels.size(); ++l) {
    const Level& range = s.layout.levels[l];
    for (std::uint32_t i = range.batched_begin; i < range.batched_end; ++i)
      s.level[s.layout.batched[i].node] = static_cast<int>(l);
    for (std::uint32_t i = range.special_begin; i < range.special_end; ++i)
      s.level[s.layout.special[i].node] = static_cast<int>(l);
  }
  return s;
}

// The scenes every invariant is checked on: the biped, the crowd rigs, random files.
template <typename Check>
void for_each_scene(Check check) {
  const File biped = content::make_biped();
  check(Scene(biped, "biped.niff"));
  const File plain = crowd_rigs::make_plain_rig(1),
             constrained = crowd_rigs::make_constrained_rig(2);
  check(Scene(plain, "plain.niff"));
  check(Scene(constrained, "constrained.niff"));
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const File file = content::make_random_file(seed);
    check(Scene(file, "random.niff"));
  }
}

bool plain_node(const SceneNode& n) {
  if (n.ik != IkMode::kOrdinary || n.billboard.enabled) return false;
  for (const ConstraintSlot& c : n.constraints)
    if (c.active()) return false;
  return true;
}

TEST(CompileSchedule, EveryDependencyRunsInAnEarlierLevel) {
  for_each_scene([](const Scene& scene) {
    const Scheduled s = schedule(scene);
    EXPECT_EQ(s.layout.batched.size() + s.layout.special.size(), scene.nodes().size());
    for (NodeId v = 0; v < scene.nodes().size(); ++v) ASSERT_GE(s.level[v], 0) << "node " << v;
    for (const Dependency& d : scene.dependencies())
      EXPECT_LT(s.level[d.from], s.level[d.to]) << "edge " << d.from << " -> " << d.to;
  });
}

TEST(CompileSchedule, PlainNodesAreBatchedAndWiredToTheirParent) {
  for_each_scene([](const Scene& scene) {
    const Scheduled s = schedule(scene);
    auto slot_of_parent = [&](NodeId v) {
      const NodeId p = scene.node(v).parent;
      return p == kNoNode ? s.layout.root_slot() : s.slots.slot[p];
    };
    for (const BatchedNode& b : s.layout.batched) {
      EXPECT_TRUE(plain_node(scene.node(b.node))) << "node " << b.node;
      EXPECT_EQ(b.slot, s.slots.slot[b.node]);
      EXPECT_EQ(b.parent_slot, slot_of_parent(b.node));
    }
    for (const SpecialNode& n : s.layout.special) {
      const SceneNode& node = scene.node(n.node);
      EXPECT_FALSE(plain_node(node)) << "node " << n.node;
      EXPECT_EQ(n.parent_slot, slot_of_parent(n.node));
      if (n.kind != IkMode::kOrdinary) continue;
      for (std::size_t c = 0; c < kConstraintCount; ++c) {
        const ConstraintSlot& cs = node.constraints[c];
        EXPECT_EQ(n.target[c],
                  cs.active() ? static_cast<std::int32_t>(s.slots.slot[cs.target]) : kNoSlot);
      }
    }
  });
}

TEST(CompileSchedule, LinearIsQOnlyWhereTheReferenceHasLEqualQ) {
  for_each_scene([](const Scene& scene) {
    const Scheduled s = schedule(scene);
    for (double t : {0.0, 3.5, 17.25}) {
      const auto poses = reference::evaluate(scene, t);
      for (NodeId v = 0; v < poses.size(); ++v) {
        if (!s.layout.slot_linear_is_q[s.slots.slot[v]]) continue;
        for (std::size_t e = 0; e < 9; ++e)
          EXPECT_NEAR(poses[v].linear[e], poses[v].rotation[e], 1e-9)
              << "node " << v << " entry " << e << " frame " << t;
      }
    }
    for (const BatchedNode& b : s.layout.batched) {  // the flags say the same as the table
      EXPECT_EQ((b.flags & kLinearIsQ) != 0, s.layout.slot_linear_is_q[b.slot] != 0);
      EXPECT_EQ((b.flags & kParentLinearIsQ) != 0, s.layout.slot_linear_is_q[b.parent_slot] != 0);
    }
  });
}

TEST(CompileSchedule, ClassicalScaleBreaksLinearIsQBelowIt) {
  // §3: L_n = L_p·R_n·diag(c_n), Q_n = Q_p·R_n: a classical scale makes L differ from Q on its
  // node and every node below it; a unique scale does not.
  content::ModelBuilder b;
  const u32 stretched = b.obj("stretched").anim(b.group().classical_scale(2, 1, 1));
  const u32 child = b.obj("child").parent(stretched).anim(b.group().translation(1, 0, 0));
  const u32 swollen = b.obj("swollen").anim(b.group().unique_scale(2, 1, 1));
  const u32 other = b.obj("other").parent(swollen).anim(b.group().rotate_z(0.5f));
  const File file = b.build();
  const Scene scene(file, "scales.niff");
  const Scheduled s = schedule(scene);
  auto linear_is_q = [&](u32 obj) {
    return s.layout.slot_linear_is_q[s.slots.slot[scene.find({0, NodeList::kObj, obj})]] != 0;
  };
  EXPECT_FALSE(linear_is_q(stretched));
  EXPECT_FALSE(linear_is_q(child));
  EXPECT_TRUE(linear_is_q(swollen));
  EXPECT_TRUE(linear_is_q(other));
}

TEST(CompileSchedule, StateUnreadExactlyWhenNothingReadsIt) {
  int unread = 0, read = 0;
  for_each_scene([&](const Scene& scene) {
    const Scheduled s = schedule(scene);
    std::vector<bool> is_read(scene.nodes().size(), false);
    for (const Dependency& d : scene.dependencies()) is_read[d.from] = true;
    for (const BatchedNode& b : s.layout.batched) {
      EXPECT_EQ((b.flags & kStateUnread) != 0, !is_read[b.node]) << "node " << b.node;
      ++(is_read[b.node] ? read : unread);
    }
  });
  EXPECT_GT(unread, 0);  // both cases occur
  EXPECT_GT(read, 0);
}

TEST(CompileSchedule, BipedChainsAsDocumented) {
  // content/biped.hpp: the left Effector's goal is a PositionConstraint on L_FootTarget and its
  // knee plane comes from the resplane axis (0, 1, 0); the right Effector's goal is its own
  // Translation and its plane an UpVector toward R_KneePole, knee DOWN.
  const File biped = content::make_biped();
  const Scene scene(biped, "biped.niff");
  const Scheduled s = schedule(scene);
  auto slot_named = [&](std::string_view name) -> std::int32_t {
    for (NodeId v = 0; v < scene.nodes().size(); ++v)
      if (scene.node(v).name == name) return static_cast<std::int32_t>(s.slots.slot[v]);
    ADD_FAILURE() << "no node " << name;
    return kNoSlot;
  };
  ASSERT_EQ(s.layout.chains.size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    const ChainLayout& wiring = s.layout.chains[c];
    const ChainParams& params = s.data.chains[c];
    const bool left = wiring.root_slot == static_cast<std::uint32_t>(slot_named("L_Hip"));
    const std::string side = left ? "L_" : "R_";
    SCOPED_TRACE(side + "Hip");
    EXPECT_EQ(static_cast<std::int32_t>(wiring.root_slot), slot_named(side + "Hip"));
    EXPECT_EQ(wiring.joint0_slot, slot_named(side + "Thigh"));
    EXPECT_EQ(wiring.joint1_slot, slot_named(side + "Shin"));
    EXPECT_EQ(wiring.effector_slot, slot_named(side + "Ankle"));
    EXPECT_EQ(wiring.goal_slot, left ? slot_named("L_FootTarget") : kNoSlot);
    EXPECT_EQ((wiring.effector_flags & kHasTranslation) != 0, !left);  // its own goal
    EXPECT_EQ(wiring.plane, left ? PlaneSource::kRootZ : PlaneSource::kUpVector);
    EXPECT_EQ(wiring.plane_slot, left ? kNoSlot : slot_named("R_KneePole"));
    EXPECT_EQ(params.bend_down, !left);
    if (left) {
      EXPECT_EQ(params.resplane, (std::array<float, 3>{0, 1, 0}));
    }
    EXPECT_GT(params.length0, 0);
    EXPECT_GT(params.length1, 0);
  }
}

}  // namespace
}  // namespace niff2::compiler
