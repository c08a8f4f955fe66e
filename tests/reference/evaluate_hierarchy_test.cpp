// SEMANTICS.md §3 composition through reference::evaluate: unique vs classical scale (the worked
// example of niff2-semantics-research.md §2.3), identity defaults, NIFF 1.0 records, a
// 100,000-node chain. Expected numbers are worked out by hand in the comments.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "model_builder.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"

namespace niff2 {
namespace {

using content::ModelBuilder;
using V = std::array<double, 3>;

constexpr double kTol = 1e-6;
const float kHalfPi = static_cast<float>(std::numbers::pi / 2);
const float kQuarterPi = static_cast<float>(std::numbers::pi / 4);

// Column c (image of local axis c) of the world matrix.
V column(const reference::NodePose& p, int c) {
  const auto i = static_cast<std::size_t>(c) * 4;
  return {p.world[i], p.world[i + 1], p.world[i + 2]};
}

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

}  // namespace
}  // namespace niff2
