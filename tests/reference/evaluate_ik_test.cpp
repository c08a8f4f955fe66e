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
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "model_builder.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"

namespace niff2 {
namespace {

using content::F3;
using content::ModelBuilder;
using V = std::array<double, 3>;

constexpr double kTol = 1e-5;  // inputs are floats
const float kHalfPi = static_cast<float>(std::numbers::pi / 2);

V column(const reference::NodePose& p, int c) {
  const auto i = static_cast<std::size_t>(c) * 4;
  return {p.world[i], p.world[i + 1], p.world[i + 2]};
}
V rot(const reference::NodePose& p, int c) {
  const auto i = static_cast<std::size_t>(c) * 3;
  return {p.rotation[i], p.rotation[i + 1], p.rotation[i + 2]};
}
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

}  // namespace
}  // namespace niff2
