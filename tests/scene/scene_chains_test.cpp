// SEMANTICS.md §6 and §8.21: IK chains in the Scene.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "model_builder.hpp"
#include "niff2/scene.hpp"

namespace niff2 {
namespace {

using content::ModelBuilder;

int count_code(const Scene& s, const std::string& code) {
  return static_cast<int>(std::count_if(s.diagnostics().begin(), s.diagnostics().end(),
                                        [&](const Diagnostic& d) { return d.code == code; }));
}

NodeId id(const Scene& s, NodeList l, u32 i) {
  return s.find({0, l, i});
}

TEST(SceneChains, TwoBoneChain) {
  ModelBuilder b;
  b.obj("parent").chain_root(0);
  b.chain_root("cr").first_joint(0);
  b.joint(3.f, "j0").next(1);
  b.joint(4.f, "j1").effector(0);
  b.effector("e");
  const File f = b.build();
  const Scene s(f, "f.niff");
  ASSERT_EQ(s.chains().size(), 1u);
  const IkChain& c = s.chains()[0];
  EXPECT_FALSE(c.broken);
  EXPECT_FALSE(c.one_joint);
  EXPECT_EQ(c.chain_root, id(s, NodeList::kChainRoot, 0));
  EXPECT_EQ(c.joint0, id(s, NodeList::kJoint, 0));
  EXPECT_EQ(c.joint1, id(s, NodeList::kJoint, 1));
  EXPECT_EQ(c.effector, id(s, NodeList::kEffector, 0));
  EXPECT_EQ(s.node(c.joint0).ik, IkMode::kJoint0);
  EXPECT_EQ(s.node(c.joint1).ik, IkMode::kJoint1);
  EXPECT_EQ(s.node(c.effector).ik, IkMode::kEffector);
  EXPECT_EQ(s.node(c.chain_root).parent, id(s, NodeList::kObj, 0));
  EXPECT_EQ(s.node(c.joint0).parent, c.chain_root);
  EXPECT_EQ(s.node(c.joint1).parent, c.joint0);
  EXPECT_EQ(s.node(c.effector).parent, c.joint1);
  EXPECT_TRUE(s.diagnostics().empty());
}

TEST(SceneChains, OneJointChainIsAWarning) {
  ModelBuilder b;
  b.chain_root().first_joint(0);
  b.joint(3.f).effector(0);
  b.effector();
  const File f = b.build();
  const Scene s(f, "f.niff");
  const IkChain& c = s.chains()[0];
  EXPECT_FALSE(c.broken);
  EXPECT_TRUE(c.one_joint);
  EXPECT_EQ(c.joint1, kNoNode);
  EXPECT_EQ(s.node(c.effector).parent, c.joint0);
  ASSERT_EQ(count_code(s, "one-joint-chain"), 1);
  EXPECT_EQ(s.diagnostics()[0].severity, Diagnostic::Severity::kWarning);
  EXPECT_EQ(s.diagnostics()[0].path, "ChainRootList/ChainRoot[0]");
}

TEST(SceneChains, Joint0JointIndexIsFollowedAndItsEffectorIgnored) {
  ModelBuilder b;
  b.chain_root().first_joint(0);
  b.joint(3.f).next(1).effector(1);  // effector_index ignored
  b.joint(4.f).effector(0);
  b.effector();
  b.effector();
  const File f = b.build();
  const Scene s(f, "f.niff");
  const IkChain& c = s.chains()[0];
  EXPECT_FALSE(c.broken);
  EXPECT_EQ(c.effector, id(s, NodeList::kEffector, 0));
  EXPECT_EQ(s.node(id(s, NodeList::kEffector, 1)).ik, IkMode::kRootFrame);
}

TEST(SceneChains, NoFirstJointIsBroken) {
  ModelBuilder b;
  b.chain_root();
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_TRUE(s.chains()[0].broken);
  EXPECT_EQ(count_code(s, "broken-chain"), 1);
  EXPECT_EQ(s.diagnostics()[0].severity, Diagnostic::Severity::kError);
}

TEST(SceneChains, LinksThatDoNotReachAnEffectorBreakTheChain) {
  ModelBuilder b;
  b.chain_root().first_joint(0);  // CR0 → J0 → J1 → (nothing)
  b.joint(3.f).next(1);
  b.joint(4.f);
  const File f = b.build();
  const Scene s(f, "f.niff");
  const IkChain& c = s.chains()[0];
  EXPECT_TRUE(c.broken);
  ASSERT_EQ(c.reached.size(), 2u);
  const NodeId j0 = id(s, NodeList::kJoint, 0), j1 = id(s, NodeList::kJoint, 1);
  EXPECT_EQ(s.node(j0).ik, IkMode::kParentFrame);
  EXPECT_EQ(s.node(j1).ik, IkMode::kParentFrame);
  EXPECT_EQ(s.node(j0).parent, id(s, NodeList::kChainRoot, 0));
  EXPECT_EQ(s.node(j1).parent, j0);
  EXPECT_EQ(count_code(s, "broken-chain"), 1);
}

TEST(SceneChains, AThirdJointBreaksTheChainAndEverythingReachedTakesItsParentsFrame) {
  ModelBuilder b;
  b.chain_root().first_joint(0);
  b.joint(1.f).next(1);
  b.joint(1.f).next(2);
  b.joint(1.f).effector(0);
  b.effector();
  const File f = b.build();
  const Scene s(f, "f.niff");
  const IkChain& c = s.chains()[0];
  EXPECT_TRUE(c.broken);
  ASSERT_EQ(c.reached.size(), 4u);
  for (NodeId r : c.reached) EXPECT_EQ(s.node(r).ik, IkMode::kParentFrame);
  EXPECT_EQ(s.node(id(s, NodeList::kEffector, 0)).parent, id(s, NodeList::kJoint, 2));
}

TEST(SceneChains, AJointClaimedTwiceStaysWithTheFirstChainRoot) {
  ModelBuilder b;
  b.chain_root().first_joint(0);  // CR0 → J0 → J1 → E0
  b.chain_root().first_joint(2);  // CR1 → J2 → J1 (claimed by CR0)
  b.joint(3.f).next(1);
  b.joint(4.f).effector(0);
  b.joint(5.f).next(1);
  b.effector();
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_FALSE(s.chains()[0].broken);
  EXPECT_TRUE(s.chains()[1].broken);
  EXPECT_EQ(s.node(id(s, NodeList::kJoint, 1)).ik, IkMode::kJoint1);
  EXPECT_EQ(s.node(id(s, NodeList::kJoint, 1)).chain, 0u);
  const NodeId j2 = id(s, NodeList::kJoint, 2);
  EXPECT_EQ(s.node(j2).ik, IkMode::kParentFrame);
  EXPECT_EQ(s.node(j2).parent, id(s, NodeList::kChainRoot, 1));
  EXPECT_EQ(count_code(s, "broken-chain"), 1);
}

TEST(SceneChains, AnEffectorClaimedTwiceBreaksTheLaterChain) {
  ModelBuilder b;
  b.chain_root().first_joint(0);
  b.chain_root().first_joint(1);
  b.joint(3.f).effector(0);
  b.joint(3.f).effector(0);
  b.effector();
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_FALSE(s.chains()[0].broken);
  EXPECT_TRUE(s.chains()[1].broken);
  EXPECT_EQ(count_code(s, "one-joint-chain"), 1);
  EXPECT_EQ(count_code(s, "broken-chain"), 1);
}

TEST(SceneChains, JointsAndEffectorsInNoChainTakeTheRootFrame) {
  ModelBuilder b;
  b.obj("hung");
  b.joint(1.f).hang(0);
  b.effector();
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_EQ(s.node(id(s, NodeList::kJoint, 0)).ik, IkMode::kRootFrame);
  EXPECT_EQ(s.node(id(s, NodeList::kEffector, 0)).ik, IkMode::kRootFrame);
  EXPECT_EQ(s.node(id(s, NodeList::kJoint, 0)).parent, kNoNode);
  EXPECT_EQ(s.node(id(s, NodeList::kObj, 0)).parent, id(s, NodeList::kJoint, 0));
}

TEST(SceneChains, JointOutOfRangeBreaksTheChain) {
  ModelBuilder b;
  b.chain_root().first_joint(5);
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_TRUE(s.chains()[0].broken);
  EXPECT_EQ(count_code(s, "broken-chain"), 1);
}

TEST(SceneChains, OnlyTheIkInputSlotsOfJointsAndEffectorsAreUsed) {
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

TEST(SceneChains, InactiveUpVectorFallsToPreferredAxisForThePlaneEdge) {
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

}  // namespace
}  // namespace niff2
