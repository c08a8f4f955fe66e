// Step 3 of compile (compile/record_writer.hpp): a track's records cover all time in order, and
// evaluated as the engine does (the record with lo <= t < hi, u = max(t − k, 0), float Horner)
// they give what reference sampling gives (SEMANTICS §1, §2.1) within §7's tolerance, split or not.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "compile/record_writer.hpp"
#include "model_builder.hpp"
#include "reference/rules.hpp"
#include "tolerance.hpp"

namespace niff2::compiler {
namespace {

const Measure kValueMeasure[] = {Measure::kValue};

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

// ---- key records (RecordForm::kKeys) ----------------------------------------------------------

// One component of `types`, `values` and `diffs`, key by key.
Component component(std::vector<u32> types, std::vector<double> values, std::vector<double> diffs) {
  Component c;
  c.type = std::move(types);
  c.value = std::move(values);
  c.diff = std::move(diffs);
  return c;
}

TEST(CompileRecordWriter, AddKeysWritesEachKeyAsItIs) {
  // Three keys at 2, 5 and 12 of a Vec3 track, after 10 floats of another track: record i at
  // 10 + 10i is [lo, hi, k, w, p0 p1 p2, v0 v1 v2], w = 1 / (k_{i+1} − k_i), 0 on the last.
  const std::vector<u32> frames = {2, 5, 12};
  const std::vector<Component> components = {
      component({interp::kHermite, interp::kHermite, interp::kHermite}, {1, -2, 3}, {0.5, 4, -6}),
      component({interp::kHermite, interp::kHermite, interp::kHermite}, {7, 8, 9}, {-0.25, 0, 1}),
      component({interp::kHermite, interp::kHermite, interp::kHermite}, {0.125, 10, -11},
                {2, -3, 0.75})};
  SplitBudget budget;
  std::vector<float> records(10, 42.0f);
  RecordWriter writer(TrackClass::kVec3Keys, records, budget);
  const TrackRange range = writer.add_keys(frames, components);
  ASSERT_EQ(written_stride(TrackClass::kVec3Keys), 10);
  EXPECT_EQ(range, (TrackRange{10, 30}));
  const std::vector<std::vector<float>> want = {
      {-3e38f, 5, 2, static_cast<float>(1.0 / 3), 1, 7, 0.125f, 0.5f, -0.25f, 2},
      {5, 12, 5, static_cast<float>(1.0 / 7), -2, 8, 10, 4, 0, -3},
      {12, 3e38f, 12, 0, 3, 9, -11, -6, 1, 0.75f}};
  ASSERT_EQ(records.size(), 40u);
  for (std::size_t f = 0; f < 10; ++f) EXPECT_EQ(records[f], 42.0f) << "the other track, " << f;
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t f = 0; f < 10; ++f)
      EXPECT_EQ(records[10 + 10 * i + f], want[i][f]) << "record " << i << " field " << f;
  EXPECT_EQ(budget.split + budget.unsplit + budget.extra_records, 0u);
}

TEST(CompileRecordWriter, AddKeysRoundsEachKeyOnceAndFillsTheStride) {
  // A scalar track (stride 6 = 4 + 2·1): values and differentials as floats, and w = 1/3 of the
  // double quotient rounded once.
  const std::vector<u32> frames = {0, 3};
  const std::vector<Component> components = {
      component({interp::kHermite, interp::kHermite}, {0.1, 1.0 / 3}, {-0.7, 2.0 / 3})};
  SplitBudget budget;
  std::vector<float> records;
  RecordWriter writer(TrackClass::kScalarKeys, records, budget);
  EXPECT_EQ(writer.add_keys(frames, components), (TrackRange{0, 6}));
  const float third = static_cast<float>(1.0 / 3);
  const std::vector<float> want = {
      -kBigTime, 3, 0, third, static_cast<float>(0.1),    static_cast<float>(-0.7), 3,
      kBigTime,  3, 0, third, static_cast<float>(2.0 / 3)};
  EXPECT_EQ(records, want);
}

// The track of keys_representable's cases: one component over `frames`.
bool representable(const std::vector<u32>& frames, const Component& c,
                   std::span<const Measure> measures = kValueMeasure) {
  return keys_representable(frames, {c}, measures);
}

TEST(CompileRecordWriter, KeysRepresentableAcceptsHermiteAndConstantSegments) {
  constexpr u32 H = interp::kHermite, L = interp::kLinear, C = interp::kConst;
  // All HERMITE: K = 1 + 2 + 10·0.3 = 6 and 2 + 1 + 20·0.25 = 8, both <= 16.8.
  EXPECT_TRUE(representable({0, 10, 30}, component({H, H, H}, {1, 2, -1}, {0.1, -0.2, 0.05})));
  // A LINEAR and a CONST segment that are constant (equal values, both differentials 0) beside a
  // HERMITE one; the last key's type is never used.
  EXPECT_TRUE(
      representable({0, 10, 30, 40}, component({L, H, C, L}, {2, 2, -1, -1}, {0, 0, 0, 0})));
  // One key: no segment, the value and differential in range.
  EXPECT_TRUE(representable({7}, component({L}, {1e30}, {-1e30})));
  // Every frame below 2^24: a segment of 2^24 − 1 frames, constant.
  EXPECT_TRUE(representable({0, (1u << 24) - 1}, component({C, C}, {3, 3}, {0, 0})));
  // Several components: each segment asks every one.
  EXPECT_TRUE(keys_representable(
      {0, 4}, {component({H, H}, {1, 2}, {0, 0}), component({C, C}, {5, 5}, {0, 0})}, {}));
}

TEST(CompileRecordWriter, KeysRepresentableRejectsWhatKeyRecordsCannotHold) {
  constexpr u32 H = interp::kHermite, L = interp::kLinear, C = interp::kConst;
  const std::vector<u32> frames = {0, 10, 30};
  // Each case is the accepted track of the test above with one thing changed.
  EXPECT_FALSE(representable(frames, component({H, L, H}, {1, 2, -1}, {0.1, -0.2, 0.05})))
      << "a LINEAR segment between different values";
  EXPECT_FALSE(representable(frames, component({H, C, H}, {1, 2, -1}, {0.1, -0.2, 0.05})))
      << "a CONST segment between different values";
  EXPECT_FALSE(representable(frames, component({H, C, H}, {1, 2, 2}, {0.1, 0.5, 0})))
      << "a CONST segment of equal values with a differential at its start";
  EXPECT_FALSE(representable(frames, component({H, C, H}, {1, 2, 2}, {0.1, 0, 0.5})))
      << "a CONST segment of equal values with a differential at its end";
  EXPECT_TRUE(representable(frames, component({H, C, H}, {1, 2, 2}, {0.1, 0, 0})))
      << "the control: the same CONST segment with no differential";
  EXPECT_FALSE(representable({}, component({}, {}, {}))) << "no key";
  // Values and differentials beyond ±1e30, inf or NaN, on a track of one key (no segment, so
  // nothing but the range check can reject it).
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double bad : {2e30, -2e30, inf, -inf, nan}) {
    EXPECT_FALSE(representable({7}, component({L}, {bad}, {0}))) << "value " << bad;
    EXPECT_FALSE(representable({7}, component({L}, {0}, {bad}))) << "differential " << bad;
  }
  // 2e30 on a constant segment is well conditioned (K = 4e30 against 16.8·2e30): the range alone.
  EXPECT_FALSE(representable({0, 10}, component({C, C}, {2e30, 2e30}, {0, 0})));
  // A frame of 2^24 or more (every k, and so u = t − k near it, exact in float below 2^24).
  EXPECT_FALSE(representable({0, 1u << 24}, component({C, C}, {3, 3}, {0, 0})));
  EXPECT_FALSE(representable({1u << 24}, component({C}, {3}, {0})));
}

TEST(CompileRecordWriter, KeysRepresentableRejectsLongSegmentsWithLargeTangents) {
  // p(u) = 1 + v·u·(1 − u/1024) on [0, 1024]: HERMITE from 1 to 1 with tangents v and −v, at
  // least 1 everywhere, so its scale is max(1, min |p|) = 1 and the key rule is
  // K = |p_0| + |p_1| + 1024·(|v| + |v|) = 2 + 2048·v <= 16.8 (1e-4 / (100·2^-24) = 16.78).
  constexpr u32 H = interp::kHermite;
  const double ok = 7.0 / 1024, too_large = 15.0 / 2048;  // K = 16 and K = 17
  EXPECT_TRUE(representable({0, 1024}, component({H, H}, {1, 1}, {ok, -ok})));
  EXPECT_FALSE(representable({0, 1024}, component({H, H}, {1, 1}, {too_large, -too_large})));
  // A cubic record holds the rejected segment whole: its terms 1 + 7.5 + 7.5 are within 240.
  const std::vector<Polynomial> cubic = {{1, too_large, -too_large / 1024, 0}};
  EXPECT_TRUE(well_conditioned(cubic, kValueMeasure, 0, 1024));
  // The same segment about 100 (scale 100, limit 1678): K = 200 + 2048·0.75 = 1736 fails,
  // K = 200 + 2048·0.7 = 1633.6 passes; judged as an angle (scale 100/60) even no tangent passes.
  EXPECT_TRUE(representable({0, 1024}, component({H, H}, {100, 100}, {0.7, -0.7})));
  EXPECT_FALSE(representable({0, 1024}, component({H, H}, {100, 100}, {0.75, -0.75})));
  const Measure angle[] = {Measure::kAngle};
  EXPECT_FALSE(representable({0, 1024}, component({H, H}, {100, 100}, {0, 0}), angle));
}

}  // namespace
}  // namespace niff2::compiler
