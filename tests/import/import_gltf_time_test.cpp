// glTF import in time: the imported NIFF, evaluated by the reference evaluator, against the glTF
// curves evaluated here from the spec's formulas (import_gltf_support.hpp: LINEAR, STEP, slerp,
// CUBICSPLINE in seconds). Clips whose first and last keys sit between frames are exact at every
// integer frame, clamped ends included, and the clip covers the source's time span (issue 14
// item 10); --max-error picks the frame rate that meets an error bound, or says it cannot
// (item 11).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "import_gltf_support.hpp"
#include "niff2/gltf_import.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"
#include "niff2/validate.hpp"

namespace niff2 {
namespace {

using gltf_test::find_issue;
using gltf_test::GltfDoc;
using gltf_test::issues_text;
using gltf_test::quat;

// Largest |entry| difference (3×4 part) between the reference evaluator on `f` and the glTF
// spec's world matrices, over the given frames (at `fps` frames per glTF second).
template <class Frames>
double world_difference(const File& f, const GltfDoc& d, double fps, const Frames& frames) {
  const Scene scene(f, "imported.niff");
  double worst = 0;
  for (const double frame : frames) {
    const auto pose = reference::evaluate(scene, frame);
    for (std::size_t i = 0; i < d.nodes().size(); ++i) {
      const NodeId id = scene.find({0, NodeList::kObj, static_cast<u32>(i)});
      const auto w = gltf_test::world_matrix(d.nodes(), static_cast<int>(i), frame / fps);
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 3; ++r)
          worst = std::max(worst, std::abs(pose[id].world[c * 4 + r] - w[c * 4 + r]));
    }
  }
  return worst;
}

std::vector<double> integer_frames(int from, int to) {
  std::vector<double> out;
  for (int f = from; f <= to; ++f) out.push_back(f);
  return out;
}

std::vector<double> sub_frames(double from, double to, int per_frame) {
  std::vector<double> out;
  for (double f = from; f <= to + 1e-9; f += 1.0 / per_frame) out.push_back(f);
  return out;
}

// ---- item 10: the clamped ends ---------------------------------------------------------------

// Khronos BoxAnimated's shape: every channel starts and ends between frames at 30 fps (first
// keys at frames 37.5 and 12.25, last keys at 111.25, 62.5 and 21.25), in all three
// interpolations and on all three paths.
GltfDoc off_frame_clip() {
  GltfDoc d;
  const int box = d.node("Box");
  const int lid = d.node("Lid", {0, 1, 0}, {0, 0, 0, 1}, {1, 1, 1}, box);
  const int tag = d.node("Tag", {1, 0, 0});
  // LINEAR translation, frames 37.5 → 50.25 → 111.25.
  d.animate(box, "translation",
            {"LINEAR", {1.25f, 1.675f, 3.7083333f}, {0, 0, 0, 3, 1, 0, -1, 2, 0.5f}, 3});
  // LINEAR rotation (slerp), frames 37.5 → 62.5: 0.9 rad about a tilted axis.
  std::vector<float> rq;
  for (const auto& q : {quat(0, 0, 1, 0), quat(1, 2, 3, 0.9)})
    rq.insert(rq.end(), q.begin(), q.end());
  d.animate(lid, "rotation", {"LINEAR", {1.25f, 2.0833333f}, rq, 4});
  // CUBICSPLINE scale, frames 12.25 → 21.25, tangents 0.3 and −0.6 per second.
  d.animate(lid, "scale",
            {"CUBICSPLINE",
             {0.40833333f, 0.70833333f},
             {0, 0, 0, 1, 1, 1, 0.3f, 0.3f, 0.3f, -0.6f, -0.6f, -0.6f, 2, 1.5f, 1, 0, 0, 0},
             3});
  // STEP translation, frames 12.25 and 21.25.
  d.animate(tag, "translation", {"STEP", {0.40833333f, 0.70833333f}, {1, 0, 0, 1, 4, 0}, 3});
  return d;
}

TEST(ImportGltfTime, ClampedEndsAreExactAtEveryIntegerFrame) {
  const GltfDoc d = off_frame_clip();
  gltf::ImportOptions o;
  o.tolerance = 1e-7;  // inside the clip, refinement then leaves nothing visible at frames
  const auto r = gltf::import_bytes(d.bytes(), "", o);
  ASSERT_TRUE(r.file) << issues_text(r.report);
  EXPECT_FALSE(r.report.has_errors()) << issues_text(r.report);
  for (const Diagnostic& dg : validate_file(*r.file))
    EXPECT_NE(dg.severity, Diagnostic::Severity::kError) << dg.code << " " << dg.path;

  // Before the first key and after the last, and every frame between: the NIFF is the glTF
  // (float32 storage aside). Frame 37 was 0.12 units off, frames 112 and later 0.06.
  EXPECT_LT(world_difference(*r.file, d, 30, integer_frames(-3, 120)), 2e-6);
  // Each channel says the same of itself.
  for (const auto& c : r.report.channels)
    EXPECT_LT(c.max_error_at_frames, 2e-6) << "nodes[" << c.node << "] " << c.path;
  // Between frames the corners at 37.5 and 111.25 are cut, and the reports say so.
  EXPECT_LE(world_difference(*r.file, d, 30, sub_frames(-2, 118, 16)),
            r.report.max_world_error + 1e-6);

  // The clip covers the source's time span: up to ceil(111.25).
  EXPECT_EQ(r.report.first_frame, 0);
  EXPECT_EQ(r.report.last_frame, 112);
  EXPECT_NE(gltf::to_text(r.report).find("frames 0..112"), std::string::npos)
      << gltf::to_text(r.report);
  const auto& box = r.file->anims()->elements[0].channels->translation;
  ASSERT_GE(box.size(), 2u);
  EXPECT_EQ(box.front().key, 37u);  // the held first value
  EXPECT_EQ(box.back().key, 112u);  // the held last value
  EXPECT_EQ(static_cast<float>(box.front().value[0]), 0.0f);
  EXPECT_EQ(static_cast<float>(box.back().value[2]), 0.5f);
}

TEST(ImportGltfTime, ClampedEndsAreExactAsEulerAnglesToo) {
  const GltfDoc d = off_frame_clip();
  gltf::ImportOptions o;
  o.tolerance = 1e-7;
  o.rotation = gltf::RotationMode::kEuler;
  const auto r = gltf::import_bytes(d.bytes(), "", o);
  ASSERT_TRUE(r.file) << issues_text(r.report);
  EXPECT_FALSE(r.report.has_errors()) << issues_text(r.report);
  EXPECT_LT(world_difference(*r.file, d, 30, integer_frames(-3, 120)), 2e-6);
}

// ---- item 11: an error bound ------------------------------------------------------------------

// A spin of 1.08 rad between keys one 30 fps frame apart (the walk cycle's fastest joint): at
// 30 fps every NIFF segment is one frame, refinement cannot split it, and OrientationXY's
// component-wise interpolation cuts slerp's corner by 0.0215 rad at a quarter of each frame.
GltfDoc fast_spin() {
  GltfDoc d;
  const int n = d.node("Spin");
  std::vector<float> times, rq;
  for (int k = 0; k <= 8; ++k) {
    times.push_back(static_cast<float>(k / 30.0));
    const auto q = quat(0, 0, 1, 1.08 * k);
    rq.insert(rq.end(), q.begin(), q.end());
  }
  d.animate(n, "rotation", {"LINEAR", times, rq, 4});
  return d;
}

TEST(ImportGltfTime, AtTheSourceRateAFastSpinCannotFollowSlerp) {
  const auto r = gltf::import_bytes(fast_spin().bytes(), "", {});
  ASSERT_TRUE(r.file) << issues_text(r.report);
  ASSERT_EQ(r.report.channels.size(), 1u);
  EXPECT_EQ(r.report.channels[0].refined_keys, 0u);
  EXPECT_NEAR(r.report.channels[0].max_error, 0.0215, 5e-4);
  EXPECT_FALSE(r.report.max_error);
  EXPECT_EQ(r.report.fps_multiple, 1u);
}

TEST(ImportGltfTime, MaxErrorPicksTheRateThatMeetsIt) {
  const GltfDoc d = fast_spin();
  gltf::ImportOptions o;
  o.max_error = 1e-3;
  const auto r = gltf::import_bytes(d.bytes(), "", o);
  ASSERT_TRUE(r.file) << issues_text(r.report);
  EXPECT_FALSE(r.report.has_errors()) << issues_text(r.report);
  // 2 frames a key leave (1.08 / 2)³-ish ≈ 2.7e-3; 3 frames ≈ 8e-4.
  EXPECT_EQ(r.report.fps_multiple, 3u);
  EXPECT_EQ(r.report.fps, 90);
  EXPECT_EQ(r.report.base_fps, 30);
  EXPECT_TRUE(r.report.max_error_met);
  EXPECT_NE(gltf::to_text(r.report).find("max error 0.001 met at 90 fps (3 x 30 fps)"),
            std::string::npos)
      << gltf::to_text(r.report);
  EXPECT_EQ(r.file->anims()->elements[0].channels->orientation_xy.back().key, 8u * 3);
  // The bound holds by the spec's own evaluation, between frames too.
  EXPECT_LE(world_difference(*r.file, d, 90, sub_frames(-1, 25, 32)), 1e-3);
  EXPECT_LE(r.report.max_world_error, 1e-3);
  EXPECT_LE(r.report.channels[0].max_error, 1e-3);
}

TEST(ImportGltfTime, MaxErrorThatNoRateMeetsIsAnError) {
  const GltfDoc d = fast_spin();
  gltf::ImportOptions o;
  o.max_error = 1e-12;  // below float32 storage
  const auto r = gltf::import_bytes(d.bytes(), "", o);
  ASSERT_TRUE(r.file) << issues_text(r.report);  // the import with the smallest error
  EXPECT_TRUE(r.report.has_errors());
  EXPECT_FALSE(r.report.max_error_met);
  const gltf::Issue* i = find_issue(r.report, "max-error");
  ASSERT_NE(i, nullptr) << issues_text(r.report);
  EXPECT_EQ(i->severity, gltf::Issue::Severity::kError);
  EXPECT_EQ(r.report.fps, 30.0 * r.report.fps_multiple);
  EXPECT_LE(r.report.fps_multiple, gltf::ImportOptions::kMaxFpsMultiple);
  for (double bad : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    o.max_error = bad;
    const auto b = gltf::import_bytes(d.bytes(), "", o);
    EXPECT_FALSE(b.file) << bad;
    EXPECT_NE(find_issue(b.report, "bad-option"), nullptr) << bad;
  }
}

}  // namespace
}  // namespace niff2
