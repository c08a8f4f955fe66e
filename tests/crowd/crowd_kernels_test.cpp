// engine/crowd/crowd_kernels.cpp: seek_segment, the segment search every ISA's section kernels
// share, on record tables written by hand (clip_data.hpp's layout: record i of a track at
// first + i · step, its lo and hi at kRecordLo and kRecordHi, the group's starts at
// TrackTable::start[times + i]). Every expected offset is counted by hand from those tables.
// And the section kernels of the key classes (crowd_bodies.hpp section and cached_section, each
// ISA's instance from its simd::Implementation) on key records written by hand, against the
// Hermite cubic of the keys computed here in double.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "crowd/crowd_kernels.hpp"
#include "simd/implementation.hpp"
#include "simd/isa.hpp"

namespace niff2::crowd {
namespace {

// Floats a record takes in these tables (any stride works: seek_segment reads lo and hi only).
constexpr std::int32_t kStride = 8;

// Four records of one track alone in its group: [-kBigTime, 10), [10, 20), [20, 30),
// [30, kBigTime), at offsets 0, 8, 16, 24; past them `tail` floats of `fill`.
struct LoneTrack {
  std::vector<float> records;
  std::vector<float> start = {-kBigTime, 10, 20, 30};
  TrackSpan span{0, kStride, 0, 4};
  explicit LoneTrack(std::size_t tail = 0, float fill = 0) {
    const float lo[4] = {-kBigTime, 10, 20, 30}, hi[4] = {10, 20, 30, kBigTime};
    records.assign(4 * kStride + tail, fill);
    for (int i = 0; i < 4; ++i) {
      records[static_cast<std::size_t>(i * kStride + kRecordLo)] = lo[i];
      records[static_cast<std::size_t>(i * kStride + kRecordHi)] = hi[i];
    }
  }
  std::int32_t seek(std::int32_t at, float lo, float hi, float t) {
    SearchMemo memo;
    return seek_segment(records.data(), start.data(), span, at, lo, hi, t, memo);
  }
};

TEST(CrowdKernels, SeekSegmentWithNothingCachedFindsTheRecordThatHoldsT) {
  LoneTrack track;
  // lo = hi = 0: nothing cached yet, whatever `at` says.
  EXPECT_EQ(track.seek(0, 0, 0, -1e30f), 0);
  EXPECT_EQ(track.seek(0, 0, 0, -5), 0);
  EXPECT_EQ(track.seek(0, 0, 0, 0), 0);
  EXPECT_EQ(track.seek(0, 0, 0, 9.5f), 0);
  EXPECT_EQ(track.seek(0, 0, 0, 10), 8);  // a record holds its lo
  EXPECT_EQ(track.seek(0, 0, 0, 19.99f), 8);
  EXPECT_EQ(track.seek(0, 0, 0, 20), 16);
  EXPECT_EQ(track.seek(16, 0, 0, 29), 16);
  EXPECT_EQ(track.seek(24, 0, 0, 30), 24);
  EXPECT_EQ(track.seek(8, 0, 0, 1e30f), 24);
}

TEST(CrowdKernels, SeekSegmentStepsForwardAndJumpsAnywhere) {
  LoneTrack track;
  // From record 1, [10, 20): one key crossed is the next record; two crossed, or a step back,
  // a search.
  EXPECT_EQ(track.seek(8, 10, 20, 25), 16);
  EXPECT_EQ(track.seek(8, 10, 20, 20), 16);
  EXPECT_EQ(track.seek(8, 10, 20, 35), 24);
  EXPECT_EQ(track.seek(8, 10, 20, 5), 0);
  EXPECT_EQ(track.seek(16, 20, 30, 12), 8);
  // From the last record (hi = kBigTime) back to the first.
  EXPECT_EQ(track.seek(24, 30, kBigTime, -3), 0);
}

// Forward playback reads only the next record's hi (crowd_kernels.hpp): with every start of the
// group spoilt (a search would now answer record 3), one key crossed still gives record 2.
TEST(CrowdKernels, SeekSegmentOneKeyForwardReadsNoStart) {
  LoneTrack track;
  track.start = {-kBigTime, -kBigTime, -kBigTime, -kBigTime};
  EXPECT_EQ(track.seek(8, 10, 20, 25), 16);
  EXPECT_EQ(track.seek(0, 0, 0, 25), 24) << "the spoilt starts do mislead a search";
}

// An offset that is none of the track's records is not followed (its "next record" would be read
// outside the track): a search instead. Past the table, floats that would say "t is in here".
TEST(CrowdKernels, SeekSegmentDoesNotFollowAnOffsetOffTheTrack) {
  LoneTrack track(64, 1e9f);
  EXPECT_EQ(track.seek(40, 10, 20, 25), 16);
  EXPECT_EQ(track.seek(-8, 10, 20, 25), 16);
  EXPECT_EQ(track.seek(8, 10, 20, 25), 16);
}

// Two tracks of one record group, interleaved record by record (step = 2 · kStride, the second
// track's records kStride after the first's), and a third track alone in a group of its own
// (starts at 4 and 5: [-kBigTime, 50), [50, kBigTime), at offsets 64 and 72).
TEST(CrowdKernels, SeekSegmentTakesTheGroupsAnswerFromTheMemo) {
  std::vector<float> records(10 * kStride, 0.0f);
  const float lo[4] = {-kBigTime, 10, 20, 30}, hi[4] = {10, 20, 30, kBigTime};
  for (int i = 0; i < 4; ++i)
    for (int track = 0; track < 2; ++track) {
      records[static_cast<std::size_t>(i * 2 * kStride + track * kStride + kRecordLo)] = lo[i];
      records[static_cast<std::size_t>(i * 2 * kStride + track * kStride + kRecordHi)] = hi[i];
    }
  records[64 + kRecordLo] = -kBigTime;
  records[64 + kRecordHi] = 50;
  records[72 + kRecordLo] = 50;
  records[72 + kRecordHi] = kBigTime;
  const std::vector<float> start = {-kBigTime, 10, 20, 30, -kBigTime, 50};
  const TrackSpan a{0, 2 * kStride, 0, 4}, b{kStride, 2 * kStride, 0, 4}, c{64, kStride, 4, 2};

  SearchMemo memo;
  // Track a, from record 0 to t = 25: a search, record 2 at 2 · 16 = 32; the memo keeps it.
  EXPECT_EQ(seek_segment(records.data(), start.data(), a, 0, -kBigTime, 10, 25, memo), 32);
  EXPECT_EQ(memo.times, 0);
  EXPECT_EQ(memo.rel, 32);
  // Track b takes record 2 of its own, 8 + 32 = 40, from the memo, whatever its cursor says.
  EXPECT_EQ(seek_segment(records.data(), start.data(), b, kStride, -kBigTime, 10, 25, memo), 40);
  EXPECT_EQ(seek_segment(records.data(), start.data(), b, 0, 0, 0, -100, memo), 40);
  // Track c is of another group: its own search, record 0 at 64, and the memo is now c's.
  EXPECT_EQ(seek_segment(records.data(), start.data(), c, 72, 50, kBigTime, 25, memo), 64);
  EXPECT_EQ(memo.times, 4);
  EXPECT_EQ(memo.rel, 0);
  // And track a, back in its group, searches again: t = 12 is record 1, at 16.
  EXPECT_EQ(seek_segment(records.data(), start.data(), a, 32, 20, 30, 12, memo), 16);
  EXPECT_EQ(memo.times, 0);
  EXPECT_EQ(memo.rel, 16);
}

// ---- key-class sections -------------------------------------------------------------------------

// One track's keys: frame k_i, and per component c the value p[i][c] and differential v[i][c].
struct Keys {
  std::vector<float> frames;
  std::vector<std::vector<float>> p, v;
};

// SEMANTICS §1 for a HERMITE track's component c at time t, in double from the keys: p_0 up to
// the first key, the last value from the last key on, else the Hermite basis on segment i.
// `terms` is the segment's K = |p_i| + |p_{i+1}| + d(|v_i| + |v_{i+1}|), what the float cubic's
// rounding is relative to (segment_conditioning.hpp keys_conditioned); 0 where the value is a
// key's own (t <= k_0, t = k_i, t >= k_last), which the kernels must give exactly.
double hermite_at(const Keys& k, std::size_t c, double t, double& terms) {
  const std::size_t n = k.frames.size();
  terms = 0;
  if (t <= k.frames[0]) return k.p[0][c];
  if (t >= k.frames[n - 1]) return k.p[n - 1][c];
  std::size_t i = 0;
  while (!(t < k.frames[i + 1])) ++i;
  const double d = double(k.frames[i + 1]) - k.frames[i];
  const double p0 = k.p[i][c], p1 = k.p[i + 1][c], m0 = d * k.v[i][c], m1 = d * k.v[i + 1][c];
  if (t == k.frames[i]) return p0;
  terms = std::abs(p0) + std::abs(p1) + std::abs(m0) + std::abs(m1);
  const double s = (t - k.frames[i]) / d, s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 +
         (s3 - s2) * m1;
}

// Keys on `frames`, values in [-4, 4] and differentials in [-0.5, 0.5] (floats), m components.
Keys random_keys(std::vector<float> frames, int m, std::mt19937& rng) {
  std::uniform_real_distribution<float> value(-4, 4), slope(-0.5f, 0.5f);
  Keys k;
  k.frames = std::move(frames);
  for (std::size_t i = 0; i < k.frames.size(); ++i) {
    k.p.emplace_back(), k.v.emplace_back();
    for (int c = 0; c < m; ++c) k.p[i].push_back(value(rng)), k.v[i].push_back(slope(rng));
  }
  return k;
}

// A key-class table as compile lays it out (clip_data.hpp: [p[m], v[m]] a record, and a
// group's bounds [lo, hi, k, w] a record in key_bounds: lo = -kBigTime on a track's first
// record, hi = +kBigTime and w = 0 on its last, w = 1 / (k_{i+1} − k_i) rounded once), written
// here field by field: tracks 0 and 1 one record group on the frames of kGroupFrames,
// interleaved record by record (step 2 · stride: the next record of a track is not the next in
// the table), track 2 alone (step stride) on kLoneFrames. Then kRecordPadding zeros.
const std::vector<float> kGroupFrames = {2, 3, 7, 15, 16, 28};  // t < 2: before the first key
const std::vector<float> kLoneFrames = {0, 6, 9, 30};

struct KeyTable {
  TrackClass cls;
  int m, stride;
  std::vector<Keys> keys;
  std::vector<float> records, start, key_bounds;
  std::vector<TrackSpan> spans;

  KeyTable(TrackClass track_class, std::mt19937& rng)
      : cls(track_class), m(class_components(track_class)), stride(class_stride(track_class)) {
    keys = {random_keys(kGroupFrames, m, rng), random_keys(kGroupFrames, m, rng),
            random_keys(kLoneFrames, m, rng)};
    const auto n_group = static_cast<std::int32_t>(kGroupFrames.size());
    const auto n_lone = static_cast<std::int32_t>(kLoneFrames.size());
    records.assign(static_cast<std::size_t>((2 * n_group + n_lone) * stride) + kRecordPadding,
                   0.0f);
    spans = {{0, 2 * stride, 0, n_group},
             {stride, 2 * stride, 0, n_group},
             {2 * n_group * stride, stride, n_group, n_lone}};
    for (std::size_t j = 0; j < 3; ++j) {
      const Keys& k = keys[j];
      const std::size_t n = k.frames.size();
      for (std::size_t i = 0; i < n; ++i) {
        float* r = records.data() + spans[j].first + static_cast<std::int32_t>(i) * spans[j].step;
        const bool last = i + 1 == n;
        for (int c = 0; c < m; ++c) {
          r[c] = k.p[i][static_cast<std::size_t>(c)];
          r[m + c] = k.v[i][static_cast<std::size_t>(c)];
        }
        if (j == 1) continue;  // one run of starts and bounds a group
        float b[kKeyBoundFields];
        b[kRecordLo] = i == 0 ? -kBigTime : k.frames[i];
        b[kRecordHi] = last ? kBigTime : k.frames[i + 1];
        b[kRecordKey] = k.frames[i];
        b[kKeyInvSpan] =
            last ? 0.0f : static_cast<float>(1.0 / (double(k.frames[i + 1]) - k.frames[i]));
        start.push_back(b[kRecordLo]);
        key_bounds.insert(key_bounds.end(), b, b + kKeyBoundFields);
      }
    }
  }
};

constexpr std::uint32_t kTracks = 3;
constexpr std::uint32_t kPlaneSlots = 16;  // the block's slots (padded, as playback's are)
constexpr std::uint8_t kFirstPlane = 2;    // the section's Section::plane
constexpr std::size_t kPlaneFloats = std::size_t{kPlaneSlots} * kBlockLanes;
constexpr float kUntouched = -12345.0f;  // the block before a section writes it

// One way of reading the table (records path or segment cache) for one ISA over a series of
// steps: each lane's cursors (and the block's cache) kept from step to step, as playback does.
class SectionRun {
 public:
  SectionRun(const KeyTable& table, const simd::Implementation& impl, bool cached,
             std::uint32_t lanes)
      : table_(table), cached_(cached), lanes_(lanes) {
    const int ci = static_cast<int>(table.cls);
    kernel_ = cached ? impl.cached_section[ci] : impl.section[ci];
    cursors_.resize(std::size_t{kBlockLanes} * kTracks);
    for (std::size_t l = 0; l < kBlockLanes; ++l)
      for (std::size_t j = 0; j < kTracks; ++j) cursors_[l * kTracks + j] = 0;  // record 0
    // A new cache is zero-filled: lo = hi = 0, every lane stale.
    bounds_.assign(std::size_t{kTracks} * kBoundFields * kBlockLanes, 0.0f);
    values_.assign(
        std::size_t{kTracks} * static_cast<std::size_t>(value_fields(table.cls)) * kBlockLanes,
        0.0f);
  }

  // The block's input planes after one section call at `times` (a time a lane).
  std::vector<float> step(const std::vector<float>& times) {
    std::vector<float> block(kInputPlanes * kPlaneFloats, kUntouched);
    SectionLane lane[kBlockLanes];
    float lane_times[kBlockLanes] = {};
    for (std::uint32_t l = 0; l < lanes_; ++l) {
      lane[l].records = table_.records.data();
      lane[l].start = table_.start.data();
      lane[l].key_bounds = table_.key_bounds.data();
      lane[l].span = table_.spans.data();
      lane[l].cursor = cursors_.data() + std::size_t{l} * kTracks;
      lane[l].t = lane_times[l] = times[l];
    }
    SectionArgs a;
    a.count = kTracks;
    a.lanes = lanes_;
    a.lane = lane;
    a.block = block.data();
    a.plane_stride = kPlaneFloats;
    a.plane = kFirstPlane;
    if (cached_) {
      a.bounds = bounds_.data();
      a.values = values_.data();
      a.times = lane_times;
    }
    kernel_(a);
    return block;
  }

  const std::vector<std::int32_t>& cursors() const { return cursors_; }

 private:
  const KeyTable& table_;
  bool cached_;
  std::uint32_t lanes_;
  void (*kernel_)(const SectionArgs&) = nullptr;
  std::vector<std::int32_t> cursors_;
  std::vector<float> bounds_, values_;
};

float block_value(const std::vector<float>& block, int q, std::uint32_t track, std::uint32_t l) {
  return block[static_cast<std::size_t>(kFirstPlane + q) * kPlaneFloats +
               std::size_t{track} * kBlockLanes + l];
}

// The lanes' times step by step: a start spread over every segment and before the first key,
// then each lane's own pattern (on a quarter-frame grid, exact in float): a small step within
// its segment, a step of one frame (one key crossed, or two where keys are one frame apart),
// several keys forward, back, a jump anywhere, to a key exactly, or to ±1e30; every third step
// the times of the step before (every lane's segment still current).
std::vector<std::vector<float>> step_times(std::uint32_t steps) {
  std::mt19937 rng(2026);
  std::uniform_int_distribution<int> quarter(-40, 180);  // t in [-10, 45]
  std::vector<std::vector<float>> out;
  std::vector<float> t(kBlockLanes);
  for (std::uint32_t l = 0; l < kBlockLanes; ++l) t[l] = -6.0f + 2.25f * static_cast<float>(l);
  out.push_back(t);
  for (std::uint32_t s = 1; s < steps; ++s) {
    if (s % 3 != 0) {
      for (std::uint32_t l = 0; l < kBlockLanes; ++l) {
        switch ((s + l) % 8) {
          case 0:
            t[l] += 0.125f;
            break;
          case 1:
            t[l] += 1.0f;
            break;
          case 2:
            t[l] += 5.5f;
            break;
          case 3:
            t[l] -= 3.25f;
            break;
          case 4:
            t[l] = 0.25f * static_cast<float>(quarter(rng));
            break;
          case 5:
            t[l] = kGroupFrames[(s + l) % kGroupFrames.size()];
            break;
          case 6:
            t[l] = kLoneFrames[(s + l) % kLoneFrames.size()];
            break;
          default:
            t[l] = (s + l) % 16 == 7 ? 1e30f : -1e30f;
            break;
        }
      }
    }
    out.push_back(t);
  }
  return out;
}

// Section (records path) and cached_section (segment cache path) of key class `cls` on every
// ISA: the Hermite cubic of the keys within a few float roundings of its terms K, the key's own
// value exactly where u = 0 or on the last record, only the section's planes and slots written;
// the two paths, and every ISA, bitwise the same, over stale and current lanes.
void expect_key_sections(TrackClass cls, std::uint32_t lanes) {
  SCOPED_TRACE("class " + std::to_string(static_cast<int>(cls)) + ", " + std::to_string(lanes) +
               " lanes");
  std::mt19937 rng(static_cast<unsigned>(cls));
  const KeyTable table(cls, rng);
  const int m = table.m;
  constexpr std::uint32_t kSteps = 60;
  const std::vector<std::vector<float>> times = step_times(kSteps);
  // Worst error seen, in units of 2^-24·K (a float rounding of the terms). The limit: about twice
  // the most these keys show on any class (6.9, kVec9Keys), far below the worst case that
  // keys_conditioned allows for (84, segment_conditioning.cpp).
  constexpr double kRoundings = 16;
  double worst = 0;
  std::vector<std::vector<float>> first_isa;  // the scalar implementation's planes, step by step
  for (simd::Isa isa : simd::supported_isas()) {
    SCOPED_TRACE(std::string(simd::isa_name(isa)));
    const simd::Implementation* impl = simd::implementation_for(isa);
    ASSERT_NE(impl, nullptr);
    SectionRun records(table, *impl, false, lanes), cache(table, *impl, true, lanes);
    std::size_t stale = 0, current = 0;
    for (std::uint32_t s = 0; s < kSteps; ++s) {
      SCOPED_TRACE("step " + std::to_string(s));
      const std::vector<std::int32_t> before = records.cursors();
      const std::vector<float> a = records.step(times[s]);
      const std::vector<float> b = cache.step(times[s]);
      for (std::size_t i = 0; i < std::size_t{lanes} * kTracks; ++i)
        ++(before[i] == records.cursors()[i] ? current : stale);
      EXPECT_EQ(records.cursors(), cache.cursors()) << "the cache path keeps the cursors";
      for (std::uint32_t j = 0; j < kTracks; ++j)
        for (std::uint32_t l = 0; l < lanes; ++l)
          for (int q = 0; q < m; ++q) {
            const float got = block_value(a, q, j, l), cached = block_value(b, q, j, l);
            EXPECT_EQ(std::memcmp(&got, &cached, sizeof got), 0)
                << "track " << j << " lane " << l << " component " << q << ": " << got
                << " from the records, " << cached << " from the cache";
            double terms = 0;
            const double want =
                hermite_at(table.keys[j], static_cast<std::size_t>(q), times[s][l], terms);
            if (terms == 0) {
              EXPECT_EQ(got, static_cast<float>(want))
                  << "track " << j << " lane " << l << " component " << q << " at t " << times[s][l]
                  << ": a key's own value";
            } else {
              const double error = std::abs(got - want) / (0x1p-24 * terms);
              worst = std::max(worst, error);
              EXPECT_LE(error, kRoundings)
                  << "track " << j << " lane " << l << " component " << q << " at t " << times[s][l]
                  << ": " << got << " for " << want;
            }
          }
      // The lanes past `lanes` repeat lane 0 (records path); nothing outside the section's
      // planes and slots is written (either path; the cache path's unused lanes come out 0).
      for (std::uint32_t j = 0; j < kTracks; ++j)
        for (std::uint32_t l = lanes; l < kBlockLanes; ++l)
          for (int q = 0; q < m; ++q) EXPECT_EQ(block_value(a, q, j, l), block_value(a, q, j, 0));
      for (const std::vector<float>* block : {&a, &b})
        for (std::size_t plane = 0; plane < kInputPlanes; ++plane)
          for (std::size_t f = 0; f < kPlaneFloats; ++f) {
            const bool section = plane >= kFirstPlane &&
                                 plane < static_cast<std::size_t>(kFirstPlane + m) &&
                                 f < std::size_t{kTracks} * kBlockLanes;
            if (!section) {
              ASSERT_EQ((*block)[plane * kPlaneFloats + f], kUntouched);
            }
          }
      if (isa == simd::Isa::kScalar) {
        first_isa.push_back(a);
      } else {
        ASSERT_LT(s, first_isa.size());
        EXPECT_EQ(std::memcmp(a.data(), first_isa[s].data(), a.size() * sizeof(float)), 0)
            << "the records path differs from the scalar implementation's";
      }
    }
    // Both kinds of lane occur, each in a quarter of the (step, lane, track)s at least (about a
    // third are stale): the test is not one of current lanes only.
    const std::size_t all = std::size_t{kSteps} * lanes * kTracks;
    EXPECT_GT(stale, all / 4);
    EXPECT_GT(current, all / 4);
  }
  ::testing::Test::RecordProperty(
      "worst_error_class_" + std::to_string(static_cast<int>(cls)) + "_" + std::to_string(lanes),
      std::to_string(worst));
}

TEST(CrowdKernels, KeySectionsGiveTheHermiteCubicOnEveryIsaAndPath) {
  for (TrackClass cls : {TrackClass::kScalarKeys, TrackClass::kVec3Keys, TrackClass::kVec6Keys,
                         TrackClass::kVec9Keys})
    for (std::uint32_t lanes : {kBlockLanes, 11u}) expect_key_sections(cls, lanes);
}

}  // namespace
}  // namespace niff2::crowd
