// The fast engine against reference::evaluate (SEMANTICS §7: 1e-4·max(1, |value|) per matrix
// entry) on every sample, on generated files and on the demo scene, under every ISA this CPU
// runs. The expected values come from the reference evaluator only.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "crowd_rigs.hpp"
#include "engine_test_util.hpp"
#include "generate.hpp"
#include "samples.hpp"

namespace niff2 {
namespace {

using engine_test::differential;
using engine_test::probe_frames;

class EngineDifferential : public ::testing::TestWithParam<std::string> {};

TEST_P(EngineDifferential, EverySampleMatchesReference) {
  const auto files = testlib::shared_files("samples");
  NIFF2_SAMPLES_OR_SKIP(files);
  for (const auto& path : files) {
    SCOPED_TRACE(path.filename().string());
    const auto file = engine_test::load_file(path);
    ASSERT_TRUE(file.has_value());
    const Scene scene(*file, path.string());
    std::vector<double> frames = probe_frames(scene);
    for (double t = 0; t <= clip_range(*file).end; t += 3.7) frames.push_back(t);
    const auto worst = differential(scene, frames, GetParam());
    EXPECT_LE(worst.excess, 1.0) << worst.where;
  }
}

TEST_P(EngineDifferential, AllSamplesAsOneSceneMatchReference) {
  const auto paths = testlib::shared_files("samples");
  NIFF2_SAMPLES_OR_SKIP(paths);
  std::vector<File> files;
  for (const auto& p : paths) files.push_back(*engine_test::load_file(p));
  std::vector<SceneFile> sf;
  for (std::size_t i = 0; i < files.size(); ++i) sf.push_back({&files[i], paths[i].string()});
  const Scene scene(std::move(sf));
  const auto worst = differential(scene, probe_frames(scene), GetParam());
  EXPECT_LE(worst.excess, 1.0) << worst.where;
}

TEST_P(EngineDifferential, DemoFileMatchesReference) {
  for (std::size_t objs : {1, 4, 17, 64}) {
    const File file = content::make_demo_file(objs, 7);
    const Scene scene(file, "demo.niff");
    const auto worst = differential(scene, probe_frames(scene), GetParam());
    EXPECT_LE(worst.excess, 1.0) << objs << " objs: " << worst.where;
  }
}

TEST_P(EngineDifferential, RandomFilesMatchReference) {
  for (std::uint64_t seed = 0; seed < 120; ++seed) {
    const File file = content::make_random_file(seed);
    const Scene scene(file, "random.niff");
    const auto worst = differential(scene, probe_frames(scene), GetParam());
    EXPECT_LE(worst.excess, 1.0) << "seed " << seed << ": " << worst.where;
  }
}

// The rigs niff2_bench times against the reference (docs/performance.md): the speed rows only
// mean something if the results agree.
TEST_P(EngineDifferential, BenchmarkRigsMatchReference) {
  for (const auto& [name, file] :
       {std::pair{std::string("plain rig"), crowd_rigs::make_plain_rig(1)},
        std::pair{std::string("plain rig, 2 keys"), crowd_rigs::make_plain_rig(2, 2)},
        std::pair{std::string("constrained rig"), crowd_rigs::make_constrained_rig(3)},
        std::pair{std::string("constrained rig, long clip"),
                  crowd_rigs::make_constrained_rig(4, 32, 2400)}}) {
    const Scene scene(file, name);
    std::vector<double> frames = probe_frames(scene);
    for (double t = 0; t <= clip_range(file).end; t += 9.7) frames.push_back(t);
    const auto worst = differential(scene, frames, GetParam());
    EXPECT_LE(worst.excess, 1.0) << name << ": " << worst.where;
  }
}

INSTANTIATE_TEST_SUITE_P(Isa, EngineDifferential, ::testing::ValuesIn(engine_test::isas()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace niff2
