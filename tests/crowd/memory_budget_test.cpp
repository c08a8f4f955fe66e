// Memory budgets of the fast engine (docs/data-layout.md): a compiled clip's key data is at most
// 2.5× the bytes of the key records it came from, and a crowd keeps at most 64 bytes of playback
// state per node besides its segment cache, which holds at most one segment and its offset (160
// bytes at most) per track. The byte counts are recomputed here from the File model (record sizes
// of niff2-anim-format.md), not taken from the engine's own statistics alone.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <variant>
#include <vector>

#include "crowd_rigs.hpp"
#include "engine_test_util.hpp"
#include "generate.hpp"

namespace niff2 {
namespace {

// Key record bytes of every AnimGroup a node of the scene uses (each group once).
std::size_t key_bytes(const Scene& scene) {
  std::vector<const AnimGroup*> groups;
  for (const SceneNode& n : scene.nodes())
    if (n.group) groups.push_back(n.group);
  std::sort(groups.begin(), groups.end());
  groups.erase(std::unique(groups.begin(), groups.end()), groups.end());
  std::size_t bytes = 0;
  for (const AnimGroup* g : groups) {
    if (g->channels) {
      const ChannelBlock& cb = *g->channels;
      bytes += cb.rotate_axis.size() * 40 + cb.rotate_x.size() * 16 + cb.rotate_y.size() * 16 +
               cb.rotate_z.size() * 16 + cb.orientation_xy.size() * 56 +
               cb.translation.size() * 32 + cb.unique_scale.size() * 32 +
               cb.classical_scale.size() * 32;
    }
    for (const AnimRecord& r : g->records) {
      if (std::holds_alternative<AnimTransform>(r.body)) bytes += 52;
      if (std::holds_alternative<AnimKeyBody>(r.body)) bytes += 64;
      if (std::holds_alternative<AnimBillboardBody>(r.body)) bytes += 20;
    }
  }
  return bytes;
}

struct Budget {
  std::string name;
  std::size_t keys = 0, data = 0, total = 0, state = 0, nodes = 0;
  std::size_t cache = 0, tracks = 0;  // an instance's share of its block's segment cache
  std::size_t split = 0;       // segments stored as several records (ClipStats::split_segments)
  std::size_t key_tracks = 0;  // tracks stored as key records (ClipStats::key_tracks)
};

Budget measure(const Scene& scene, const std::string& name, RecordForm form = RecordForm::kCubic) {
  const auto clip = compile(scene, CompileOptions{form});
  const ClipStats& st = clip->stats();
  Budget b;
  b.name = name;
  b.keys = key_bytes(scene);
  b.data = st.segment_bytes + st.track_bytes;
  b.total = st.compiled_bytes();
  b.nodes = st.nodes;
  b.split = st.split_segments;
  // The crowd's own accounting of one instance's state, minus the per-instance header.
  CrowdOptions records;  // cursors, no cache (measured below)
  records.segment_cache = CrowdOptions::SegmentCache::kOff;
  Crowd one(records), two(records);
  one.add({clip});
  two.add({clip});
  two.add({clip});
  b.state = two.state_bytes() - one.state_bytes();
  // The cache is allocated a block (16 instances) at a time.
  CrowdOptions cached;
  cached.segment_cache = CrowdOptions::SegmentCache::kOn;
  Crowd block(cached), blocks(cached);
  for (int i = 0; i < 16; ++i) block.add({clip});
  for (int i = 0; i < 32; ++i) blocks.add({clip});
  b.cache = (blocks.state_bytes() - block.state_bytes()) / 16 - b.state;
  b.tracks = st.tracks;
  b.key_tracks = st.key_tracks;
  EXPECT_EQ(st.key_record_bytes, b.keys) << name;
  return b;
}

double ratio(std::size_t a, std::size_t b) {
  return b ? static_cast<double>(a) / static_cast<double>(b) : 0.0;
}

void report(const Budget& b) {
  std::printf(
      "%-28s nodes %5zu  keys %9zu B  data %9zu B (%.2fx)  total %9zu B (%.2fx)  state %6.1f "
      "B/node  cache %6.1f B/node  split %zu\n",
      b.name.c_str(), b.nodes, b.keys, b.data, ratio(b.data, b.keys), b.total,
      ratio(b.total, b.keys), ratio(b.state, b.nodes), ratio(b.cache, b.nodes), b.split);
}

// make_random_file seeds 0..99, each within the per-node budgets, summed.
Budget random_files_budget(RecordForm form) {
  Budget sum;
  sum.name = form == RecordForm::kKeys            ? "random files 0..99, keys"
             : form == RecordForm::kQuantisedKeys ? "random files 0..99, quantised"
                                                  : "random files 0..99";
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const File file = content::make_random_file(seed);
    const Budget b = measure(Scene(file, "random.niff"), "seed " + std::to_string(seed), form);
    EXPECT_LE(b.state, 64 * b.nodes) << b.name;
    EXPECT_LE(b.cache, 160 * b.tracks) << b.name;
    sum.keys += b.keys;
    sum.data += b.data;
    sum.total += b.total;
    sum.state += b.state;
    sum.cache += b.cache;
    sum.nodes += b.nodes;
    sum.split += b.split;
    sum.key_tracks += b.key_tracks;
  }
  return sum;
}

TEST(EngineMemory, BenchmarkRigsWithinBudget) {
  for (const auto& [name, file] :
       {std::pair{std::string("plain_rig_32keys"), crowd_rigs::make_plain_rig(1)},
        std::pair{std::string("constrained_rig"), crowd_rigs::make_constrained_rig(3)},
        std::pair{std::string("plain_rig_2keys"), crowd_rigs::make_plain_rig(2, 2)}}) {
    const Scene scene(file, name);
    const Budget b = measure(scene, name);
    report(b);
    EXPECT_LE(b.total, 2.5 * static_cast<double>(b.keys)) << name;
    EXPECT_LE(b.state, 64 * b.nodes) << name;
    EXPECT_LE(b.cache, 160 * b.tracks) << name;
    EXPECT_EQ(b.split, 0u) << name;  // docs/data-layout.md "Long segments": records unchanged
  }
}

// RecordForm::kKeys: a HERMITE track's records hold its keys (18 floats a key for a merged
// Translation + Euler + scale track, against a cubic record's 39) and the rig's one record group
// its bounds (4 floats a key, once a clip), so the benchmark rig's clip and playback state
// shrink to under half: 32 keys · 72 bytes a node of records, where the cubic form has 32 · 156.
TEST(EngineMemory, KeyRecordsShrinkTheBenchmarkRig) {
  const File file = crowd_rigs::make_plain_rig(1);
  const Scene scene(file, "plain_rig_32keys");
  const Budget cubic = measure(scene, "plain_rig_32keys");
  const Budget keys = measure(scene, "plain_rig_32keys, keys", RecordForm::kKeys);
  report(keys);
  EXPECT_EQ(cubic.key_tracks, 0u);
  EXPECT_EQ(keys.key_tracks, keys.tracks);  // every track HERMITE and well conditioned
  EXPECT_EQ(keys.tracks, cubic.tracks);
  EXPECT_EQ(keys.state, cubic.state);
  const std::size_t records = 32 * 18 * 4 * keys.nodes, cubic_records = 32 * 156 * cubic.nodes;
  const std::size_t bounds = 32 * 4 * 4;  // one group: lo, hi, k, w a key
  EXPECT_LE(keys.data, records + bounds + (cubic.data - cubic_records));  // the rest unchanged
  EXPECT_GE(keys.data, records);
  std::printf("plain_rig_32keys: %.0f bytes a node (clip + state) with key records, %.0f cubic\n",
              ratio(keys.total + keys.state, keys.nodes),
              ratio(cubic.total + cubic.state, cubic.nodes));
}

// RecordForm::kQuantisedKeys: the rig's keys fit their grids (every track quantised: its world
// error stays within half the tolerance), 12 floats a key of 9 components (5 bytes a component,
// padded) and 27 floats of grids a track, so the clip and playback state of the crowd_distinct
// clip fit issue 13's 2,000 bytes a node, the segment cache included.
TEST(EngineMemory, QuantisedKeysBringTheBenchmarkRigUnder2000BytesANode) {
  const File file = crowd_rigs::make_plain_rig(1);
  const Scene scene(file, "plain_rig_32keys");
  const Budget keys = measure(scene, "plain_rig_32keys, keys", RecordForm::kKeys);
  const Budget quantised =
      measure(scene, "plain_rig_32keys, quantised", RecordForm::kQuantisedKeys);
  report(quantised);
  const auto clip = compile(scene, CompileOptions{RecordForm::kQuantisedKeys});
  EXPECT_EQ(clip->stats().quantised_tracks, quantised.tracks);
  EXPECT_EQ(quantised.key_tracks, quantised.tracks);
  const std::size_t records = 32 * 12 * 4 * quantised.nodes, grids = 27 * 4 * quantised.nodes;
  const std::size_t exact = 32 * 18 * 4 * keys.nodes;
  EXPECT_EQ(quantised.data, keys.data - exact + records + grids);  // the rest is unchanged
  const double per_node =
      ratio(quantised.total + quantised.state + quantised.cache, quantised.nodes);
  std::printf(
      "plain_rig_32keys: %.0f bytes a node (clip + state + segment cache) quantised, %.0f exact "
      "keys\n",
      per_node, ratio(keys.total + keys.state + keys.cache, keys.nodes));
  EXPECT_LE(per_node, 2000.0);
}

// Key records on the samples and generated files: within the same budgets (the key data of each
// sample, of the generated files together: a small file's extra tables, each with its padding,
// can outweigh what its few key tracks save), and used where the tracks allow it.
TEST(EngineMemory, KeyRecordsWithinBudget) {
  for (RecordForm form : {RecordForm::kKeys, RecordForm::kQuantisedKeys}) {
    const std::string suffix = form == RecordForm::kKeys ? ", keys" : ", quantised";
    std::size_t key_tracks = 0, quantised = 0;
    for (const auto& path : testlib::shared_files("samples")) {
      const File file = *engine_test::load_file(path);
      const Scene scene(file, path.filename().string());
      const Budget b = measure(scene, path.filename().string() + suffix, form);
      report(b);
      EXPECT_LE(b.data, 2.5 * static_cast<double>(b.keys)) << b.name;
      EXPECT_LE(b.state, 64 * b.nodes) << b.name;
      EXPECT_LE(b.cache, 160 * b.tracks) << b.name;
      key_tracks += b.key_tracks;
      quantised += compile(scene, CompileOptions{form})->stats().quantised_tracks;
    }
    const Budget sum = random_files_budget(form);
    report(sum);
    std::printf("%s: key tracks %zu in the samples (%zu quantised), %zu in the random files\n",
                suffix.c_str() + 2, key_tracks, quantised, sum.key_tracks);
    EXPECT_LE(sum.data, 2.5 * static_cast<double>(sum.keys));
    EXPECT_GT(key_tracks + sum.key_tracks, 0u);
    if (form == RecordForm::kQuantisedKeys) {
      EXPECT_GT(quantised, 0u);
    }
  }
}

TEST(EngineMemory, SamplesWithinBudget) {
  const auto files = testlib::shared_files("samples");
  NIFF2_SAMPLES_OR_SKIP(files);
  for (const auto& path : files) {
    const auto file = engine_test::load_file(path);
    ASSERT_TRUE(file.has_value());
    const Scene scene(*file, path.string());
    const Budget b = measure(scene, path.filename().string());
    report(b);
    // The key data; node tables (Budget::total) add a few hundred bytes, which dominate files
    // with almost no keys (LMS-lod.niff: 156 bytes of STATIC records for 18 nodes).
    EXPECT_LE(b.data, 2.5 * static_cast<double>(b.keys)) << b.name;
    EXPECT_LE(b.state, 64 * b.nodes) << b.name;
    EXPECT_LE(b.cache, 160 * b.tracks) << b.name;
    EXPECT_EQ(b.split, 0u) << b.name;
  }
}

TEST(EngineMemory, GeneratedFilesWithinBudget) {
  const Budget sum = random_files_budget(RecordForm::kCubic);
  report(sum);
  EXPECT_LE(sum.data, 2.5 * static_cast<double>(sum.keys));
  // One segment is split: seed 81's OrientationXY X between nearly opposite vectors, which passes
  // within 0.0054 of 0 (at frame 14.01), where a vector's rounding counts against its length
  // (docs/data-layout.md "Long segments"). Every other segment keeps its one record.
  EXPECT_EQ(sum.split, 1u);
}

// CrowdOptions::SegmentCache::kAuto: a crowd of distinct clips keeps the cache (their records
// outweigh it), many instances of one clip read the shared records and keep no cache.
TEST(EngineMemory, AutoSegmentCacheOnlyWhereRecordsOutweighIt) {
  std::vector<std::shared_ptr<const CompiledClip>> clips;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const File file = crowd_rigs::make_plain_rig(seed);
    clips.push_back(compile(Scene(file, "rig.niff")));
  }
  const std::size_t nodes = clips[0]->node_count();
  Crowd distinct, shared;
  for (const auto& c : clips) distinct.add({c});
  for (int i = 0; i < 256; ++i) shared.add({clips[0]});
  // Distinct: a whole block's cache (16 lanes × 64 tracks × 160 B) for 4 instances.
  EXPECT_GE(distinct.state_bytes(), 16 * nodes * 156);
  // Shared: cursors and headers only, 4.9 B a node and 64 B an instance.
  EXPECT_LE(shared.state_bytes(), 256 * (nodes * 8 + 128));
}

}  // namespace
}  // namespace niff2
