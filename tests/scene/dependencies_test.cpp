// Phase 5 of Scene::build (engine/scene/dependencies.cpp): the schedule of SEMANTICS.md §5 and
// §8.20 (Kahn's order and its tie-break, levels, constraint cycles and their deterministic break,
// the IK goal and plane edges; 100,000-node graphs: iterative graph code), and the §8.10
// mixed-scale-modes warning.

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "model_builder.hpp"
#include "niff2/scene.hpp"
#include "scene_test_util.hpp"

namespace niff2 {
namespace {

using content::ModelBuilder;
using scene_test::count_code;
using scene_test::find_code;
using scene_test::order;
using scene_test::state;

// ---- Kahn's order and levels (§5, §8.20) --------------------------------------------------------

TEST(SceneDependencies, KahnTieBreakByFileListIndex) {
  ModelBuilder b;
  b.obj("o0").parent(2);  // id 0, after Obj2
  b.obj("o1");            // id 1
  b.obj("o2");            // id 2
  b.obj("o3").parent(1);  // id 3, after Obj1
  b.chain_root();         // id 4: ready from the start, but ChainRoot sorts after every Obj
  b.scene_chain_root(0);
  const File f = b.build();
  const Scene s(f, "f.niff");
  // Ready {1, 2, 4} → 1; ready {2, 3, 4} → 2; ready {0, 3, 4} → 0, 3, 4.
  EXPECT_EQ(order(s), (std::vector<NodeId>{1, 2, 0, 3, 4}));
  ASSERT_EQ(s.levels().size(), 2u);
  EXPECT_EQ(s.levels()[0], (std::vector<NodeId>{1, 2, 4}));
  EXPECT_EQ(s.levels()[1], (std::vector<NodeId>{0, 3}));
}

TEST(SceneDependencies, FilesInLoadOrderAndCrossFileDependencies) {
  ModelBuilder a;
  a.obj("A0").anim(a.group().external(Constraint::kPosition, "b.niff", "B0"));
  a.obj("A1");
  ModelBuilder bb;
  bb.obj("B0");
  const File fa = a.build(), fb = bb.build();
  const Scene s({{&fa, "a.niff"}, {&fb, "b.niff"}});
  // Ids: A0 = 0, A1 = 1, B0 = 2. Ready {1, 2} → 1, 2, then 0.
  EXPECT_EQ(order(s), (std::vector<NodeId>{1, 2, 0}));
  ASSERT_EQ(s.levels().size(), 2u);
  EXPECT_EQ(s.levels()[1], (std::vector<NodeId>{0}));
}

// ---- constraint cycles and their break ----------------------------------------------------------

TEST(SceneDependencies, ConstraintCycleIsReportedOnceAndBrokenDeterministically) {
  ModelBuilder b;
  // Obj0: Direction → Obj1 (slot 1), Position → Obj2 (slot 4). Obj1: Position → Obj2.
  // Obj2: Position → Obj0. One component {0, 1, 2}.
  b.obj("o0").anim(b.group()
                       .constraint(Constraint::kDirection, NodeList::kObj, 1)
                       .constraint(Constraint::kPosition, NodeList::kObj, 2));
  b.obj("o1").anim(b.group().constraint(Constraint::kPosition, NodeList::kObj, 2));
  b.obj("o2").anim(b.group().constraint(Constraint::kPosition, NodeList::kObj, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  ASSERT_EQ(count_code(s, "constraint-cycle"), 1);
  const Diagnostic* d = find_code(s, "constraint-cycle");
  EXPECT_EQ(d->severity, Diagnostic::Severity::kError);
  EXPECT_EQ(d->path, "ObjList/Obj[0]");
  EXPECT_EQ(d->message.rfind("Obj[0],Obj[1],Obj[2]", 0), 0u) << d->message;
  // First break: Obj0's lowest slot with a target in the component (Direction). That leaves the
  // cycle Obj0 ↔ Obj2; second break: Obj0's Position. Obj1's and Obj2's slots stay.
  EXPECT_EQ(state(s, 0, Constraint::kDirection), SlotState::kCycleBroken);
  EXPECT_EQ(state(s, 0, Constraint::kPosition), SlotState::kCycleBroken);
  EXPECT_EQ(state(s, 1, Constraint::kPosition), SlotState::kActive);
  EXPECT_EQ(state(s, 2, Constraint::kPosition), SlotState::kActive);
  // Remaining edges: Obj0 → Obj2 → Obj1.
  EXPECT_EQ(order(s), (std::vector<NodeId>{0, 2, 1}));
}

TEST(SceneDependencies, SelfConstraintIsAOneMemberCycle) {
  ModelBuilder b;
  b.obj("o0").anim(b.group().constraint(Constraint::kOrientation, NodeList::kObj, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  ASSERT_EQ(count_code(s, "constraint-cycle"), 1);
  EXPECT_EQ(find_code(s, "constraint-cycle")->message.rfind("Obj[0]", 0), 0u);
  EXPECT_EQ(state(s, 0, Constraint::kOrientation), SlotState::kCycleBroken);
}

TEST(SceneDependencies, ConstraintOnADescendantIsACycle) {
  ModelBuilder b;
  b.obj("parent").anim(b.group().constraint(Constraint::kPosition, NodeList::kObj, 1));
  b.obj("child").parent(0);
  const File f = b.build();
  const Scene s(f, "f.niff");
  ASSERT_EQ(count_code(s, "constraint-cycle"), 1);
  EXPECT_EQ(find_code(s, "constraint-cycle")->message.rfind("Obj[0],Obj[1]", 0), 0u);
  EXPECT_EQ(state(s, 0, Constraint::kPosition), SlotState::kCycleBroken);
  EXPECT_EQ(order(s), (std::vector<NodeId>{0, 1}));
}

TEST(SceneDependencies, TwoSeparateCyclesAreTwoReports) {
  ModelBuilder b;
  b.obj("a").anim(b.group().constraint(Constraint::kPosition, NodeList::kObj, 1));
  b.obj("b").anim(b.group().constraint(Constraint::kPosition, NodeList::kObj, 0));
  b.obj("c").anim(b.group().constraint(Constraint::kPosition, NodeList::kObj, 3));
  b.obj("d").anim(b.group().constraint(Constraint::kUniqueScale, NodeList::kObj, 2));
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_EQ(count_code(s, "constraint-cycle"), 2);
  EXPECT_EQ(state(s, 0, Constraint::kPosition), SlotState::kCycleBroken);
  EXPECT_EQ(state(s, 1, Constraint::kPosition), SlotState::kActive);
  EXPECT_EQ(state(s, 2, Constraint::kPosition), SlotState::kCycleBroken);
  EXPECT_EQ(state(s, 3, Constraint::kUniqueScale), SlotState::kActive);
}

TEST(SceneDependencies, GoalEdgeCycleBreaksTheEffectorsPositionSlot) {
  // The goal target hangs on the Effector itself: target → Joint0 → Joint1 → Effector → target.
  ModelBuilder b;
  b.obj("goal");
  b.chain_root().first_joint(0);
  b.joint(3.f).next(1);
  b.joint(4.f).effector(0);
  b.effector().hang(0).anim(b.group().constraint(Constraint::kPosition, NodeList::kObj, 0));
  b.scene_chain_root(0);
  const File f = b.build();
  const Scene s(f, "f.niff");
  ASSERT_EQ(count_code(s, "constraint-cycle"), 1);
  const NodeId e = s.find({0, NodeList::kEffector, 0});
  EXPECT_EQ(state(s, e, Constraint::kPosition), SlotState::kCycleBroken);
  EXPECT_EQ(
      find_code(s, "constraint-cycle")->message.rfind("Obj[0],Joint[0],Joint[1],Effector[0]", 0),
      0u)
      << find_code(s, "constraint-cycle")->message;
}

TEST(SceneDependencies, GoalEdgeCycleWithoutTheEffectorBreaksTheEffectorsPositionSlot) {
  // The goal hangs on Joint0: Joint0 → goal (hierarchy) → Joint0 (goal edge). The component is
  // {goal, Joint0}; the edge inside it belongs to the Effector's position slot.
  ModelBuilder b;
  b.obj("goal");
  b.chain_root().first_joint(0);
  b.joint(3.f).next(1).hang(0);
  b.joint(4.f).effector(0);
  b.effector().anim(b.group().constraint(Constraint::kPosition, NodeList::kObj, 0));
  b.scene_chain_root(0);
  const File f = b.build();
  const Scene s(f, "f.niff");
  ASSERT_EQ(count_code(s, "constraint-cycle"), 1);
  EXPECT_EQ(find_code(s, "constraint-cycle")->message.rfind("Obj[0],Joint[0];", 0), 0u)
      << find_code(s, "constraint-cycle")->message;
  EXPECT_EQ(state(s, s.find({0, NodeList::kEffector, 0}), Constraint::kPosition),
            SlotState::kCycleBroken);
}

TEST(SceneDependencies, BrokenUpVectorPlaneFallsToPreferredAxis) {
  // Joint0's UpVector target hangs on Joint1 (a cycle); its PreferredAxis target is free. After
  // the break the plane edge comes from PreferredAxis.
  ModelBuilder b;
  b.obj("up");
  b.obj("pref");
  b.chain_root().first_joint(0);
  b.joint(3.f).next(1).anim(b.group()
                                .constraint(Constraint::kUpVector, NodeList::kObj, 0)
                                .constraint(Constraint::kPreferredAxis, NodeList::kObj, 1));
  b.joint(4.f).effector(0).hang(0);
  b.effector();
  b.scene_chain_root(0);
  const File f = b.build();
  const Scene s(f, "f.niff");
  ASSERT_EQ(count_code(s, "constraint-cycle"), 1);
  const NodeId j0 = s.find({0, NodeList::kJoint, 0});
  EXPECT_EQ(state(s, j0, Constraint::kUpVector), SlotState::kCycleBroken);
  EXPECT_EQ(state(s, j0, Constraint::kPreferredAxis), SlotState::kActive);
  int plane = 0;
  for (const Dependency& d : s.dependencies())
    if (d.kind == EdgeKind::kPlane) {
      ++plane;
      EXPECT_EQ(d.from, 1u);
      EXPECT_EQ(d.slot, static_cast<int>(Constraint::kPreferredAxis));
    }
  EXPECT_EQ(plane, 1);
}

TEST(SceneDependencies, InactiveUpVectorFallsToPreferredAxisForThePlaneEdge) {
  ModelBuilder b;
  b.obj("pref");
  b.chain_root().first_joint(0);
  const u32 g0 = b.group()
                     .constraint(Constraint::kUpVector, NodeList::kObj, 7)  // out of range
                     .constraint(Constraint::kPreferredAxis, NodeList::kObj, 0);
  b.joint(3.f).next(1).anim(g0);
  b.joint(4.f).effector(0);
  b.effector();
  const File f = b.build();
  const Scene s(f, "f.niff");
  int plane = 0;
  for (const Dependency& d : s.dependencies())
    if (d.kind == EdgeKind::kPlane) {
      ++plane;
      EXPECT_EQ(d.slot, static_cast<int>(Constraint::kPreferredAxis));
    }
  EXPECT_EQ(plane, 1);
  EXPECT_EQ(count_code(s, "constraint-target-out-of-range"), 1);
}

TEST(SceneDependencies, EveryEdgeGoesToALaterLevelAndALaterPlaceInTheOrder) {
  ModelBuilder b;
  b.obj("root").chain_root(0);
  b.obj("kid").parent(0).anim(b.group().constraint(Constraint::kDirection, NodeList::kObj, 3));
  b.obj("up").anim(b.group().translation(0, 0, 5));
  b.obj("goal").anim(b.group().constraint(Constraint::kPosition, NodeList::kChainRoot, 0));
  b.obj("bb").anim(b.group().billboard(1, 4 /* itself: a one-member cycle */));
  b.chain_root().first_joint(0);
  b.joint(3.f).next(1).anim(b.group().constraint(Constraint::kUpVector, NodeList::kObj, 2));
  b.joint(4.f).effector(0);
  b.effector().hang(5).anim(b.group().constraint(Constraint::kPosition, NodeList::kObj, 3));
  b.obj("hand");
  const File f = b.build();
  const Scene s(f, "f.niff");
  std::vector<std::uint32_t> level(s.nodes().size()), place(s.nodes().size());
  for (std::uint32_t l = 0; l < s.levels().size(); ++l)
    for (NodeId v : s.levels()[l]) level[v] = l;
  for (std::uint32_t i = 0; i < s.order().size(); ++i) place[s.order()[i]] = i;
  ASSERT_EQ(s.order().size(), s.nodes().size());
  for (const Dependency& d : s.dependencies()) {
    EXPECT_LT(level[d.from], level[d.to]);
    EXPECT_LT(place[d.from], place[d.to]);
  }
  EXPECT_EQ(count_code(s, "constraint-cycle"), 1);  // the billboard's upper link to itself
  EXPECT_EQ(s.node(4).billboard.upper, kNoNode);
  EXPECT_EQ(s.node(4).billboard.lookat, 1u);
}

TEST(SceneDependencies, HierarchyAndBillboardCycleRemovesTheLookAtLinkThenTheUpperLink) {
  ModelBuilder b;
  b.obj("bb").anim(b.group().billboard(1, 1));  // looks at and up to its own child
  b.obj("child").parent(0);
  const File f = b.build();
  const Scene s(f, "f.niff");
  ASSERT_EQ(count_code(s, "constraint-cycle"), 1);
  EXPECT_TRUE(s.node(0).billboard.enabled);
  EXPECT_EQ(s.node(0).billboard.lookat, kNoNode);
  EXPECT_EQ(s.node(0).billboard.upper, kNoNode);
  EXPECT_EQ(order(s), (std::vector<NodeId>{0, 1}));
}

// ---- 100,000 nodes: iterative graph code --------------------------------------------------------

TEST(SceneDependencies, HundredThousandNodeChainBuilds) {
  constexpr u32 kN = 100000;
  ModelBuilder b;
  const u32 g = b.group().translation(1, 0, 0);
  for (u32 i = 0; i < kN; ++i) {
    auto o = b.obj().anim(g);
    if (i > 0) o.parent(i - 1);
  }
  const File f = b.build();
  const Scene s(f, "chain.niff");
  EXPECT_TRUE(s.diagnostics().empty());
  ASSERT_EQ(s.order().size(), kN);
  EXPECT_EQ(s.order().front(), 0u);
  EXPECT_EQ(s.order().back(), kN - 1);
  EXPECT_EQ(s.levels().size(), kN);
}

TEST(SceneDependencies, HundredThousandNodeConstraintCycleIsBroken) {
  constexpr u32 kN = 100000;
  ModelBuilder b;
  for (u32 i = 0; i < kN; ++i)
    b.obj().anim(b.group().constraint(Constraint::kPosition, NodeList::kObj, (i + 1) % kN));
  const File f = b.build();
  const Scene s(f, "ring.niff");
  EXPECT_EQ(count_code(s, "constraint-cycle"), 1);
  EXPECT_EQ(state(s, 0, Constraint::kPosition), SlotState::kCycleBroken);
  EXPECT_EQ(state(s, 1, Constraint::kPosition), SlotState::kActive);
  ASSERT_EQ(s.order().size(), kN);
  EXPECT_EQ(s.order().front(), 0u);  // Obj0 no longer depends on Obj1
  EXPECT_EQ(s.order().back(), 1u);
}

// ---- mixed scale modes (§8.10) ------------------------------------------------------------------

TEST(SceneDependencies, MixedScaleModesOncePerTopNode) {
  ModelBuilder b;
  // Hierarchy under Obj0: unique on Obj0, classical on its grandchild Obj2.
  b.obj("top").anim(b.group().unique_scale(2, 1, 1));
  b.obj("mid").parent(0);
  b.obj("low").parent(1).anim(b.group().classical_scale(1, 2, 1));
  b.obj("low2").parent(1).anim(b.group().niff1_static({0, 0, 0}));  // NIFF 1.0: classical
  // Hierarchy under Obj4: all unique (a scale of exactly 1 counts).
  b.obj("top2").anim(b.group().unique_scale(1, 1, 1));
  b.obj("kid2").parent(4).anim(b.group().constraint(Constraint::kUniqueScale, NodeList::kObj, 0));
  // Hierarchy under Obj6: classical scale overridden by UniqueScale counts as unique only.
  b.obj("top3").anim(b.group().unique_scale(1, 1, 1).classical_scale(2, 2, 2));
  const File f = b.build();
  const Scene s(f, "f.niff");
  ASSERT_EQ(count_code(s, "mixed-scale-modes"), 1);
  const Diagnostic* d = find_code(s, "mixed-scale-modes");
  EXPECT_EQ(d->path, "ObjList/Obj[0]");
  EXPECT_EQ(d->severity, Diagnostic::Severity::kWarning);
}

TEST(SceneDependencies, AJointUniqueScaleCountsOnlyWithMoreThanOneKey) {
  auto build = [](bool two_keys) {
    ModelBuilder b;
    b.obj("top").anim(b.group().classical_scale(1, 1, 1)).chain_root(0);
    b.chain_root().first_joint(0);
    auto g = b.group().unique_scale_key(0, {1, 1, 1});
    if (two_keys) g.unique_scale_key(10, {2, 1, 1});
    b.joint(1.f).anim(g).effector(0);
    b.effector();
    return b.build();
  };
  const File one = build(false), two = build(true);
  EXPECT_EQ(count_code(Scene(one, "f.niff"), "mixed-scale-modes"), 0);
  EXPECT_EQ(count_code(Scene(two, "f.niff"), "mixed-scale-modes"), 1);
}

}  // namespace
}  // namespace niff2
