// engine/reference/evaluate.cpp: reference::evaluate through the Scene, one section a part of
// SEMANTICS.md it walks (each in a namespace of its own, with its own tolerance): §7 clips, §3
// hierarchy, §4 constraints (with §8.6 billboards, §5 cycle breaks, §4.3 external targets), §6 IK,
// and Nintendo's sample files. Expected values are worked out by hand in the comments.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "model_builder.hpp"
#include "niff2/io.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"
#include "samples.hpp"

namespace niff2 {
namespace {

// What the evaluate tests read of a pose: a world matrix column (the image of local axis c), a
// column of the rotation Q or of the linear part L.
using V = std::array<double, 3>;
const float kHalfPi = static_cast<float>(std::numbers::pi / 2);
V column(const reference::NodePose& p, int c) {
  const auto i = static_cast<std::size_t>(c) * 4;
  return {p.world[i], p.world[i + 1], p.world[i + 2]};
}
V rot(const reference::NodePose& p, int c) {
  const auto i = static_cast<std::size_t>(c) * 3;
  return {p.rotation[i], p.rotation[i + 1], p.rotation[i + 2]};
}
V lin(const reference::NodePose& p, int c) {
  const auto i = static_cast<std::size_t>(c) * 3;
  return {p.linear[i], p.linear[i + 1], p.linear[i + 2]};
}

// ==== clip =======================================================================================

// SEMANTICS.md §7: clip range per file and looped playback.
namespace clip {

using content::ModelBuilder;

TEST(EvaluateClip, RangeOverEveryKeyArray) {
  ModelBuilder b;
  b.group().translation_key(3, {0, 0, 0}).translation_key(7, {1, 0, 0});
  b.group().rotate_x_key(1, 0).rotate_x_key(12, 1);
  // A Joint's group and an array whose bit is clear count too.
  auto g = b.group().unique_scale_key(15, {1, 1, 1});
  g.raw().channels->use_animation_channel = 0;
  b.joint(1.f).anim(g);
  EXPECT_EQ(clip_range(b.build()), (ClipRange{1, 15}));
}

TEST(EvaluateClip, Niff1KeyRecordsAndFullGroups) {
  ModelBuilder key;
  key.group().niff1_key(2, {0, 0, 0}).niff1_key(20, {0, 0, 0});
  EXPECT_EQ(clip_range(key.build()), (ClipRange{2, 20}));
  ModelBuilder full;
  auto g = full.group();
  for (int i = 0; i < 5; ++i) g.niff1_full({0, 0, 0});
  EXPECT_EQ(clip_range(full.build()), (ClipRange{0, 4}));  // frames 0 … anim_num − 1
}

TEST(EvaluateClip, NoKeysGivesZeroZero) {
  ModelBuilder b;
  b.group().niff1_static({1, 2, 3});
  b.obj("x");
  EXPECT_EQ(clip_range(b.build()), (ClipRange{0, 0}));
}

TEST(EvaluateClip, WrapTime) {
  const ClipRange r{2, 12};
  EXPECT_DOUBLE_EQ(wrap_time(7.5, r), 7.5);
  EXPECT_DOUBLE_EQ(wrap_time(14, r), 4);   // 2 + (12 mod 10)
  EXPECT_DOUBLE_EQ(wrap_time(12, r), 2);   // the end maps to the start
  EXPECT_DOUBLE_EQ(wrap_time(0, r), 10);   // 2 + (−2 mod 10) = 2 + 8
  EXPECT_DOUBLE_EQ(wrap_time(-18, r), 2);  // −20 mod 10 = 0
  EXPECT_DOUBLE_EQ(wrap_time(33.25, r), 3.25);
  EXPECT_DOUBLE_EQ(wrap_time(9, ClipRange{5, 5}), 9);  // no period: unchanged
}

TEST(EvaluateClip, LoopedFramesWrapEachFileIntoItsOwnRange) {
  ModelBuilder a;
  a.obj("a").anim(a.group().translation_key(0, {0, 0, 0}).translation_key(10, {10, 0, 0}));
  ModelBuilder b;
  b.obj("b").anim(b.group().translation_key(0, {0, 0, 0}).translation_key(4, {4, 0, 0}));
  const File fa = a.build(), fb = b.build();
  const Scene s({{&fa, "a.niff"}, {&fb, "b.niff"}});
  const auto frames = reference::looped_frames(s, 13);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_DOUBLE_EQ(frames[0], 3);  // 13 mod 10
  EXPECT_DOUBLE_EQ(frames[1], 1);  // 13 mod 4
  const auto pose = reference::evaluate(s, frames);
  EXPECT_NEAR(pose[0].world[12], 3, 1e-9);
  EXPECT_NEAR(pose[1].world[12], 1, 1e-9);
}

}  // namespace clip

// ==== hierarchy ==================================================================================

// SEMANTICS.md §3 composition through reference::evaluate: unique vs classical scale (the worked
// example of niff2-semantics-research.md §2.3), identity defaults, NIFF 1.0 records, a
// 100,000-node chain. Expected numbers are worked out by hand in the comments.
namespace hierarchy {

using content::ModelBuilder;

constexpr double kTol = 1e-6;
const float kQuarterPi = static_cast<float>(std::numbers::pi / 4);

V translation(const reference::NodePose& p) {
  return {p.world[12], p.world[13], p.world[14]};
}

void expect_near(const V& got, const V& want, double tol = kTol) {
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(got[i], want[i], tol) << "component " << i;
}

double dot(const V& a, const V& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

TEST(EvaluateHierarchy, WorkedExampleClassicalScale) {
  // Parent t = 0, R = I, classical scale (2,1,1); child t = (1,0,0), R = Rz(90°).
  // W_p = diag(2,1,1); p_c = W_p·(1,0,0) = (2,0,0);
  // L_c = diag(2,1,1)·Rz(90°): X → (0,1,0), Y → (−2,0,0), Z → (0,0,1).
  ModelBuilder b;
  b.obj("parent").anim(b.group().classical_scale(2, 1, 1));
  b.obj("child").parent(0).anim(b.group().translation(1, 0, 0).rotate_z(kHalfPi));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_near(translation(pose[1]), {2, 0, 0});
  expect_near(column(pose[1], 0), {0, 1, 0});
  expect_near(column(pose[1], 1), {-2, 0, 0});
  expect_near(column(pose[1], 2), {0, 0, 1});
  expect_near(pose[1].classical_scale, {2, 1, 1});
  expect_near(pose[1].unique_scale, {1, 1, 1});
  EXPECT_EQ(pose[1].world[3], 0);
  EXPECT_EQ(pose[1].world[15], 1);
}

TEST(EvaluateHierarchy, WorkedExampleUniqueScale) {
  // Same with unique scale: L_c = Rz(90°), σ_c = (2,1,1), W_c = Rz(90°)·diag(2,1,1):
  // X → (0,2,0), Y → (−1,0,0), Z → (0,0,1); position (2,0,0).
  ModelBuilder b;
  b.obj("parent").anim(b.group().unique_scale(2, 1, 1));
  b.obj("child").parent(0).anim(b.group().translation(1, 0, 0).rotate_z(kHalfPi));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_near(translation(pose[1]), {2, 0, 0});
  expect_near(column(pose[1], 0), {0, 2, 0});
  expect_near(column(pose[1], 1), {-1, 0, 0});
  expect_near(column(pose[1], 2), {0, 0, 1});
  expect_near(pose[1].unique_scale, {2, 1, 1});
}

TEST(EvaluateHierarchy, WorkedExample45DegreesClassicalShearsUniqueDoesNot) {
  // Classical with Rz(45°): columns (√2, √2/2, 0) and (−√2, √2/2, 0), dot −1.5.
  const double r2 = std::sqrt(2.0);
  for (bool unique : {false, true}) {
    ModelBuilder b;
    auto pg = b.group();
    if (unique)
      pg.unique_scale(2, 1, 1);
    else
      pg.classical_scale(2, 1, 1);
    b.obj("parent").anim(pg);
    b.obj("child").parent(0).anim(b.group().translation(1, 0, 0).rotate_z(kQuarterPi));
    const File f = b.build();
    const Scene s(f, "f.niff");
    const auto pose = reference::evaluate(s, 0);
    if (unique) {
      // Rz(45°)·diag(2,1,1): (√2, √2, 0) and (−√2/2, √2/2, 0), orthogonal.
      expect_near(column(pose[1], 0), {r2, r2, 0});
      expect_near(column(pose[1], 1), {-r2 / 2, r2 / 2, 0});
      EXPECT_NEAR(dot(column(pose[1], 0), column(pose[1], 1)), 0, kTol);
    } else {
      expect_near(column(pose[1], 0), {r2, r2 / 2, 0});
      expect_near(column(pose[1], 1), {-r2, r2 / 2, 0});
      EXPECT_NEAR(dot(column(pose[1], 0), column(pose[1], 1)), -1.5, kTol);
    }
  }
}

TEST(EvaluateHierarchy, GrandchildOffsetGoesThroughTheFullParentMatrix) {
  // Root: t = (1,2,3), Rz(90°), unique (2,3,1). Child: t = (1,1,0).
  // p = (1,2,3) + Rz90·(2,3,0) = (1,2,3) + (−3,2,0) = (−2,4,3). Q = Rz90, σ = (2,3,1).
  ModelBuilder b;
  b.obj("root").anim(b.group().translation(1, 2, 3).rotate_z(kHalfPi).unique_scale(2, 3, 1));
  b.obj("child").parent(0).anim(b.group().translation(1, 1, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_near(translation(pose[1]), {-2, 4, 3});
  expect_near(pose[1].position, {-2, 4, 3});
  expect_near(column(pose[1], 0), {0, 2, 0});
  expect_near(column(pose[1], 1), {-3, 0, 0});
  expect_near({pose[1].rotation[0], pose[1].rotation[1], pose[1].rotation[2]}, {0, 1, 0});
}

TEST(EvaluateHierarchy, NoGroupIsIdentityAndJointsInNoChainTakeTheRootFrame) {
  ModelBuilder b;
  b.obj("parent").anim(b.group().translation(5, 0, 0));
  b.obj("plain").parent(0);  // no AnimGroup: at the parent's origin
  b.obj("hung").anim(b.group().translation(1, 2, 3));
  b.joint(2.f).hang(2).anim(b.group().translation(7, 7, 7));  // in no chain: root frame
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_near(translation(pose[1]), {5, 0, 0});
  expect_near(translation(pose[s.find({0, NodeList::kJoint, 0})]), {0, 0, 0});
  expect_near(translation(pose[2]), {1, 2, 3});
}

TEST(EvaluateHierarchy, Niff1StaticRecordsAreClassical) {
  // NIFF 1.0 STATIC: parent scale (2,1,1) is classical, so the child (Rz 90°) shears like the
  // classical worked example.
  ModelBuilder b;
  b.obj("parent").anim(b.group().niff1_static({0, 0, 0}, {0, 0, 0}, {2, 1, 1}));
  b.obj("child").parent(0).anim(b.group().niff1_static({1, 0, 0}, {0, 0, kHalfPi}));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_near(translation(pose[1]), {2, 0, 0});
  expect_near(column(pose[1], 1), {-2, 0, 0});
}

TEST(EvaluateHierarchy, FramesInterpolatePerFile) {
  // LINEAR translation key 0 → (0,0,0), key 10 → (10,0,0); frame 2.5 gives (2.5,0,0).
  ModelBuilder b;
  b.obj("m").anim(b.group().translation_key(0, {0, 0, 0}).translation_key(10, {10, 0, 0}));
  const File f = b.build();
  const Scene s({{&f, "a.niff"}, {&f, "b.niff"}});
  const double frames[2] = {2.5, 20};
  const auto pose = reference::evaluate(s, frames);
  expect_near(translation(pose[0]), {2.5, 0, 0});
  expect_near(translation(pose[1]), {10, 0, 0});  // clamped at the last key
}

TEST(EvaluateHierarchy, HundredThousandNodeChainEvaluates) {
  constexpr u32 kN = 100000;
  ModelBuilder b;
  const u32 g = b.group().translation(1, 0, 0);
  for (u32 i = 0; i < kN; ++i) {
    auto o = b.obj().anim(g);
    if (i > 0) o.parent(i - 1);
  }
  const File f = b.build();
  const Scene s(f, "chain.niff");
  const auto pose = reference::evaluate(s, 0);
  ASSERT_EQ(pose.size(), kN);
  // Obj i sits at (i + 1, 0, 0): integers, exact in double.
  EXPECT_EQ(pose[0].world[12], 1.0);
  EXPECT_EQ(pose[kN / 2].world[12], kN / 2 + 1.0);
  EXPECT_EQ(pose[kN - 1].world[12], static_cast<double>(kN));
}

}  // namespace hierarchy

// ==== constraints ================================================================================

// SEMANTICS.md §4 constraints, §8.6 billboards, §5 cycle breaks and §4.3 external targets,
// evaluated through the Scene. Every expected value is worked out by hand in the comments.
namespace constraints {

using content::ModelBuilder;

constexpr double kTol = 1e-6;
const double kR = 1 / std::sqrt(2.0);  // 1/√2

void expect_near(const V& got, const V& want, double tol = kTol) {
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(got[i], want[i], tol) << "component " << i;
}
void expect_rotation(const reference::NodePose& p, const V& x, const V& y, const V& z) {
  expect_near(rot(p, 0), x);
  expect_near(rot(p, 1), y);
  expect_near(rot(p, 2), z);
}

int count_code(const Scene& s, const std::string& code) {
  int n = 0;
  for (const Diagnostic& d : s.diagnostics()) n += d.code == code;
  return n;
}

// ---- position -----------------------------------------------------------------------------------

TEST(EvaluateConstraints, PositionReplacesTheOffsetAndChildrenFollow) {
  // Target at (1,2,3). The constrained node sits under a parent at (10,0,0) with its own
  // translation (5,5,5), both replaced: p = (1,2,3). Its child (1,0,0) lands at (2,2,3).
  ModelBuilder b;
  b.obj("target").anim(b.group().translation(1, 2, 3));
  b.obj("parent").anim(b.group().translation(10, 0, 0));
  b.obj("node").parent(1).anim(
      b.group().translation(5, 5, 5).constraint(Constraint::kPosition, NodeList::kObj, 0));
  b.obj("child").parent(2).anim(b.group().translation(1, 0, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_near(pose[2].position, {1, 2, 3});
  expect_near(pose[3].position, {2, 2, 3});
}

// ---- orientation --------------------------------------------------------------------------------

TEST(EvaluateConstraints, OrientationCopiesTheTargetRotationThenTheLocalRotation) {
  // Target Q_T = Rz(90°). Node under a parent rotated by Ry(1) (ignored by the constraint), with
  // its own RotateX(90°): Q = Rz90·Rx90. Rx90 columns: (1,0,0), (0,0,1), (0,−1,0); Rz90 maps
  // (x,y,z) → (−y,x,z): (0,1,0), (0,0,1), (1,0,0).
  ModelBuilder b;
  b.obj("target").anim(b.group().rotate_z(kHalfPi));
  b.obj("parent").anim(b.group().rotate_y(1.0f).translation(0, 0, 4));
  b.obj("node").parent(1).anim(
      b.group().rotate_x(kHalfPi).constraint(Constraint::kOrientation, NodeList::kObj, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_rotation(pose[2], {0, 1, 0}, {0, 0, 1}, {1, 0, 0});
  expect_near(pose[2].position, {0, 0, 4});
}

TEST(EvaluateConstraints, RotationConstraintDropsAncestorShearKeepsOwnClassicalScale) {
  // Parent classical (2,1,1). Node: t = (1,1,0), classical (1,3,1), Orientation → identity
  // target. p = diag(2,1,1)·(1,1,0) = (2,1,0); L = I·diag(1,3,1) (not diag(2,3,1));
  // κ = (2,1,1) ⊙ (1,3,1) = (2,3,1).
  ModelBuilder b;
  b.obj("target");
  b.obj("parent").anim(b.group().classical_scale(2, 1, 1));
  b.obj("node").parent(1).anim(b.group().translation(1, 1, 0).classical_scale(1, 3, 1).constraint(
      Constraint::kOrientation, NodeList::kObj, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_near(pose[2].position, {2, 1, 0});
  expect_near(column(pose[2], 0), {1, 0, 0});
  expect_near(column(pose[2], 1), {0, 3, 0});
  expect_near(column(pose[2], 2), {0, 0, 1});
  expect_near(pose[2].classical_scale, {2, 3, 1});
}

// ---- aim constraints ----------------------------------------------------------------------------

TEST(EvaluateConstraints, DirectionAloneUsesTheParentYAsReference) {
  // Node at the origin, target at (1,1,0): x = (1,1,0)/√2; y = GS(ŷ, x) = (−1,1,0)/√2;
  // z = x × y = (0,0,1): Rz(45°).
  ModelBuilder b;
  b.obj("target").anim(b.group().translation(1, 1, 0));
  b.obj("node").anim(b.group().constraint(Constraint::kDirection, NodeList::kObj, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_rotation(pose[1], {kR, kR, 0}, {-kR, kR, 0}, {0, 0, 1});
}

TEST(EvaluateConstraints, DirectionReferenceAxisComesFromTheParentRotation) {
  // Parent Rx(90°): Q_ref·ŷ = (0,0,1). x = (1,1,0)/√2; y = GS((0,0,1), x) = (0,0,1);
  // z = x × y = (1,−1,0)/√2.
  ModelBuilder b;
  b.obj("target").anim(b.group().translation(1, 1, 0));
  b.obj("parent").anim(b.group().rotate_x(kHalfPi));
  b.obj("node").parent(1).anim(b.group().constraint(Constraint::kDirection, NodeList::kObj, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_rotation(pose[2], {kR, kR, 0}, {0, 0, 1}, {kR, -kR, 0});
}

TEST(EvaluateConstraints, DirectionWithLocalRollIsPostMultiplied) {
  // R_cns = Rz(45°) (as above); RotateX(90°) → Q = Rz45·Rx90:
  // columns Rz45·(1,0,0) = (1,1,0)/√2, Rz45·(0,0,1) = (0,0,1), Rz45·(0,−1,0) = (1,−1,0)/√2.
  ModelBuilder b;
  b.obj("target").anim(b.group().translation(1, 1, 0));
  b.obj("node").anim(
      b.group().rotate_x(kHalfPi).constraint(Constraint::kDirection, NodeList::kObj, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_rotation(pose[1], {kR, kR, 0}, {0, 0, 1}, {kR, -kR, 0});
}

TEST(EvaluateConstraints, UpVectorAloneAimsY) {
  // Target at (1,0,0): y = x̂; z = GS(ẑ, y) = ẑ; x = y × z = (0,−1,0): Rz(−90°).
  ModelBuilder b;
  b.obj("target").anim(b.group().translation(1, 0, 0));
  b.obj("node").anim(b.group().constraint(Constraint::kUpVector, NodeList::kObj, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_rotation(pose[1], {0, -1, 0}, {1, 0, 0}, {0, 0, 1});
}

TEST(EvaluateConstraints, PreferredAxisAloneAimsZ) {
  // Target at (0,1,0): z = ŷ; x = GS(x̂, z) = x̂; y = z × x = (0,0,−1): Rx(−90°).
  ModelBuilder b;
  b.obj("target").anim(b.group().translation(0, 1, 0));
  b.obj("node").anim(b.group().constraint(Constraint::kPreferredAxis, NodeList::kObj, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_rotation(pose[1], {1, 0, 0}, {0, 0, -1}, {0, 1, 0});
}

TEST(EvaluateConstraints, AimPairs) {
  const double r10 = 1 / std::sqrt(10.0);
  // Each case: node at the origin; targets Obj0 and Obj1.
  {
    // Direction (0,0,2) + UpVector (3,1,0): x = ẑ, y = (3,1,0)/√10, z = x × y = (−1,3,0)/√10.
    ModelBuilder b;
    b.obj("dir").anim(b.group().translation(0, 0, 2));
    b.obj("up").anim(b.group().translation(3, 1, 0));
    b.obj("node").anim(b.group()
                           .constraint(Constraint::kDirection, NodeList::kObj, 0)
                           .constraint(Constraint::kUpVector, NodeList::kObj, 1));
    const File f = b.build();
    const Scene s(f, "f.niff");
    const auto pose = reference::evaluate(s, 0);
    expect_rotation(pose[2], {0, 0, 1}, {3 * r10, r10, 0}, {-r10, 3 * r10, 0});
    EXPECT_EQ(count_code(s, "rotation-constraint-conflict"), 0);
  }
  {
    // Direction (2,0,0) + PreferredAxis (0,5,5): x = x̂, z = (0,1,1)/√2, y = z × x = (0,1,−1)/√2.
    ModelBuilder b;
    b.obj("dir").anim(b.group().translation(2, 0, 0));
    b.obj("pref").anim(b.group().translation(0, 5, 5));
    b.obj("node").anim(b.group()
                           .constraint(Constraint::kDirection, NodeList::kObj, 0)
                           .constraint(Constraint::kPreferredAxis, NodeList::kObj, 1));
    const File f = b.build();
    const Scene s(f, "f.niff");
    const auto pose = reference::evaluate(s, 0);
    expect_rotation(pose[2], {1, 0, 0}, {0, kR, -kR}, {0, kR, kR});
  }
  {
    // UpVector (0,3,0) + PreferredAxis (1,0,1): y = ŷ, z = (1,0,1)/√2, x = y × z = (1,0,−1)/√2.
    ModelBuilder b;
    b.obj("up").anim(b.group().translation(0, 3, 0));
    b.obj("pref").anim(b.group().translation(1, 0, 1));
    b.obj("node").anim(b.group()
                           .constraint(Constraint::kUpVector, NodeList::kObj, 0)
                           .constraint(Constraint::kPreferredAxis, NodeList::kObj, 1));
    const File f = b.build();
    const Scene s(f, "f.niff");
    const auto pose = reference::evaluate(s, 0);
    expect_rotation(pose[2], {kR, 0, -kR}, {0, 1, 0}, {kR, 0, kR});
  }
}

TEST(EvaluateConstraints, ThreeAimsIgnoreThePreferredAxisAndReportAConflict) {
  // As Direction + UpVector above; the PreferredAxis target (9,9,9) must not matter.
  const double r10 = 1 / std::sqrt(10.0);
  ModelBuilder b;
  b.obj("dir").anim(b.group().translation(0, 0, 2));
  b.obj("up").anim(b.group().translation(3, 1, 0));
  b.obj("pref").anim(b.group().translation(9, 9, 9));
  b.obj("node").anim(b.group()
                         .constraint(Constraint::kDirection, NodeList::kObj, 0)
                         .constraint(Constraint::kUpVector, NodeList::kObj, 1)
                         .constraint(Constraint::kPreferredAxis, NodeList::kObj, 2));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_rotation(pose[3], {0, 0, 1}, {3 * r10, r10, 0}, {-r10, 3 * r10, 0});
  EXPECT_EQ(count_code(s, "rotation-constraint-conflict"), 1);
}

TEST(EvaluateConstraints, OrientationWinsOverAnAim) {
  ModelBuilder b;
  b.obj("orient").anim(b.group().rotate_z(kHalfPi));
  b.obj("dir").anim(b.group().translation(0, 0, 5));
  b.obj("node").anim(b.group()
                         .constraint(Constraint::kOrientation, NodeList::kObj, 0)
                         .constraint(Constraint::kDirection, NodeList::kObj, 1));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_rotation(pose[2], {0, 1, 0}, {-1, 0, 0}, {0, 0, 1});
  EXPECT_EQ(count_code(s, "rotation-constraint-conflict"), 1);
}

TEST(EvaluateConstraints, AnInactiveDirectionLetsUpVectorBePrimary) {
  // Direction's target is out of range; UpVector (1,0,0) alone: Rz(−90°) as above.
  ModelBuilder b;
  b.obj("up").anim(b.group().translation(1, 0, 0));
  b.obj("node").anim(b.group()
                         .constraint(Constraint::kDirection, NodeList::kObj, 9)
                         .constraint(Constraint::kUpVector, NodeList::kObj, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_rotation(pose[1], {0, -1, 0}, {1, 0, 0}, {0, 0, 1});
  EXPECT_EQ(count_code(s, "constraint-target-out-of-range"), 1);
  EXPECT_EQ(count_code(s, "rotation-constraint-conflict"), 0);
}

TEST(EvaluateConstraints, AimReadsThePositionAfterThePositionConstraint) {
  // Position → (4,0,0), Direction → (4,3,0): x = ŷ (from the constrained position, not from the
  // origin where the node would be); y = GS(ŷ, x) falls back to Q_ref·(third axis) = ẑ;
  // z = x × y = (1,0,0).
  ModelBuilder b;
  b.obj("pos").anim(b.group().translation(4, 0, 0));
  b.obj("dir").anim(b.group().translation(4, 3, 0));
  b.obj("node").anim(b.group()
                         .constraint(Constraint::kPosition, NodeList::kObj, 0)
                         .constraint(Constraint::kDirection, NodeList::kObj, 1));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_near(pose[2].position, {4, 0, 0});
  expect_rotation(pose[2], {0, 1, 0}, {0, 0, 1}, {1, 0, 0});
}

// ---- scale constraints --------------------------------------------------------------------------

TEST(EvaluateConstraints, UniqueScaleCopiesTheTargetsAccumulatedScale) {
  // Target σ = (2,3,4). Node under a parent with unique (5,5,5): σ = (2,3,4) instead of 5s.
  // Its child at t = (1,1,1) lands at W·t = σ ⊙ t = (2,3,4).
  ModelBuilder b;
  b.obj("target").anim(b.group().unique_scale(2, 3, 4));
  b.obj("parent").anim(b.group().unique_scale(5, 5, 5));
  b.obj("node").parent(1).anim(b.group().constraint(Constraint::kUniqueScale, NodeList::kObj, 0));
  b.obj("child").parent(2).anim(b.group().translation(1, 1, 1));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_near(pose[2].unique_scale, {2, 3, 4});
  expect_near(column(pose[2], 0), {2, 0, 0});
  expect_near(column(pose[2], 2), {0, 0, 4});
  expect_near(pose[3].position, {2, 3, 4});
}

TEST(EvaluateConstraints, ClassicalScaleSetsKappaToTheTargets) {
  // Target κ = (2,3,4). Parent classical (2,1,0.5). Node RotateZ(90°) + constraint:
  // c = (2,3,4) ⊘ (2,1,0.5) = (1,3,8); L = diag(2,1,0.5)·Rz90·diag(1,3,8):
  // Rz90·diag(1,3,8) columns (0,1,0), (−3,0,0), (0,0,8); then diag(2,1,0.5):
  // (0,1,0), (−6,0,0), (0,0,4). κ = (2,3,4).
  ModelBuilder b;
  b.obj("target").anim(b.group().classical_scale(2, 3, 4));
  b.obj("parent").anim(b.group().classical_scale(2, 1, 0.5f));
  b.obj("node").parent(1).anim(
      b.group().rotate_z(kHalfPi).constraint(Constraint::kClassicalScale, NodeList::kObj, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_near(lin(pose[2], 0), {0, 1, 0});
  expect_near(lin(pose[2], 1), {-6, 0, 0});
  expect_near(lin(pose[2], 2), {0, 0, 4});
  expect_near(pose[2].classical_scale, {2, 3, 4});
}

TEST(EvaluateConstraints, ClassicalScaleWithAZeroInTheParentsKappa) {
  // κ_p = (0,1,1): c = (0 [κ_p is 0], 3, 4); L = diag(0,1,1)·diag(0,3,4) = diag(0,3,4);
  // κ = κ_T = (2,3,4) (§8.14).
  ModelBuilder b;
  b.obj("target").anim(b.group().classical_scale(2, 3, 4));
  b.obj("parent").anim(b.group().classical_scale(0, 1, 1));
  b.obj("node").parent(1).anim(
      b.group().constraint(Constraint::kClassicalScale, NodeList::kObj, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_near(lin(pose[2], 0), {0, 0, 0});
  expect_near(lin(pose[2], 1), {0, 3, 0});
  expect_near(lin(pose[2], 2), {0, 0, 4});
  expect_near(pose[2].classical_scale, {2, 3, 4});
  for (double v : pose[2].world) EXPECT_TRUE(std::isfinite(v));
}

// ---- cycles, externals --------------------------------------------------------------------------

TEST(EvaluateConstraints, ABrokenCycleEvaluatesFromTheRemainingConstraints) {
  // Obj0: Direction → Obj1, Position → Obj2; Obj1: Position → Obj2; Obj2: Position → Obj0.
  // Both of Obj0's slots are broken (see SceneDependencies), so Obj0 stays at its own (1,2,3) with
  // no rotation; Obj2 copies Obj0, Obj1 copies Obj2.
  ModelBuilder b;
  b.obj("o0").anim(b.group()
                       .translation(1, 2, 3)
                       .constraint(Constraint::kDirection, NodeList::kObj, 1)
                       .constraint(Constraint::kPosition, NodeList::kObj, 2));
  b.obj("o1").anim(
      b.group().translation(7, 7, 7).constraint(Constraint::kPosition, NodeList::kObj, 2));
  b.obj("o2").anim(b.group().constraint(Constraint::kPosition, NodeList::kObj, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  for (int i = 0; i < 3; ++i) expect_near(pose[static_cast<std::size_t>(i)].position, {1, 2, 3});
  expect_rotation(pose[0], {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
}

TEST(EvaluateConstraints, ExternalTargetAcrossTwoFilesResolvedAndUnresolved) {
  ModelBuilder a;
  a.obj("Mover").anim(
      a.group().translation(9, 9, 9).external(Constraint::kPosition, "b.niff", "Target"));
  a.obj("Lost").anim(
      a.group().translation(5, 6, 7).external(Constraint::kPosition, "b.niff", "Missing"));
  ModelBuilder bb;
  bb.obj("Base").anim(bb.group().translation(1, 0, 0));
  bb.obj("Target").parent(0).anim(bb.group().translation(0, 2, 0));  // world (1,2,0)
  const File fa = a.build(), fb = bb.build();
  const Scene s({{&fa, "a.niff"}, {&fb, "dir/b.niff"}});
  const auto pose = reference::evaluate(s, 0);
  expect_near(pose[0].position, {1, 2, 0});
  expect_near(pose[1].position, {5, 6, 7});  // inactive: its own translation
  EXPECT_EQ(count_code(s, "external-unresolved"), 1);
}

// ---- billboards ---------------------------------------------------------------------------------

TEST(EvaluateConstraints, BillboardAimsZAtLookAtAndYAtUpper) {
  // Billboard under a parent at (1,0,0) rotated Ry(0.7) (ignored: a world frame). t = 0, so
  // p = (1,0,0). Look-at (1,5,0): z = ŷ. Upper (1,0,−3): y = GS((0,0,−3), z) = (0,0,−1);
  // x = y × z = (1,0,0). Q = [x̂, −ẑ, ŷ] = Rx(−90°).
  ModelBuilder b;
  b.obj("look").anim(b.group().translation(1, 5, 0));
  b.obj("up").anim(b.group().translation(1, 0, -3));
  b.obj("parent").anim(b.group().translation(1, 0, 0).rotate_y(0.7f));
  b.obj("bb").parent(2).anim(b.group().billboard(0, 1));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_near(pose[3].position, {1, 0, 0});
  expect_rotation(pose[3], {1, 0, 0}, {0, 0, -1}, {0, 1, 0});
  expect_near(column(pose[3], 1), {0, 0, -1});
}

TEST(EvaluateConstraints, BillboardWithoutUpperUsesRowZNone) {
  // Upper out of range: z = a, x = GS(Q_ref·x̂, z), y = z × x. Parent Rz(90°) → Q_ref·x̂ = ŷ.
  // Look-at at (0,0,5) from the origin: z = ẑ; x = ŷ; y = ẑ × ŷ = (−1,0,0).
  ModelBuilder b;
  b.obj("look").anim(b.group().translation(0, 0, 5));
  b.obj("parent").anim(b.group().rotate_z(kHalfPi));
  b.obj("bb").parent(1).anim(b.group().billboard(0, 77));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_rotation(pose[2], {0, 1, 0}, {-1, 0, 0}, {0, 0, 1});
  EXPECT_EQ(count_code(s, "constraint-target-out-of-range"), 1);
}

TEST(EvaluateConstraints, ARotationConstraintWinsOverTheBillboard) {
  ModelBuilder b;
  b.obj("look").anim(b.group().translation(0, 5, 0));
  b.obj("orient").anim(b.group().rotate_z(kHalfPi));
  auto g = b.group().billboard(0, kNone);
  g.raw().channels->use_animation_channel = constraint_bit(Constraint::kOrientation);
  g.raw().channels->targets[0] = ConstraintTarget{tag::kObjList, 1};
  b.obj("bb").anim(g);
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  expect_rotation(pose[2], {0, 1, 0}, {-1, 0, 0}, {0, 0, 1});
}

}  // namespace constraints

// ==== ik =========================================================================================

// SEMANTICS.md §6 IK through the Scene: a 3-4-5 triangle (ChainRoot, two Joints, Effector) UP and
// DOWN, goal and plane sources, bone scaling, one-joint and broken chains, hung Objs.
//
// The 3-4-5 numbers: a = 3, b = 4, d = 5. cos α = (9 + 25 − 16)/30 = 0.6, sin α = 0.8, so
// x = 1.8, h = 2.4. cos γ = (9 + 16 − 25)/24 = 0: γ = β = 90°. With X̂ = x̂, Ŷ = ŷ, Ẑ = ẑ:
//   UP   (s = +1): knee k = (1.8, −2.4, 0), X0 = (0.6, −0.8, 0), Y0 = Ẑ×X0 = (0.8, 0.6, 0),
//                  X1 = cos β·X0 + sin β·Y0 = (0.8, 0.6, 0), Y1 = Ẑ×X1 = (−0.6, 0.8, 0).
//   DOWN (s = −1): k = (1.8, 2.4, 0), X0 = (0.6, 0.8, 0), Y0 = (−0.8, 0.6, 0),
//                  X1 = −Y0 = (0.8, −0.6, 0), Y1 = (0.6, 0.8, 0).
// Tip q = k + 4·X1 = (5, 0, 0) in both.
namespace ik {

using content::F3;
using content::ModelBuilder;

constexpr double kTol = 1e-5;  // inputs are floats

void expect_near(const V& got, const V& want, double tol = kTol) {
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(got[i], want[i], tol) << "component " << i;
}
V plus(const V& a, const V& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}

struct Chain {
  ModelBuilder b;
  u32 parent = 0, cr = 0, j0 = 0, j1 = 0, e = 0;
  u32 j0_group = 0, e_group = 0;
};

// Obj "parent" (translation t) → ChainRoot → Joint0 (3) → Joint1 (4) → Effector, the Effector's
// group keyed at `goal`.
Chain make_chain(F3 root, F3 goal, bool down) {
  Chain c;
  c.parent = c.b.obj("parent").anim(c.b.group().translation(root[0], root[1], root[2]));
  c.cr = c.b.chain_root("cr").first_joint(0);
  c.b.obj_at(c.parent).chain_root(c.cr);
  c.j0_group = c.b.group("j0");
  auto j0 = c.b.joint(3.f, "j0").next(1).anim(c.j0_group);
  if (down) j0.down();
  c.j0 = j0;
  c.j1 = c.b.joint(4.f, "j1").effector(0).second().down();  // Joint1's flag is not read
  c.e_group = c.b.group("e").translation(goal[0], goal[1], goal[2]);
  c.e = c.b.effector("e").anim(c.e_group);
  return c;
}

struct Ids {
  NodeId cr, j0, j1, e;
};
Ids ids(const Scene& s) {
  return {s.find({0, NodeList::kChainRoot, 0}), s.find({0, NodeList::kJoint, 0}),
          s.find({0, NodeList::kJoint, 1}), s.find({0, NodeList::kEffector, 0})};
}

TEST(EvaluateIk, ThreeFourFiveUp) {
  Chain c = make_chain({1, 2, 3}, {6, 2, 3}, false);  // root moved to (1,2,3): same triangle
  const File f = c.b.build();
  const Scene s(f, "f.niff");
  EXPECT_TRUE(s.diagnostics().empty());
  const auto pose = reference::evaluate(s, 0);
  const Ids n = ids(s);
  const V root{1, 2, 3};
  expect_near(pose[n.cr].position, root);
  expect_near(pose[n.j0].position, root);
  expect_near(rot(pose[n.j0], 0), {0.6, -0.8, 0});
  expect_near(rot(pose[n.j0], 1), {0.8, 0.6, 0});
  expect_near(rot(pose[n.j0], 2), {0, 0, 1});
  expect_near(pose[n.j1].position, plus(root, {1.8, -2.4, 0}));
  expect_near(rot(pose[n.j1], 0), {0.8, 0.6, 0});
  expect_near(rot(pose[n.j1], 1), {-0.6, 0.8, 0});
  expect_near(pose[n.e].position, plus(root, {5, 0, 0}));
  expect_near(rot(pose[n.e], 0), {0.8, 0.6, 0});
  expect_near(column(pose[n.j1], 0), {0.8, 0.6, 0});  // σ = 1: W's columns are R1's
}

TEST(EvaluateIk, ThreeFourFiveDown) {
  Chain c = make_chain({0, 0, 0}, {5, 0, 0}, true);
  const File f = c.b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  const Ids n = ids(s);
  expect_near(rot(pose[n.j0], 0), {0.6, 0.8, 0});
  expect_near(rot(pose[n.j0], 1), {-0.8, 0.6, 0});
  expect_near(pose[n.j1].position, {1.8, 2.4, 0});
  expect_near(rot(pose[n.j1], 0), {0.8, -0.6, 0});
  expect_near(rot(pose[n.j1], 1), {0.6, 0.8, 0});
  expect_near(pose[n.e].position, {5, 0, 0});
}

TEST(EvaluateIk, HungObjsFollowTheirIkNodes) {
  // On Joint1 at (4,0,0): k + R1·(4,0,0) = (1.8,−2.4,0) + (3.2,2.4,0) = (5,0,0).
  // The Effector has RotateZ(90°): Q_E = R1·Rz90; an Obj at (0,1,0) on it lands at
  // q + R1·(−1,0,0) = (5,0,0) − (0.8,0.6,0) = (4.2,−0.6,0).
  Chain c = make_chain({0, 0, 0}, {5, 0, 0}, false);
  c.b.group_at(c.e_group).rotate_z(kHalfPi);
  const u32 on_j1 = c.b.obj("on_j1").anim(c.b.group().translation(4, 0, 0));
  const u32 on_e = c.b.obj("on_e").anim(c.b.group().translation(0, 1, 0));
  c.b.joint_at(c.j1).hang(on_j1);
  c.b.effector_at(c.e).hang(on_e);
  const File f = c.b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  const Ids n = ids(s);
  expect_near(pose[on_j1].position, {5, 0, 0});
  expect_near(pose[on_e].position, {4.2, -0.6, 0});
  expect_near(rot(pose[n.e], 0), {-0.6, 0.8, 0});  // R1·Rz90·x̂ = Y1
  expect_near(pose[n.e].position, {5, 0, 0});      // the tip, not rotated
}

TEST(EvaluateIk, ChainRootRotationTiltsTheRootZPlane) {
  // ChainRoot Rx(90°): Q_C·ẑ = (0,−1,0) = Ẑ, Ŷ = Ẑ × x̂ = (0,0,1). UP: k = 1.8x̂ − 2.4Ŷ =
  // (1.8,0,−2.4); X0 = (0.6,0,−0.8), Y0 = Ẑ × X0 = (0.8,0,0.6).
  Chain c = make_chain({0, 0, 0}, {5, 0, 0}, false);
  c.b.chain_root_at(c.cr).anim(c.b.group().rotate_x(kHalfPi));
  const File f = c.b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  const Ids n = ids(s);
  expect_near(pose[n.j1].position, {1.8, 0, -2.4});
  expect_near(rot(pose[n.j0], 0), {0.6, 0, -0.8});
  expect_near(rot(pose[n.j0], 1), {0.8, 0, 0.6});
  expect_near(rot(pose[n.j0], 2), {0, -1, 0});
  expect_near(pose[n.e].position, {5, 0, 0});
}

TEST(EvaluateIk, GoalFromTheEffectorsPositionConstraint) {
  // Goal Obj at (0,5,0); the Effector's own translation (100,0,0) is not used. X̂ = ŷ,
  // Ẑ = GS(ẑ, ŷ) = ẑ, Ŷ = ẑ × ŷ = (−1,0,0). UP: k = 1.8ŷ − 2.4·(−1,0,0) = (2.4,1.8,0).
  Chain c = make_chain({0, 0, 0}, {100, 0, 0}, false);
  const u32 goal = c.b.obj("goal").anim(c.b.group().translation(0, 5, 0));
  c.b.group_at(c.e_group).constraint(Constraint::kPosition, NodeList::kObj, goal);
  const File f = c.b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  const Ids n = ids(s);
  expect_near(pose[n.j1].position, {2.4, 1.8, 0});
  expect_near(pose[n.e].position, {0, 5, 0});
}

TEST(EvaluateIk, AGoalTargetRemovedByACycleLeavesTheEffectorsTranslation) {
  // The goal Obj hangs on Joint0 (a cycle through the goal edge): the Effector's position slot
  // is broken, and its own translation (5,0,0) is the goal: the plain 3-4-5 UP solution.
  Chain c = make_chain({0, 0, 0}, {5, 0, 0}, false);
  const u32 goal = c.b.obj("goal").anim(c.b.group().translation(0, 3, 0));
  c.b.joint_at(c.j0).hang(goal);
  c.b.group_at(c.e_group).constraint(Constraint::kPosition, NodeList::kObj, goal);
  const File f = c.b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  const Ids n = ids(s);
  expect_near(pose[n.j1].position, {1.8, -2.4, 0});
  expect_near(pose[n.e].position, {5, 0, 0});
  // The goal Obj itself hangs on Joint0: p = R0·(0,3,0) = 3·Y0 = (2.4, 1.8, 0).
  expect_near(pose[goal].position, {2.4, 1.8, 0});
}

TEST(EvaluateIk, UpVectorPlane) {
  // UpVector target (0,0,7): Ŷb = GS((0,0,7), x̂) = ẑ, Ẑb = x̂ × ẑ = (0,−1,0), Ŷ = (0,0,1).
  // UP: k = (1.8, 0, −2.4) (the knee away from the up object).
  Chain c = make_chain({0, 0, 0}, {5, 0, 0}, false);
  const u32 up = c.b.obj("up").anim(c.b.group().translation(0, 0, 7));
  c.b.group_at(c.j0_group).constraint(Constraint::kUpVector, NodeList::kObj, up);
  const File f = c.b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  const Ids n = ids(s);
  expect_near(pose[n.j1].position, {1.8, 0, -2.4});
  expect_near(rot(pose[n.j0], 2), {0, -1, 0});
}

TEST(EvaluateIk, PreferredAxisPlane) {
  // PreferredAxis target (0,7,0): Ẑb = GS((0,7,0), x̂) = ŷ, Ŷb = ŷ × x̂ = (0,0,−1).
  // UP: k = 1.8x̂ − 2.4·(0,0,−1) = (1.8, 0, 2.4).
  Chain c = make_chain({0, 0, 0}, {5, 0, 0}, false);
  const u32 pref = c.b.obj("pref").anim(c.b.group().translation(0, 7, 0));
  c.b.group_at(c.j0_group).constraint(Constraint::kPreferredAxis, NodeList::kObj, pref);
  const File f = c.b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  const Ids n = ids(s);
  expect_near(pose[n.j1].position, {1.8, 0, 2.4});
  expect_near(rot(pose[n.j0], 2), {0, 1, 0});
}

TEST(EvaluateIk, BoneLengthsScaleOnlyWithAnimatedJointUniqueScale) {
  // Joint0 length 1.5 with a two-key UniqueScale (2,1,1): a = 3. Joint1 length 4 with a one-key
  // UniqueScale (10,1,1): ignored, b = 4. Joint channels (translation, rotation) are ignored.
  // ChainRoot unique scale (3,3,3) does not stretch the bones: the 3-4-5 triangle again.
  // σ_J0 = (3,3,3) ⊙ (2,1,1) = (6,3,3): W_J0 column 0 = 6·X0 = (3.6,−4.8,0).
  Chain c = make_chain({0, 0, 0}, {5, 0, 0}, false);
  c.b.joint_at(c.j0).raw().length = Float32(1.5f);
  c.b.group_at(c.j0_group)
      .unique_scale_key(0, {2, 1, 1})
      .unique_scale_key(10, {2, 1, 1})
      .translation(100, 0, 0)
      .rotate_z(1.0f);
  c.b.joint_at(c.j1).anim(c.b.group().unique_scale(10, 1, 1).translation(3, 3, 3));
  c.b.chain_root_at(c.cr).anim(c.b.group().unique_scale(3, 3, 3));
  const File f = c.b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  const Ids n = ids(s);
  expect_near(pose[n.j1].position, {1.8, -2.4, 0});
  expect_near(pose[n.e].position, {5, 0, 0});
  expect_near(pose[n.j0].unique_scale, {6, 3, 3});
  expect_near(column(pose[n.j0], 0), {3.6, -4.8, 0});
  expect_near(pose[n.j1].unique_scale, {6, 3, 3});
}

TEST(EvaluateIk, NegativeLengthClampsToZero) {
  // a = 0, b = 4, d = 5 ≥ a + b: straight; k = p, X0 = X̂ (a = 0), tip (4,0,0).
  Chain c = make_chain({0, 0, 0}, {5, 0, 0}, false);
  c.b.joint_at(c.j0).raw().length = Float32(-2.f);
  const File f = c.b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  const Ids n = ids(s);
  expect_near(pose[n.j1].position, {0, 0, 0});
  expect_near(rot(pose[n.j0], 0), {1, 0, 0});
  expect_near(pose[n.e].position, {4, 0, 0});
}

TEST(EvaluateIk, OutOfReachStraightensAndTargetsReadTheTip) {
  // Goal (10,0,0), a + b = 7: straight, k = (3,0,0), tip (7,0,0). An Obj constrained to the
  // Effector reads the tip, not the goal.
  Chain c = make_chain({0, 0, 0}, {10, 0, 0}, false);
  const u32 follower =
      c.b.obj("follower")
          .anim(c.b.group().constraint(Constraint::kPosition, NodeList::kEffector, 0));
  const File f = c.b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  const Ids n = ids(s);
  expect_near(pose[n.j1].position, {3, 0, 0});
  expect_near(pose[n.e].position, {7, 0, 0});
  expect_near(pose[follower].position, {7, 0, 0});
}

TEST(EvaluateIk, OneJointChain) {
  // Joint0 (3) → Effector; Joint1 has length 0. Goal (5,0,0): d ≥ a + b → α = 0, k = (3,0,0);
  // γ = π (ab = 0) → β = 0, R1 = R0 = I; tip = k.
  ModelBuilder b;
  b.chain_root().first_joint(0);
  b.scene_chain_root(0);
  b.joint(3.f).effector(0);
  b.effector().anim(b.group().translation(5, 0, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  ASSERT_EQ(s.diagnostics().size(), 1u);
  EXPECT_EQ(s.diagnostics()[0].code, "one-joint-chain");
  const auto pose = reference::evaluate(s, 0);
  const NodeId j0 = s.find({0, NodeList::kJoint, 0}), e = s.find({0, NodeList::kEffector, 0});
  expect_near(pose[j0].position, {0, 0, 0});
  expect_near(rot(pose[j0], 0), {1, 0, 0});
  expect_near(rot(pose[j0], 1), {0, 1, 0});
  expect_near(pose[e].position, {3, 0, 0});
  expect_near(rot(pose[e], 0), {1, 0, 0});
}

TEST(EvaluateIk, BrokenChainJointsTakeTheirParentsFrame) {
  // ChainRoot under an Obj at (1,2,3), ChainRoot RotateZ(90°); CR → J0 → J1 → (no effector).
  // Both joints take the ChainRoot's frame; an Obj (1,0,0) on J1 lands at (1,2,3) + ŷ.
  ModelBuilder b;
  b.obj("parent").anim(b.group().translation(1, 2, 3)).chain_root(0);
  b.chain_root().first_joint(0).anim(b.group().rotate_z(kHalfPi));
  b.joint(3.f).next(1).anim(b.group().translation(50, 0, 0));
  b.joint(4.f).hang(1);
  b.obj("hung").anim(b.group().translation(1, 0, 0));
  const File f = b.build();
  const Scene s(f, "f.niff");
  const auto pose = reference::evaluate(s, 0);
  const NodeId cr = s.find({0, NodeList::kChainRoot, 0});
  for (u32 j = 0; j < 2; ++j) {
    const NodeId id = s.find({0, NodeList::kJoint, j});
    for (std::size_t k = 0; k < 16; ++k) EXPECT_NEAR(pose[id].world[k], pose[cr].world[k], 1e-12);
  }
  expect_near(pose[cr].position, {1, 2, 3});
  expect_near(pose[1].position, {1, 3, 3});
}

TEST(EvaluateIk, GoalKeyedOverTimeStaysOnTheGoal) {
  // A LINEAR goal from (5,0,0) at frame 0 to (0,5,0) at frame 10; within reach the tip equals
  // the goal at every frame, and the bone lengths hold.
  Chain c = make_chain({0, 0, 0}, {5, 0, 0}, false);
  c.b.group_at(c.e_group).raw().channels->translation.clear();
  c.b.group_at(c.e_group).translation_key(0, {5, 0, 0}).translation_key(10, {0, 5, 0});
  const File f = c.b.build();
  const Scene s(f, "f.niff");
  const Ids n = ids(s);
  for (double t : {0.0, 2.5, 5.0, 10.0}) {
    const auto pose = reference::evaluate(s, t);
    const double u = t / 10;
    expect_near(pose[n.e].position, {5 * (1 - u), 5 * u, 0});
    const V k = pose[n.j1].position;
    EXPECT_NEAR(std::sqrt(k[0] * k[0] + k[1] * k[1] + k[2] * k[2]), 3, kTol);
  }
}

}  // namespace ik

// ==== samples ====================================================================================

// The reference evaluator on Nintendo's sample files (shared/samples; skipped when absent).
namespace samples {

std::vector<std::filesystem::path> sample_files() {
  return testlib::shared_files("samples");
}

std::optional<File> load(const std::filesystem::path& path) {
  const auto bytes = read_bytes(path);
  if (!bytes) return std::nullopt;
  auto result = read_file(*bytes);
  if (!result) return std::nullopt;
  return std::move(*result);
}

double dot(const V& a, const V& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

TEST(EvaluateSamples, EverySampleEvaluatesToFiniteMatrices) {
  const auto files = sample_files();
  if (files.empty()) GTEST_SKIP() << "no shared/samples folder (set NIFF2_SHARED_DIR)";
  for (const auto& path : files) {
    SCOPED_TRACE(path.filename().string());
    const auto file = load(path);
    ASSERT_TRUE(file.has_value()) << "cannot read";
    const Scene scene(*file, path.string());
    EXPECT_FALSE(scene.has_errors());
    EXPECT_FALSE(scene.nodes().empty());
    const ClipRange range = clip_range(*file);
    for (double t : {0.0, 0.5, 10.0, 100.0, range.end}) {
      const auto pose = reference::evaluate(scene, t);
      ASSERT_EQ(pose.size(), scene.nodes().size());
      for (std::size_t n = 0; n < pose.size(); ++n)
        for (double v : pose[n].world)
          ASSERT_TRUE(std::isfinite(v)) << "frame " << t << " node " << n;
    }
  }
}

// A sample whose every key array (and NIFF 1.0 record list) ends on the value it starts with:
// a loop by its data (NIFF 1.0 §4-14: a looping animation's initial value equals its final one).
bool loops_by_data(const File& file) {
  auto same = [](double a, double b) {
    return std::abs(a - b) <= 1e-5 * std::max(1.0, std::abs(a));
  };
  auto ends_match = [&](const auto& keys) {
    if (keys.size() < 2) return true;
    for (std::size_t j = 0; j < keys.front().value.size(); ++j)
      if (!same(keys.front().value[j], keys.back().value[j])) return false;
    return true;
  };
  auto transform_of = [](const AnimRecord& r) -> const AnimTransform* {
    if (const auto* t = std::get_if<AnimTransform>(&r.body)) return t;
    if (const auto* k = std::get_if<AnimKeyBody>(&r.body)) return &k->transform;
    return nullptr;
  };
  for (const AnimGroup& g : file.anims()->elements) {
    if (g.channels) {
      const ChannelBlock& c = *g.channels;
      if (!ends_match(c.rotate_axis) || !ends_match(c.rotate_x) || !ends_match(c.rotate_y) ||
          !ends_match(c.rotate_z) || !ends_match(c.orientation_xy) || !ends_match(c.translation) ||
          !ends_match(c.unique_scale) || !ends_match(c.classical_scale))
        return false;
    }
    if (g.records.size() >= 2) {
      const AnimTransform* a = transform_of(g.records.front());
      const AnimTransform* b = transform_of(g.records.back());
      if (!a || !b) continue;
      for (std::size_t j = 0; j < 3; ++j)
        if (!same(a->translate[j], b->translate[j]) || !same(a->rotate[j], b->rotate[j]) ||
            !same(a->scale[j], b->scale[j]))
          return false;
    }
  }
  return true;
}

TEST(EvaluateSamples, LoopingSamplesGiveTheSamePoseAtTheFirstAndLastKey) {
  const auto files = sample_files();
  if (files.empty()) GTEST_SKIP() << "no shared/samples folder (set NIFF2_SHARED_DIR)";
  int looping = 0;
  for (const auto& path : files) {
    SCOPED_TRACE(path.filename().string());
    const auto file = load(path);
    ASSERT_TRUE(file.has_value());
    if (!file->anims() || !loops_by_data(*file)) continue;
    const ClipRange range = clip_range(*file);
    if (!(range.end > range.start)) continue;
    ++looping;
    const Scene scene(*file, path.string());
    const auto first = reference::evaluate(scene, range.start);
    const auto last = reference::evaluate(scene, range.end);
    // Looped playback maps the last key onto the first.
    const auto wrapped = reference::evaluate(scene, reference::looped_frames(scene, range.end));
    for (std::size_t n = 0; n < first.size(); ++n)
      for (std::size_t k = 0; k < 16; ++k) {
        const double v = first[n].world[k];
        EXPECT_NEAR(last[n].world[k], v, 1e-4 * std::max(1.0, std::abs(v)))
            << "node " << n << " entry " << k;
        EXPECT_EQ(wrapped[n].world[k], v);
      }
  }
  // ClusterBird, OyajiGirl, Rings, kirikobu and walk loop by their data; Bridge does not.
  EXPECT_GE(looping, 5);
}

// niff2-ik-research.md §4.2: at frame 0 the solved OyajiGirl chains reproduce the frame-0
// snapshot the exporter wrote into the Joint AnimGroups: Joint1's RotateZ is the knee bend β,
// and Joint0's RotateY is the Y Euler angle (XYZ order) of Q_Cᵀ·R0.
TEST(EvaluateSamples, OyajiGirlFrameZeroReproducesTheStoredKneeAngles) {
  const auto dir = testlib::shared_dir();
  const auto path = dir ? *dir / "samples" / "OyajiGirl.niff" : std::filesystem::path();
  if (!dir || !std::filesystem::exists(path)) GTEST_SKIP() << "no shared/samples/OyajiGirl.niff";
  const auto file = load(path);
  ASSERT_TRUE(file.has_value());
  const Scene scene(*file, "OyajiGirl.niff");
  const auto pose = reference::evaluate(scene, 0);
  ASSERT_EQ(scene.chains().size(), 4u);
  for (const IkChain& chain : scene.chains()) {
    ASSERT_FALSE(chain.broken);
    ASSERT_NE(chain.joint1, kNoNode);
    const SceneNode& j0 = scene.node(chain.joint0);
    const SceneNode& j1 = scene.node(chain.joint1);
    SCOPED_TRACE(j1.name);
    ASSERT_TRUE(j1.group && j1.group->channels && !j1.group->channels->rotate_z.empty());
    ASSERT_TRUE(j0.group && j0.group->channels && !j0.group->channels->rotate_y.empty());
    const double stored_knee = j1.group->channels->rotate_z[0].value[0];
    const double stored_y = j0.group->channels->rotate_y[0].value[0];

    // R1 = R0·Rz(β) for an UP chain: X1 = cos β·X0 + sin β·Y0.
    const auto& p0 = pose[chain.joint0];
    const auto& p1 = pose[chain.joint1];
    const double knee = std::atan2(dot(rot(p1, 0), rot(p0, 1)), dot(rot(p1, 0), rot(p0, 0)));
    EXPECT_NEAR(knee, stored_knee, 1e-3);

    // M = Q_Cᵀ·R0; for M = Rz·Ry·Rx, M(2,0) = −sin y.
    const auto& pc = pose[chain.chain_root];
    const double m20 = dot(rot(pc, 2), rot(p0, 0));  // row 2 of Q_Cᵀ is Q_C's column 2
    EXPECT_NEAR(-std::asin(m20), stored_y, 1e-3);
  }
}

}  // namespace samples

}  // namespace
}  // namespace niff2
