// engine/crowd/crowd.cpp: the Crowd, many instances in blocks of 16 same-layout lanes.
//  * Crowd instances (start, speed, loop, clamp, seeks of whole blocks and of some lanes) match an
//    Evaluator at the instance's time, bit for bit, read through the segment cache and from the
//    records.
//  * advance() on TBB matches advance_range() run on the caller's own threads, bit for bit.
//  * Streaming, cached and kAuto world stores give identical output.
#include <gtest/gtest.h>

#include <algorithm>
#include <concepts>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "crowd/world_stores.hpp"
#include "crowd_test_util.hpp"
#include "niff2/isa.hpp"

namespace niff2 {
namespace {

using crowd_test::CrowdFixture;
using crowd_test::kCacheModes;
using crowd_test::same_bits;
using crowd_test::with_cache;

// A compiled clip's data and a scratch's buffers stay behind the public classes: the engine
// reaches them through ClipAccess and ScratchAccess, a user of engine.hpp cannot.
template <class T>
concept ExposesData = requires(T& t) {
  t.data();
};
static_assert(!ExposesData<const CompiledClip>);
static_assert(!ExposesData<CrowdScratch>);

TEST(Crowd, CrowdMatchesEvaluatorAtEachInstanceTime) {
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
TEST(Crowd, SeeksOfWholeBlocksAndOfSomeLanesMatchTheEvaluator) {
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

TEST(Crowd, TbbAndCallerRangesGiveIdenticalOutput) {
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

TEST(Crowd, StreamingAndCachedStoresGiveIdenticalOutput) {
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
TEST(Crowd, AutoStoresOnALargeCrowdGiveIdenticalOutput) {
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

}  // namespace
}  // namespace niff2
