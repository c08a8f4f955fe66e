// Long HERMITE segments whose tangent terms d·|v| dwarf their key values. One float cubic per
// segment rounds to about ε·d·|v| near the segment's ends, where the reference is exact; compile
// stores such a segment as pieces that each keep their terms near their values
// (segment_conditioning.cpp, well_conditioned), within a per-clip budget of extra records.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "biped.hpp"
#include "engine_test_util.hpp"
#include "kernels/kernels.hpp"
#include "model_builder.hpp"

namespace niff2 {
namespace {

using content::F3;
using content::ModelBuilder;

constexpr u32 kLongStart = 10, kLongEnd = 196862;  // the fuzzer's 196852-frame segment

// The case fuzz_fast_vs_reference found (corpus regress_long_hermite_segment.niff), rebuilt: a
// short segment, the long one with tangents about 0.4, a LINEAR one; a child that rotates.
File long_segment_file(F3 v_start = {0.4f, -0.37f, 0.41f}, F3 v_end = {0.39f, 0.42f, -0.4f}) {
  ModelBuilder b;
  auto g = b.group();
  g.translation_key(0, {0.5f, -1.0f, 0.25f}, interp::kHermite, {0.01f, 0.02f, 0.0f});
  g.translation_key(kLongStart, {0.75f, -0.5f, 1.0f}, interp::kHermite, v_start);
  g.translation_key(kLongEnd, {-0.25f, 1.5f, 0.5f}, interp::kLinear, v_end);
  g.translation_key(kLongEnd + 8, {0.0f, 0.0f, 0.0f}, interp::kConst);
  const u32 mover = b.obj("mover").anim(g);
  auto c = b.group();
  c.translation(1, 0, 0).rotate_z(0.5f);
  b.obj("child").parent(mover).anim(c);
  return b.build();
}

// Frames near both ends of [k0, k1] (where a single float cubic is worst), inside and around it.
std::vector<double> frames_near(double k0, double k1) {
  std::vector<double> out = {k0 - 3, k0, k0 + 0.25, k0 + 1, k0 + 7.5, k0 + 100};
  for (double x : {0.125, 0.5, 0.875}) out.push_back(std::floor(k0 + x * (k1 - k0)));
  for (double back : {1000.0, 100.0, 7.5, 1.0, 0.5, 0.125}) out.push_back(k1 - back);
  out.push_back(k1);
  out.push_back(k1 + 0.5);
  return out;
}

// The value at frame t of one float cubic for the whole segment, as the engine evaluated it before
// splitting (Horner in float, u = t − k0).
float whole_segment_float(double k0, double k1, double p0, double p1, double v0, double v1,
                          double t, u32 type = interp::kHermite) {
  const auto s = kernels::make_segment_cubic(type, k0, k1, p0, p1, v0, v1);
  const float u = static_cast<float>(t) - s.k0;
  return s.c[0] + u * (s.c[1] + u * (s.c[2] + u * s.c[3]));
}

TEST(EngineLongSegments, OneFloatCubicWouldMissTheTolerance) {
  // Not vacuous: without splitting, the x component alone misses §7 near the segment's end.
  const File file = long_segment_file();
  const Scene scene(file, "long.niff");
  double worst = 0;
  for (double t : frames_near(kLongStart, kLongEnd)) {
    if (t <= kLongStart || t >= kLongEnd) continue;
    const double ref = reference::evaluate(scene, t)[0].world[12];
    const float whole = whole_segment_float(kLongStart, kLongEnd, 0.75f, -0.25f, 0.4f, 0.39f, t);
    worst = std::max(worst, testlib::tolerance_excess(whole, ref));
  }
  EXPECT_GT(worst, 1.0);
}

TEST(EngineLongSegments, SplitIntoPiecesOnlyWhereNeeded) {
  const File file = long_segment_file();
  const auto clip = compile(Scene(file, "long.niff"));
  EXPECT_EQ(clip->stats().split_segments, 1u);  // the long one; the short and LINEAR ones not
  EXPECT_EQ(clip->stats().unsplit_segments, 0u);
  // A few dozen pieces (halvings towards both ends), not one per frame.
  EXPECT_GT(clip->stats().segments, 8u);
  EXPECT_LT(clip->stats().segments, 80u);

  const File tame_file = long_segment_file({0, 0, 0}, {0, 0, 0});
  const auto tame = compile(Scene(tame_file, "long.niff"));
  EXPECT_EQ(tame->stats().split_segments, 0u);
}

TEST(EngineLongSegments, SamplesOfNormalClipsAreNotSplit) {
  const File biped = content::make_biped();
  EXPECT_EQ(compile(Scene(biped, "biped.niff"))->stats().split_segments, 0u);
}

class EngineLongSegmentsIsa : public ::testing::TestWithParam<std::string> {};

TEST_P(EngineLongSegmentsIsa, PiecesMatchReference) {
  const File file = long_segment_file();
  const Scene scene(file, "long.niff");
  auto frames = frames_near(kLongStart, kLongEnd);
  const auto probes = engine_test::probe_frames(scene);
  frames.insert(frames.end(), probes.begin(), probes.end());
  const auto worst = engine_test::differential(scene, frames, GetParam());
  EXPECT_LE(worst.excess, 1.0) << worst.where;
}

// Random long HERMITE translation segments (values within ±10, tangents within ±2, 1,000 to
// 2^18 frames, so that every probe frame is exact in float). With translations alone (no
// rotation, no IK) the reference is stable however large the curve's terms, so the fast engine
// must meet §7 at every frame.
TEST_P(EngineLongSegmentsIsa, RandomLongSegmentsMatchReference) {
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<float> value(-10, 10), tangent(-2, 2);
  std::uniform_int_distribution<u32> length(1000, 1u << 18);
  for (int round = 0; round < 20; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    ModelBuilder b;
    auto g = b.group();
    std::vector<double> frames;
    u32 k = 0;
    for (int i = 0; i < 4; ++i) {
      const u32 next = k + length(rng);
      g.translation_key(k, {value(rng), value(rng), value(rng)}, interp::kHermite,
                        {tangent(rng), tangent(rng), tangent(rng)});
      const auto near = frames_near(k, next);
      frames.insert(frames.end(), near.begin(), near.end());
      k = next;
    }
    g.translation_key(k, {value(rng), value(rng), value(rng)}, interp::kConst);
    b.obj("mover").anim(g);
    const File file = b.build();
    const Scene scene(file, "random.niff");
    EXPECT_EQ(compile(scene)->stats().unsplit_segments, 0u);
    const auto worst = engine_test::differential(scene, frames, GetParam());
    EXPECT_LE(worst.excess, 1.0) << worst.where;
  }
}

// A segment from a large value to one near 0: one float cubic's c0 alone costs ε·5000 ≈ 3e-4 at
// the end, three times §7's 1e-4 there. Both the NIFF 2.0 and the NIFF 1.0 KEY path split it.
TEST_P(EngineLongSegmentsIsa, LargeToNearZeroMatchesReference) {
  for (bool niff1 : {false, true}) {
    SCOPED_TRACE(niff1 ? "NIFF 1.0 KEY" : "NIFF 2.0 LINEAR");
    ModelBuilder b;
    auto g = b.group();
    if (niff1) {
      g.niff1_key(0, {5000, -3000, 1}, {0, 0, 0}, {1, 1, 1}, interp1::kLinear);
      g.niff1_key(1000, {0.01f, 0.02f, 1}, {0, 0, 0}, {1, 1, 1}, interp1::kLinear);
      g.niff1_key(1010, {0, 0, 0}, {0, 0, 0}, {1, 1, 1}, interp1::kLinear);
    } else {
      g.translation_key(0, {5000, -3000, 1}, interp::kLinear);
      g.translation_key(1000, {0.01f, 0.02f, 1}, interp::kLinear);
      g.translation_key(1010, {0, 0, 0}, interp::kLinear);
    }
    b.obj("mover").anim(g);
    const File file = b.build();
    const Scene scene(file, "large.niff");
    EXPECT_GE(compile(scene)->stats().split_segments, 1u);
    const auto worst = engine_test::differential(scene, frames_near(0, 1000), GetParam());
    EXPECT_LE(worst.excess, 1.0) << worst.where;
  }
}

// The node under test (AnimGroup `group`) and a child offset from it, so that all of the node's
// frame reaches a world matrix.
File with_child(ModelBuilder& b, u32 group) {
  const u32 node = b.obj("node").anim(group);
  auto c = b.group();
  c.translation(1, 2, 3);
  b.obj("child").parent(node).anim(c);
  return b.build();
}

// The case fuzz_fast_vs_reference found (corpus regress_vanishing_y.niff), rebuilt: an
// OrientationXY Y going linearly from unit length to 0 over 31264 frames. §2 normalises Y, so its
// rounding counts against its length, 3.2e-5 at the last frame, not against §7's max(1, |p|);
// one float cubic (c0 about 0.7 cancelling against c1·u) is then 0.3 % off in direction there.
constexpr u32 kYStart = 2, kYEnd = 31266;
constexpr F3 kX0 = {-0.6983110f, -0.0664100f, -0.7127071f},
             kY0 = {0.7157562f, -0.0544865f, -0.6962214f};
constexpr F3 kX1 = {2.0391932f, 4.9951353f, 5.5658474f};

File vanishing_y_file() {
  ModelBuilder b;
  auto g = b.group();
  // X is the fuzzer's end value at both keys, so that only Y can ask for a split.
  g.orientation_xy_key(kYStart, kX1, kY0, interp::kLinear);
  g.orientation_xy_key(kYEnd, kX1, {0, 0, 0}, interp::kLinear);
  g.unique_scale(1.26f, 2.52f, 0.56f);
  return with_child(b, g);
}

TEST(EngineLongSegments, OneFloatCubicWouldTurnAVanishingVector) {
  // Not vacuous: Y's direction from one float cubic per component at the segment's last frame.
  const double t = kYEnd - 1;
  std::array<double, 3> exact{}, whole{};
  for (int c = 0; c < 3; ++c) {
    exact[c] = kY0[c] * (kYEnd - t) / (kYEnd - kYStart);
    whole[c] = whole_segment_float(kYStart, kYEnd, kY0[c], 0, 0, 0, t, interp::kLinear);
  }
  const double length = std::hypot(exact[0], exact[1], exact[2]);
  const double miss = std::hypot(whole[0] - exact[0], whole[1] - exact[1], whole[2] - exact[2]);
  EXPECT_GT(miss / length, 1e-4);
}

TEST_P(EngineLongSegmentsIsa, VanishingOrientationVectorMatchesReference) {
  const File file = vanishing_y_file();
  const Scene scene(file, "vanishing.niff");
  const auto clip = compile(scene);
  EXPECT_EQ(clip->stats().split_segments, 1u);
  EXPECT_EQ(clip->stats().unsplit_segments, 0u);
  auto frames = frames_near(kYStart, kYEnd);
  frames.insert(frames.end(), {kYEnd - 2.0, kYEnd - 1.5, kYEnd - 0.875, kYEnd - 0.25});
  const auto worst = engine_test::differential(scene, frames, GetParam());
  EXPECT_LE(worst.excess, 1.0) << worst.where;
}

// An angle is judged against 1 (up to |θ|/60): a rotation's entries move by its absolute error.
// A RotateZ HERMITE segment about 50 rad over 2^17 frames with tangents of 0.05 has terms near
// 10^4, inside max(1, |θ|)-relative rounding but not inside 1e-4 rad: judged by max(1, |θ|), as
// before this rule, it missed by 3.4× at frame 130972.
TEST_P(EngineLongSegmentsIsa, LongAngleSegmentMatchesReference) {
  constexpr u32 kEnd = 1u << 17;
  ModelBuilder b;
  auto g = b.group();
  g.rotate_z_key(0, 50.0f, interp::kHermite, 0.05f);
  g.rotate_z_key(kEnd, 50.5f, interp::kConst, -0.05f);
  const File file = with_child(b, g);
  const Scene scene(file, "angle.niff");
  EXPECT_EQ(compile(scene)->stats().split_segments, 1u);
  const auto worst = engine_test::differential(scene, frames_near(0, kEnd), GetParam());
  EXPECT_LE(worst.excess, 1.0) << worst.where;
}

// The fuzzer's regress_coarse_piece.niff, rebuilt: RotateZ from 5.80 (tangent 2883.7) to −2.79
// over 7 frames. The angle reaches about 3000 rad inside the segment, so even its one-frame
// piece [7, 8) has terms of hundreds against a value near 22 at frame 7.75: counted in
// coarse_pieces (no finer piece exists).
TEST(EngineLongSegments, AOneFramePieceThatFailsIsCounted) {
  ModelBuilder b;
  auto g = b.group();
  g.rotate_z_key(1, 5.804229736328125f, interp::kHermite, 2883.71875f);
  g.rotate_z_key(8, -2.7874562740325928f, interp::kHermite, 0.0f);
  const File file = with_child(b, g);
  const ClipStats st = compile(Scene(file, "coarse.niff"))->stats();
  EXPECT_GT(st.split_segments, 0u);
  EXPECT_GE(st.coarse_pieces, 1u);
  EXPECT_EQ(st.unsplit_segments, 0u);
  // The benchmark biped and an ordinary long segment have none.
  const File biped = content::make_biped();
  EXPECT_EQ(compile(Scene(biped, "biped.niff"))->stats().coarse_pieces, 0u);
  const File ordinary = long_segment_file();
  EXPECT_EQ(compile(Scene(ordinary, "long.niff"))->stats().coarse_pieces, 0u);
}

// RotateAxis records hold key i's axis in c0 of 0..2 (the §8.4 fallback when the interpolated
// axis is near 0), so its segments are kept whole and counted as such: an axis from (5000, 0, 0)
// to (−5000, 0, 0) passes through 0 at frame 500, where the reference falls back to x̂.
TEST_P(EngineLongSegmentsIsa, RotateAxisSegmentsAreKeptWhole) {
  ModelBuilder b;
  auto g = b.group();
  Key<4> k0, k1;
  k0.key = 0;
  k0.interpolation = interp::kLinear;
  k0.value = {5000, 0, 0, 1};
  k1.key = 1000;
  k1.interpolation = interp::kLinear;
  k1.value = {-5000, 0, 0, 1};
  g.raw().channels->rotate_axis = {k0, k1};
  g.raw().channels->use_animation_channel |= channel_bit(Channel::kRotateAxis);
  const File file = with_child(b, g);
  const Scene scene(file, "axis.niff");
  const auto clip = compile(scene);
  EXPECT_EQ(clip->stats().split_segments, 0u);
  EXPECT_EQ(clip->stats().unsplit_segments, 1u);
  const auto worst =
      engine_test::differential(scene, {-1, 0, 250, 499.875, 500, 500.125, 750}, GetParam());
  EXPECT_LE(worst.excess, 1.0) << worst.where;
}

// Keys beyond 2^24 are not all floats (times there are not either, so only frames before the
// first key are compared, unlooped): the value there is still key 0's.
TEST_P(EngineLongSegmentsIsa, BeforeAFirstKeyBeyondFloatPrecision) {
  ModelBuilder b;
  auto g = b.group();
  g.translation_key((1u << 24) + 3, {0, 1, 2}, interp::kLinear);
  g.translation_key((1u << 24) + 103, {100, 1, 2}, interp::kLinear);
  b.obj("late").anim(g);
  const File file = b.build();
  const Scene scene(file, "late.niff");
  Evaluator ev(compile(scene), EvaluatorOptions{GetParam()});
  std::vector<float> world(ev.world_floats());
  for (double t : {-5.0, 0.0, 10.0}) {
    ev.evaluate(t, world);
    EXPECT_EQ(world[12], 0.0f) << t;  // translation x: key 0's value
    engine_test::Worst worst;
    engine_test::compare(reference::evaluate(scene, t), world, "frame " + std::to_string(t), worst);
    EXPECT_LE(worst.excess, 1.0) << worst.where;
  }
}

INSTANTIATE_TEST_SUITE_P(Isa, EngineLongSegmentsIsa, ::testing::ValuesIn(engine_test::isas()));

// A file made of nothing but such segments cannot make the clip grow beyond its budget:
// 256 extra records plus one per 32 bytes of key records; what is left is counted as unsplit.
TEST(EngineLongSegments, SplittingStaysWithinTheBudget) {
  auto make = [](float v) {
    ModelBuilder b;
    auto g = b.group();
    for (u32 i = 0; i < 200; ++i)
      g.translation_key(i * 100000, {0.5f, -0.5f, 0.25f}, interp::kHermite, {v, -v, v});
    b.obj("mover").anim(g);
    return b.build();
  };
  const File tame_file = make(0), wild_file = make(1);
  const auto tame = compile(Scene(tame_file, "budget.niff"));
  const auto wild = compile(Scene(wild_file, "budget.niff"));
  const ClipStats& st = wild->stats();
  EXPECT_EQ(tame->stats().split_segments, 0u);
  EXPECT_GT(st.split_segments, 0u);
  EXPECT_GT(st.unsplit_segments, 0u);
  EXPECT_LE(st.unsplit_segments, 199u);
  EXPECT_LE(st.segments, tame->stats().segments + 256 + st.key_record_bytes / 32);
  EXPECT_GE(st.segments, tame->stats().segments + 256 + st.key_record_bytes / 32 - 1);
}

}  // namespace
}  // namespace niff2
