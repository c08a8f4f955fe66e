// Level of detail (engine/scene/lod.cpp, niff2::lod_active_nodes and lod_distances; docs/lod.md):
// the selection rule on LMS-lod.niff and on generated files whose inactive subtrees hold a
// constraint target, an IK chain, an IK goal or a billboard link that an active node needs.
// Every expectation is worked out by hand from the file's structure (written next to it).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "engine_test_util.hpp"
#include "model_builder.hpp"
#include "niff2/scene.hpp"
#include "samples.hpp"

namespace niff2 {
namespace {

using content::ModelBuilder;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The nodes lod_active_nodes leaves out.
std::set<NodeId> inactive(const Scene& s, double d) {
  const std::vector<bool> a = lod_active_nodes(s, d);
  EXPECT_EQ(a.size(), s.nodes().size());
  std::set<NodeId> out;
  for (NodeId v = 0; v < a.size(); ++v)
    if (!a[v]) out.insert(v);
  return out;
}

std::set<NodeId> range(NodeId first, NodeId last) {  // [first, last]
  std::set<NodeId> out;
  for (NodeId v = first; v <= last; ++v) out.insert(v);
  return out;
}

// LMS-lod.niff: 18 Objs, one file, no chain (node i = Obj[i]). Obj[4] hangs on Obj[0] and has
// obj_lod_dist = {50, 200, 1e7}, obj_lod_link = {5, 9, 15}; the LOD subtrees are
//   5 → 6 → {7, 8}        9 → 10 → {11, 12, 13, 14}        15 → 16 → 17
// and Objs 0..4 are outside them (1, 2 and 3, the animated ones, are children of 0).
TEST(SceneLod, LmsLodSelectsOneSubtreeByDistance) {
  const auto dir = testlib::shared_dir();
  const auto path = dir ? *dir / "samples" / "LMS-lod.niff" : std::filesystem::path();
  const auto file = dir ? engine_test::load_file(path) : std::nullopt;
  if (!file) {
    if (engine_test::samples_required()) FAIL() << "no " << path << " (NIFF2_REQUIRE_SAMPLES=1)";
    GTEST_SKIP() << "no shared/samples/LMS-lod.niff (set NIFF2_SHARED_DIR)";
  }
  const Scene s(*file, "LMS-lod.niff");
  ASSERT_EQ(s.nodes().size(), 18u);
  const std::set<NodeId> lod0 = range(5, 8), lod1 = range(9, 14), lod2 = range(15, 17);
  auto both = [](std::set<NodeId> a, const std::set<NodeId>& b) {
    a.insert(b.begin(), b.end());
    return a;
  };
  const std::set<NodeId> all = both(both(lod0, lod1), lod2);
  EXPECT_EQ(inactive(s, 0), both(lod1, lod2));     // 0 < 50: LOD 0
  EXPECT_EQ(inactive(s, -5), both(lod1, lod2));    // below every distance: LOD 0
  EXPECT_EQ(inactive(s, 49.9), both(lod1, lod2));  // 49.9 < 50
  EXPECT_EQ(inactive(s, 50), both(lod0, lod2));    // 50 is not < 50; 50 < 200: LOD 1
  EXPECT_EQ(inactive(s, 199), both(lod0, lod2));
  EXPECT_EQ(inactive(s, 200), both(lod0, lod1));  // 200 < 1e7: LOD 2
  EXPECT_EQ(inactive(s, 9999999), both(lod0, lod1));
  EXPECT_EQ(inactive(s, 1e7), all);  // d >= every distance: no LOD child
  EXPECT_EQ(inactive(s, kInf), all);
  EXPECT_EQ(inactive(s, kNaN), all);
  EXPECT_EQ(lod_distances(s), (std::vector<double>{50, 200, 1e7}));
}

// Objs: 0 root; 1 plain (obj_child_link of root: never gated); 2 watcher (child of root, its
// UniqueScaleConstraint targets 7 when `watcher_needs_hand`); 3 near and 4 far (root's LOD links
// at 10 and 20); 5 near_leaf (child of near); 6 far_leaf and 8 goal (children of far); 7 hand
// (obj_index of Joint[1]: its parent is Joint[1], §3 rule 1). ChainRoot[0] = 9 on near
// (obj_chain_root_link), Joint[0] = 10, Joint[1] = 11, Effector[0] = 12 whose PositionConstraint
// (the IK goal) targets 8.
Scene lod_scene(File& storage, bool watcher_needs_hand) {
  ModelBuilder b;
  auto root = b.obj("root");
  b.obj("plain");
  auto watcher = b.obj("watcher");
  if (watcher_needs_hand)
    watcher.anim(b.group().constraint(Constraint::kUniqueScale, NodeList::kObj, 7));
  auto near = b.obj("near");
  auto far = b.obj("far");
  b.obj("near_leaf");
  b.obj("far_leaf");
  b.obj("hand");
  b.obj("goal");
  root.child(1).child(2).lod(3, 10).lod(4, 20);
  near.child(5).chain_root(0);
  far.child(6).child(8);
  b.chain_root().first_joint(0);
  b.joint(3.f).next(1);
  b.joint(4.f).effector(0).hang(7);
  b.effector().anim(b.group().constraint(Constraint::kPosition, NodeList::kObj, 8));
  storage = b.build();
  return Scene(storage, "lod.niff");
}

TEST(SceneLod, GeneratedFileStructure) {
  File f;
  const Scene s = lod_scene(f, true);
  ASSERT_EQ(s.nodes().size(), 13u);
  EXPECT_FALSE(s.has_errors());
  EXPECT_EQ(s.node(3).parent, 0u);
  EXPECT_EQ(s.node(4).parent, 0u);
  EXPECT_EQ(s.node(7).parent, 11u);    // hung on Joint[1]
  EXPECT_EQ(s.node(9).parent, 3u);     // ChainRoot on near
  ASSERT_NE(s.node(10).chain, kNone);  // Joint[0], Joint[1] and the Effector: ChainRoot 9's chain
  EXPECT_EQ(s.chains()[s.node(10).chain].chain_root, 9u);
  EXPECT_EQ(s.node(11).chain, s.node(10).chain);
  EXPECT_EQ(s.node(12).chain, s.node(10).chain);
  EXPECT_TRUE(s.node(2).constraints[static_cast<int>(Constraint::kUniqueScale)].active());
  EXPECT_TRUE(s.node(12).constraints[static_cast<int>(Constraint::kPosition)].active());
  EXPECT_EQ(lod_distances(s), (std::vector<double>{10, 20}));
}

TEST(SceneLod, InactiveSubtreesKeepWhatActiveNodesNeed) {
  File f;
  const Scene s = lod_scene(f, true);
  // d = 5: near (LOD 0). far's subtree {4, 6, 8} is gated, but the Effector (in near's chain)
  // needs its goal 8, and 8 its parent 4: only far_leaf 6 is left out.
  EXPECT_EQ(inactive(s, 5), (std::set<NodeId>{6}));
  EXPECT_EQ(inactive(s, -kInf), (std::set<NodeId>{6}));
  // d = 15: far (LOD 1). near's subtree {3, 5, 9, 10, 11, 12, 7} is gated; watcher needs hand 7,
  // 7 its parent Joint[1], which brings its whole chain 9..12, and ChainRoot 9 its parent near.
  // Only near_leaf 5 is left out.
  EXPECT_EQ(inactive(s, 10), (std::set<NodeId>{5}));
  EXPECT_EQ(inactive(s, 15), (std::set<NodeId>{5}));
  // d >= 20 or NaN: both gated. watcher brings 7 → chain → near as above, the Effector its goal 8
  // → far: the two leaves are left out.
  for (double d : {20.0, 25.0, 1e30, kInf, kNaN})
    EXPECT_EQ(inactive(s, d), (std::set<NodeId>{5, 6})) << d;
}

TEST(SceneLod, GatedChainFollowsItsChainRoot) {
  File f;
  const Scene s = lod_scene(f, false);  // nothing outside near needs the chain
  // d = 15: near's subtree, its ChainRoot, both Joints, the Effector and the Obj hung on Joint[1].
  EXPECT_EQ(inactive(s, 15), (std::set<NodeId>{3, 5, 7, 9, 10, 11, 12}));
  // d = 5: far's subtree, but the Effector's goal 8 and its parent 4.
  EXPECT_EQ(inactive(s, 5), (std::set<NodeId>{6}));
  // d = 30: every LOD subtree: {3, 5, 7, 9..12} and {4, 6, 8}.
  EXPECT_EQ(inactive(s, 30), (std::set<NodeId>{3, 4, 5, 6, 7, 8, 9, 10, 11, 12}));
}

// Objs: 0 root with LOD links 1 (at 10) and 2 (at 20); 3 look (child of 2), 4 up (child of 1);
// 5 bb (child of root) a NIFF 1.0 billboard looking at 3 with up 4.
TEST(SceneLod, BillboardLinksAreKept) {
  ModelBuilder b;
  auto root = b.obj("root");
  auto a = b.obj("a");
  auto c = b.obj("c");
  b.obj("look");
  b.obj("up");
  b.obj("bb").anim(b.group().billboard(3, 4));
  b.obj("a_leaf");  // 6, child of a
  root.lod(1, 10).lod(2, 20).child(5);
  c.child(3);
  a.child(4).child(6);
  const File f = b.build();
  const Scene s(f, "bb.niff");
  ASSERT_TRUE(s.node(5).billboard.enabled);
  ASSERT_EQ(s.node(5).billboard.lookat, 3u);
  ASSERT_EQ(s.node(5).billboard.upper, 4u);
  // d = 5: a (LOD 0); c's subtree {2, 3} is gated but look 3 is the billboard's: 3 and 2 kept.
  EXPECT_EQ(inactive(s, 5), (std::set<NodeId>{}));
  // d = 15: c; a's subtree {1, 4, 6}: up 4 kept with its parent 1, a_leaf 6 left out.
  EXPECT_EQ(inactive(s, 15), (std::set<NodeId>{6}));
  EXPECT_EQ(inactive(s, 50), (std::set<NodeId>{6}));
}

// Without LOD links every node is active at every distance; obj_child_link is not a LOD link.
TEST(SceneLod, NoLodLinksKeepEverything) {
  ModelBuilder b;
  auto root = b.obj("root");
  b.obj("child");
  root.child(1);
  const File f = b.build();
  const Scene s(f, "plain.niff");
  for (double d : {-1.0, 0.0, 1e9, kNaN}) EXPECT_TRUE(inactive(s, d).empty()) << d;
  EXPECT_TRUE(lod_distances(s).empty());
}

// A LOD link whose distance is NaN is never chosen (d < NaN is false), and the distances of one
// Obj are read in array order, not sorted: {30, 10} chooses LOD 0 for every d < 30.
TEST(SceneLod, ArrayOrderAndNaNDistances) {
  ModelBuilder b;
  auto root = b.obj("root");
  b.obj("first");
  b.obj("second");
  b.obj("never");
  root.lod(1, 30).lod(2, 10).lod(3, std::numeric_limits<float>::quiet_NaN());
  const File f = b.build();
  const Scene s(f, "order.niff");
  EXPECT_EQ(inactive(s, 5), (std::set<NodeId>{2, 3}));  // 5 < 30: LOD 0, though 5 < 10 too
  EXPECT_EQ(inactive(s, 29), (std::set<NodeId>{2, 3}));
  EXPECT_EQ(inactive(s, 30), (std::set<NodeId>{1, 2, 3}));  // none: 30 >= 30, 10; NaN
  EXPECT_EQ(lod_distances(s), (std::vector<double>{10, 30}));
}

}  // namespace
}  // namespace niff2
