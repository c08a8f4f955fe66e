// Concurrency: what an engine does from many threads at once, checked for equal results here
// and for data races in the ThreadSanitizer tree (preset tsan, which runs this suite and the
// Crowd, Evaluator, CrowdWorldStores and EngineAllocations suites; docs/hardening.md).
//
//  * Many threads, each with its own Evaluator, evaluate one shared CompiledClip (and the
//    reference evaluator reads one shared Scene) at once: every result equals the one-thread one.
//  * Threads compile one Scene at once: the clips evaluate equal.
//  * Crowd::advance on a TBB arena of several threads equals a one-thread crowd, bit for bit.
//  * Caller threads advancing disjoint ranges of one Crowd, each with its own scratch, equal
//    Crowd::advance.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <thread>
#include <vector>

#include "biped.hpp"
#include "niff2/engine.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"

namespace niff2 {
namespace {

constexpr int kThreads = 6;

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

struct Biped {
  File file = content::make_biped();
  Scene scene{file, "biped.niff"};
  std::shared_ptr<const CompiledClip> clip = compile(scene);
};

double frame_of(int thread, int step) {
  return 0.37 * (thread + 1) * step - 2.0;
}

TEST(EngineThreads, ManyThreadsEvaluateOneClipAndOneScene) {
  const Biped biped;
  constexpr int kSteps = 40;
  // One thread first: the expected results.
  std::vector<std::vector<std::vector<float>>> want(kThreads);
  std::vector<std::vector<std::vector<reference::NodePose>>> want_reference(kThreads);
  for (int t = 0; t < kThreads; ++t) {
    Evaluator ev(biped.clip);
    for (int s = 0; s < kSteps; ++s) {
      std::vector<float> w(ev.world_floats());
      ev.evaluate_looped(frame_of(t, s), w);
      want[static_cast<std::size_t>(t)].push_back(w);
      if (s % 8 == 0)
        want_reference[static_cast<std::size_t>(t)].push_back(
            reference::evaluate(biped.scene, frame_of(t, s)));
    }
  }
  std::vector<std::vector<std::vector<float>>> got(kThreads);
  std::vector<int> reference_mismatches(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      const auto ti = static_cast<std::size_t>(t);
      Evaluator ev(biped.clip);
      for (int s = 0; s < kSteps; ++s) {
        std::vector<float> w(ev.world_floats());
        ev.evaluate_looped(frame_of(t, s), w);
        got[ti].push_back(std::move(w));
        if (s % 8 != 0) continue;
        const auto poses = reference::evaluate(biped.scene, frame_of(t, s));
        const auto& expected = want_reference[ti][static_cast<std::size_t>(s / 8)];
        if (poses.size() != expected.size() ||
            std::memcmp(poses.data(), expected.data(),
                        poses.size() * sizeof(reference::NodePose)) != 0)
          ++reference_mismatches[ti];
      }
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) {
    const auto ti = static_cast<std::size_t>(t);
    EXPECT_EQ(reference_mismatches[ti], 0) << "thread " << t;
    for (int s = 0; s < kSteps; ++s)
      ASSERT_TRUE(
          same_bits(got[ti][static_cast<std::size_t>(s)], want[ti][static_cast<std::size_t>(s)]))
          << "thread " << t << " step " << s;
  }
}

TEST(EngineThreads, ThreadsCompileOneSceneAtOnce) {
  const Biped biped;
  std::vector<std::shared_ptr<const CompiledClip>> clips(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] { clips[static_cast<std::size_t>(t)] = compile(biped.scene); });
  for (auto& th : threads) th.join();
  Evaluator want(biped.clip);
  std::vector<float> w(want.world_floats());
  want.evaluate(7.25, w);
  for (const auto& clip : clips) {
    Evaluator ev(clip);
    std::vector<float> g(ev.world_floats());
    ev.evaluate(7.25, g);
    EXPECT_TRUE(same_bits(g, w));
  }
}

void fill(Crowd& crowd, const std::shared_ptr<const CompiledClip>& clip, int count) {
  for (int i = 0; i < count; ++i) {
    CrowdInstance in;
    in.clip = clip;
    in.start = 1.75 * i;
    in.speed = 0.5 + 0.125 * (i % 7);
    in.loop = i % 5 == 0 ? LoopMode::kClamp : LoopMode::kLoop;
    crowd.add(in);
  }
}

TEST(EngineThreads, TbbCrowdEqualsOneThreadCrowd) {
  const Biped biped;
  CrowdOptions many, one;
  many.max_threads = 4;
  one.max_threads = 1;
  Crowd a(many), b(one);
  fill(a, biped.clip, 203);
  fill(b, biped.clip, 203);
  std::vector<float> wa(a.world_floats()), wb(b.world_floats());
  for (int step = 0; step < 12; ++step) {
    a.advance(0.5, wa);
    b.advance(0.5, wb);
    ASSERT_TRUE(same_bits(wa, wb)) << "step " << step;
  }
}

TEST(EngineThreads, CallerThreadsAdvanceDisjointRanges) {
  const Biped biped;
  Crowd a, b;
  fill(a, biped.clip, 203);
  fill(b, biped.clip, 203);
  std::vector<float> wa(a.world_floats()), wb(b.world_floats());
  std::vector<CrowdScratch> scratch;
  for (int t = 0; t < kThreads; ++t) scratch.push_back(b.make_scratch());
  const std::size_t n = b.size();
  for (int step = 0; step < 12; ++step) {
    a.advance(0.5, wa);
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
      threads.emplace_back([&, t] {
        const auto ti = static_cast<std::size_t>(t);
        b.advance_range(0.5, n * ti / kThreads, n * (ti + 1) / kThreads, wb, scratch[ti]);
      });
    for (auto& th : threads) th.join();
    ASSERT_TRUE(same_bits(wa, wb)) << "step " << step;
  }
}

}  // namespace
}  // namespace niff2
