// engine/crowd/evaluator.cpp: the Evaluator, one instance at random times.
//  * An Evaluator that moved through a time sequence (forward, backward, random jumps, loops)
//    returns the same bits as a fresh Evaluator asked for that time (cursors never change a
//    result, only its cost).
//  * EvaluatorOptions choose the implementation (and the world layout) as the old EngineOptions
//    did, and an unknown ISA name is refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "crowd_rigs.hpp"
#include "crowd_test_util.hpp"
#include "engine_test_util.hpp"
#include "generate.hpp"

namespace niff2 {
namespace {

using crowd_test::first_difference;
using crowd_test::same_bits;

std::vector<float> fresh(const std::shared_ptr<const CompiledClip>& clip, double t) {
  Evaluator ev(clip);
  std::vector<float> w(ev.world_floats());
  ev.evaluate(t, w);
  return w;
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

TEST(Evaluator, CursorsMatchFreshEvaluation) {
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

// An Evaluator takes only what it uses (EvaluatorOptions: the implementation, the world layout);
// a Crowd's options add threads, stores and the segment cache. The one struct of both,
// EngineOptions, still compiles where it did: as a Crowd's options and as an Evaluator's, which
// reads its isa and world layout.
static_assert(std::is_same_v<EngineOptions, CrowdOptions>);
static_assert(!std::is_constructible_v<Crowd, EvaluatorOptions>);

TEST(Evaluator, EvaluatorOptionsChooseTheImplementationAsTheOldEngineOptionsDid) {
  const File plain = crowd_rigs::make_plain_rig(3, 7, 40);
  const auto clip = compile(Scene(plain, "a.niff"));
  EXPECT_THROW(Evaluator(clip, EvaluatorOptions{"no-such-isa"}), std::invalid_argument);
  EXPECT_THROW(Evaluator(clip, EngineOptions{"no-such-isa", 0}), std::invalid_argument);
  const std::vector<double> frames{0, 3.5, 17, 41};
  for (const std::string& isa : engine_test::isas()) {
    Evaluator old_spelling(clip, EngineOptions{isa, 0});
    Evaluator from_crowd_options(clip, CrowdOptions{isa, 2});
    Evaluator evaluator(clip, EvaluatorOptions{isa});
    std::vector<float> a(evaluator.world_floats()), b(a.size()), c(a.size());
    for (double t : frames) {
      old_spelling.evaluate(t, a);
      from_crowd_options.evaluate(t, b);
      evaluator.evaluate(t, c);
      EXPECT_EQ(first_difference(a, c), -1) << isa << " at " << t;
      EXPECT_EQ(first_difference(b, c), -1) << isa << " at " << t;
    }
    CrowdOptions rows{isa, 1};
    rows.world_layout = WorldLayout::kRowMajor3x4;
    EXPECT_EQ(Evaluator(clip, rows).world_floats(), clip->node_count() * 12) << isa;
    Crowd crowd(EngineOptions{isa, 1});
    crowd.add({clip, 3.5, 1, LoopMode::kClamp});
    std::vector<float> world(crowd.world_floats());
    crowd.advance(0, world);
    evaluator.evaluate(3.5, c);
    EXPECT_EQ(first_difference(world, c), -1) << isa;
  }
}

}  // namespace
}  // namespace niff2
