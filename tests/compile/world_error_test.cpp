// What lossy keys cost in world space (compile/world_error.hpp): a LossyScene's edits show in
// its own Scene only, and world_error_ratios measures them as §7 ratios per node; the expected
// ratios come from the hierarchy rule (§3) and the exact pose, not from the code under test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <vector>

#include "compile/world_error.hpp"
#include "crowd_rigs.hpp"
#include "generate.hpp"
#include "model_builder.hpp"
#include "niff2/reference.hpp"

namespace niff2::compiler {
namespace {

using content::ModelBuilder;

// The plain rig with 8 keys a channel at frames 0, 10, ..., 70; Obj i is node i.
File small_rig() {
  return crowd_rigs::make_plain_rig(7, 8, 70);
}

// Whether `node` is `ancestor` or hangs below it in the rig's skeleton.
bool in_subtree(u32 node, u32 ancestor) {
  const auto parents = crowd_rigs::skeleton_parents();
  for (u32 n = node; n != kNone; n = parents[n])
    if (n == ancestor) return true;
  return false;
}

TEST(CompileWorldError, CopyKeepsFilesNamesAndNodes) {
  const File rig = small_rig();
  const File demo = content::make_demo_file(5, 3);
  const Scene exact({{&rig, "rigs/rig.niff"}, {&demo, "demo.niff"}});
  const LossyScene lossy(exact);
  const Scene& copy = lossy.scene();
  ASSERT_EQ(copy.file_count(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(copy.file_name(i), exact.file_name(i));
    EXPECT_NE(&copy.file(i), &exact.file(i));
    EXPECT_EQ(copy.file(i), exact.file(i));
  }
  ASSERT_EQ(copy.nodes().size(), exact.nodes().size());
  for (NodeId id = 0; id < exact.nodes().size(); ++id)
    EXPECT_EQ(copy.node(id).ref, exact.node(id).ref);
  EXPECT_EQ(copy.diagnostics().size(), exact.diagnostics().size());
}

TEST(CompileWorldError, IdenticalCopyHasNoError) {
  // Random files cover IK, constraints, externals and the NIFF 1.0 path.
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    const File file = content::make_random_file(seed);
    const Scene exact(file, "random.niff");
    const LossyScene lossy(exact);
    const std::vector<double> frames = error_sample_frames(exact, 64);
    const std::vector<double> ratios = world_error_ratios(exact, lossy.scene(), frames);
    ASSERT_EQ(ratios.size(), exact.nodes().size()) << seed;
    for (double r : ratios) EXPECT_EQ(r, 0.0) << seed;
  }
  const File rig = small_rig();
  const Scene exact(rig, "rig.niff");
  const LossyScene lossy(exact);
  const std::vector<double> ratios =
      world_error_ratios(exact, lossy.scene(), error_sample_frames(exact, 1000));
  ASSERT_EQ(ratios.size(), crowd_rigs::kRigNodes);
  for (double r : ratios) EXPECT_EQ(r, 0.0);
}

TEST(CompileWorldError, EditsShowInTheCopyOnly) {
  const File rig = small_rig();
  const Scene exact(rig, "rig.niff");
  LossyScene lossy(exact);
  const NodeId node = 6;  // the first clavicle
  const LocalSpec exact_spec = node_spec(exact.node(node));
  const LocalSpec spec = lossy.spec(node);
  ASSERT_NE(spec.translation, nullptr);
  EXPECT_NE(spec.translation, exact_spec.translation);
  EXPECT_EQ(*spec.translation, *exact_spec.translation);
  EXPECT_NE(spec.group, exact_spec.group);
  // The exact scene's vectors are not ours to edit.
  EXPECT_THROW(lossy.mutable_keys(exact_spec.translation), std::invalid_argument);
  EXPECT_THROW(lossy.mutable_keys<3>(nullptr), std::invalid_argument);

  const auto exact_before = reference::evaluate(exact, 30.0);
  const auto lossy_before = reference::evaluate(lossy.scene(), 30.0);
  lossy.mutable_keys(spec.translation)[3].value[0] = 5.0f;
  const auto exact_after = reference::evaluate(exact, 30.0);
  const auto lossy_after = reference::evaluate(lossy.scene(), 30.0);
  EXPECT_EQ(exact_after[node].world, exact_before[node].world);
  EXPECT_EQ(lossy_before[node].world, exact_before[node].world);
  EXPECT_NE(lossy_after[node].world, lossy_before[node].world);
  EXPECT_EQ(rig, small_rig());  // the exact file is untouched
}

TEST(CompileWorldError, TranslationErrorMovesTheSubtree) {
  // §3: a child's position is its translation moved by the parent's whole world matrix W_p, so
  // δ on the x of node 6's translation moves node 6 and everything below it by Δ = δ·W_p[:, 0],
  // and nothing else. At key 3's frame (30) the channel is exactly key 3's value (§1).
  const File rig = small_rig();
  const Scene exact(rig, "rig.niff");
  LossyScene lossy(exact);
  const NodeId node = 6;
  const NodeId parent = exact.node(node).parent;
  ASSERT_EQ(parent, crowd_rigs::skeleton_parents()[node]);
  Vec3Key& key = lossy.mutable_keys(lossy.spec(node).translation)[3];
  ASSERT_EQ(key.key, 30u);
  const float before = key.value[0];
  key.value[0] = before + 0.01f;
  const double delta = static_cast<double>(float(key.value[0])) - before;
  ASSERT_GT(delta, 0.009);

  const std::vector<reference::NodePose> pose = reference::evaluate(exact, 30.0);
  const double frames[] = {30.0, 0.0};  // frame 0 lies in key 0's segment: no error there
  const std::vector<double> at_zero =
      world_error_ratios(exact, lossy.scene(), std::span(frames).subspan(1));
  const std::vector<double> ratios = world_error_ratios(exact, lossy.scene(), frames);
  ASSERT_EQ(ratios.size(), crowd_rigs::kRigNodes);
  std::size_t moved = 0;
  for (NodeId id = 0; id < ratios.size(); ++id) {
    EXPECT_EQ(at_zero[id], 0.0) << id;
    if (!in_subtree(id, node)) {
      EXPECT_EQ(ratios[id], 0.0) << id;
      continue;
    }
    ++moved;
    double expected = 0;
    for (int r = 0; r < 3; ++r) {
      const double shift = delta * pose[parent].world[r];
      const double position = pose[id].world[12 + r];
      expected = std::max(expected, std::abs(shift) / (1e-4 * std::max(1.0, std::abs(position))));
    }
    EXPECT_GT(expected, 10.0) << id;
    EXPECT_NEAR(ratios[id], expected, 1e-9 * expected) << id;
  }
  EXPECT_EQ(moved, 19u);  // the clavicle, upper arm, forearm, hand and 15 finger bones
}

TEST(CompileWorldError, RotationErrorGrowsWithDistance) {
  // A parent at the origin turning about z, 0 at frame 0; a child 3 units along its x axis.
  // An angle error δθ turns the parent's axes by δθ (ratio sin δθ / 1e-4 on an entry of about
  // 1) and moves the child by about 3·δθ where its y is 0 (ratio 3·sin δθ / 1e-4).
  ModelBuilder b;
  const u32 parent = b.obj("parent").anim(b.group().rotate_z_key(0, 0.0f).rotate_z_key(10, 1.0f));
  b.obj("child").parent(parent).anim(b.group().translation(3, 0, 0));
  const File file = b.build();
  const Scene exact(file, "turn.niff");
  LossyScene lossy(exact);
  const float dtheta = 1e-3f;
  lossy.mutable_keys(lossy.spec(0).angle[2])[0].value[0] = dtheta;
  const double frames[] = {0.0};
  const std::vector<double> ratios = world_error_ratios(exact, lossy.scene(), frames);
  ASSERT_EQ(ratios.size(), 2u);
  EXPECT_NEAR(ratios[0], std::sin(double{dtheta}) / 1e-4, 1e-6);
  EXPECT_NEAR(ratios[1], 3 * std::sin(double{dtheta}) / 1e-4, 1e-6);
  EXPECT_NEAR(ratios[1], 3 * double{dtheta} / 1e-4, 1e-5);  // r·δθ
  EXPECT_GT(ratios[1], 2.9 * ratios[0]);
}

TEST(CompileWorldError, RatioOfOneValue) {
  EXPECT_DOUBLE_EQ(world_error_ratio(1.5, 1.0), 5000.0);
  EXPECT_DOUBLE_EQ(world_error_ratio(0.5, 0.25), 2500.0);   // below 1: absolute
  EXPECT_DOUBLE_EQ(world_error_ratio(199.0, 200.0), 50.0);  // above 1: relative
  EXPECT_EQ(world_error_ratio(-2.0, -2.0), 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(world_error_ratio(nan, nan), 0.0);
  EXPECT_EQ(world_error_ratio(inf, inf), 0.0);
  EXPECT_EQ(world_error_ratio(nan, 1.0), kNonFiniteRatio);
  EXPECT_EQ(world_error_ratio(1.0, nan), kNonFiniteRatio);
  EXPECT_EQ(world_error_ratio(inf, 1.0), kNonFiniteRatio);
  EXPECT_EQ(world_error_ratio(1.0, -inf), kNonFiniteRatio);
  EXPECT_EQ(world_error_ratio(inf, -inf), kNonFiniteRatio);
  EXPECT_EQ(world_error_ratio(nan, inf), kNonFiniteRatio);
}

TEST(CompileWorldError, NonFiniteKeyFails) {
  const File rig = small_rig();
  const Scene exact(rig, "rig.niff");
  LossyScene lossy(exact);
  lossy.mutable_keys(lossy.spec(63).translation)[0].value[1] =
      std::numeric_limits<float>::quiet_NaN();  // a face bone: no children
  const double frames[] = {0.0};
  const std::vector<double> ratios = world_error_ratios(exact, lossy.scene(), frames);
  EXPECT_EQ(ratios[63], kNonFiniteRatio);
  EXPECT_EQ(ratios[62], 0.0);
}

TEST(CompileWorldError, ScenesMustHaveTheSameNodes) {
  const File rig = small_rig();
  const File demo = content::make_demo_file(5, 3);
  const Scene a(rig, "rig.niff");
  const Scene b(demo, "demo.niff");
  const double frames[] = {0.0};
  EXPECT_THROW(world_error_ratios(a, b, frames), std::invalid_argument);
  const auto poses = exact_poses(a, frames);
  EXPECT_THROW(world_error_ratios(poses, b, frames), std::invalid_argument);
  const double two_frames[] = {0.0, 1.0};
  EXPECT_THROW(world_error_ratios(poses, a, two_frames), std::invalid_argument);
}

// Key frames 0, 3, 9, 10 on channels that feed node specs, and keys that feed none.
File sample_frames_file() {
  ModelBuilder b;
  auto a = b.group();
  a.translation_key(0, {0, 0, 0}).translation_key(9, {1, 0, 0});
  a.rotate_x_key(3, 0.0f).rotate_x_key(9, 1.0f, interp::kHermite);
  b.obj("a").anim(a);
  auto s = b.group();
  s.unique_scale(2, 2, 2);                     // one key at frame 0 ...
  s.raw().channels->unique_scale[0].key = 10;  // ... moved to 10
  s.classical_scale_key(50, {3, 3, 3});        // UniqueScale wins (§2): not in the spec
  b.obj("s").parent(0).anim(s);
  auto t = b.group();
  t.translation_key(20, {0, 0, 1}).translation_key(5, {0, 0, 2});  // not increasing: absent (§1)
  b.obj("t").anim(t);
  b.obj("niff1").anim(b.group().niff1_key(0, {0, 0, 0}).niff1_key(100, {1, 0, 0}));  // §2.1
  return b.build();
}

TEST(CompileWorldError, SampleFramesAreKeysAndThirds) {
  const File file = sample_frames_file();
  const Scene scene(file, "frames.niff");
  const std::vector<double> expected = {0, 1, 2, 3, 5, 7, 9, 9 + 1.0 / 3, 9 + 2.0 / 3, 10};
  for (std::size_t limit : {10u, 11u, 1000u}) {
    const std::vector<double> frames = error_sample_frames(scene, limit);
    ASSERT_EQ(frames.size(), expected.size()) << limit;
    for (std::size_t i = 0; i < expected.size(); ++i)
      EXPECT_DOUBLE_EQ(frames[i], expected[i]) << limit << " " << i;
  }
  // Thinned: indices 0, 3, 6, 9 of the ten.
  const std::vector<double> four = error_sample_frames(scene, 4);
  ASSERT_EQ(four.size(), 4u);
  EXPECT_EQ(four[0], 0.0);
  EXPECT_EQ(four[1], 3.0);
  EXPECT_EQ(four[2], 9.0);
  EXPECT_EQ(four[3], 10.0);
  EXPECT_EQ(error_sample_frames(scene, 2), (std::vector<double>{0.0, 10.0}));
  EXPECT_EQ(error_sample_frames(scene, 1), (std::vector<double>{0.0}));
  EXPECT_TRUE(error_sample_frames(scene, 0).empty());
}

TEST(CompileWorldError, ThinningKeepsEndsAndLimit) {
  const File rig = small_rig();
  const Scene scene(rig, "rig.niff");
  const std::vector<double> all = error_sample_frames(scene, 1000);
  ASSERT_EQ(all.size(), 22u);  // keys 0, 10, ..., 70 and two thirds in each of 7 segments
  EXPECT_EQ(all.front(), 0.0);
  EXPECT_EQ(all.back(), 70.0);
  for (std::size_t limit = 2; limit < all.size(); ++limit) {
    const std::vector<double> thinned = error_sample_frames(scene, limit);
    ASSERT_EQ(thinned.size(), limit);
    EXPECT_EQ(thinned.front(), all.front()) << limit;
    EXPECT_EQ(thinned.back(), all.back()) << limit;
    EXPECT_TRUE(std::is_sorted(thinned.begin(), thinned.end())) << limit;
    EXPECT_EQ(std::adjacent_find(thinned.begin(), thinned.end()), thinned.end()) << limit;
    for (double f : thinned)
      EXPECT_TRUE(std::binary_search(all.begin(), all.end(), f)) << limit << " " << f;
  }
  const File empty = content::make_minimal_niff2();
  EXPECT_TRUE(error_sample_frames(Scene(empty, "empty.niff"), 8).empty());
}

}  // namespace
}  // namespace niff2::compiler
