// Step 3 of compile (compile/record_writer.hpp): a track's records cover all time in order, and
// evaluated as the engine does (the record with lo <= t < hi, u = max(t − k, 0), float Horner)
// they give what reference sampling gives (SEMANTICS §1, §2.1) within §7's tolerance, split or not.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "compile/record_writer.hpp"
#include "model_builder.hpp"
#include "reference/rules.hpp"
#include "tolerance.hpp"

namespace niff2::compiler {
namespace {

// Component c of the track [range.first, range.second] at frame t, as the kernels evaluate it.
float track_value(const std::vector<float>& records, TrackClass cls, TrackRange range,
                  std::size_t c, double t) {
  const std::size_t stride = static_cast<std::size_t>(class_stride(cls));
  const std::size_t m = static_cast<std::size_t>(class_components(cls));
  const float time = static_cast<float>(t);
  for (auto r = static_cast<std::size_t>(range.first); r <= static_cast<std::size_t>(range.second);
       r += stride) {
    const float* rec = &records[r];
    if (!(rec[kRecordLo] <= time && time < rec[kRecordHi])) continue;
    const float u = std::max(time - rec[kRecordKey], 0.0f);
    const float* coef = rec + kRecordCoef + c;
    if (!class_cubic(cls)) return coef[0];
    return coef[0] + u * (coef[m] + u * (coef[2 * m] + u * coef[3 * m]));
  }
  ADD_FAILURE() << "no record covers frame " << t;
  return NAN;
}

// The records of a track tile the time axis: −kBigTime, k_1, ..., +kBigTime.
void expect_tiles_time(const std::vector<float>& records, TrackClass cls, TrackRange range) {
  const std::int32_t stride = class_stride(cls);
  ASSERT_LE(range.first, range.second);
  EXPECT_EQ(records[static_cast<std::size_t>(range.first) + kRecordLo], -kBigTime);
  EXPECT_EQ(records[static_cast<std::size_t>(range.second) + kRecordHi], kBigTime);
  for (std::int32_t r = range.first; r < range.second; r += stride) {
    const auto at = static_cast<std::size_t>(r);
    EXPECT_EQ(records[at + kRecordHi], records[at + static_cast<std::size_t>(stride) + kRecordLo]);
    EXPECT_LT(records[at + kRecordLo], records[at + kRecordHi]);
  }
}

template <std::size_t N>
std::vector<u32> frames_of(const std::vector<Key<N>>& keys) {
  std::vector<u32> frames;
  for (const Key<N>& k : keys) frames.push_back(k.key);
  return frames;
}

// Writes a Vec3 track of `keys` and checks it against reference::sample_keys at `frames`.
void expect_samples_like_reference(const std::vector<Vec3Key>& keys,
                                   const std::vector<double>& frames, SplitBudget& budget) {
  std::vector<float> records;
  RecordWriter writer(TrackClass::kVec3, records, budget);
  std::vector<Component> components;
  append_components(keys, components);
  const TrackRange range = writer.add(frames_of(keys), components);
  expect_tiles_time(records, TrackClass::kVec3, range);
  double worst = 0;
  std::string where;
  for (double t : frames) {
    const auto want = reference::sample_keys(keys, t);
    for (std::size_t c = 0; c < 3; ++c) {
      const float got = track_value(records, TrackClass::kVec3, range, c, t);
      const double excess = testlib::tolerance_excess(got, (*want)[c]);
      if (excess > worst)
        worst = excess, where = "frame " + std::to_string(t) + " component " + std::to_string(c);
    }
  }
  EXPECT_LE(worst, 1.0) << where;
}

Vec3Key key(u32 frame, std::array<float, 3> value, u32 type, std::array<float, 3> slope = {}) {
  Vec3Key k;
  k.key = frame;
  k.interpolation = type;
  for (std::size_t c = 0; c < 3; ++c) k.value[c] = value[c], k.differential[c] = slope[c];
  return k;
}

TEST(CompileRecordWriter, RandomTracksSampleLikeTheReference) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> value(-50, 50), slope(-3, 3);
  std::uniform_int_distribution<u32> gap(1, 40), type(0, 3), count(1, 8);
  for (int round = 0; round < 50; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    std::vector<Vec3Key> keys;
    u32 frame = gap(rng) - 1;
    for (u32 i = count(rng); i > 0; --i, frame += gap(rng))
      keys.push_back(key(frame, {value(rng), value(rng), value(rng)}, type(rng),
                         {slope(rng), slope(rng), slope(rng)}));
    std::vector<double> frames = {-10, 0};
    for (double t = keys[0].key - 1.5; t < frame + 2; t += 0.375) frames.push_back(t);
    SplitBudget budget;
    expect_samples_like_reference(keys, frames, budget);
  }
}

// A HERMITE segment of 196852 frames with tangents 0.4 (long_segments_test.cpp): one
// float cubic misses §7 near its end, so the writer halves it while its budget lasts.
const std::vector<Vec3Key> kLongSegment = {
    key(0, {0.5f, -1, 0.25f}, interp::kHermite, {0.01f, 0.02f, 0}),
    key(10, {0.75f, -0.5f, 1}, interp::kHermite, {0.4f, -0.37f, 0.41f}),
    key(196862, {-0.25f, 1.5f, 0.5f}, interp::kLinear, {0.39f, 0.42f, -0.4f}),
    key(196870, {0, 0, 0}, interp::kConst)};

// Every frame of the track, and fractions of frames near the long segment's ends.
std::vector<double> long_segment_frames() {
  std::vector<double> frames = {-1, 10.25, 10.5, 10.75, 196861.25, 196861.5, 196861.75};
  for (u32 t = 0; t <= 196872; ++t) frames.push_back(t);
  return frames;
}

TEST(CompileRecordWriter, SplitSegmentSamplesLikeTheReference) {
  SplitBudget budget;
  budget.extra_records = 1000;
  expect_samples_like_reference(kLongSegment, long_segment_frames(), budget);
  EXPECT_EQ(budget.split, 1u);  // the long segment only
  EXPECT_EQ(budget.unsplit, 0u);
  EXPECT_LT(budget.extra_records, 1000u);
}

TEST(CompileRecordWriter, EachExtraRecordSpendsOneOfTheBudget) {
  for (std::size_t extra : {0u, 5u, 1000u}) {
    SplitBudget budget;
    budget.extra_records = extra;
    std::vector<float> records;
    RecordWriter writer(TrackClass::kVec3, records, budget);
    std::vector<Component> components;
    append_components(kLongSegment, components);
    writer.add(frames_of(kLongSegment), components);
    const std::size_t written =
        records.size() / static_cast<std::size_t>(class_stride(TrackClass::kVec3));
    EXPECT_EQ(written, kLongSegment.size() + (extra - budget.extra_records)) << extra;
    EXPECT_EQ(budget.unsplit, extra == 1000 ? 0u : 1u) << extra;  // kept whole: counted
  }
}

TEST(CompileRecordWriter, RotateAxisSegmentsAreNeverSplit) {
  // c0 of an axis record is key i's axis (the §8.4 fallback), so the long segment stays whole.
  SplitBudget budget;
  budget.extra_records = 1000;
  std::vector<float> records;
  RecordWriter writer(TrackClass::kAxis, records, budget);
  std::vector<Component> components;
  append_components(kLongSegment, components);
  append_zero(kLongSegment.size(), components);
  writer.add(frames_of(kLongSegment), components);
  const auto stride = static_cast<std::size_t>(class_stride(TrackClass::kAxis));
  ASSERT_EQ(records.size(), kLongSegment.size() * stride);
  EXPECT_EQ(budget.unsplit, 1u);
  for (std::size_t i = 0; i < kLongSegment.size(); ++i)
    for (std::size_t c = 0; c < 3; ++c)
      EXPECT_EQ(records[i * stride + kRecordCoef + c],
                static_cast<float>(kLongSegment[i].value[c]));
}

// NIFF 1.0 records of group 0 against reference::sample_local: t and c directly, the Euler
// angles through the rotation they make.
void expect_niff1_like_reference(const File& file, bool key_records,
                                 const std::vector<double>& frames) {
  const AnimGroup& g = file.anims()->elements[0];
  const TrackClass cls = key_records ? TrackClass::kVec9 : TrackClass::kHold9;
  SplitBudget budget;
  std::vector<float> records;
  RecordWriter writer(cls, records, budget);
  const TrackRange range = key_records ? writer.add_niff1_key(g) : writer.add_niff1_hold(g);
  expect_tiles_time(records, cls, range);
  for (double t : frames) {
    const reference::LocalTransform want = reference::sample_local(&g, t);
    reference::Vec3 angles;
    for (std::size_t j = 0; j < 3; ++j) {
      EXPECT_LE(testlib::tolerance_excess(track_value(records, cls, range, j, t), want.t[j]), 1)
          << "t" << j << " at " << t;
      EXPECT_LE(testlib::tolerance_excess(track_value(records, cls, range, 6 + j, t), want.c[j]), 1)
          << "c" << j << " at " << t;
      angles[j] = track_value(records, cls, range, 3 + j, t);
    }
    const reference::Mat3 rotation = reference::euler_rotation(angles, g.rot_order);
    for (std::size_t e = 0; e < 9; ++e)
      EXPECT_LE(testlib::tolerance_excess(rotation.m[e], want.R.m[e]), 1) << "R at " << t;
  }
}

TEST(CompileRecordWriter, Niff1KeyRecordsSampleLikeTheReference) {
  // Every KEY interpolation of §2.1 on its own segment (SLOWIN, SLOWOUT: one end tangent m).
  content::ModelBuilder b;
  auto g = b.group();
  g.rot_order(rot_order::kYZX);
  g.niff1_key(0, {0, 1, 2}, {0, 0.5f, 1}, {1, 1, 1}, interp1::kLinear);
  g.niff1_key(8, {4, -1, 2}, {0.5f, 0.25f, 0}, {2, 1, 1}, interp1::kSlowIn);
  g.niff1_key(16, {0, 3, -2}, {1, 0, -1}, {1, 3, 1}, interp1::kSlowOut);
  g.niff1_key(30, {6, 0, 0}, {0, 1, 0}, {1, 1, 2}, interp1::kSlow);
  g.niff1_key(40, {1, 1, 1}, {-1, 0, 1}, {2, 2, 2}, interp1::kStatic);
  g.niff1_key(44, {5, 5, 5}, {0, 0, 0}, {1, 1, 1}, interp1::kLinear);
  std::vector<double> frames;
  for (double t = -2; t < 47; t += 0.625) frames.push_back(t);
  expect_niff1_like_reference(b.build(), true, frames);
}

TEST(CompileRecordWriter, Niff1HoldRecordsSampleLikeTheReference) {
  const std::vector<double> frames = {-3, 0, 0.5, 0.999, 1, 1.5, 2, 2.75, 3, 100};
  content::ModelBuilder full;
  full.group()
      .niff1_full({0, 1, 2}, {0, 0.5f, 1}, {1, 2, 3})
      .niff1_full({4, -1, 2}, {0.5f, 0.25f, 0}, {2, 1, 1})
      .niff1_full({0, 3, -2}, {1, 0, -1}, {1, 3, 1});
  expect_niff1_like_reference(full.build(), false, frames);
  content::ModelBuilder still;
  still.group().niff1_static({7, 8, 9}, {0.1f, 0.2f, 0.3f}, {2, 2, 2});
  expect_niff1_like_reference(still.build(), false, frames);
}

}  // namespace
}  // namespace niff2::compiler
