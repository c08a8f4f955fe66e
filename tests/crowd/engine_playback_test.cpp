// Playback: segment cursors, Crowd scheduling and allocation-free stepping.
//
//  * An Evaluator that moved through a time sequence (forward, backward, random jumps, loops)
//    returns the same bits as a fresh Evaluator asked for that time (cursors never change a
//    result, only its cost).
//  * Crowd instances (start, speed, loop, clamp) match an Evaluator at the instance's time, and
//    advance() on TBB matches advance_range() run on the caller's own threads, bit for bit.
//  * advance_range() and Evaluator::evaluate() make no heap allocation once their scratch
//    exists: counted by interposing malloc and friends for this test binary (every operator new
//    goes through them), checked first to see an allocation that does happen.
#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "crowd/world_stores.hpp"
#include "crowd_rigs.hpp"
#include "engine_test_util.hpp"
#include "generate.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define NIFF2_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || \
    __has_feature(thread_sanitizer)
#define NIFF2_COUNT_MALLOC 0
#endif
#endif
#if !defined(NIFF2_COUNT_MALLOC) && defined(__GLIBC__)
#define NIFF2_COUNT_MALLOC 1
#endif
#if !defined(NIFF2_COUNT_MALLOC)
#define NIFF2_COUNT_MALLOC 0
#endif

#if NIFF2_COUNT_MALLOC
namespace {
thread_local bool t_counting = false;
thread_local std::size_t t_allocations = 0;
void count() {
  if (t_counting) ++t_allocations;
}
}  // namespace

// glibc's own entry points; the definitions below interpose the public names for this binary.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t align, std::size_t n) {
  count();
  return __libc_memalign(align, n);
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  count();
  return __libc_memalign(align, n);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  count();
  void* p = __libc_memalign(align, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}

namespace {
// Allocations made by the calling thread while f runs.
template <class F>
std::size_t allocations_during(F&& f) {
  t_allocations = 0;
  t_counting = true;
  f();
  t_counting = false;
  return t_allocations;
}
}  // namespace
#endif

namespace niff2 {
namespace {

std::vector<float> fresh(const std::shared_ptr<const CompiledClip>& clip, double t) {
  Evaluator ev(clip);
  std::vector<float> w(ev.world_floats());
  ev.evaluate(t, w);
  return w;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

std::vector<double> time_sequence(double end, std::uint32_t seed) {
  std::vector<double> t;
  for (double x = -2; x <= end + 3; x += 0.37) t.push_back(x);  // forward, small steps
  for (double x = end + 3; x >= -2; x -= 1.13) t.push_back(x);  // backward
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> any(-5, end + 5);
  for (int i = 0; i < 60; ++i) t.push_back(any(rng));                               // random jumps
  for (int i = 0; i < 40; ++i) t.push_back(std::fmod(0.9 * i, end > 0 ? end : 1));  // loops
  return t;
}

void expect_cursors_match_fresh(const Scene& scene, const std::string& what) {
  const auto clip = compile(scene);
  Evaluator ev(clip);
  std::vector<float> w(ev.world_floats());
  double end = 0;
  for (std::size_t f = 0; f < clip->file_count(); ++f) end = std::max(end, clip->range(f).end);
  for (double t : time_sequence(end, 11)) {
    ev.evaluate(t, w);
    ASSERT_TRUE(same_bits(w, fresh(clip, t))) << what << " at frame " << t;
  }
}

TEST(EnginePlayback, CursorsMatchFreshEvaluation) {
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    const File file = content::make_random_file(seed);
    expect_cursors_match_fresh(Scene(file, "random.niff"), "seed " + std::to_string(seed));
  }
  const File rig = crowd_rigs::make_constrained_rig(2, 32, 240);
  expect_cursors_match_fresh(Scene(rig, "rig.niff"), "constrained rig");
  const auto samples = testlib::shared_files("samples");
  NIFF2_SAMPLES_OR_SKIP(samples);
  for (const auto& path : samples) {
    const auto file = engine_test::load_file(path);
    ASSERT_TRUE(file.has_value());
    expect_cursors_match_fresh(Scene(*file, path.string()), path.filename().string());
  }
}

struct CrowdFixture {
  File plain = crowd_rigs::make_plain_rig(21, 12, 100);
  File constrained = crowd_rigs::make_constrained_rig(22, 12, 100);
  File demo = content::make_demo_file(9, 6);
  File plain2 = crowd_rigs::make_plain_rig(23, 12, 100);
  std::vector<std::shared_ptr<const CompiledClip>> clips;
  CrowdFixture() {
    clips.push_back(compile(Scene(plain, "plain.niff")));
    clips.push_back(compile(Scene(constrained, "constrained.niff")));
    clips.push_back(compile(Scene(demo, "demo.niff")));
    clips.push_back(compile(Scene(plain2, "plain2.niff")));
  }
  // Instances of every clip interleaved, with partial blocks in every layout group.
  void fill(Crowd& crowd) const {
    for (int i = 0; i < 75; ++i) {
      CrowdInstance in;
      in.clip = clips[static_cast<std::size_t>(i % 4)];
      in.start = -3.0 + 2.25 * i;
      in.speed = i % 7 == 0 ? -0.75 : 0.25 + 0.125 * (i % 5);
      in.loop = i % 3 == 0 ? LoopMode::kClamp : LoopMode::kLoop;
      crowd.add(in);
    }
  }
};

// Both ways a Crowd reads its tracks (CrowdOptions::segment_cache): the block's segment cache
// and the records through cursors.
CrowdOptions with_cache(CrowdOptions::SegmentCache cache) {
  CrowdOptions o;
  o.segment_cache = cache;
  return o;
}
constexpr CrowdOptions::SegmentCache kCacheModes[] = {CrowdOptions::SegmentCache::kOn,
                                                      CrowdOptions::SegmentCache::kOff};

TEST(EnginePlayback, CrowdMatchesEvaluatorAtEachInstanceTime) {
  for (const auto mode : kCacheModes) {
    SCOPED_TRACE(mode == CrowdOptions::SegmentCache::kOn ? "segment cache" : "records");
    const CrowdFixture fx;
    Crowd crowd(with_cache(mode));
    fx.fill(crowd);
    std::vector<float> world(crowd.world_floats());
    for (int step = 0; step < 25; ++step) {
      crowd.advance(step == 0 ? 0 : 1.5, world);
      for (std::size_t i = 0; i < crowd.size(); ++i) {
        const auto& clip = fx.clips[i % 4];
        Evaluator ev(clip);
        std::vector<float> w(ev.world_floats());
        const double t = crowd.time(i);
        if (i % 3 == 0)
          ev.evaluate(t, w);
        else
          ev.evaluate_looped(t, w);
        ASSERT_EQ(crowd.node_count(i) * 16, w.size());
        ASSERT_EQ(std::memcmp(world.data() + crowd.world_offset(i), w.data(), w.size() * 4), 0)
            << "instance " << i << " step " << step << " time " << t;
      }
    }
    // Times advanced by dt·speed from the start.
    for (std::size_t i = 0; i < crowd.size(); ++i) {
      const double start = -3.0 + 2.25 * static_cast<double>(i);
      const double speed = i % 7 == 0 ? -0.75 : 0.25 + 0.125 * static_cast<double>(i % 5);
      EXPECT_DOUBLE_EQ(crowd.time(i), start + 24 * 1.5 * speed);
    }
  }
}

// A block most of whose lanes seek() reads the records for that step and leaves its segment cache
// as it was (crowd.cpp, run_block); the next steps refresh the cache from there. Every pattern of
// seeks (whole blocks, a few lanes, none) gives the Evaluator's bits at each instance's time, with
// the cache on and with kAuto.
TEST(EnginePlayback, SeeksOfWholeBlocksAndOfSomeLanesMatchTheEvaluator) {
  for (const auto mode : {CrowdOptions::SegmentCache::kOn, CrowdOptions::SegmentCache::kAuto}) {
    const CrowdFixture fx;
    Crowd crowd(with_cache(mode));
    for (int k = 0; k < 2; ++k) fx.fill(crowd);  // whole blocks of 16 in every layout group
    std::vector<float> world(crowd.world_floats());
    std::vector<Evaluator> evaluators;
    for (const auto& clip : fx.clips) evaluators.emplace_back(clip);
    for (int step = 0; step < 24; ++step) {
      for (std::size_t i = 0; i < crowd.size(); ++i) {
        const bool all = step % 6 == 2 || step % 6 == 3;  // two steps of seeks in a row
        const bool some = step % 6 == 5 && i % 5 == 0;
        if (all || some) crowd.seek(i, static_cast<double>((i * 37 + step * 11) % 130) - 12.5);
      }
      crowd.advance(step == 0 ? 0 : 0.75, world);
      for (std::size_t i = 0; i < crowd.size(); ++i) {
        Evaluator& ev = evaluators[(i % 75) % 4];  // fill(): instance k plays clip k % 4
        std::vector<float> w(ev.world_floats());
        const double t = crowd.time(i);
        if ((i % 75) % 3 == 0)
          ev.evaluate(t, w);
        else
          ev.evaluate_looped(t, w);
        ASSERT_EQ(std::memcmp(world.data() + crowd.world_offset(i), w.data(), w.size() * 4), 0)
            << "instance " << i << " step " << step << " time " << t;
      }
    }
  }
}

TEST(EnginePlayback, TbbAndCallerRangesGiveIdenticalOutput) {
  for (const auto mode : kCacheModes) {
    SCOPED_TRACE(mode == CrowdOptions::SegmentCache::kOn ? "segment cache" : "records");
    const CrowdFixture fx;
    Crowd a(with_cache(mode)), b(with_cache(mode));
    fx.fill(a);
    fx.fill(b);
    std::vector<float> wa(a.world_floats()), wb(b.world_floats());
    std::vector<CrowdScratch> scratch;
    scratch.push_back(b.make_scratch());
    scratch.push_back(b.make_scratch());
    for (int step = 0; step < 20; ++step) {
      const double dt = step % 4 == 3 ? -2.0 : 0.75;
      a.advance(dt, wa);
      // b: two caller threads, then uneven sub-ranges on this thread.
      const std::size_t n = b.size();
      if (step % 2 == 0) {
        std::thread t0([&] { b.advance_range(dt, 0, n / 3, wb, scratch[0]); });
        std::thread t1([&] { b.advance_range(dt, n / 3, n, wb, scratch[1]); });
        t0.join();
        t1.join();
      } else {
        for (std::size_t i = 0; i < n; i += 7)
          b.advance_range(dt, i, std::min(n, i + 7), wb, scratch[0]);
      }
      ASSERT_TRUE(same_bits(wa, wb)) << "step " << step;
    }
  }
}

TEST(EnginePlayback, StreamingAndCachedStoresGiveIdenticalOutput) {
  const CrowdFixture fx;
  CrowdOptions cached, streaming;
  cached.world_stores = CrowdOptions::WorldStores::kCached;
  streaming.world_stores = CrowdOptions::WorldStores::kStreaming;
  Crowd a(cached), b(streaming);
  fx.fill(a);
  fx.fill(b);
  // 64-byte aligned so streaming is allowed.
  struct Free {
    void operator()(float* p) const { std::free(p); }
  };
  const std::size_t n = b.world_floats();
  std::unique_ptr<float, Free> pb(
      static_cast<float*>(std::aligned_alloc(64, (n * 4 + 63) / 64 * 64)));
  std::vector<float> wa(n);
  for (int step = 0; step < 5; ++step) {
    a.advance(1.25, wa);
    b.advance(1.25, std::span<float>(pb.get(), n));
    ASSERT_EQ(std::memcmp(wa.data(), pb.get(), n * 4), 0) << "step " << step;
  }
}

// kAuto (the default) streams once the matrices exceed 2 MiB and the span is 64-byte aligned
// (engine.hpp): a crowd that large, on an aligned span, gives what ordinary stores give.
TEST(EnginePlayback, AutoStoresOnALargeCrowdGiveIdenticalOutput) {
  const CrowdFixture fx;
  CrowdOptions cached;
  cached.world_stores = CrowdOptions::WorldStores::kCached;
  Crowd a(cached), b;  // b: CrowdOptions{} is kAuto
  ASSERT_EQ(CrowdOptions{}.world_stores, CrowdOptions::WorldStores::kAuto);
  for (int i = 0; i < 12; ++i) {
    fx.fill(a);
    fx.fill(b);
  }
  const std::size_t n = b.world_floats();
  ASSERT_GT(n * sizeof(float), crowd::kAutoStreamingBytes)
      << "the crowd must be over kAuto's 2 MiB";
  struct Free {
    void operator()(float* p) const { std::free(p); }
  };
  std::unique_ptr<float, Free> pb(
      static_cast<float*>(std::aligned_alloc(64, (n * 4 + 63) / 64 * 64)));
  // The rule crowd.cpp asks on every call: b streams here, unless this process runs scalar.
  EXPECT_EQ(crowd::streams_world(EngineOptions{}.world_stores, active_isa_name() == "scalar",
                                 pb.get(), n),
            active_isa_name() != "scalar");
  std::vector<float> wa(n);
  for (int step = 0; step < 3; ++step) {
    a.advance(1.25, wa);
    b.advance(1.25, std::span<float>(pb.get(), n));
    ASSERT_EQ(std::memcmp(wa.data(), pb.get(), n * 4), 0) << "step " << step;
  }
}

// EngineOptions::world_stores as crowd.cpp decides it for each call (crowd/world_stores.hpp):
// kAuto streams only over 2 MiB of matrices, on a 64-byte aligned span, off the scalar path.
TEST(EnginePlayback, AutoStoresStreamOnlyOverTwoMiBOnAnAlignedSimdSpan) {
  using Stores = EngineOptions::WorldStores;
  alignas(64) static float span[64];
  const std::size_t over = crowd::kAutoStreamingBytes / sizeof(float) + 1;
  const std::size_t at = crowd::kAutoStreamingBytes / sizeof(float);
  EXPECT_TRUE(crowd::streams_world(Stores::kAuto, false, span, over));
  EXPECT_FALSE(crowd::streams_world(Stores::kAuto, false, span, at));
  EXPECT_FALSE(crowd::streams_world(Stores::kAuto, false, span + 1, over)) << "unaligned";
  EXPECT_FALSE(crowd::streams_world(Stores::kAuto, true, span, over)) << "scalar path";
  EXPECT_FALSE(crowd::streams_world(Stores::kCached, false, span, over));
  EXPECT_TRUE(crowd::streams_world(Stores::kStreaming, false, span, 16));
  EXPECT_FALSE(crowd::streams_world(Stores::kStreaming, false, span + 4, 16)) << "unaligned";
  EXPECT_FALSE(crowd::streams_world(Stores::kStreaming, true, span, 16)) << "scalar path";
}

#if NIFF2_COUNT_MALLOC
TEST(EnginePlayback, AdvanceRangeMakesNoHeapAllocation) {
  // The counter sees allocations that do happen.
  ASSERT_GE(allocations_during([] {
              auto p = std::make_unique<std::vector<int>>(100);
              EXPECT_EQ(p->size(), 100u);
            }),
            2u);
  const CrowdFixture fx;
  for (const auto mode : kCacheModes) {
    SCOPED_TRACE(mode == CrowdOptions::SegmentCache::kOn ? "segment cache" : "records");
    Crowd crowd(with_cache(mode));
    fx.fill(crowd);
    std::vector<float> world(crowd.world_floats());
    CrowdScratch scratch = crowd.make_scratch();
    const std::size_t n = crowd.size();
    for (int step = 0; step < 30; ++step) {
      const double dt = step % 10 == 9 ? 37.0 : 0.5;  // forward steps and jumps
      if (step % 5 == 4) crowd.seek(static_cast<std::size_t>(step) % n, -1.0 * step);
      const std::size_t count = allocations_during([&] {
        crowd.advance_range(dt, 0, n / 2, world, scratch);
        crowd.advance_range(dt, n / 2, n, world, scratch);
      });
      EXPECT_EQ(count, 0u) << "step " << step;
    }
  }
  Evaluator ev(fx.clips[1]);
  std::vector<float> w(ev.world_floats());
  for (double t : {0.0, 50.5, 3.25, 99.0, -4.0}) {
    EXPECT_EQ(allocations_during([&] { ev.evaluate(t, w); }), 0u) << "Evaluator at " << t;
    EXPECT_EQ(allocations_during([&] { ev.evaluate_looped(t, w); }), 0u) << "looped " << t;
  }
}
#else
TEST(EnginePlayback, AdvanceRangeMakesNoHeapAllocation) {
  GTEST_SKIP() << "malloc is not interposable here (sanitizer or non-glibc build)";
}
#endif

}  // namespace
}  // namespace niff2
