// The "in range" conditions of fuzz_fast_vs_reference (fuzz/fast_vs_reference_check.hpp) that
// are pure functions: condition e (aims too short for float world positions, and aims of length
// 0 whose ends are not the same floats in the fast engine), the key window of conditions a
// and b, and condition c's moved floats. The Scene wiring is checked by the corpus replays
// (regress_short_billboard_aim.niff and regress_zero_aim_float_ends.niff fail without condition e).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "crowd_rigs.hpp"
#include "fuzz/fast_vs_reference_check.hpp"

namespace niff2::fuzz {
namespace {

NodePose at(double x, double y, double z) {
  NodePose p{};
  p.world[0] = p.world[5] = p.world[10] = p.world[15] = 1;
  p.world[12] = x;
  p.world[13] = y;
  p.world[14] = z;
  return p;
}

// The finding: a billboard 5e-4 from its look-at Obj at |p| ≈ 8 (6.9 times the tolerance off).
TEST(FuzzConditions, AnAimMuchShorterThanItsPositionsIsOutOfRange) {
  const NodePose node = at(-2.0779357711778244, 8.1524755163599476, 6.6375168217476164);
  const NodePose lookat = at(-2.078033447265625, 8.1528587341308594, 6.6378288269042969);
  EXPECT_EQ(aim_length(lookat, node), AimLength::kShort);
  EXPECT_EQ(aim_length(at(-1.0, 8.0, 6.0), node), AimLength::kLong);  // 1.3 away
  EXPECT_EQ(aim_length(node, node), AimLength::kZero);                // keep_zero_aims_coincident
  EXPECT_EQ(aim_length(at(1e-3, 0, 0), at(0, 0, 0)), AimLength::kLong);  // near the origin
  // The bound scales with the positions: 0.0165 of the largest component.
  EXPECT_EQ(aim_length(at(100 + 1.7, 0, 0), at(100, 0, 0)), AimLength::kLong);
  EXPECT_EQ(aim_length(at(100 + 1.6, 0, 0), at(100, 0, 0)), AimLength::kShort);
}

TEST(FuzzConditions, TheSecondaryIsJudgedByItsResidual) {
  const NodePose node = at(0, 0, 0), primary = at(1, 0, 0);
  const double z[3] = {0, 0, 1};
  EXPECT_EQ(secondary_length(primary, at(0, 1, 0), node, z), AimLength::kLong);
  // Nearly along the primary, and exactly along it.
  EXPECT_EQ(secondary_length(primary, at(1, 1e-3, 0), node, z), AimLength::kShort);
  EXPECT_EQ(secondary_length(primary, at(2, 0, 0), node, z), AimLength::kZero);
  // The same vector as the primary's: one vector (a zero aim between the two targets).
  EXPECT_TRUE(one_vector(primary, primary, node));
  EXPECT_FALSE(one_vector(primary, at(1, 1e-3, 0), node));
  // A zero primary is §4.2's degenerate one: the residual is taken against Q_ref·(its axis).
  EXPECT_EQ(secondary_length(node, at(1, 0, 0), node, z), AimLength::kLong);
  EXPECT_EQ(secondary_length(node, at(1e-3, 0, 1), node, z), AimLength::kShort);
}

// The finding (fuzz/corpus/fast_vs_reference/regress_zero_aim_float_ends.niff): ChainRoot[0]
// (node 6 there) aims at Obj[2], at the same doubles in the reference, whose x the fast engine
// makes 15.573634147644043 and 15.57363510131836: the aim is out of range. An aim whose ends
// are the same floats, a zero of either sign too, is kept.
TEST(FuzzConditions, AZeroAimIsKeptOnlyWhereItsEndsAreTheSameFloats) {
  std::vector<float> fast(3 * 16, 0.0f);
  const auto position = [&](std::size_t n, float x, float y, float z) {
    fast[n * 16 + 12] = x;
    fast[n * 16 + 13] = y;
    fast[n * 16 + 14] = z;
  };
  position(0, 15.573634147644043f, 2.0f, -0.0f);
  position(1, 15.57363510131836f, 2.0f, 0.0f);
  position(2, 15.573634147644043f, 2.0f, 0.0f);
  const std::vector<ZeroAim> apart = {{2, 0, 1}}, same = {{1, 0, 2}};
  std::vector<char> ok(3, 1);
  keep_zero_aims_coincident(apart, fast, ok);
  EXPECT_EQ(ok, (std::vector<char>{1, 1, 0}));  // the aim's node, only
  ok.assign(3, 1);
  keep_zero_aims_coincident(same, fast, ok);
  EXPECT_EQ(ok, (std::vector<char>{1, 1, 1}));
}

// The finding (fuzz/corpus/fast_vs_reference/regress_billboard_degenerate_lookat.niff): a
// billboard whose look-at Obj is out of range (a = Q_ref·ẑ, here ẑ) and whose upper Obj is
// 1.8e-3 from it, mostly along ẑ, at |p| ≈ 3: its residual against ẑ is 1.0e-3 long, and the
// fast engine's world rotation was 2.5 times the tolerance off.
TEST(FuzzConditions, ABillboardsUpperObjIsJudgedAgainstTheDegeneratePrimary) {
  const NodePose node = at(2.0372806689191450, 0.47148258048606306, 3.0120611389792113);
  const NodePose upper = at(2.0382928252220154, 0.47171682119369507, 3.013557583093643);
  const double z[3] = {0, 0, 1};
  EXPECT_EQ(residual_length(z, upper, node), AimLength::kShort);
  EXPECT_EQ(residual_length(z, at(3.0, 0.47, 3.0), node), AimLength::kLong);  // 1 off the axis
}

struct Key {
  u32 key;
};

// Condition c moves a key's value by 2^-22 of the largest |value| of its component among it and
// its neighbours (the finding regress_small_key_next_to_large.niff: a value of 4e-39 beside
// 1.78), other floats by 2^-22 of their own size, and leaves zeros as they are.
TEST(FuzzConditions, AKeyMovesWithTheSizeOfItsSegment) {
  File file = crowd_rigs::make_plain_rig(1);
  auto translation_of = [](File& f) -> std::vector<Vec3Key>* {
    for (auto& list : f.lists)
      if (auto* anims = std::get_if<AnimList>(&list))
        for (auto& g : anims->elements)
          if (g.channels && g.channels->translation.size() >= 4) return &g.channels->translation;
    return nullptr;
  };
  std::vector<Vec3Key>* keys = translation_of(file);
  ASSERT_NE(keys, nullptr);
  (*keys)[0].value[0] = 1.78f;
  (*keys)[1].value[0] = 4.4e-39f;
  (*keys)[2].value[0] = 0.5f;
  (*keys)[3].value[0] = 0.0f;
  File moved = perturbed(file, 1);
  const std::vector<Vec3Key>& m = *translation_of(moved);
  auto moved_by = [&](std::size_t k, float from) {
    return std::fabs(static_cast<double>(static_cast<float>(m[k].value[0])) - from);
  };
  // Each to the float nearest: within half an ulp of what it moved to.
  EXPECT_NEAR(moved_by(0, 1.78f), 0x1p-22 * 1.78, 0x1p-24);   // its own size, the largest
  EXPECT_NEAR(moved_by(1, 4.4e-39f), 0x1p-22 * 1.78, 1e-13);  // its neighbour's
  EXPECT_NEAR(moved_by(2, 0.5f), 0x1p-22 * 0.5, 1e-13);       // beside 4e-39 and 0: its own
  EXPECT_EQ(static_cast<float>(m[3].value[0]), 0.0f);
}

TEST(FuzzConditions, KeyWindowIsTheFramesSegmentAndOneKeyEitherSide) {
  const std::vector<Key> keys = {{0}, {10}, {20}, {30}, {40}};
  auto window = [&](double t) {
    const KeyWindow w = key_window(keys, t);
    return std::pair{w.first, w.last};
  };
  EXPECT_EQ(window(-7.5), (std::pair<std::size_t, std::size_t>{0, 3}));  // before the first key
  EXPECT_EQ(window(15), (std::pair<std::size_t, std::size_t>{0, 4}));    // segment [10, 20]
  EXPECT_EQ(window(20), (std::pair<std::size_t, std::size_t>{1, 5}));    // on a key
  EXPECT_EQ(window(1e6), (std::pair<std::size_t, std::size_t>{3, 5}));   // after the last
  EXPECT_EQ(key_window(std::vector<Key>{}, 3.0).last, 0u);
}

}  // namespace
}  // namespace niff2::fuzz
