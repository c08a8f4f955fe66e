// engine/crowd/crowd_kernels.cpp: seek_segment, the segment search every ISA's section kernels
// share, on record tables written by hand (clip_data.hpp's layout: record i of a track at
// first + i · step, its lo and hi at kRecordLo and kRecordHi, the group's starts at
// TrackTable::start[times + i]). Every expected offset is counted by hand from those tables.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "crowd/crowd_kernels.hpp"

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

}  // namespace
}  // namespace niff2::crowd
