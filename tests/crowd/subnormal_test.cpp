// A classical scale below float's normal range, then a ClassicalScaleConstraint that divides it
// out again: the case fuzz_fast_vs_reference found (corpus regress_denormal_world.niff), rebuilt
// with its scale key. The fast engine keeps world state in float, where a linear part of about
// 1e-43 is a whole number of 2^-149 steps (about 8 bits); the constraint multiplies that rounding
// by 1/κ. These tests pin down that this is the whole error, so the fuzzer's condition d (no
// reference entry below 2^-102) excludes a limit of float world state, not a fault of the engine.
// Should the engine ever keep such state more precisely, the second test fails on purpose: then
// docs/fast-engine.md "Accuracy" and condition d are out of date too.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine_test_util.hpp"
#include "model_builder.hpp"

namespace niff2 {
namespace {

using content::ModelBuilder;

constexpr float kTinyScale = -2.2981294814927e-43f;  // the fuzzer's key value: −164 · 2^-149
constexpr double kQuantum = 0x1p-149;                // float's spacing below 2^-126
constexpr NodeId kFlat = 1, kRestored = 2;           // Objs are the first nodes, in list order

// Obj[0] "unit" has κ = 1; Obj[1] "flat" turns about Z and squashes Y to kTinyScale;
// Obj[2] "restored", its child, takes κ = 1 from "unit" (c = κ_T ⊘ κ_p, §4.1).
File subnormal_file() {
  ModelBuilder b;
  const u32 unit = b.obj("unit").index();
  auto flat = b.group();
  flat.rotate_z(1.2f).classical_scale(2.0136564f, kTinyScale, 0.9542195f);
  const u32 squashed = b.obj("flat").anim(flat);
  b.obj("restored")
      .parent(squashed)
      .anim(b.group().translation(1, 2, 3).constraint(Constraint::kClassicalScale, NodeList::kObj,
                                                      unit));
  return b.build();
}

TEST(EngineSubnormal, TheScaleIsSubnormalInFloat) {
  ASSERT_NE(kTinyScale, 0.0f);
  EXPECT_LT(std::fabs(kTinyScale), 0x1p-126f);
  EXPECT_EQ(static_cast<double>(kTinyScale), -164 * kQuantum);
}

TEST(EngineSubnormal, TheRestoredNodeMissesTheToleranceOnEveryIsa) {
  // Not vacuous: the kind of mismatch the fuzzer reported (here 0.095 % and 0.72 % of a unit
  // column, 8.9 and 26 times the tolerance), from finite values.
  const File file = subnormal_file();
  const Scene scene(file, "subnormal.niff");
  const auto ref = reference::evaluate(scene, 0);
  for (const std::string& isa : engine_test::isas()) {
    SCOPED_TRACE(isa);
    Evaluator fast(compile(scene), EvaluatorOptions{isa});
    std::vector<float> world(fast.world_floats());
    fast.evaluate(0, world);
    double worst = 0;
    for (int k = 4; k < 8; ++k) {  // column 1, the squashed axis
      ASSERT_TRUE(std::isfinite(world[kRestored * 16 + k]));
      worst = std::max(
          worst, testlib::tolerance_excess(world[kRestored * 16 + k], ref[kRestored].world[k]));
    }
    EXPECT_GT(worst, 1.0);
  }
}

TEST(EngineSubnormal, TheErrorIsTheParentsRoundingToFloat) {
  const File file = subnormal_file();
  const Scene scene(file, "subnormal.niff");
  const auto ref = reference::evaluate(scene, 0);
  const double c = 1.0 / static_cast<double>(kTinyScale);  // κ_T ⊘ κ_p for the squashed axis
  for (const std::string& isa : engine_test::isas()) {
    SCOPED_TRACE(isa);
    Evaluator fast(compile(scene), EvaluatorOptions{isa});
    std::vector<float> world(fast.world_floats());
    fast.evaluate(0, world);
    for (int k = 4; k < 7; ++k) {
      SCOPED_TRACE(k);
      // The parent's entry is the reference's rounded to the nearest float, a whole number of
      // 2^-149 steps (152.85 → 153 and −59.43 → −59 here, and 0): no flush to zero, no
      // truncation.
      const double parent = world[kFlat * 16 + k];
      EXPECT_EQ(world[kFlat * 16 + k], static_cast<float>(ref[kFlat].world[k]));
      EXPECT_LE(std::fabs(parent - ref[kFlat].world[k]), kQuantum / 2);
      // The child is that rounded value times c, rounded once to float: the constraint itself
      // adds no error beyond its own rounding.
      const double restored = world[kRestored * 16 + k];
      EXPECT_NEAR(restored, parent * c, 0x1p-24 * std::fabs(parent * c));
    }
    // The other columns, with normal-range values, are inside the tolerance.
    for (int k : {0, 1, 2, 8, 9, 10, 12, 13, 14})
      EXPECT_LE(testlib::tolerance_excess(world[kRestored * 16 + k], ref[kRestored].world[k]), 1.0)
          << "entry " << k;
  }
}

}  // namespace
}  // namespace niff2
