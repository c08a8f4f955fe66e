// Crowd playback benchmarks (docs/performance.md has the table and the exact commands):
//
//   crowd_distinct/<threads>/<isa>  2,048 instances × 64 nodes, each its own clip (Translation,
//                                   RotateX/Y/Z, UniqueScale, HERMITE, 32 keys a channel over 240
//                                   frames), forward 0.5 frame a step, world matrices out
//   crowd_shared/<threads>/<isa>    10,000 instances × 64 nodes playing 16 shared clips at
//                                   distinct phases
//   crowd_one_clip/<threads>/<isa>  crowd_shared with one clip (its records stay in L2): the
//                                   cost of the arithmetic and the output with few record misses
//   crowd_shared_cache/1/<isa>      crowd_shared with the segment cache forced on (kAuto reads
//                                   the 16 clips' records instead)
//   crowd_rig_oyaji_{cache,records}/1/<isa>  crowd_rig_oyaji with the cache forced on and off
//   crowd_rig_oyaji_keys/1/<isa>    crowd_rig_oyaji with key records (RecordForm::kKeys)
//   crowd_distinct_keys/1/<isa>     crowd_distinct, crowd_shared and random_access with key
//   crowd_shared_keys/1/<isa>       records (CompileOptions::records = RecordForm::kKeys: the
//   random_access_keys/1/<isa>      keys stored, each segment's cubic built when read)
//   crowd_distinct_quantised/1/<isa>  the same three with quantised key records
//   crowd_shared_quantised/1/<isa>    (RecordForm::kQuantisedKeys: 24-bit values, 16-bit
//   random_access_quantised/1/<isa>   differentials; every track of the rig qualifies)
//   crowd_distinct_3x4/1/<isa>      crowd_distinct and crowd_shared writing 3×4 row-major
//   crowd_shared_3x4/1/<isa>        matrices (CrowdOptions::world_layout, 48 bytes a node)
//   crowd_blend2/1/<isa>            crowd_shared with every instance blending 2 (crowd_blend4:
//   crowd_blend4/1/<isa>            4) of the 16 clips (docs/blending.md)
//   crowd_additive/1/<isa>          crowd_blend2 with layer 1 additive (its difference from its
//                                   frame 0 at weight 0.5, docs/blending.md rule 7)
//   crowd_lod_<mode>/1/<isa>        2,048 instances of 16 clips of the LOD rig (crowd_rigs::
//                                   make_lod_rig: 90 nodes, three LODs; docs/lod.md) with mode
//                                   full (no distance), lod0 .. lod3 (every instance at a
//                                   distance in that band: 66, 30, 14, 10 nodes evaluated),
//                                   mixed (instance i in band i mod 4) or interval4 (no distance,
//                                   Crowd::set_update_interval 4)
//   crowd_shared_palette/1/<isa>    crowd_shared writing skinning palettes W(t)·W(rest)⁻¹
//   crowd_shared_palette_3x4/1/<isa>  (CrowdOptions::palette_rest_frame = 0), 4×4 and 3×4
//   random_access/<threads>/<isa>   crowd_distinct with every instance jumping to a random frame
//                                   every step
//   crowd_rig/1/<isa>               1,000 instances of the rig with IK legs and constraints
//   crowd_rig_reference             the same work through reference::evaluate (one thread)
//   crowd_rig_oyaji/1/<isa>         1,000 instances of OyajiGirl.niff ($NIFF2_SHARED_DIR/samples)
//   crowd_rig_oyaji_reference       the same work through reference::evaluate
//   memory_floor/<workload>         the bytes crowd_distinct or crowd_shared must move per node
//                                   per step (segment cache read, records read at key crossings,
//                                   world matrix written), moved by a plain streaming loop over
//                                   buffers of the same size: the time the memory system alone
//                                   needs, the floor the crowd is measured against
//
// Counters: ns_per_node     wall-clock nanoseconds per node per step (all threads together)
//           cpu_ns_per_node CPU time of the whole process per node per step (all threads summed:
//                           the work, which on a loaded machine is steadier than wall time)
//           bytes_per_node  resident bytes per node: the compiled clips (each distinct clip once)
//                           plus the crowd's playback state, over instances × nodes
//           bytes_moved_per_node (memory_floor) bytes read and written per node per step
//           world_bytes_per_node the bytes of one world matrix written (64 for 4×4, 48 for 3×4)
//           nodes_evaluated_fraction (crowd_lod) the nodes evaluated a step over all nodes
//           ns_per_evaluated_node (crowd_lod) ns_per_node over that fraction
// Threads are the Crowd's TBB arena size (CrowdOptions::max_threads).
#include <benchmark/benchmark.h>
#include <emmintrin.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "crowd_rigs.hpp"
#include "niff2/engine.hpp"
#include "niff2/io.hpp"
#include "niff2/isa.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"
#include "samples.hpp"

namespace {

using namespace niff2;
using Clock = std::chrono::steady_clock;

struct ClipSet {
  std::vector<std::shared_ptr<const CompiledClip>> clips;
  std::size_t compiled_bytes = 0;
  std::size_t key_bytes = 0;
};

ClipSet make_clips(std::size_t count, std::uint64_t seed0, RecordForm form = RecordForm::kCubic) {
  ClipSet set;
  for (std::size_t i = 0; i < count; ++i) {
    const File file = crowd_rigs::make_plain_rig(seed0 + i);
    const Scene scene(file, "rig.niff");
    set.clips.push_back(compile(scene, CompileOptions{form}));
    set.compiled_bytes += set.clips.back()->stats().compiled_bytes();
    set.key_bytes += set.clips.back()->stats().key_record_bytes;
  }
  return set;
}

const ClipSet& distinct_clips() {
  static const ClipSet set = make_clips(2048, 1);
  return set;
}
const ClipSet& shared_clips() {
  static const ClipSet set = make_clips(16, 100000);
  return set;
}
// The same clips with key records (CompileOptions::records = RecordForm::kKeys).
const ClipSet& distinct_key_clips() {
  static const ClipSet set = make_clips(2048, 1, RecordForm::kKeys);
  return set;
}
const ClipSet& shared_key_clips() {
  static const ClipSet set = make_clips(16, 100000, RecordForm::kKeys);
  return set;
}
// And with quantised key records (RecordForm::kQuantisedKeys: every track of the rig qualifies).
const ClipSet& distinct_quantised_clips() {
  static const ClipSet set = make_clips(2048, 1, RecordForm::kQuantisedKeys);
  return set;
}
const ClipSet& shared_quantised_clips() {
  static const ClipSet set = make_clips(16, 100000, RecordForm::kQuantisedKeys);
  return set;
}
const ClipSet& one_clip() {
  static const ClipSet set = make_clips(1, 100000);
  return set;
}

// World matrices, 64-byte aligned (so the crowd may stream them, CrowdOptions::world_stores).
class WorldBuffer {
 public:
  explicit WorldBuffer(std::size_t n)
      : n_(n), p_(static_cast<float*>(std::aligned_alloc(64, (n * sizeof(float) + 63) / 64 * 64))) {
    std::fill_n(p_.get(), n_, 0.0f);
  }
  std::span<float> span() { return {p_.get(), n_}; }
  float* data() { return p_.get(); }

 private:
  struct Free {
    void operator()(float* p) const { std::free(p); }
  };
  std::size_t n_;
  std::unique_ptr<float, Free> p_;
};

double process_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e9 + static_cast<double>(ts.tv_nsec);
}

// Runs `step` (one crowd step, or the reference's) once per benchmark iteration; the wall and
// process CPU nanoseconds of all of them.
struct StepTimes {
  double ns = 0, cpu = 0;
};
template <class Step>
StepTimes time_steps(benchmark::State& state, Step step) {
  StepTimes t;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const double c0 = process_cpu_ns();
    step();
    benchmark::ClobberMemory();
    t.cpu += process_cpu_ns() - c0;
    t.ns += std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
  }
  return t;
}

void set_counters(benchmark::State& state, double ns, double cpu_ns, std::size_t nodes,
                  double resident) {
  const double steps = static_cast<double>(state.iterations());
  state.counters["ns_per_node"] = ns / (steps * static_cast<double>(nodes));
  state.counters["cpu_ns_per_node"] = cpu_ns / (steps * static_cast<double>(nodes));
  state.counters["bytes_per_node"] = resident / static_cast<double>(nodes);
}

// Instances of `set` (instance i plays clip i % size), phases spread over the clip.
// `layers` > 1: every instance blends that many clips of the set (i % size, then 5 clips on
// each time, at other phases), weights 0.7 / 0.3 or 0.4 / 0.3 / 0.2 / 0.1 (docs/blending.md).
void bm_crowd(benchmark::State& state, const ClipSet* set, std::size_t instances, int threads,
              std::string isa, bool jump, WorldLayout world_layout = WorldLayout::kColumnMajor4x4,
              CrowdOptions::SegmentCache cache = CrowdOptions::SegmentCache::kAuto,
              std::size_t layers = 1, std::optional<double> palette_rest_frame = std::nullopt,
              bool additive = false) {
  CrowdOptions options{isa, threads};
  options.world_layout = world_layout;
  options.segment_cache = cache;
  options.palette_rest_frame = palette_rest_frame;
  Crowd crowd(options);
  std::size_t nodes = 0;
  for (std::size_t i = 0; i < instances; ++i) {
    const auto& clip = set->clips[i % set->clips.size()];
    crowd.add({clip, static_cast<double>((i * 7919) % 2400) * 0.1, 1.0, LoopMode::kLoop});
    nodes += clip->node_count();
    if (layers > 1) {
      static constexpr double kWeights[2][4] = {{0.7, 0.3, 0, 0}, {0.4, 0.3, 0.2, 0.1}};
      std::vector<CrowdLayer> ls;
      for (std::size_t k = 0; k < layers; ++k) {
        ls.push_back({set->clips[(i + 5 * k) % set->clips.size()],
                      static_cast<double>(((i + 31 * k) * 7919) % 2400) * 0.1,
                      1.0,
                      LoopMode::kLoop,
                      kWeights[layers > 2 ? 1 : 0][k],
                      {}});
        if (additive && k > 0) {  // the layer's difference from its frame 0, at weight 0.5
          ls.back().additive = true;
          ls.back().weight = 0.5;
        }
      }
      crowd.set_layers(i, ls);
    }
  }
  WorldBuffer world(crowd.world_floats());
  // Random jump targets, a fresh set for each of 64 steps (cycled).
  std::vector<double> jumps;
  if (jump) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> frame(0, 240);
    jumps.resize(64 * instances);
    for (double& j : jumps) j = frame(rng);
  }
  crowd.advance(0, world.span());  // warm: per-thread scratch, cursors
  std::size_t step = 0;
  const StepTimes t = time_steps(state, [&] {
    if (jump) {
      const double* j = jumps.data() + (step % 64) * instances;
      for (std::size_t i = 0; i < instances; ++i) crowd.seek(i, j[i]);
      crowd.advance(0, world.span());
    } else {
      crowd.advance(0.5, world.span());
    }
    benchmark::DoNotOptimize(world.data());
    ++step;
  });
  set_counters(state, t.ns, t.cpu, nodes,
               static_cast<double>(set->compiled_bytes + crowd.state_bytes()));
  state.counters["world_bytes_per_node"] =
      static_cast<double>(world_floats_per_node(world_layout) * sizeof(float));
}

// ---- level of detail ----------------------------------------------------------------------------

const ClipSet& lod_clips() {
  static const ClipSet set = [] {
    ClipSet out;
    for (std::uint64_t i = 0; i < 16; ++i) {
      const File file = crowd_rigs::make_lod_rig(200 + i);
      out.clips.push_back(compile(Scene(file, "lod.niff")));
      out.compiled_bytes += out.clips.back()->stats().compiled_bytes();
      out.key_bytes += out.clips.back()->stats().key_record_bytes;
    }
    return out;
  }();
  return set;
}

// mode: -1 full, 0..3 that band for every instance, 4 mixed (band i mod 4), 5 interval 4.
void bm_lod(benchmark::State& state, int mode, std::string isa) {
  const ClipSet& set = lod_clips();
  constexpr std::size_t kInstances = 2048;
  Crowd crowd(CrowdOptions{isa, 1});
  const double in_band[4] = {1, 40, 100, 1000};  // crowd_rigs::kLodDistances: 20, 60, 150
  std::size_t nodes = 0;
  double evaluated = 0;
  for (std::size_t i = 0; i < kInstances; ++i) {
    const auto& clip = set.clips[i % set.clips.size()];
    crowd.add({clip, static_cast<double>((i * 7919) % 2400) * 0.1, 1.0, LoopMode::kLoop});
    nodes += clip->node_count();
    if (mode >= 0 && mode <= 4) crowd.set_camera_distance(i, in_band[mode == 4 ? i % 4 : mode]);
    if (mode == 5) crowd.set_update_interval(i, 4);
    evaluated += static_cast<double>(crowd.active_node_count(i)) / (mode == 5 ? 4.0 : 1.0);
  }
  WorldBuffer world(crowd.world_floats());
  crowd.advance(0, world.span());  // warm
  const StepTimes t = time_steps(state, [&] {
    crowd.advance(0.5, world.span());
    benchmark::DoNotOptimize(world.data());
  });
  set_counters(state, t.ns, t.cpu, nodes,
               static_cast<double>(set.compiled_bytes + crowd.state_bytes()));
  const double fraction = evaluated / static_cast<double>(nodes);
  state.counters["nodes_evaluated_fraction"] = fraction;
  state.counters["ns_per_evaluated_node"] = state.counters["ns_per_node"] / fraction;
}

// ---- the memory floor
// ----------------------------------------------------------------------------

// What a forward step of crowd_distinct / crowd_shared moves per node, and a loop that moves
// exactly that with nothing else to do: every node's cached segment read (the whole segment
// cache, one contiguous stream), the records of the segments whose key was crossed (a record
// of the merged track, 32 keys over 240 frames at 0.5 frame a step: 31/480 of them a step,
// read, and written into the cache), and its 16-float world matrix written with streaming
// stores. The crowd's own arithmetic, hierarchy and record misses come on top: the ratio
// crowd / floor says how far the engine is from what the memory system alone allows.
void bm_memory_floor(benchmark::State& state, std::size_t instances) {
  // The crowd's figures, not assumed: its segment cache per instance (crowd_distinct keeps one;
  // crowd_shared's instances read their shared clips' records instead, CrowdOptions::
  // segment_cache kAuto, so its floor is what a cached crowd_shared would move).
  CrowdOptions cached;
  cached.segment_cache = CrowdOptions::SegmentCache::kOn;
  Crowd probe(cached);
  const auto clip = shared_clips().clips[0];
  for (int i = 0; i < 32; ++i) probe.add({clip});
  const std::size_t before = probe.state_bytes();
  for (int i = 0; i < 16; ++i) probe.add({clip});
  const std::size_t per_instance_state = (probe.state_bytes() - before) / 16;
  const std::size_t nodes = clip->node_count();
  const std::size_t cache_floats = per_instance_state / sizeof(float);  // state read a step
  const std::size_t record_floats = 39;  // a merged Translation + Euler + scale segment
  const double crossings = 31.0 / 480.0;
  const std::size_t world_floats = nodes * 16;
  auto aligned = [](std::size_t floats) {
    return static_cast<float*>(std::aligned_alloc(64, (floats * sizeof(float) + 63) / 64 * 64));
  };
  const std::size_t cache_total = (cache_floats * instances + 15) / 16 * 16;
  const std::size_t refresh_floats =
      static_cast<std::size_t>(crossings * static_cast<double>(nodes * record_floats * instances));
  const std::size_t refresh_total = (refresh_floats + 15) / 16 * 16;
  float* cache = aligned(cache_total);
  float* records = aligned(refresh_total);
  WorldBuffer world(world_floats * instances);
  std::fill_n(cache, cache_total, 1.0f);
  std::fill_n(records, refresh_total, 1.0f);
  const std::size_t cache_per_instance = cache_total / instances / 16 * 16;
  const std::size_t refresh_per_instance = refresh_total / instances / 16 * 16;
  double ns = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    __m128 sum = _mm_setzero_ps();
    for (std::size_t i = 0; i < instances; ++i) {
      const float* c = cache + i * cache_per_instance;
      __m128 a = _mm_setzero_ps(), b = a, d = a, e = a;
      for (std::size_t k = 0; k < cache_per_instance; k += 16) {
        a = _mm_add_ps(a, _mm_load_ps(c + k));
        b = _mm_add_ps(b, _mm_load_ps(c + k + 4));
        d = _mm_add_ps(d, _mm_load_ps(c + k + 8));
        e = _mm_add_ps(e, _mm_load_ps(c + k + 12));
      }
      // The crossed segments: read from the records, written into the cache (fewer floats
      // than the cache holds).
      const float* r = records + i * refresh_per_instance;
      float* into = cache + i * cache_per_instance;
      for (std::size_t k = 0; k < refresh_per_instance; k += 4)
        _mm_store_ps(into + k, _mm_load_ps(r + k));
      sum = _mm_add_ps(sum, _mm_add_ps(_mm_add_ps(a, b), _mm_add_ps(d, e)));
      float* w = world.data() + i * world_floats;
      for (std::size_t k = 0; k < world_floats; k += 4) _mm_stream_ps(w + k, sum);
    }
    _mm_sfence();
    benchmark::DoNotOptimize(sum);
    benchmark::ClobberMemory();
    ns += std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
  }
  std::free(cache);
  std::free(records);
  const double steps = static_cast<double>(state.iterations());
  const double all_nodes = static_cast<double>(nodes * instances);
  state.counters["ns_per_node"] = ns / (steps * all_nodes);
  state.counters["bytes_moved_per_node"] =
      static_cast<double>((cache_per_instance + 2 * refresh_per_instance + world_floats) *
                          sizeof(float) * instances) /
      all_nodes;
}

// ---- rigs with constraints and IK: fast vs reference --------------------------------------------

struct RigScene {
  std::unique_ptr<File> file;
  std::unique_ptr<Scene> scene;
  std::shared_ptr<const CompiledClip> clip;
  double end = 0;
};

RigScene make_rig_scene(File file, const std::string& name, CompileOptions options = {}) {
  RigScene r;
  r.file = std::make_unique<File>(std::move(file));
  r.scene = std::make_unique<Scene>(*r.file, name);
  r.clip = compile(*r.scene, options);
  r.end = clip_range(*r.file).end;
  return r;
}

const RigScene& constrained_rig() {
  static const RigScene r = make_rig_scene(crowd_rigs::make_constrained_rig(3), "rig.niff");
  return r;
}

// OyajiGirl.niff from the samples, compiled with cubic records or with key records.
std::optional<RigScene> load_oyaji(RecordForm form) {
  for (const auto& p : testlib::shared_files("samples")) {
    if (p.filename() != "OyajiGirl.niff") continue;
    const auto bytes = read_bytes(p);
    if (!bytes) return std::nullopt;
    auto file = read_file(*bytes);
    if (!file) return std::nullopt;
    return make_rig_scene(std::move(*file), p.string(), CompileOptions{form});
  }
  return std::nullopt;
}

const RigScene* oyaji() {
  static const std::optional<RigScene> r = load_oyaji(RecordForm::kCubic);
  return r ? &*r : nullptr;
}
const RigScene* oyaji_keys() {
  static const std::optional<RigScene> r = load_oyaji(RecordForm::kKeys);
  return r ? &*r : nullptr;
}

constexpr std::size_t kRigInstances = 1000;

double rig_phase(std::size_t i, double end) {
  return end > 0 ? static_cast<double>((i * 7919) % 10000) * 1e-4 * end : 0;
}

void bm_rig_fast(benchmark::State& state, const RigScene* rig, std::string isa,
                 CrowdOptions::SegmentCache cache = CrowdOptions::SegmentCache::kAuto) {
  if (rig == nullptr) {
    state.SkipWithError("no shared/samples/OyajiGirl.niff (set NIFF2_SHARED_DIR)");
    return;
  }
  CrowdOptions options{isa, 1};
  options.segment_cache = cache;
  Crowd crowd(options);
  for (std::size_t i = 0; i < kRigInstances; ++i)
    crowd.add({rig->clip, rig_phase(i, rig->end), 1.0, LoopMode::kLoop});
  WorldBuffer world(crowd.world_floats());
  crowd.advance(0, world.span());
  const StepTimes t = time_steps(state, [&] {
    crowd.advance(0.5, world.span());
    benchmark::DoNotOptimize(world.data());
  });
  const std::size_t nodes = kRigInstances * rig->clip->node_count();
  set_counters(state, t.ns, t.cpu, nodes,
               static_cast<double>(rig->clip->stats().compiled_bytes() + crowd.state_bytes()));
}

// The same work through the oracle: every instance's poses at its own looped time each step.
void bm_rig_reference(benchmark::State& state, const RigScene* rig) {
  if (rig == nullptr) {
    state.SkipWithError("no shared/samples/OyajiGirl.niff (set NIFF2_SHARED_DIR)");
    return;
  }
  std::vector<double> time(kRigInstances);
  for (std::size_t i = 0; i < kRigInstances; ++i) time[i] = rig_phase(i, rig->end);
  const StepTimes t = time_steps(state, [&] {
    for (std::size_t i = 0; i < kRigInstances; ++i) {
      time[i] += 0.5;
      auto pose = reference::evaluate(*rig->scene, reference::looped_frames(*rig->scene, time[i]));
      benchmark::DoNotOptimize(pose.data());
    }
  });
  const std::size_t nodes = kRigInstances * rig->scene->nodes().size();
  set_counters(state, t.ns, t.cpu, nodes, static_cast<double>(rig->clip->stats().key_record_bytes));
}

// Appends rather than prepends: g++ 12 at -O3 reports a false -Werror=restrict inside
// libstdc++ for `"literal" + std::string`.
std::string join(std::initializer_list<std::string_view> parts) {
  std::string s;
  for (std::string_view p : parts) s += p;
  return s;
}

int register_all() {
  std::vector<std::string> isas;
  for (std::string_view s : supported_isa_names()) isas.emplace_back(s);
  for (int threads : {1, 2}) {
    for (const std::string& isa : isas) {
      const std::string suffix = join({"/", std::to_string(threads), "/", isa});
      benchmark::RegisterBenchmark(
          join({"crowd_distinct", suffix}).c_str(),
          [=](benchmark::State& s) { bm_crowd(s, &distinct_clips(), 2048, threads, isa, false); })
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(
          join({"crowd_shared", suffix}).c_str(),
          [=](benchmark::State& s) { bm_crowd(s, &shared_clips(), 10000, threads, isa, false); })
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(
          join({"crowd_one_clip", suffix}).c_str(),
          [=](benchmark::State& s) { bm_crowd(s, &one_clip(), 10000, threads, isa, false); })
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(
          join({"random_access", suffix}).c_str(),
          [=](benchmark::State& s) { bm_crowd(s, &distinct_clips(), 2048, threads, isa, true); })
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
    }
  }
  for (const std::string& isa : isas) {
    const std::string suffix = join({"/1/", isa});
    benchmark::RegisterBenchmark(join({"crowd_distinct_3x4", suffix}).c_str(),
                                 [=](benchmark::State& s) {
                                   bm_crowd(s, &distinct_clips(), 2048, 1, isa, false,
                                            WorldLayout::kRowMajor3x4);
                                 })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(
        join({"crowd_distinct_keys", suffix}).c_str(),
        [=](benchmark::State& s) { bm_crowd(s, &distinct_key_clips(), 2048, 1, isa, false); })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(
        join({"crowd_shared_keys", suffix}).c_str(),
        [=](benchmark::State& s) { bm_crowd(s, &shared_key_clips(), 10000, 1, isa, false); })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(
        join({"random_access_keys", suffix}).c_str(),
        [=](benchmark::State& s) { bm_crowd(s, &distinct_key_clips(), 2048, 1, isa, true); })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(
        join({"crowd_distinct_quantised", suffix}).c_str(),
        [=](benchmark::State& s) { bm_crowd(s, &distinct_quantised_clips(), 2048, 1, isa, false); })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(
        join({"crowd_shared_quantised", suffix}).c_str(),
        [=](benchmark::State& s) { bm_crowd(s, &shared_quantised_clips(), 10000, 1, isa, false); })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(
        join({"random_access_quantised", suffix}).c_str(),
        [=](benchmark::State& s) { bm_crowd(s, &distinct_quantised_clips(), 2048, 1, isa, true); })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(join({"crowd_shared_cache", suffix}).c_str(),
                                 [=](benchmark::State& s) {
                                   bm_crowd(s, &shared_clips(), 10000, 1, isa, false,
                                            WorldLayout::kColumnMajor4x4,
                                            CrowdOptions::SegmentCache::kOn);
                                 })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    for (std::size_t layers : {2, 4})
      benchmark::RegisterBenchmark(join({"crowd_blend", std::to_string(layers), suffix}).c_str(),
                                   [=](benchmark::State& s) {
                                     bm_crowd(s, &shared_clips(), 10000, 1, isa, false,
                                              WorldLayout::kColumnMajor4x4,
                                              CrowdOptions::SegmentCache::kAuto, layers);
                                   })
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(
        join({"crowd_additive", suffix}).c_str(),
        [=](benchmark::State& s) {
          bm_crowd(s, &shared_clips(), 10000, 1, isa, false, WorldLayout::kColumnMajor4x4,
                   CrowdOptions::SegmentCache::kAuto, 2, std::nullopt, true);
        })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(join({"crowd_shared_3x4", suffix}).c_str(),
                                 [=](benchmark::State& s) {
                                   bm_crowd(s, &shared_clips(), 10000, 1, isa, false,
                                            WorldLayout::kRowMajor3x4);
                                 })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    static constexpr const char* kLodModes[] = {"full", "lod0",  "lod1",     "lod2",
                                                "lod3", "mixed", "interval4"};
    for (int mode = -1; mode <= 5; ++mode)
      benchmark::RegisterBenchmark(join({"crowd_lod_", kLodModes[mode + 1], suffix}).c_str(),
                                   [=](benchmark::State& s) { bm_lod(s, mode, isa); })
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
    for (const WorldLayout layout : {WorldLayout::kColumnMajor4x4, WorldLayout::kRowMajor3x4})
      benchmark::RegisterBenchmark(
          join({"crowd_shared_palette", layout == WorldLayout::kRowMajor3x4 ? "_3x4" : "", suffix})
              .c_str(),
          [=](benchmark::State& s) {
            bm_crowd(s, &shared_clips(), 10000, 1, isa, false, layout,
                     CrowdOptions::SegmentCache::kAuto, 1, 0.0);
          })
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
  }
  benchmark::RegisterBenchmark("memory_floor/crowd_distinct",
                               [](benchmark::State& s) { bm_memory_floor(s, 2048); })
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("memory_floor/crowd_shared",
                               [](benchmark::State& s) { bm_memory_floor(s, 10000); })
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  for (const std::string& isa : isas) {
    benchmark::RegisterBenchmark(
        join({"crowd_rig/1/", isa}).c_str(),
        [=](benchmark::State& s) { bm_rig_fast(s, &constrained_rig(), isa); })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RegisterBenchmark("crowd_rig_reference",
                               [](benchmark::State& s) { bm_rig_reference(s, &constrained_rig()); })
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  for (const std::string& isa : isas) {
    benchmark::RegisterBenchmark(join({"crowd_rig_oyaji/1/", isa}).c_str(),
                                 [=](benchmark::State& s) { bm_rig_fast(s, oyaji(), isa); })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(join({"crowd_rig_oyaji_keys/1/", isa}).c_str(),
                                 [=](benchmark::State& s) { bm_rig_fast(s, oyaji_keys(), isa); })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    for (const auto& variant :
         {std::pair{"crowd_rig_oyaji_cache/1/", CrowdOptions::SegmentCache::kOn},
          std::pair{"crowd_rig_oyaji_records/1/", CrowdOptions::SegmentCache::kOff}}) {
      const CrowdOptions::SegmentCache cache = variant.second;  // (clang 14: no captured bindings)
      benchmark::RegisterBenchmark(
          join({variant.first, isa}).c_str(),
          [=](benchmark::State& s) { bm_rig_fast(s, oyaji(), isa, cache); })
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
    }
  }
  benchmark::RegisterBenchmark("crowd_rig_oyaji_reference",
                               [](benchmark::State& s) { bm_rig_reference(s, oyaji()); })
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  return 0;
}

[[maybe_unused]] const int kRegistered = register_all();

}  // namespace
