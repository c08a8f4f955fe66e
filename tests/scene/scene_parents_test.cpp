// SEMANTICS.md §3 parent rules, §8.9 ChainRoot parents, §8.11 hierarchy cycles, §8.13 links.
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

const Diagnostic* find_code(const Scene& s, const std::string& code) {
  for (const Diagnostic& d : s.diagnostics())
    if (d.code == code) return &d;
  return nullptr;
}

NodeId obj(const Scene& s, u32 i, std::size_t file = 0) {
  return s.find({file, NodeList::kObj, i});
}

TEST(SceneParents, ParentLinkAloneParents) {
  ModelBuilder b;
  b.obj("a");
  b.obj("b").parent(0);
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_EQ(s.node(obj(s, 1)).parent, obj(s, 0));
  EXPECT_EQ(s.node(obj(s, 0)).parent, kNoNode);
  EXPECT_TRUE(s.diagnostics().empty());
}

TEST(SceneParents, ChildLinkBeatsParentLinkWithConflictWarning) {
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

TEST(SceneParents, AgreeingClaimsDoNotConflict) {
  ModelBuilder b;
  b.obj("a").child(1).lod(1);
  b.obj("b").parent(0);
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_EQ(s.node(obj(s, 1)).parent, obj(s, 0));
  EXPECT_EQ(count_code(s, "parent-conflict"), 0);
}

TEST(SceneParents, LodLinkParents) {
  ModelBuilder b;
  b.obj("a");
  b.obj("b").lod(0, 10.f);
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_EQ(s.node(obj(s, 0)).parent, obj(s, 1));
}

TEST(SceneParents, IkObjIndexBeatsChildLinks) {
  ModelBuilder b;
  b.obj("hung");
  b.obj("other").child(0);
  b.joint(1.f).hang(0);  // a Joint in no chain
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_EQ(s.node(obj(s, 0)).parent, s.find({0, NodeList::kJoint, 0}));
  EXPECT_EQ(count_code(s, "parent-conflict"), 1);
}

TEST(SceneParents, FirstClaimantInListAndIndexOrderWins) {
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

TEST(SceneParents, ChainRootParentsObjClaimsThenSceneList) {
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

TEST(SceneParents, LinksOutOfRangeAreErrorsAndIgnored) {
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

TEST(SceneParents, HierarchyCycleExcludesTheFile) {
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

TEST(SceneParents, HierarchyCycleThroughAnIkNode) {
  // Obj0 owns ChainRoot0, and ChainRoot0 hangs Obj0: each is the other's parent.
  ModelBuilder b;
  b.obj("a").chain_root(0);
  b.chain_root().hang(0);
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_FALSE(s.file_evaluated(0));
  EXPECT_EQ(count_code(s, "hierarchy-cycle"), 1);
}

TEST(SceneParents, SelfParentIsAHierarchyCycle) {
  ModelBuilder b;
  b.obj("a").child(0);
  const File f = b.build();
  const Scene s(f, "f.niff");
  EXPECT_FALSE(s.file_evaluated(0));
  EXPECT_EQ(count_code(s, "hierarchy-cycle"), 1);
}

TEST(SceneParents, NodeNamesAndFileBasenames) {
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

}  // namespace
}  // namespace niff2
