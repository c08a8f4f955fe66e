// The Scene (engine/scene/scene.cpp): the phases that number and place the nodes (names, file
// basenames; §8.22, the slots of Joints and Effectors that are not IK inputs) and its interface.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "model_builder.hpp"
#include "niff2/scene.hpp"
#include "scene_test_util.hpp"

namespace niff2 {
namespace {

using content::ModelBuilder;
using scene_test::id;

TEST(Scene, NodeNamesAndFileBasenames) {
  ModelBuilder b;
  b.obj("Hips");
  b.obj();
  const File f = b.build();
  const Scene s(f, "/some/dir/walk.niff");
  EXPECT_EQ(s.file_basename(0), "walk.niff");
  EXPECT_EQ(s.file_name(0), "/some/dir/walk.niff");
  EXPECT_EQ(s.node(0).name, "Hips");
  EXPECT_EQ(s.node(1).name, "");
}

TEST(Scene, OnlyTheIkInputSlotsOfJointsAndEffectorsAreUsed) {
  ModelBuilder b;
  b.obj("target");
  b.chain_root().first_joint(0);
  const u32 g0 = b.group()
                     .constraint(Constraint::kUpVector, NodeList::kObj, 0)
                     .constraint(Constraint::kPosition, NodeList::kObj, 0);
  const u32 g1 = b.group().constraint(Constraint::kOrientation, NodeList::kObj, 0);
  const u32 ge = b.group()
                     .constraint(Constraint::kPosition, NodeList::kObj, 0)
                     .constraint(Constraint::kDirection, NodeList::kObj, 0);
  b.joint(3.f).next(1).anim(g0);
  b.joint(4.f).effector(0).anim(g1);
  b.effector().anim(ge);
  const File f = b.build();
  const Scene s(f, "f.niff");
  const IkChain& c = s.chains()[0];
  const auto state = [&](NodeId n, Constraint k) {
    return s.node(n).constraints[static_cast<std::size_t>(k)].state;
  };
  EXPECT_EQ(state(c.joint0, Constraint::kUpVector), SlotState::kActive);
  EXPECT_EQ(state(c.joint0, Constraint::kPosition), SlotState::kIgnored);
  EXPECT_EQ(state(c.joint1, Constraint::kOrientation), SlotState::kIgnored);
  EXPECT_EQ(state(c.effector, Constraint::kPosition), SlotState::kActive);
  EXPECT_EQ(state(c.effector, Constraint::kDirection), SlotState::kIgnored);

  // The goal edge (target → Joint0, owned by the Effector's position slot) and the plane edge.
  const NodeId target = id(s, NodeList::kObj, 0);
  int goal = 0, plane = 0;
  for (const Dependency& d : s.dependencies()) {
    if (d.kind == EdgeKind::kGoal) {
      ++goal;
      EXPECT_EQ(d.from, target);
      EXPECT_EQ(d.to, c.joint0);
      EXPECT_EQ(d.owner, c.effector);
      EXPECT_EQ(d.slot, static_cast<int>(Constraint::kPosition));
    }
    if (d.kind == EdgeKind::kPlane) {
      ++plane;
      EXPECT_EQ(d.from, target);
      EXPECT_EQ(d.to, c.joint0);
      EXPECT_EQ(d.slot, static_cast<int>(Constraint::kUpVector));
    }
    EXPECT_NE(d.kind, EdgeKind::kConstraint);  // no slot of an IK node makes a plain edge
  }
  EXPECT_EQ(goal, 1);
  EXPECT_EQ(plane, 1);
}

// docs/validation.md: the eight codes `niff2 validate` takes from the Scene; the Scene's other
// diagnostics (out-of-range links and constraint targets) are validate_file's too.
TEST(Scene, SceneOnlyCodesAreTheEightOfValidationMd) {
  for (const char* code :
       {"hierarchy-cycle", "constraint-cycle", "external-unresolved", "parent-conflict",
        "mixed-scale-modes", "one-joint-chain", "broken-chain", "rotation-constraint-conflict"})
    EXPECT_TRUE(is_scene_only_code(code)) << code;
  for (const char* code : {"link-out-of-range", "constraint-target-out-of-range",
                           "constraint-target-missing", "constraint-slot-unused", "bad-tag", ""})
    EXPECT_FALSE(is_scene_only_code(code)) << code;
}

TEST(Scene, FindNumbersTheListsInOrderAndMissesTheRest) {
  ModelBuilder b;
  b.obj("a");
  b.chain_root();
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_EQ(s.find({0, NodeList::kObj, 0}), 0u);
  EXPECT_EQ(s.find({0, NodeList::kChainRoot, 0}), 1u);   // after every Obj
  EXPECT_EQ(s.find({0, NodeList::kObj, 1}), kNoNode);    // past the list
  EXPECT_EQ(s.find({0, NodeList::kJoint, 0}), kNoNode);  // an empty list
  EXPECT_EQ(s.find({1, NodeList::kObj, 0}), kNoNode);    // no such file
}

}  // namespace
}  // namespace niff2
