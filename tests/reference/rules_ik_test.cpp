// engine/reference/rules_ik.cpp: solve_two_bone (SEMANTICS.md §6, §8.22, §8.23). The 3-4-5
// triangle (a = 3, b = 4, d = 5) has its right angle at the knee: cos α = (9 + 25 − 16)/30 = 0.6,
// sin α = 0.8, so the knee sits 1.8 along X̂ and 2.4 off the root–goal line, and β = π − π/2 = π/2.
#include <gtest/gtest.h>

#include <cmath>

#include "reference/rules.hpp"
#include "reference_test_util.hpp"

namespace niff2::reference {
namespace {

using testutil::Columns;
using testutil::kTol;
using testutil::Near;

using testutil::add;
using testutil::kRx90;
using testutil::kRz90;
using testutil::neg;
using testutil::P;
using testutil::X;
using testutil::Y;
using testutil::Z;

IkInput input(const Vec3& goal_offset, double a, double b, const Mat3& q_c = Mat3::identity()) {
  IkInput in;
  in.root_position = P;
  in.root_rotation = q_c;
  in.goal = add(P, goal_offset);
  in.length0 = a;
  in.length1 = b;
  return in;
}

// ---- the 3-4-5 triangle, root-Z plane ----------------------------------------------------------

TEST(ReferenceIk, RightTriangleUp) {
  // Q_C = I, goal along x̂: X̂ = x̂, Ẑ = ẑ, Ŷ = ẑ × x̂ = ŷ. UP (s = +1): k = p + 1.8x̂ − 2.4ŷ.
  // X0 = (0.6, −0.8, 0), Y0 = ẑ × X0 = (0.8, 0.6, 0). R1 = R0·Rz(π/2): X1 = Y0, Y1 = −X0.
  const IkSolution s = solve_two_bone(input({5, 0, 0}, 3, 4));
  EXPECT_TRUE(Near(s.joint0_position, P));
  EXPECT_TRUE(Near(s.joint1_position, add(P, {1.8, -2.4, 0})));
  EXPECT_TRUE(Columns(s.joint0_rotation, {0.6, -0.8, 0}, {0.8, 0.6, 0}, Z));
  EXPECT_TRUE(Columns(s.joint1_rotation, {0.8, 0.6, 0}, {-0.6, 0.8, 0}, Z));
  EXPECT_TRUE(Near(s.tip, add(P, {5, 0, 0})));
}

TEST(ReferenceIk, RightTriangleDown) {
  // DOWN (s = −1): k = p + 1.8x̂ + 2.4ŷ. X0 = (0.6, 0.8, 0), Y0 = (−0.8, 0.6, 0).
  // R1 = R0·Rz(−π/2): X1 = −Y0 = (0.8, −0.6, 0), Y1 = X0.
  IkInput in = input({5, 0, 0}, 3, 4);
  in.bend_down = true;
  const IkSolution s = solve_two_bone(in);
  EXPECT_TRUE(Near(s.joint1_position, add(P, {1.8, 2.4, 0})));
  EXPECT_TRUE(Columns(s.joint0_rotation, {0.6, 0.8, 0}, {-0.8, 0.6, 0}, Z));
  EXPECT_TRUE(Columns(s.joint1_rotation, {0.8, -0.6, 0}, {0.6, 0.8, 0}, Z));
  EXPECT_TRUE(Near(s.tip, add(P, {5, 0, 0})));
}

TEST(ReferenceIk, RootZFollowsTheChainRoot) {
  // Q_C = Rx(90°): Ẑ = GS(Q_C·ẑ = −ŷ, x̂) = −ŷ, Ŷ = −ŷ × x̂ = ẑ. UP: k = p + 1.8x̂ − 2.4ẑ,
  // X0 = (0.6, 0, −0.8), Y0 = −ŷ × X0 = (0.8, 0, 0.6).
  const IkSolution s = solve_two_bone(input({5, 0, 0}, 3, 4, kRx90));
  EXPECT_TRUE(Near(s.joint1_position, add(P, {1.8, 0, -2.4})));
  EXPECT_TRUE(Columns(s.joint0_rotation, {0.6, 0, -0.8}, {0.8, 0, 0.6}, neg(Y)));
  EXPECT_TRUE(Near(s.tip, add(P, {5, 0, 0})));
}

// ---- reach cases
// ---------------------------------------------------------------------------------

TEST(ReferenceIk, OutOfReachIsStraight) {
  // d = 10 ≥ 7: α = 0, k = p + 3x̂; γ = π (clamped), β = 0: R0 = R1 = I, tip = p + 7x̂.
  const IkSolution s = solve_two_bone(input({10, 0, 0}, 3, 4));
  EXPECT_TRUE(Near(s.joint1_position, add(P, {3, 0, 0})));
  EXPECT_TRUE(Columns(s.joint0_rotation, X, Y, Z));
  EXPECT_TRUE(Columns(s.joint1_rotation, X, Y, Z));
  EXPECT_TRUE(Near(s.tip, add(P, {7, 0, 0})));
  // Exactly d = a + b is straight too, and the tip reaches the goal.
  const IkSolution e = solve_two_bone(input({7, 0, 0}, 3, 4));
  EXPECT_TRUE(Near(e.joint1_position, add(P, {3, 0, 0})));
  EXPECT_TRUE(Near(e.tip, add(P, {7, 0, 0})));
}

TEST(ReferenceIk, TooCloseWithLongFirstBone) {
  // a = 4 ≥ b = 3, d = 0.5 ≤ 1: α = 0, k = p + 4x̂, R0 = I. cos γ = (16 + 9 − 0.25)/24 > 1 → γ = 0,
  // β = π: R1 = Rz(π) = [−x̂, −ŷ, ẑ]; tip = k − 3x̂ = p + x̂.
  const IkSolution s = solve_two_bone(input({0.5, 0, 0}, 4, 3));
  EXPECT_TRUE(Near(s.joint1_position, add(P, {4, 0, 0})));
  EXPECT_TRUE(Columns(s.joint0_rotation, X, Y, Z));
  EXPECT_TRUE(Columns(s.joint1_rotation, neg(X), neg(Y), Z));
  EXPECT_TRUE(Near(s.tip, add(P, {1, 0, 0})));
}

TEST(ReferenceIk, TooCloseWithShortFirstBone) {
  // a = 3 < b = 4, d = 0.5 ≤ 1: α = π, k = p − 3x̂, X0 = −x̂, Y0 = ẑ × (−x̂) = −ŷ. γ = 0, β = π:
  // R1 = R0·Rz(π) = I; tip = k + 4x̂ = p + x̂.
  const IkSolution s = solve_two_bone(input({0.5, 0, 0}, 3, 4));
  EXPECT_TRUE(Near(s.joint1_position, add(P, {-3, 0, 0})));
  EXPECT_TRUE(Columns(s.joint0_rotation, neg(X), neg(Y), Z));
  EXPECT_TRUE(Columns(s.joint1_rotation, X, Y, Z));
  EXPECT_TRUE(Near(s.tip, add(P, {1, 0, 0})));
}

TEST(ReferenceIk, GoalAtTheRoot) {
  // d = 0: X̂ = Q_C·x̂ = ŷ (Q_C = Rz90). Ẑ = GS(Q_C·ẑ = ẑ, ŷ) = ẑ, Ŷ = ẑ × ŷ = −x̂.
  // a = 3 < b = 4: α = π: k = p − 3ŷ, X0 = −ŷ, Y0 = ẑ × (−ŷ) = x̂. γ = 0, β = π:
  // R1 = R0·Rz(π) = [ŷ, −x̂, ẑ]; tip = k + 4ŷ = p + ŷ.
  const IkSolution s = solve_two_bone(input({0, 0, 0}, 3, 4, kRz90));
  EXPECT_TRUE(Near(s.joint1_position, add(P, {0, -3, 0})));
  EXPECT_TRUE(Columns(s.joint0_rotation, neg(Y), X, Z));
  EXPECT_TRUE(Columns(s.joint1_rotation, Y, neg(X), Z));
  EXPECT_TRUE(Near(s.tip, add(P, {0, 1, 0})));
  // d = 5e-6 is below 1e-6·max(1, a + b) = 7e-6: still degenerate (X̂ = ŷ, not x̂).
  const IkSolution t = solve_two_bone(input({5e-6, 0, 0}, 3, 4, kRz90));
  EXPECT_TRUE(Near(t.joint1_position, add(P, {0, -3, 0})));
  // a = b = 2, d = 0: α = 0 (a ≥ b), k = p + 2ŷ; cos γ = 8/8 = 1, β = π: the tip folds back to p.
  const IkSolution u = solve_two_bone(input({0, 0, 0}, 2, 2, kRz90));
  EXPECT_TRUE(Near(u.joint1_position, add(P, {0, 2, 0})));
  EXPECT_TRUE(Near(u.tip, P));
}

TEST(ReferenceIk, ZeroFirstBone) {
  // a = 0: X0 = X̂ = x̂ exactly, k = p; γ = π (ab = 0), β = 0: R1 = R0 = I; tip = p + 4x̂.
  const IkSolution s = solve_two_bone(input({2, 0, 0}, 0, 4));
  EXPECT_TRUE(Near(s.joint1_position, P));
  EXPECT_TRUE(Columns(s.joint0_rotation, X, Y, Z));
  EXPECT_TRUE(Columns(s.joint1_rotation, X, Y, Z));
  EXPECT_TRUE(Near(s.tip, add(P, {4, 0, 0})));
}

// ---- the plane from UpVector and PreferredAxis --------------------------------------------------

TEST(ReferenceIk, PlaneFromUpVector) {
  // Up target p + (2,0,7): Ŷb = GS((2,0,7), x̂) = ẑ, Ẑb = x̂ × ẑ = −ŷ; Ŷ = −ŷ × x̂ = ẑ.
  // UP: k = p + 1.8x̂ − 2.4ẑ (away from the up object); X0 = (0.6, 0, −0.8),
  // Y0 = −ŷ × X0 = (0.8, 0, 0.6); X1 = Y0.
  IkInput in = input({5, 0, 0}, 3, 4);
  in.plane = PlaneSource::kUpVector;
  in.plane_target = add(P, {2, 0, 7});
  const IkSolution s = solve_two_bone(in);
  EXPECT_TRUE(Near(s.joint1_position, add(P, {1.8, 0, -2.4})));
  EXPECT_TRUE(Columns(s.joint0_rotation, {0.6, 0, -0.8}, {0.8, 0, 0.6}, neg(Y)));
  EXPECT_TRUE(Columns(s.joint1_rotation, {0.8, 0, 0.6}, {-0.6, 0, 0.8}, neg(Y)));
  EXPECT_TRUE(Near(s.tip, add(P, {5, 0, 0})));
}

TEST(ReferenceIk, PlaneFromPreferredAxis) {
  // Q_C = Rx90 (root-Z would give Ẑ = −ŷ). Preferred target p + (2,7,0): Ẑb = ŷ,
  // Ŷb = ŷ × x̂ = −ẑ. UP: k = p + 1.8x̂ + 2.4ẑ, X0 = (0.6, 0, 0.8), Y0 = ŷ × X0 = (0.8, 0, −0.6).
  IkInput in = input({5, 0, 0}, 3, 4, kRx90);
  in.plane = PlaneSource::kPreferredAxis;
  in.plane_target = add(P, {2, 7, 0});
  const IkSolution s = solve_two_bone(in);
  EXPECT_TRUE(Near(s.joint1_position, add(P, {1.8, 0, 2.4})));
  EXPECT_TRUE(Columns(s.joint0_rotation, {0.6, 0, 0.8}, {0.8, 0, -0.6}, Y));
  EXPECT_TRUE(Near(s.tip, add(P, {5, 0, 0})));
}

TEST(ReferenceIk, PlaneTargetResidualThresholdIsRelative) {
  // Q_C = Rx90, so the root-Z fallback gives k = p + (1.8, 0, −2.4) and an accepted target along
  // ŷ gives Ẑ = x̂ × ŷ = ẑ, Ŷ = ŷ, k = p + (1.8, −2.4, 0).
  IkInput in = input({5, 0, 0}, 3, 4, kRx90);
  in.plane = PlaneSource::kUpVector;
  // Target on the root–goal line: residual 0 → root-Z.
  in.plane_target = add(P, {9, 0, 0});
  EXPECT_TRUE(Near(solve_two_bone(in).joint1_position, add(P, {1.8, 0, -2.4})));
  // |target − p| ≈ 1000, residual 1e-4 < 1e-6·1000: root-Z (an absolute ε would accept it).
  in.plane_target = add(P, {1000, 1e-4, 0});
  EXPECT_TRUE(Near(solve_two_bone(in).joint1_position, add(P, {1.8, 0, -2.4}), 1e-9));
  // |target − p| ≈ 0.5, residual 2e-6 ≥ 1e-6·max(1, 0.5): accepted.
  in.plane_target = add(P, {0.5, 2e-6, 0});
  EXPECT_TRUE(Near(solve_two_bone(in).joint1_position, add(P, {1.8, -2.4, 0}), 1e-9));
  // The same for PreferredAxis: a degenerate target falls to root-Z.
  in.plane = PlaneSource::kPreferredAxis;
  in.plane_target = add(P, {-4, 0, 0});
  EXPECT_TRUE(Near(solve_two_bone(in).joint1_position, add(P, {1.8, 0, -2.4})));
}

TEST(ReferenceIk, RootZFallsBackToRootY) {
  // Goal along ẑ = Q_C·ẑ: GS fails. Ẑb = X̂ × GS(Q_C·ŷ, X̂) = ẑ × ŷ = −x̂, Ŷ = −x̂ × ẑ = ŷ.
  // UP: k = p + 1.8ẑ − 2.4ŷ, X0 = (0, −0.8, 0.6), Y0 = −x̂ × X0 = (0, 0.6, 0.8).
  const IkSolution s = solve_two_bone(input({0, 0, 5}, 3, 4));
  EXPECT_TRUE(Near(s.joint1_position, add(P, {0, -2.4, 1.8})));
  EXPECT_TRUE(Columns(s.joint0_rotation, {0, -0.8, 0.6}, {0, 0.6, 0.8}, neg(X)));
  EXPECT_TRUE(Near(s.tip, add(P, {0, 0, 5})));
}

TEST(ReferenceIk, RootZFallsBackToRootX) {
  // Only with a degenerate Q_C (columns x̂, ẑ, ẑ): goal along ẑ, Q_C·ẑ and Q_C·ŷ both ∥ X̂, so
  // Ẑb = X̂ × GS(Q_C·x̂ = x̂, ẑ) = ẑ × x̂ = ŷ, Ŷ = ŷ × ẑ = x̂. UP: k = p + 1.8ẑ − 2.4x̂,
  // X0 = (−0.8, 0, 0.6), Y0 = ŷ × X0 = (0.6, 0, 0.8).
  const Mat3 degenerate = Mat3::from_columns(X, Z, Z);
  const IkSolution s = solve_two_bone(input({0, 0, 5}, 3, 4, degenerate));
  EXPECT_TRUE(Near(s.joint1_position, add(P, {-2.4, 0, 1.8})));
  EXPECT_TRUE(Columns(s.joint0_rotation, {-0.8, 0, 0.6}, {0.6, 0, 0.8}, Y));
}

// ---- resplane tilt
// -------------------------------------------------------------------------------

TEST(ReferenceIk, ResplaneTilt) {
  // (0, 1, 1): Ẑ = n(ŷ + ẑ) = (0,1,1)/√2, Ŷ = Ẑ × x̂ = (0, 1, −1)/√2.
  // UP: k = p + 1.8x̂ − 2.4·(0, 1, −1)/√2.
  const double r = 1 / std::sqrt(2.0);
  IkInput in = input({5, 0, 0}, 3, 4);
  in.resplane_axis = {0, 1, 1};
  IkSolution s = solve_two_bone(in);
  EXPECT_TRUE(Near(s.joint1_position, add(P, {1.8, -2.4 * r, 2.4 * r})));
  EXPECT_TRUE(Near(s.joint0_rotation.column(2), {0, r, r}));
  EXPECT_TRUE(Near(s.tip, add(P, {5, 0, 0})));
  // (0, −1, 0): Ẑ = −ŷ, Ŷ = −ŷ × x̂ = ẑ: k = p + 1.8x̂ − 2.4ẑ.
  in.resplane_axis = {0, -1, 0};
  s = solve_two_bone(in);
  EXPECT_TRUE(Near(s.joint1_position, add(P, {1.8, 0, -2.4})));
  // ax is ignored: (5, 0, 1) is the untilted plane.
  in.resplane_axis = {5, 0, 1};
  EXPECT_TRUE(Near(solve_two_bone(in).joint1_position, add(P, {1.8, -2.4, 0})));
  // (1, 0, 0): ay·Ŷb + az·Ẑb = 0, shorter than ε → Ẑb.
  in.resplane_axis = {1, 0, 0};
  EXPECT_TRUE(Near(solve_two_bone(in).joint1_position, add(P, {1.8, -2.4, 0})));
  // Scaling the axis does not matter: (0, 0, 3) = (0, 0, 1).
  in.resplane_axis = {0, 0, 3};
  EXPECT_TRUE(Near(solve_two_bone(in).joint1_position, add(P, {1.8, -2.4, 0})));
}

// ---- evidence: OyajiGirl.niff frame 0 (niff2-ik-research.md §4.2)
// --------------------------------

TEST(ReferenceIk, OyajiGirlKneeAnglesMatchTheExporter) {
  // Root p and goal g (world, rounded to the digits the research table prints), bone lengths from
  // the JointList, and the knee angle β that the research's solver found and the exporter stored
  // as Joint1 RotZ. The rounding of p and g moves β by up to 4.3e-4, hence the tolerance.
  struct Chain {
    Vec3 p, g;
    double a, b, beta_ik, stored_rot_z;
  };
  const Chain chains[] = {
      {{2.175, 14.148, -4.5}, {3.635, 2.8615, -3.78}, 6.1098, 6.08533, 0.72476, 0.72482},
      {{-2.175, 14.148, -4.5}, {-3.135, 2.8617, -3.78}, 6.1098, 6.08533, 0.74904, 0.74899},
      {{3.648, 22.341, -2.712}, {0.000, 17.234, 1.020}, 5.22033, 3.38281, 1.14438, 1.1444},
      {{-3.820, 22.966, -5.335}, {-0.000, 20.432, 1.019}, 5.22034, 3.38281, 0.87276, 0.87278},
  };
  for (const Chain& c : chains) {
    IkInput in;
    in.root_position = c.p;
    in.goal = c.g;
    in.length0 = c.a;
    in.length1 = c.b;
    const IkSolution s = solve_two_bone(in);
    // R0ᵀ·R1 = Rz(β): X1 = cos β·X0 + sin β·Y0 (UP), Z1 = Z0.
    const Mat3& r0 = s.joint0_rotation;
    const Mat3& r1 = s.joint1_rotation;
    const double beta =
        std::atan2(dot(r1.column(0), r0.column(1)), dot(r1.column(0), r0.column(0)));
    EXPECT_NEAR(beta, c.beta_ik, 5e-4);
    EXPECT_NEAR(beta, c.stored_rot_z, 5e-4);
    EXPECT_TRUE(Near(r1.column(2), r0.column(2)));
    // Reachable: the knee is a from the root and the tip lands on the goal.
    EXPECT_NEAR(length(s.joint1_position - c.p), c.a, 1e-9);
    EXPECT_TRUE(Near(s.tip, c.g, 1e-9));
  }
}

}  // namespace
}  // namespace niff2::reference
