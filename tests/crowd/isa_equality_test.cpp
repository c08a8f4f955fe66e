// Every ISA the CPU runs returns bitwise identical world matrices (docs/fast-engine.md,
// "Determinism"): the Evaluator and the Crowd on generated files, hand-built rigs and the samples,
// compared byte for byte with the scalar implementation.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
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

// For every record form (CompileOptions::records).
void expect_isas_identical(const Scene& scene, const std::string& what) {
  const auto frames = engine_test::probe_frames(scene);
  for (RecordForm form : engine_test::kRecordForms) {
    const auto clip = compile(scene, CompileOptions{form});
    const std::string records = engine_test::form_suffix(form);
    const std::vector<float> scalar =
        engine_test::evaluate_all(clip, EvaluatorOptions{"scalar"}, frames);
    for (const std::string& isa : engine_test::isas()) {
      if (isa == "scalar") continue;
      const std::vector<float> other =
          engine_test::evaluate_all(clip, EvaluatorOptions{isa}, frames);
      const long at = first_difference(scalar, other);
      EXPECT_EQ(at, -1) << what << records << ": " << isa << " differs from scalar at float " << at
                        << " (" << (at >= 0 ? other[static_cast<std::size_t>(at)] : 0) << " vs "
                        << (at >= 0 ? scalar[static_cast<std::size_t>(at)] : 0) << ")";
    }
  }
}

TEST(EngineIsa, GeneratedFilesBitwiseIdenticalAcrossIsas) {
  if (engine_test::isas().size() < 2) GTEST_SKIP() << "this CPU runs only the scalar ISA";
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    const File file = content::make_random_file(seed);
    const Scene scene(file, "random.niff");
    expect_isas_identical(scene, "seed " + std::to_string(seed));
  }
  const File demo = content::make_demo_file(33, 6);
  expect_isas_identical(Scene(demo, "demo.niff"), "demo");
  const File rig = crowd_rigs::make_constrained_rig(9);
  expect_isas_identical(Scene(rig, "rig.niff"), "constrained rig");
}

TEST(EngineIsa, SamplesBitwiseIdenticalAcrossIsas) {
  if (engine_test::isas().size() < 2) GTEST_SKIP() << "this CPU runs only the scalar ISA";
  const auto files = testlib::shared_files("samples");
  NIFF2_SAMPLES_OR_SKIP(files);
  for (const auto& path : files) {
    const auto file = engine_test::load_file(path);
    ASSERT_TRUE(file.has_value());
    expect_isas_identical(Scene(*file, path.string()), path.filename().string());
  }
}

// A crowd of mixed rigs with partial blocks, stepped forward under each ISA.
TEST(EngineIsa, CrowdBitwiseIdenticalAcrossIsas) {
  if (engine_test::isas().size() < 2) GTEST_SKIP() << "this CPU runs only the scalar ISA";
  const File plain = crowd_rigs::make_plain_rig(4, 9, 60);
  const File constrained = crowd_rigs::make_constrained_rig(5, 9, 60);
  for (RecordForm form : engine_test::kRecordForms) {
    SCOPED_TRACE("records" + engine_test::form_suffix(form));
    const auto a = compile(Scene(plain, "a.niff"), CompileOptions{form});
    const auto b = compile(Scene(constrained, "b.niff"), CompileOptions{form});
    if (form != RecordForm::kCubic) {
      ASSERT_GT(a->stats().key_tracks, 0u);
      ASSERT_GT(b->stats().key_tracks, 0u);
    }
    if (form == RecordForm::kQuantisedKeys) {
      ASSERT_GT(a->stats().quantised_tracks, 0u);
      ASSERT_GT(b->stats().quantised_tracks, 0u);
    }
    auto run = [&](const std::string& isa, CrowdOptions::SegmentCache cache) {
      CrowdOptions options{isa, 1};
      options.segment_cache = cache;
      Crowd crowd(options);
      for (int i = 0; i < 37; ++i)
        crowd.add({i % 3 == 0 ? b : a, 1.7 * i, 0.5 + 0.1 * (i % 5),
                   i % 2 ? LoopMode::kLoop : LoopMode::kClamp});
      std::vector<float> world(crowd.world_floats()), all;
      for (int step = 0; step < 12; ++step) {
        crowd.advance(step == 0 ? 0.0 : 3.25, world);
        all.insert(all.end(), world.begin(), world.end());
      }
      return all;
    };
    // Read through the segment cache and from the records: the same bits as well.
    const std::vector<float> scalar = run("scalar", CrowdOptions::SegmentCache::kOff);
    for (const std::string& isa : engine_test::isas()) {
      if (isa != "scalar") {
        EXPECT_EQ(first_difference(scalar, run(isa, CrowdOptions::SegmentCache::kOff)), -1) << isa;
      }
      EXPECT_EQ(first_difference(scalar, run(isa, CrowdOptions::SegmentCache::kOn)), -1)
          << isa << " with the segment cache";
    }
  }
}

}  // namespace
}  // namespace niff2
