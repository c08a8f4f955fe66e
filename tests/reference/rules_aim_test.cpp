// engine/reference/rules_aim.cpp: aim_frame (SEMANTICS.md §4.2 and §8.15): each table row, the
// reference axes without a secondary, and every degenerate fallback. Expected frames are worked out
// by hand.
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

AimSpec spec(Axis primary, const Vec3& primary_offset) {
  AimSpec s;
  s.primary = primary;
  s.primary_target = add(P, primary_offset);
  return s;
}
AimSpec spec(Axis primary, const Vec3& primary_offset, Axis secondary,
             const Vec3& secondary_offset) {
  AimSpec s = spec(primary, primary_offset);
  s.secondary = secondary;
  s.secondary_target = add(P, secondary_offset);
  return s;
}

// ---- the table rows
// ------------------------------------------------------------------------------

TEST(ReferenceAim, RowXY) {
  // a = n(0,0,2) = ẑ; b = GS((1,0,1), ẑ) = x̂; x = ẑ, y = x̂, z = x × y = ẑ × x̂ = ŷ.
  const Mat3 r = aim_frame(spec(Axis::kX, {0, 0, 2}, Axis::kY, {1, 0, 1}), P, kRz90);
  EXPECT_TRUE(Columns(r, Z, X, Y));
}

TEST(ReferenceAim, RowXZ) {
  // a = ẑ; b = GS((3,0,5), ẑ) = x̂ is z; y = z × x = x̂ × ẑ = −ŷ.
  const Mat3 r = aim_frame(spec(Axis::kX, {0, 0, 2}, Axis::kZ, {3, 0, 5}), P, kRz90);
  EXPECT_TRUE(Columns(r, Z, neg(Y), X));
}

TEST(ReferenceAim, RowYZ) {
  // y = a = x̂; z = b = GS((1,3,0), x̂) = ŷ; x = y × z = x̂ × ŷ = ẑ.
  const Mat3 r = aim_frame(spec(Axis::kY, {2, 0, 0}, Axis::kZ, {1, 3, 0}), P, kRz90);
  EXPECT_TRUE(Columns(r, Z, X, Y));
}

TEST(ReferenceAim, RowZY) {
  // z = a = −ŷ; y = b = GS((0,1,2), −ŷ) = ẑ; x = y × z = ẑ × (−ŷ) = x̂.
  const Mat3 r = aim_frame(spec(Axis::kZ, {0, -4, 0}, Axis::kY, {0, 1, 2}), P, kRz90);
  EXPECT_TRUE(Columns(r, X, Z, neg(Y)));
}

TEST(ReferenceAim, RowZNone) {
  // z = a = −ẑ; x = b = GS(Q_ref·x̂ = ŷ, −ẑ) = ŷ; y = z × x = −ẑ × ŷ = x̂.
  const Mat3 r = aim_frame(spec(Axis::kZ, {0, 0, -3}), P, kRz90);
  EXPECT_TRUE(Columns(r, Y, X, neg(Z)));
}

TEST(ReferenceAim, XWithoutSecondaryUsesQrefY) {
  // x = a = ẑ; y = b = GS(Q_ref·ŷ = −x̂, ẑ) = −x̂; z = x × y = ẑ × (−x̂) = −ŷ.
  const Mat3 r = aim_frame(spec(Axis::kX, {0, 0, 1}), P, kRz90);
  EXPECT_TRUE(Columns(r, Z, neg(X), neg(Y)));
}

TEST(ReferenceAim, YWithoutSecondaryUsesQrefZ) {
  // y = a = x̂; z = b = GS(Q_ref·ẑ = ẑ, x̂) = ẑ; x = y × z = x̂ × ẑ = −ŷ.
  const Mat3 r = aim_frame(spec(Axis::kY, {1, 0, 0}), P, kRz90);
  EXPECT_TRUE(Columns(r, neg(Y), X, Z));
}

TEST(ReferenceAim, NonAxisTargetsGiveAnOrthonormalFrame) {
  // a = n(3,4,0) = (0.6, 0.8, 0); secondary (0,0,5) + (3,4,0): residual (0,0,5) → b = ẑ (y);
  // z = a × ẑ = (0.8, −0.6, 0).
  const Mat3 r = aim_frame(spec(Axis::kX, {3, 4, 0}, Axis::kY, {3, 4, 5}), P, kRz90);
  EXPECT_TRUE(Columns(r, {0.6, 0.8, 0}, Z, {0.8, -0.6, 0}));
}

// ---- degenerate primary ------------------------------------------------------------------------

TEST(ReferenceAim, PrimaryAtNodeUsesQrefAxis) {
  // |p_T − p| = 0 < ε: a = Q_ref·x̂ = ŷ; b = GS(Q_ref·ŷ = −x̂, ŷ) = −x̂; z = ŷ × (−x̂) = ẑ: Q_ref.
  EXPECT_TRUE(Columns(aim_frame(spec(Axis::kX, {0, 0, 0}), P, kRz90), Y, neg(X), Z));
  // 5e-7 away is still degenerate.
  EXPECT_TRUE(Columns(aim_frame(spec(Axis::kX, {0, 0, 5e-7}), P, kRz90), Y, neg(X), Z));
  // 2e-6 away is a direction: a = ẑ (as in XWithoutSecondaryUsesQrefY).
  EXPECT_TRUE(Columns(aim_frame(spec(Axis::kX, {0, 0, 2e-6}), P, kRz90), Z, neg(X), neg(Y), 1e-9));
}

TEST(ReferenceAim, InvalidPrimaryTargetUsesQrefAxis) {
  // Billboard with its look-at missing: a = Q_ref·ẑ = ẑ even though the stored target is far.
  // y = b = GS((1,0,0), ẑ) = x̂; x = y × z = x̂ × ẑ = −ŷ.
  AimSpec s = spec(Axis::kZ, {0, 9, 0}, Axis::kY, {1, 0, 0});
  s.primary_target_valid = false;
  EXPECT_TRUE(Columns(aim_frame(s, P, kRz90), neg(Y), X, Z));
}

// ---- degenerate secondary: Q_ref·e, then Q_ref·(third axis), then the world axis
// -----------------

TEST(ReferenceAim, SecondaryParallelFallsBackToQrefE) {
  // X|Z: a = x̂, secondary along x̂ → e = ẑ (the secondary's own axis): b = GS(Q_ref·ẑ, x̂) = ẑ;
  // y = z × x = ŷ: identity.
  EXPECT_TRUE(
      Columns(aim_frame(spec(Axis::kX, {3, 0, 0}, Axis::kZ, {7, 0, 0}), P, kRz90), X, Y, Z));
  // A residual below the absolute ε (5e-7) is degenerate too.
  EXPECT_TRUE(
      Columns(aim_frame(spec(Axis::kX, {3, 0, 0}, Axis::kZ, {7, 5e-7, 0}), P, kRz90), X, Y, Z));
  // Secondary target at the node itself.
  EXPECT_TRUE(
      Columns(aim_frame(spec(Axis::kX, {3, 0, 0}, Axis::kZ, {0, 0, 0}), P, kRz90), X, Y, Z));
}

TEST(ReferenceAim, ZYFallbackUsesQrefY) {
  // Z|Y (billboard), upper Obj on the look-at line: e = ŷ (not x̂): b = GS(Q_ref·ŷ = −x̂, ẑ) = −x̂
  // is y; x = y × z = −x̂ × ẑ = ŷ. The frame is Rz(90°).
  EXPECT_TRUE(
      Columns(aim_frame(spec(Axis::kZ, {0, 0, 5}, Axis::kY, {0, 0, 9}), P, kRz90), Y, neg(X), Z));
}

TEST(ReferenceAim, YZFallbackUsesQrefZ) {
  // Y|Z: y = a = x̂, secondary along x̂ → e = ẑ: z = GS(Q_ref·ẑ = −ŷ (Rx90), x̂) = −ŷ;
  // x = y × z = x̂ × (−ŷ) = −ẑ.
  EXPECT_TRUE(Columns(aim_frame(spec(Axis::kY, {2, 0, 0}, Axis::kZ, {4, 0, 0}), P, kRx90), neg(Z),
                      X, neg(Y)));
}

TEST(ReferenceAim, QrefEParallelFallsBackToQrefThird) {
  // X|none with Q_ref = I and a = ŷ: Q_ref·ŷ ∥ a. Then Q_ref·(third axis) = ẑ, Gram-Schmidted as
  // axis e (y): y = ẑ; z = x × y = ŷ × ẑ = x̂.
  EXPECT_TRUE(Columns(aim_frame(spec(Axis::kX, {0, 5, 0}), P, Mat3::identity()), Y, Z, X));
  // Z|Y with a = ẑ, upper on the line, Q_ref = Rx90: Q_ref·ŷ = ẑ ∥ a; Q_ref·x̂ = x̂ is y;
  // x = y × z = x̂ × ẑ = −ŷ.
  EXPECT_TRUE(
      Columns(aim_frame(spec(Axis::kZ, {0, 0, 5}, Axis::kY, {0, 0, 1}), P, kRx90), neg(Y), X, Z));
}

TEST(ReferenceAim, LastResortIsTheLeastAlignedWorldAxis) {
  // Only reachable with a degenerate Q_ref: every column equal to a.
  // a = n(0,3,4) = (0, 0.6, 0.8); |x̂·a| = 0 is the smallest → b = x̂ (y);
  // z = a × x̂ = (0, 0.8, −0.6).
  const Vec3 a{0, 0.6, 0.8};
  const Mat3 flat = Mat3::from_columns(a, a, a);
  EXPECT_TRUE(Columns(aim_frame(spec(Axis::kX, {0, 3, 4}), P, flat), a, X, {0, 0.8, -0.6}));
  // Tie: a = ẑ, |x̂·a| = |ŷ·a| = 0 → x̂ (the first): y = x̂, z = ẑ × x̂ = ŷ.
  const Mat3 flat_z = Mat3::from_columns(Z, Z, Z);
  EXPECT_TRUE(Columns(aim_frame(spec(Axis::kX, {0, 0, 2}), P, flat_z), Z, X, Y));
}

}  // namespace
}  // namespace niff2::reference
