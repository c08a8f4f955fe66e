// Phase 3 of Scene::build (engine/scene/targets.cpp): constraint targets by SEMANTICS.md §4.3,
// §8.16, §8.18, §8.19, the §4.2 conflicts, the §8.6 billboard links.

#include <gtest/gtest.h>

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
using scene_test::slot;

TEST(SceneTargets, LocalTargetsOfEveryKind) {
  ModelBuilder b;
  b.obj("a").anim(b.group()
                      .constraint(Constraint::kPosition, NodeList::kChainRoot, 0)
                      .constraint(Constraint::kOrientation, NodeList::kJoint, 0)
                      .constraint(Constraint::kUniqueScale, NodeList::kEffector, 0));
  b.obj("b").anim(b.group().constraint(Constraint::kClassicalScale, NodeList::kObj, 0));
  b.chain_root();
  b.joint(1.f);
  b.effector();
  const File f = b.build();
  const Scene s(f, "f.niff");
  const NodeId a = s.find({0, NodeList::kObj, 0});
  EXPECT_EQ(slot(s, a, Constraint::kPosition).target, s.find({0, NodeList::kChainRoot, 0}));
  EXPECT_EQ(slot(s, a, Constraint::kOrientation).target, s.find({0, NodeList::kJoint, 0}));
  EXPECT_EQ(slot(s, a, Constraint::kUniqueScale).target, s.find({0, NodeList::kEffector, 0}));
  EXPECT_EQ(slot(s, 1, Constraint::kClassicalScale).target, a);
  EXPECT_TRUE(slot(s, a, Constraint::kPosition).active());
  EXPECT_EQ(slot(s, a, Constraint::kDirection).state, SlotState::kUnused);
  EXPECT_EQ(count_code(s, "broken-chain"), 1);  // the bare ChainRoot
  EXPECT_EQ(s.diagnostics().size(), 1u);
}

TEST(SceneTargets, MissingAndOutOfRangeTargets) {
  ModelBuilder b;
  const u32 g = b.group()
                    .constraint(Constraint::kOrientation, NodeList::kObj, 5)  // index
                    .constraint_raw(Constraint::kDirection, 0x00130000, 0)    // kind
                    .constraint_raw(Constraint::kUpVector, kNone, 0)          // half set
                    .external_raw(Constraint::kPreferredAxis, kNone, kNone)   // nothing
                    .external_raw(Constraint::kPosition, 0, kNone)            // one name
                    .external_raw(Constraint::kUniqueScale, 3, 4);            // past list
  b.obj("a").anim(g);
  const File f = b.build();
  const Scene s(f, "f.niff");
  const NodeId a = 0;
  EXPECT_EQ(slot(s, a, Constraint::kOrientation).state, SlotState::kOutOfRange);
  EXPECT_EQ(slot(s, a, Constraint::kDirection).state, SlotState::kOutOfRange);
  EXPECT_EQ(slot(s, a, Constraint::kUpVector).state, SlotState::kOutOfRange);
  EXPECT_EQ(slot(s, a, Constraint::kPreferredAxis).state, SlotState::kMissing);
  EXPECT_EQ(slot(s, a, Constraint::kPosition).state, SlotState::kMissing);
  EXPECT_EQ(slot(s, a, Constraint::kUniqueScale).state, SlotState::kOutOfRange);
  EXPECT_EQ(count_code(s, "constraint-target-out-of-range"), 4);
  EXPECT_EQ(count_code(s, "constraint-target-missing"), 2);
  const Diagnostic* d = find_code(s, "constraint-target-missing");
  EXPECT_EQ(d->path, "AnimList/AnimGroup[0]/PreferredAxisConstraint");
  EXPECT_EQ(d->severity, Diagnostic::Severity::kError);
  // Three aim bits: rotation-constraint-conflict is judged on the bits alone (§8.16).
  EXPECT_EQ(count_code(s, "rotation-constraint-conflict"), 1);
  EXPECT_TRUE(s.dependencies().empty());
}

TEST(SceneTargets, LocalTargetWinsOverExternalNames) {
  ModelBuilder b;
  b.obj("a");
  const u32 g = b.group().external(Constraint::kPosition, "other.niff", "x");
  b.group_at(g).raw().channels->targets[static_cast<std::size_t>(Constraint::kPosition)] =
      ConstraintTarget{tag::kObjList, 0};
  b.obj("b").anim(g);
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_TRUE(slot(s, 1, Constraint::kPosition).active());
  EXPECT_EQ(slot(s, 1, Constraint::kPosition).target, 0u);
  EXPECT_FALSE(slot(s, 1, Constraint::kPosition).external);
  EXPECT_TRUE(s.diagnostics().empty());
}

TEST(SceneTargets, ExternalTargetsResolveByBasenameAndObjName) {
  ModelBuilder a;
  a.obj("Mover").anim(a.group().external(Constraint::kPosition, "b.niff", "Target"));
  a.obj("Self").anim(a.group().external(Constraint::kOrientation, "a.niff", "Mover"));
  a.obj("Case").anim(a.group().external(Constraint::kPosition, "b.niff", "target"));
  a.obj("NoFile").anim(a.group().external(Constraint::kPosition, "c.niff", "Target"));
  ModelBuilder bb;
  bb.obj("Other");
  bb.obj("Target");
  bb.obj("Target");  // the first by index wins
  const File fa = a.build(), fb = bb.build();
  const Scene s({{&fa, "x/a.niff"}, {&fb, "/y/z/b.niff"}});
  const NodeId target = s.find({1, NodeList::kObj, 1});
  EXPECT_TRUE(slot(s, 0, Constraint::kPosition).active());
  EXPECT_TRUE(slot(s, 0, Constraint::kPosition).external);
  EXPECT_EQ(slot(s, 0, Constraint::kPosition).target, target);
  EXPECT_EQ(slot(s, 1, Constraint::kOrientation).target, s.find({0, NodeList::kObj, 0}));
  EXPECT_EQ(slot(s, 2, Constraint::kPosition).state, SlotState::kUnresolved);
  EXPECT_EQ(slot(s, 3, Constraint::kPosition).state, SlotState::kUnresolved);
  ASSERT_EQ(count_code(s, "external-unresolved"), 2);
  EXPECT_EQ(find_code(s, "external-unresolved")->severity, Diagnostic::Severity::kWarning);
  // The dependency crosses files.
  bool found = false;
  for (const Dependency& d : s.dependencies())
    if (d.kind == EdgeKind::kConstraint && d.from == target && d.to == 0) found = true;
  EXPECT_TRUE(found);
}

TEST(SceneTargets, AFileWithAHierarchyCycleIsNotLoadedForExternals) {
  ModelBuilder a;
  a.obj("Mover").anim(a.group().external(Constraint::kPosition, "b.niff", "Target"));
  ModelBuilder bad;
  bad.obj("Target").parent(0);  // its own parent
  ModelBuilder good;
  good.obj("Target");
  const File fa = a.build(), fbad = bad.build(), fgood = good.build();
  // The first b.niff has a cycle; the second one (same basename) is the first loaded one.
  const Scene s({{&fa, "a.niff"}, {&fbad, "one/b.niff"}, {&fgood, "two/b.niff"}});
  EXPECT_EQ(slot(s, 0, Constraint::kPosition).target, s.find({2, NodeList::kObj, 0}));
  const Scene s2({{&fa, "a.niff"}, {&fbad, "b.niff"}});
  EXPECT_EQ(slot(s2, 0, Constraint::kPosition).state, SlotState::kUnresolved);
}

TEST(SceneTargets, OrientationWithAnAimIsAConflict) {
  ModelBuilder b;
  b.obj("t");
  b.obj("a").anim(b.group()
                      .constraint(Constraint::kOrientation, NodeList::kObj, 0)
                      .constraint(Constraint::kPreferredAxis, NodeList::kObj, 0));
  b.obj("ok").anim(b.group()
                       .constraint(Constraint::kDirection, NodeList::kObj, 0)
                       .constraint(Constraint::kUpVector, NodeList::kObj, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  ASSERT_EQ(count_code(s, "rotation-constraint-conflict"), 1);
  EXPECT_EQ(find_code(s, "rotation-constraint-conflict")->path, "AnimList/AnimGroup[0]");
}

TEST(SceneTargets, BillboardLinksAreDependenciesOnTheNiff1PathOnly) {
  ModelBuilder b;
  b.obj("look");
  b.obj("up");
  b.obj("bb").anim(b.group().billboard(0, 1));
  b.obj("bad").anim(b.group().billboard(9, 1));
  // Channel path: the records are not used, nor the links.
  b.obj("chan").anim(b.group().billboard(0, 1).translation(1, 0, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_TRUE(s.node(2).billboard.enabled);
  EXPECT_EQ(s.node(2).billboard.lookat, 0u);
  EXPECT_EQ(s.node(2).billboard.upper, 1u);
  EXPECT_TRUE(s.node(3).billboard.enabled);
  EXPECT_EQ(s.node(3).billboard.lookat, kNoNode);
  EXPECT_FALSE(s.node(4).billboard.enabled);
  EXPECT_EQ(count_code(s, "constraint-target-out-of-range"), 1);
  int lookat = 0, upper = 0;
  for (const Dependency& d : s.dependencies()) {
    if (d.kind == EdgeKind::kBillboardLookat) ++lookat;
    if (d.kind == EdgeKind::kBillboardUpper) ++upper;
  }
  EXPECT_EQ(lookat, 1);
  EXPECT_EQ(upper, 2);
}

}  // namespace
}  // namespace niff2
