// SEMANTICS.md §4 constraints, §8.6 billboards, §5 cycle breaks and §4.3 external targets,
// evaluated through the Scene. Every expected value is worked out by hand in the comments.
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
const double kR = 1 / std::sqrt(2.0);  // 1/√2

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

// ---- position ---------------------------------------------------------------------------------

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

// ---- orientation ------------------------------------------------------------------------------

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

// ---- aim constraints ---------------------------------------------------------------------------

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

// ---- scale constraints ------------------------------------------------------------------------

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

// ---- cycles, externals ------------------------------------------------------------------------

TEST(EvaluateConstraints, ABrokenCycleEvaluatesFromTheRemainingConstraints) {
  // Obj0: Direction → Obj1, Position → Obj2; Obj1: Position → Obj2; Obj2: Position → Obj0.
  // Both of Obj0's slots are broken (see SceneSchedule), so Obj0 stays at its own (1,2,3) with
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

// ---- billboards -------------------------------------------------------------------------------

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

}  // namespace
}  // namespace niff2
