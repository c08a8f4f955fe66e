// Step 6b of compile (compile/record_groups.hpp): tracks whose records have the same bounds are
// one record group, interleaved record by record and sharing one run of starts; every track still
// reads exactly the records RecordWriter wrote for it.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "compile/clip_data.hpp"
#include "compile/record_groups.hpp"
#include "crowd_rigs.hpp"
#include "generate.hpp"
#include "niff2/engine.hpp"

namespace niff2::compiler {
namespace {

constexpr TrackClass kClass = TrackClass::kVec3;
constexpr std::int32_t kStride = class_stride(kClass);

// A track of kVec3 records with the given inner bounds (-kBigTime .. bounds .. +kBigTime),
// appended to `records`; the coefficient floats are `tag` + their index, so that every record
// of every track is told apart.
TrackRange add_track(std::vector<float>& records, const std::vector<float>& bounds, float tag) {
  const auto first = static_cast<std::int32_t>(records.size());
  for (std::size_t i = 0; i <= bounds.size(); ++i) {
    const float lo = i == 0 ? -kBigTime : bounds[i - 1];
    const float hi = i == bounds.size() ? kBigTime : bounds[i];
    records.push_back(lo);
    records.push_back(hi);
    records.push_back(i == 0 ? 0.0f : lo);
    for (std::int32_t f = kRecordCoef; f < kStride; ++f)
      records.push_back(tag + static_cast<float>(i * 100 + static_cast<std::size_t>(f)));
  }
  return {first, static_cast<std::int32_t>(records.size()) - kStride};
}

// Every track of `table` holds, record by record, the floats written for it in `records`, its
// starts are its records' lo, and its records tile time.
void expect_same_records(const std::vector<float>& records, const std::vector<TrackRange>& tracks,
                         const TrackTable& table) {
  ASSERT_EQ(table.spans.size(), tracks.size());
  for (std::size_t j = 0; j < tracks.size(); ++j) {
    SCOPED_TRACE("track " + std::to_string(j));
    const TrackSpan& s = table.spans[j];
    ASSERT_EQ((tracks[j].second - tracks[j].first) / kStride + 1, s.count);
    for (std::int32_t i = 0; i < s.count; ++i) {
      const auto in = static_cast<std::size_t>(tracks[j].first + i * kStride);
      const auto out = static_cast<std::size_t>(s.first + i * s.step);
      ASSERT_LE(out + kStride, table.records.size() - kRecordPadding);
      for (std::size_t f = 0; f < static_cast<std::size_t>(kStride); ++f)
        EXPECT_EQ(table.records[out + f], records[in + f]) << "record " << i << " field " << f;
      EXPECT_EQ(table.start[static_cast<std::size_t>(s.times + i)], records[in + kRecordLo]);
    }
  }
}

TEST(CompileRecordGroups, TracksWithTheSameBoundsAreInterleaved) {
  std::vector<float> records;
  const TrackRange a = add_track(records, {4, 8}, 1000);
  const TrackRange b = add_track(records, {4, 8}, 2000);
  const TrackRange c = add_track(records, {4, 9}, 3000);  // other bounds: its own group
  const TrackRange d = add_track(records, {4, 9}, 4000);
  // a twice (two nodes sharing an AnimGroup), b, c, d.
  const std::vector<TrackRange> tracks = {a, b, a, c, d};
  const TrackTable table = group_records(kClass, records, tracks);
  expect_same_records(records, tracks, table);
  EXPECT_EQ(table.records.size(), records.size() + kRecordPadding);  // nothing copied twice
  EXPECT_EQ(table.start.size(), 6u);                                 // two groups of 3 records
  const TrackSpan& sa = table.spans[0];
  const TrackSpan& sb = table.spans[1];
  const TrackSpan& sc = table.spans[3];
  EXPECT_EQ(table.spans[2], sa);
  EXPECT_EQ(sa.step, 2 * kStride);
  EXPECT_EQ(sb.first, sa.first + kStride);  // record i of a, then record i of b
  EXPECT_EQ(sb.times, sa.times);
  EXPECT_EQ(sc.step, 2 * kStride);
  EXPECT_NE(sc.times, sa.times);
  EXPECT_EQ(table.spans[4].first, sc.first + kStride);
}

TEST(CompileRecordGroups, ATrackAloneKeepsItsOwnLayout) {
  std::vector<float> records;
  const TrackRange a = add_track(records, {2}, 1000);
  const TrackRange b = add_track(records, {2, 5, 7}, 2000);
  const TrackRange c = add_track(records, {}, 3000);  // one constant record
  const std::vector<TrackRange> tracks = {a, b, c};
  const TrackTable table = group_records(kClass, records, tracks);
  expect_same_records(records, tracks, table);
  for (const TrackSpan& s : table.spans) EXPECT_EQ(s.step, kStride);
  EXPECT_EQ(table.spans[0].first, a.first);
  EXPECT_EQ(table.spans[1].first, b.first);
  EXPECT_EQ(table.spans[2].first, c.first);
}

TEST(CompileRecordGroups, NoTracksNoRecords) {
  const TrackTable table = group_records(kClass, {}, {});
  EXPECT_TRUE(table.records.empty());
  EXPECT_TRUE(table.spans.empty());
  EXPECT_TRUE(table.start.empty());
}

// The number of distinct record groups of a clip, over every class.
std::size_t group_count(const CompiledClip& clip) {
  std::size_t n = 0;
  for (const TrackTable& t : ClipAccess::data(clip).tracks) {
    std::set<std::int32_t> times;
    for (const TrackSpan& s : t.spans) times.insert(s.times);
    n += times.size();
  }
  return n;
}

TEST(CompileRecordGroups, TheBenchmarkRigIsOneGroup) {
  // 64 nodes keyed on the same 32 frames: one merged track a node, all in one group, whose 32
  // starts (a record a key, the last one constant to +kBigTime) are the clip's whole time index.
  const File rig = crowd_rigs::make_plain_rig(3);
  const auto clip = compile(Scene(rig, "rig.niff"));
  EXPECT_EQ(clip->stats().tracks, 64u);
  EXPECT_EQ(group_count(*clip), 1u);
  const TrackTable& t = ClipAccess::data(*clip).tracks[static_cast<int>(TrackClass::kVec9)];
  EXPECT_EQ(t.start.size(), 32u);
  EXPECT_EQ(t.spans[0].step, 64 * class_stride(TrackClass::kVec9));
}

TEST(CompileRecordGroups, TheDemoFilesObjsShareGroups) {
  // make_demo_file keys every Obj on frames 0, 10, 20, ...: its Objs' tracks of one class are one
  // group (the fuzzer's demo seeds, fuzz/corpus/fast_vs_reference/demo*.niff, play this layout).
  const File demo = content::make_demo_file(8, 5);
  const auto clip = compile(Scene(demo, "demo.niff"));
  EXPECT_LE(group_count(*clip) * 2, clip->stats().tracks);
}

TEST(CompileRecordGroups, GeneratedFilesMixGroupsAndLoneTracks) {
  // Both layouts occur in the generated files the crowd tests and the fuzzer's seeds compare
  // against the reference: tracks in groups and tracks alone.
  std::size_t tracks = 0, groups = 0;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const File file = content::make_random_file(seed);
    const auto clip = compile(Scene(file, "random.niff"));
    tracks += clip->stats().tracks;
    groups += group_count(*clip);
  }
  EXPECT_LT(groups, tracks);
  EXPECT_GT(groups, tracks / 10);
  std::printf("make_random_file seeds 0..99: %zu tracks in %zu record groups\n", tracks, groups);
}

}  // namespace
}  // namespace niff2::compiler
