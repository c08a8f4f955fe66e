// testlib/tolerance.hpp: the SEMANTICS §7 rule every differential (tests and
// fuzz_fast_vs_reference) judges the fast engine by. A helper that passes what it should not
// makes every one of those comparisons unable to fail, so it gets its own tests.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tolerance.hpp"

namespace niff2 {
namespace {

using testlib::tolerance_excess;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(TestlibTolerance, FiniteValuesAreMeasuredInUnitsOfTheTolerance) {
  EXPECT_DOUBLE_EQ(tolerance_excess(1.0, 1.0), 0.0);
  EXPECT_NEAR(tolerance_excess(0.5 + 1e-4, 0.5), 1.0, 1e-9);  // |ref| < 1: absolute 1e-4
  EXPECT_NEAR(tolerance_excess(1000.2, 1000.0), 2.0, 1e-6);   // |ref| > 1: relative 1e-4
  EXPECT_NEAR(tolerance_excess(-1000.05, -1000.0), 0.5, 1e-6);
  EXPECT_GT(tolerance_excess(2e-4, 0.0), 1.0);
}

TEST(TestlibTolerance, ANonFiniteReferenceFailsAgainstAFiniteValue) {
  for (double ref : {kNan, kInf, -kInf}) {
    for (double fast : {0.0, 1.0, -3.5, 1e30}) {
      EXPECT_GT(tolerance_excess(fast, ref), 1.0) << "fast " << fast << " reference " << ref;
    }
  }
}

TEST(TestlibTolerance, ANonFiniteFastValueFailsAgainstAFiniteReference) {
  for (double fast : {kNan, kInf, -kInf}) {
    for (double ref : {0.0, 1.0, -3.5, 1e30}) {
      EXPECT_GT(tolerance_excess(fast, ref), 1.0) << "fast " << fast << " reference " << ref;
    }
  }
}

TEST(TestlibTolerance, DifferentNonFiniteValuesFail) {
  EXPECT_GT(tolerance_excess(kInf, -kInf), 1.0);
  EXPECT_GT(tolerance_excess(-kInf, kInf), 1.0);
  EXPECT_GT(tolerance_excess(kNan, kInf), 1.0);
  EXPECT_GT(tolerance_excess(kInf, kNan), 1.0);
  EXPECT_GT(tolerance_excess(-kInf, kNan), 1.0);
}

TEST(TestlibTolerance, TheSameNonFiniteValuePasses) {
  EXPECT_LE(tolerance_excess(kNan, kNan), 1.0);
  EXPECT_LE(tolerance_excess(-kNan, kNan), 1.0);  // a NaN is a NaN whatever its sign bit
  EXPECT_LE(tolerance_excess(kInf, kInf), 1.0);
  EXPECT_LE(tolerance_excess(-kInf, -kInf), 1.0);
}

}  // namespace
}  // namespace niff2
