// SEMANTICS.md §5 and §8.20: Kahn's order and its tie-break, levels, constraint cycles and their
// deterministic break; a 100,000-node chain (iterative graph code).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "model_builder.hpp"
#include "niff2/scene.hpp"

namespace niff2 {
namespace {

using content::ModelBuilder;

int count_code(const Scene& s, const std::string& code) {
  return static_cast<int>(std::count_if(s.diagnostics().begin(), s.diagnostics().end(),
                                        [&](const Diagnostic& d) { return d.code == code; }));
}

const Diagnostic* find_code(const Scene& s, const std::string& code) {
  for (const Diagnostic& d : s.diagnostics())
    if (d.code == code) return &d;
  return nullptr;
}

SlotState state(const Scene& s, NodeId n, Constraint c) {
  return s.node(n).constraints[static_cast<std::size_t>(c)].state;
}

std::vector<NodeId> order(const Scene& s) {
  return {s.order().begin(), s.order().end()};
}

TEST(SceneSchedule, KahnTieBreakByFileListIndex) {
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

TEST(SceneSchedule, FilesInLoadOrderAndCrossFileDependencies) {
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

TEST(SceneSchedule, ConstraintCycleIsReportedOnceAndBrokenDeterministically) {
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

TEST(SceneSchedule, SelfConstraintIsAOneMemberCycle) {
  ModelBuilder b;
  b.obj("o0").anim(b.group().constraint(Constraint::kOrientation, NodeList::kObj, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  ASSERT_EQ(count_code(s, "constraint-cycle"), 1);
  EXPECT_EQ(find_code(s, "constraint-cycle")->message.rfind("Obj[0]", 0), 0u);
  EXPECT_EQ(state(s, 0, Constraint::kOrientation), SlotState::kCycleBroken);
}

TEST(SceneSchedule, ConstraintOnADescendantIsACycle) {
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

TEST(SceneSchedule, TwoSeparateCyclesAreTwoReports) {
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

TEST(SceneSchedule, GoalEdgeCycleBreaksTheEffectorsPositionSlot) {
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

TEST(SceneSchedule, GoalEdgeCycleWithoutTheEffectorBreaksTheEffectorsPositionSlot) {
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

TEST(SceneSchedule, BrokenUpVectorPlaneFallsToPreferredAxis) {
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

TEST(SceneSchedule, EveryEdgeGoesToALaterLevelAndALaterPlaceInTheOrder) {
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

TEST(SceneSchedule, HierarchyAndBillboardCycleRemovesTheLookAtLinkThenTheUpperLink) {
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

TEST(SceneSchedule, HundredThousandNodeChainBuilds) {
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

TEST(SceneSchedule, HundredThousandNodeHierarchyCycleIsFound) {
  constexpr u32 kN = 100000;
  ModelBuilder b;
  for (u32 i = 0; i < kN; ++i) b.obj().parent(i == 0 ? kN - 1 : i - 1);
  const File f = b.build();
  const Scene s(f, "ring.niff");
  EXPECT_FALSE(s.file_evaluated(0));
  EXPECT_EQ(count_code(s, "hierarchy-cycle"), 1);
}

TEST(SceneSchedule, HundredThousandNodeConstraintCycleIsBroken) {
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

}  // namespace
}  // namespace niff2
