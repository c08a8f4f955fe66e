// Phase 1 of Scene::build (engine/scene/file_graph.cpp): one file's graph. Parents by SEMANTICS.md
// §3, ChainRoot parents §8.9, links §8.13, hierarchy cycles §8.11 (a 100,000-node ring: iterative
// graph code); IK chains §6 and §8.21.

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
using scene_test::id;
using scene_test::obj;

// ---- parents (§3, §8.9, §8.13) ------------------------------------------------------------------

TEST(SceneFileGraph, ParentLinkAloneParents) {
  ModelBuilder b;
  b.obj("a");
  b.obj("b").parent(0);
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_EQ(s.node(obj(s, 1)).parent, obj(s, 0));
  EXPECT_EQ(s.node(obj(s, 0)).parent, kNoNode);
  EXPECT_TRUE(s.diagnostics().empty());
}

TEST(SceneFileGraph, ChildLinkBeatsParentLinkWithConflictWarning) {
  ModelBuilder b;
  b.obj("a").child(1);   // rule 2 claims Obj1 for Obj0
  b.obj("b").parent(2);  // rule 3 claims Obj1 for Obj2
  b.obj("c");
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_EQ(s.node(obj(s, 1)).parent, obj(s, 0));
  ASSERT_EQ(count_code(s, "parent-conflict"), 1);
  const Diagnostic* d = find_code(s, "parent-conflict");
  EXPECT_EQ(d->severity, Diagnostic::Severity::kWarning);
  EXPECT_EQ(d->path, "ObjList/Obj[1]");
  EXPECT_EQ(d->file, 0u);
}

TEST(SceneFileGraph, AgreeingClaimsDoNotConflict) {
  ModelBuilder b;
  b.obj("a").child(1).lod(1);
  b.obj("b").parent(0);
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_EQ(s.node(obj(s, 1)).parent, obj(s, 0));
  EXPECT_EQ(count_code(s, "parent-conflict"), 0);
}

TEST(SceneFileGraph, LodLinkParents) {
  ModelBuilder b;
  b.obj("a");
  b.obj("b").lod(0, 10.f);
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_EQ(s.node(obj(s, 0)).parent, obj(s, 1));
}

TEST(SceneFileGraph, IkObjIndexBeatsChildLinks) {
  ModelBuilder b;
  b.obj("hung");
  b.obj("other").child(0);
  b.joint(1.f).hang(0);  // a Joint in no chain
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_EQ(s.node(obj(s, 0)).parent, s.find({0, NodeList::kJoint, 0}));
  EXPECT_EQ(count_code(s, "parent-conflict"), 1);
}

TEST(SceneFileGraph, FirstClaimantInListAndIndexOrderWins) {
  ModelBuilder b;
  b.obj("hung");
  b.chain_root().hang(0);  // ChainRoot[0]
  b.chain_root().hang(0);  // ChainRoot[1]
  b.effector().hang(0);    // Effector[0]: a later list
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_EQ(s.node(obj(s, 0)).parent, s.find({0, NodeList::kChainRoot, 0}));
  ASSERT_EQ(count_code(s, "parent-conflict"), 1);  // one warning per node
  const Diagnostic* d = find_code(s, "parent-conflict");
  EXPECT_NE(d->message.find("ChainRoot[1]"), std::string::npos) << d->message;
  EXPECT_NE(d->message.find("Effector[0]"), std::string::npos) << d->message;
}

TEST(SceneFileGraph, ChainRootParentsObjClaimsThenSceneList) {
  ModelBuilder b;
  b.obj("a");
  b.obj("b").chain_root(0);
  b.obj("c").chain_root(0);
  b.chain_root();  // ChainRoot[0]: claimed by Obj1, Obj2 and the SceneList
  b.chain_root();  // ChainRoot[1]: claimed by the SceneList only
  b.scene_chain_root(0).scene_chain_root(1);
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_EQ(s.node(s.find({0, NodeList::kChainRoot, 0})).parent, obj(s, 1));
  EXPECT_EQ(s.node(s.find({0, NodeList::kChainRoot, 1})).parent, kNoNode);
  ASSERT_EQ(count_code(s, "parent-conflict"), 1);
  const Diagnostic* d = find_code(s, "parent-conflict");
  EXPECT_EQ(d->path, "ChainRootList/ChainRoot[0]");
  EXPECT_NE(d->message.find("Obj[2]"), std::string::npos);
  EXPECT_NE(d->message.find("SceneList"), std::string::npos);
}

TEST(SceneFileGraph, LinksOutOfRangeAreErrorsAndIgnored) {
  ModelBuilder b;
  b.obj("a").child(7).parent(9).anim(4).chain_root(3);
  b.obj("b").lod(5);
  b.chain_root().hang(6).anim(8);
  b.scene_chain_root(2);
  const File f = b.build();
  const Scene s(f, "f.niff");
  // child, parent, anim, chain-root link of Obj0; LOD of Obj1; obj_index and anim of the
  // ChainRoot; the SceneList's chain-root link.
  EXPECT_EQ(count_code(s, "link-out-of-range"), 8);
  for (const Diagnostic& d : s.diagnostics()) {
    if (d.code == "link-out-of-range") {
      EXPECT_EQ(d.severity, Diagnostic::Severity::kError);
    }
  }
  EXPECT_EQ(s.node(obj(s, 0)).parent, kNoNode);
  EXPECT_EQ(s.node(obj(s, 0)).group, nullptr);
  EXPECT_EQ(s.node(s.find({0, NodeList::kChainRoot, 0})).group, nullptr);
  EXPECT_TRUE(s.file_evaluated(0));
}

// ---- hierarchy cycles (§8.11) -------------------------------------------------------------------

TEST(SceneFileGraph, HierarchyCycleExcludesTheFile) {
  ModelBuilder cyclic;
  cyclic.obj("a").parent(2);
  cyclic.obj("b").parent(0);
  cyclic.obj("c").parent(1);
  cyclic.obj("free");
  ModelBuilder good;
  good.obj("Target");
  const File f0 = cyclic.build(), f1 = good.build();
  const Scene s({{&f0, "cyclic.niff"}, {&f1, "good.niff"}});
  EXPECT_FALSE(s.file_evaluated(0));
  EXPECT_TRUE(s.file_evaluated(1));
  ASSERT_EQ(s.nodes().size(), 1u);  // only good.niff's Obj
  EXPECT_EQ(s.node(0).ref, (NodeRef{1, NodeList::kObj, 0}));
  EXPECT_EQ(obj(s, 3, 0), kNoNode);
  ASSERT_EQ(count_code(s, "hierarchy-cycle"), 1);
  const Diagnostic* d = find_code(s, "hierarchy-cycle");
  EXPECT_EQ(d->severity, Diagnostic::Severity::kError);
  EXPECT_EQ(d->file, 0u);
  EXPECT_EQ(d->path, "ObjList/Obj[0]");
  EXPECT_NE(d->message.find("Obj[0],Obj[1],Obj[2]"), std::string::npos) << d->message;
  EXPECT_TRUE(s.has_errors());
}

TEST(SceneFileGraph, HierarchyCycleThroughAnIkNode) {
  // Obj0 owns ChainRoot0, and ChainRoot0 hangs Obj0: each is the other's parent.
  ModelBuilder b;
  b.obj("a").chain_root(0);
  b.chain_root().hang(0);
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_FALSE(s.file_evaluated(0));
  EXPECT_EQ(count_code(s, "hierarchy-cycle"), 1);
}

TEST(SceneFileGraph, SelfParentIsAHierarchyCycle) {
  ModelBuilder b;
  b.obj("a").child(0);
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_FALSE(s.file_evaluated(0));
  EXPECT_EQ(count_code(s, "hierarchy-cycle"), 1);
}

TEST(SceneFileGraph, HundredThousandNodeHierarchyCycleIsFound) {
  constexpr u32 kN = 100000;
  ModelBuilder b;
  for (u32 i = 0; i < kN; ++i) b.obj().parent(i == 0 ? kN - 1 : i - 1);
  const File f = b.build();
  const Scene s(f, "ring.niff");
  EXPECT_FALSE(s.file_evaluated(0));
  EXPECT_EQ(count_code(s, "hierarchy-cycle"), 1);
}

// ---- IK chains (§6, §8.21) ----------------------------------------------------------------------

TEST(SceneFileGraph, TwoBoneChain) {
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

TEST(SceneFileGraph, OneJointChainIsAWarning) {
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

TEST(SceneFileGraph, Joint0JointIndexIsFollowedAndItsEffectorIgnored) {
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

TEST(SceneFileGraph, NoFirstJointIsBroken) {
  ModelBuilder b;
  b.chain_root();
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_TRUE(s.chains()[0].broken);
  EXPECT_EQ(count_code(s, "broken-chain"), 1);
  EXPECT_EQ(s.diagnostics()[0].severity, Diagnostic::Severity::kError);
}

TEST(SceneFileGraph, LinksThatDoNotReachAnEffectorBreakTheChain) {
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

TEST(SceneFileGraph, AThirdJointBreaksTheChainAndEverythingReachedTakesItsParentsFrame) {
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

TEST(SceneFileGraph, AJointClaimedTwiceStaysWithTheFirstChainRoot) {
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

TEST(SceneFileGraph, AnEffectorClaimedTwiceBreaksTheLaterChain) {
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

TEST(SceneFileGraph, JointsAndEffectorsInNoChainTakeTheRootFrame) {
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

TEST(SceneFileGraph, JointOutOfRangeBreaksTheChain) {
  ModelBuilder b;
  b.chain_root().first_joint(5);
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_TRUE(s.chains()[0].broken);
  EXPECT_EQ(count_code(s, "broken-chain"), 1);
}

}  // namespace
}  // namespace niff2
