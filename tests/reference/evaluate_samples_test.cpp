// The reference evaluator on Nintendo's sample files (shared/samples; skipped when absent).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "niff2/io.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"
#include "samples.hpp"

namespace niff2 {
namespace {

using V = std::array<double, 3>;

std::vector<std::filesystem::path> sample_files() {
  return testlib::shared_files("samples");
}

std::optional<File> load(const std::filesystem::path& path) {
  const auto bytes = read_bytes(path);
  if (!bytes) return std::nullopt;
  auto result = read_file(*bytes);
  if (!result) return std::nullopt;
  return std::move(*result);
}

V rot(const reference::NodePose& p, int c) {
  const auto i = static_cast<std::size_t>(c) * 3;
  return {p.rotation[i], p.rotation[i + 1], p.rotation[i + 2]};
}
double dot(const V& a, const V& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

TEST(EvaluateSamples, EverySampleEvaluatesToFiniteMatrices) {
  const auto files = sample_files();
  if (files.empty()) GTEST_SKIP() << "no shared/samples folder (set NIFF2_SHARED_DIR)";
  for (const auto& path : files) {
    SCOPED_TRACE(path.filename().string());
    const auto file = load(path);
    ASSERT_TRUE(file.has_value()) << "cannot read";
    const Scene scene(*file, path.string());
    EXPECT_FALSE(scene.has_errors());
    EXPECT_FALSE(scene.nodes().empty());
    const ClipRange range = clip_range(*file);
    for (double t : {0.0, 0.5, 10.0, 100.0, range.end}) {
      const auto pose = reference::evaluate(scene, t);
      ASSERT_EQ(pose.size(), scene.nodes().size());
      for (std::size_t n = 0; n < pose.size(); ++n)
        for (double v : pose[n].world)
          ASSERT_TRUE(std::isfinite(v)) << "frame " << t << " node " << n;
    }
  }
}

// A sample whose every key array (and NIFF 1.0 record list) ends on the value it starts with:
// a loop by its data (NIFF 1.0 §4-14: a looping animation's initial value equals its final one).
bool loops_by_data(const File& file) {
  auto same = [](double a, double b) {
    return std::abs(a - b) <= 1e-5 * std::max(1.0, std::abs(a));
  };
  auto ends_match = [&](const auto& keys) {
    if (keys.size() < 2) return true;
    for (std::size_t j = 0; j < keys.front().value.size(); ++j)
      if (!same(keys.front().value[j], keys.back().value[j])) return false;
    return true;
  };
  auto transform_of = [](const AnimRecord& r) -> const AnimTransform* {
    if (const auto* t = std::get_if<AnimTransform>(&r.body)) return t;
    if (const auto* k = std::get_if<AnimKeyBody>(&r.body)) return &k->transform;
    return nullptr;
  };
  for (const AnimGroup& g : file.anims()->elements) {
    if (g.channels) {
      const ChannelBlock& c = *g.channels;
      if (!ends_match(c.rotate_axis) || !ends_match(c.rotate_x) || !ends_match(c.rotate_y) ||
          !ends_match(c.rotate_z) || !ends_match(c.orientation_xy) || !ends_match(c.translation) ||
          !ends_match(c.unique_scale) || !ends_match(c.classical_scale))
        return false;
    }
    if (g.records.size() >= 2) {
      const AnimTransform* a = transform_of(g.records.front());
      const AnimTransform* b = transform_of(g.records.back());
      if (!a || !b) continue;
      for (std::size_t j = 0; j < 3; ++j)
        if (!same(a->translate[j], b->translate[j]) || !same(a->rotate[j], b->rotate[j]) ||
            !same(a->scale[j], b->scale[j]))
          return false;
    }
  }
  return true;
}

TEST(EvaluateSamples, LoopingSamplesGiveTheSamePoseAtTheFirstAndLastKey) {
  const auto files = sample_files();
  if (files.empty()) GTEST_SKIP() << "no shared/samples folder (set NIFF2_SHARED_DIR)";
  int looping = 0;
  for (const auto& path : files) {
    SCOPED_TRACE(path.filename().string());
    const auto file = load(path);
    ASSERT_TRUE(file.has_value());
    if (!file->anims() || !loops_by_data(*file)) continue;
    const ClipRange range = clip_range(*file);
    if (!(range.end > range.start)) continue;
    ++looping;
    const Scene scene(*file, path.string());
    const auto first = reference::evaluate(scene, range.start);
    const auto last = reference::evaluate(scene, range.end);
    // Looped playback maps the last key onto the first.
    const auto wrapped = reference::evaluate(scene, reference::looped_frames(scene, range.end));
    for (std::size_t n = 0; n < first.size(); ++n)
      for (std::size_t k = 0; k < 16; ++k) {
        const double v = first[n].world[k];
        EXPECT_NEAR(last[n].world[k], v, 1e-4 * std::max(1.0, std::abs(v)))
            << "node " << n << " entry " << k;
        EXPECT_EQ(wrapped[n].world[k], v);
      }
  }
  // ClusterBird, OyajiGirl, Rings, kirikobu and walk loop by their data; Bridge does not.
  EXPECT_GE(looping, 5);
}

// niff2-ik-research.md §4.2: at frame 0 the solved OyajiGirl chains reproduce the frame-0
// snapshot the exporter wrote into the Joint AnimGroups: Joint1's RotateZ is the knee bend β,
// and Joint0's RotateY is the Y Euler angle (XYZ order) of Q_Cᵀ·R0.
TEST(EvaluateSamples, OyajiGirlFrameZeroReproducesTheStoredKneeAngles) {
  const auto dir = testlib::shared_dir();
  const auto path = dir ? *dir / "samples" / "OyajiGirl.niff" : std::filesystem::path();
  if (!dir || !std::filesystem::exists(path)) GTEST_SKIP() << "no shared/samples/OyajiGirl.niff";
  const auto file = load(path);
  ASSERT_TRUE(file.has_value());
  const Scene scene(*file, "OyajiGirl.niff");
  const auto pose = reference::evaluate(scene, 0);
  ASSERT_EQ(scene.chains().size(), 4u);
  for (const IkChain& chain : scene.chains()) {
    ASSERT_FALSE(chain.broken);
    ASSERT_NE(chain.joint1, kNoNode);
    const SceneNode& j0 = scene.node(chain.joint0);
    const SceneNode& j1 = scene.node(chain.joint1);
    SCOPED_TRACE(j1.name);
    ASSERT_TRUE(j1.group && j1.group->channels && !j1.group->channels->rotate_z.empty());
    ASSERT_TRUE(j0.group && j0.group->channels && !j0.group->channels->rotate_y.empty());
    const double stored_knee = j1.group->channels->rotate_z[0].value[0];
    const double stored_y = j0.group->channels->rotate_y[0].value[0];

    // R1 = R0·Rz(β) for an UP chain: X1 = cos β·X0 + sin β·Y0.
    const auto& p0 = pose[chain.joint0];
    const auto& p1 = pose[chain.joint1];
    const double knee = std::atan2(dot(rot(p1, 0), rot(p0, 1)), dot(rot(p1, 0), rot(p0, 0)));
    EXPECT_NEAR(knee, stored_knee, 1e-3);

    // M = Q_Cᵀ·R0; for M = Rz·Ry·Rx, M(2,0) = −sin y.
    const auto& pc = pose[chain.chain_root];
    const double m20 = dot(rot(pc, 2), rot(p0, 0));  // row 2 of Q_Cᵀ is Q_C's column 2
    EXPECT_NEAR(-std::asin(m20), stored_y, 1e-3);
  }
}

}  // namespace
}  // namespace niff2
