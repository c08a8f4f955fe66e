// glTF import (niff2::gltf, docs/gltf-import.md): STEP, LINEAR and CUBICSPLINE channels, split
// tangents, slerp resampled into OrientationXY and Euler keys, a three-level hierarchy with
// classical and unique scale, key times off integer frames, GLB and external buffers. Every
// import is validated, and sampled with the reference evaluator against the glTF spec's own
// evaluation (import_gltf_support.hpp) within the error the importer reports.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "import/gltf_curves.hpp"
#include "import_gltf_support.hpp"
#include "niff2/gltf_import.hpp"
#include "niff2/io.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"
#include "niff2/validate.hpp"
#include "reference/rules.hpp"

namespace niff2 {
namespace {

using gltf_test::GltfDoc;
using gltf_test::issues_text;
using gltf_test::quat;
using gltf_test::Sampler;

constexpr double kFps = 30;
constexpr double kPi = std::numbers::pi;

gltf::ImportResult import(const GltfDoc& d, gltf::ImportOptions o = {}) {
  return gltf::import_bytes(d.bytes(), "", o);
}

const gltf::ChannelReport& channel(const gltf::ImportReport& r, u32 node, const std::string& path) {
  for (const auto& c : r.channels)
    if (c.node == node && c.path == path) return c;
  ADD_FAILURE() << "no channel report for node " << node << " " << path;
  static const gltf::ChannelReport none;
  return none;
}

bool has_issue(const gltf::ImportReport& r, const std::string& code) {
  for (const auto& i : r.issues)
    if (i.code == code) return true;
  return false;
}

// The imported file passes the validator and the Scene without errors, and round-trips.
void expect_valid(const File& f) {
  for (const Diagnostic& d : validate_file(f))
    EXPECT_NE(d.severity, Diagnostic::Severity::kError)
        << d.code << " " << d.path << ": " << d.message;
  const Scene scene(f, "imported.niff");
  for (const Diagnostic& d : scene.diagnostics())
    EXPECT_NE(d.severity, Diagnostic::Severity::kError) << d.code << " " << d.path;
  const auto bytes = write_file(f);
  auto back = read_file(bytes);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(write_file(*back), bytes);
}

// Largest |entry| difference (3×4 part) between the reference evaluator's world matrices and the
// glTF evaluation, over [0, last] at quarter frames and at every glTF key time.
double world_difference(const File& f, const GltfDoc& d, double fps, double last_frame) {
  const Scene scene(f, "imported.niff");
  std::vector<double> frames;
  for (double t = 0; t <= last_frame + 1e-9; t += 0.25) frames.push_back(t);
  for (const auto& n : d.nodes())
    for (const auto* s : n.anim)
      if (s)
        for (float t : s->times) frames.push_back(t * fps);
  double worst = 0;
  for (double frame : frames) {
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

// Largest error of a translation / scale key array against its glTF sampler, and at integer
// frames only, over [0, last].
std::pair<double, double> vec3_difference(const std::vector<Vec3Key>& keys, const Sampler& s,
                                          double fps, double last_frame) {
  double any = 0, at_frames = 0;
  for (int j = 0; j <= static_cast<int>(last_frame * 16); ++j) {
    const double f = j / 16.0;
    const auto niff = reference::sample_keys(keys, f);
    const auto want = gltf_test::sample(s, f / fps);
    for (std::size_t c = 0; c < 3; ++c) {
      const double e = std::abs((*niff)[c] - want[c]);
      any = std::max(any, e);
      if (j % 16 == 0) at_frames = std::max(at_frames, e);
    }
  }
  return {any, at_frames};
}

double angle_between(const reference::Mat3& a, const std::array<double, 9>& b) {
  reference::Mat3 m;
  m.m = b;
  return gltf::detail::rotation_angle_between(a, m);
}

// ---- STEP, LINEAR, CUBICSPLINE on integer frames -----------------------------------------

TEST(ImportGltf, LinearTranslationOnIntegerFramesIsExact) {
  GltfDoc d;
  const int n = d.node("Mover", {0, 0, 0}, gltf_test::quat_d(0, 1, 0, 0.5), {1, 2, 1});
  d.animate(n, "translation", {"LINEAR", {0, 0.5f, 1}, {0, 0, 0, 3, 1, 0, 3, 4, -2}, 3});
  const auto r = import(d);
  ASSERT_TRUE(r.file) << issues_text(r.report);
  EXPECT_FALSE(r.report.has_errors()) << issues_text(r.report);
  expect_valid(*r.file);

  const auto& c = channel(r.report, 0, "translation");
  EXPECT_EQ(c.interpolation, "LINEAR");
  EXPECT_EQ(c.channel, "Translation");
  EXPECT_EQ(c.source_keys, 3u);
  EXPECT_EQ(c.keys, 3u);
  EXPECT_EQ(c.refined_keys, 0u);
  EXPECT_EQ(c.rounded_keys, 0u);
  EXPECT_LT(c.max_error, 1e-6);
  EXPECT_EQ(r.report.first_frame, 0);
  EXPECT_EQ(r.report.last_frame, 30);

  const AnimGroup& g = r.file->anims()->elements[0];
  const ChannelBlock& b = *g.channels;
  EXPECT_EQ(b.use_animation_channel, channel_bit(Channel::kTranslation) |
                                         channel_bit(Channel::kOrientationXY) |
                                         channel_bit(Channel::kClassicalScale));
  ASSERT_EQ(b.translation.size(), 3u);
  EXPECT_EQ(b.translation[1].key, 15u);
  EXPECT_EQ(b.translation[1].interpolation, interp::kLinear);
  EXPECT_EQ(static_cast<float>(b.translation[1].value[0]), 3.0f);
  EXPECT_EQ(b.translation[2].key, 30u);
  // The rest pose: single CONST keys at frame 0.
  ASSERT_EQ(b.orientation_xy.size(), 1u);
  EXPECT_EQ(b.orientation_xy[0].interpolation, interp::kConst);
  EXPECT_NEAR(b.orientation_xy[0].value[0], std::cos(0.5), 1e-6);  // X axis = (cos, 0, -sin)
  EXPECT_NEAR(b.orientation_xy[0].value[2], -std::sin(0.5), 1e-6);
  ASSERT_EQ(b.classical_scale.size(), 1u);
  EXPECT_EQ(static_cast<float>(b.classical_scale[0].value[1]), 2.0f);
  EXPECT_TRUE(b.unique_scale.empty());

  const auto [any, at_frames] = vec3_difference(b.translation, *d.nodes()[0].anim[0], kFps, 30);
  EXPECT_LE(any, c.max_error + 1e-6);
  EXPECT_LT(r.report.max_world_error, 1e-5);
  EXPECT_LE(world_difference(*r.file, d, kFps, 30), r.report.max_world_error + 1e-6);
  EXPECT_GT(r.report.world_samples, 100u);
}

TEST(ImportGltf, StepBecomesConstExactAtIntegerFrames) {
  GltfDoc d;
  const int a = d.node("OnFrames");
  const int b = d.node("OffFrames");
  d.animate(a, "scale", {"STEP", {0, 0.5f, 1}, {1, 1, 1, 2, 2, 2, 0.5f, 1, 3}, 3});
  // 0.25 s, 0.5 s, 1 s = frames 7.5, 15, 30.
  d.animate(b, "scale", {"STEP", {0.25f, 0.5f, 1}, {1, 1, 1, 4, 1, 1, 2, 2, 2}, 3});
  const auto r = import(d);
  ASSERT_TRUE(r.file) << issues_text(r.report);
  EXPECT_FALSE(r.report.has_errors()) << issues_text(r.report);
  expect_valid(*r.file);

  const auto& on = channel(r.report, 0, "scale");
  EXPECT_EQ(on.interpolation, "STEP");
  EXPECT_EQ(on.rounded_keys, 0u);
  EXPECT_LT(on.max_error, 1e-6);
  const auto& ka = r.file->anims()->elements[0].channels->classical_scale;
  ASSERT_EQ(ka.size(), 3u);
  for (const auto& k : ka) EXPECT_EQ(k.interpolation, interp::kConst);
  EXPECT_EQ(ka[1].key, 15u);

  const auto& off = channel(r.report, 1, "scale");
  EXPECT_EQ(off.rounded_keys, 1u);  // 7.5 → 8
  EXPECT_NEAR(off.max_time_shift, 0.5, 1e-6);
  EXPECT_LT(off.max_error_at_frames, 1e-6);  // a step moved to the next frame: exact on frames
  // Before its first key (7.5 → 8) each side holds that key's value: no error even between
  // frames. (Steps later than the first key are tested below.)
  EXPECT_LT(off.max_error, 1e-6);
  const auto& kb = r.file->anims()->elements[1].channels->classical_scale;
  ASSERT_EQ(kb.size(), 3u);
  EXPECT_EQ(kb[0].key, 8u);
  EXPECT_EQ(kb[1].key, 15u);
  EXPECT_EQ(kb[2].key, 30u);
  const auto [any, at_frames] = vec3_difference(kb, *d.nodes()[1].anim[2], kFps, 30);
  EXPECT_LT(at_frames, 1e-6);
  EXPECT_LE(any, off.max_error + 1e-6);
  EXPECT_LE(world_difference(*r.file, d, kFps, 30), r.report.max_world_error + 1e-6);
}

TEST(ImportGltf, StepOffFramesMovesToTheNextFrame) {
  GltfDoc d;
  const int n = d.node("Blink");
  // Steps at 0, 0.375 s (frame 11.25), 0.625 s (18.75) and float32 0.8 s (24.0000004: on frame
  // 24 for the importer, which snaps times within 1e-4 frames).
  d.animate(n, "translation",
            {"STEP", {0, 0.375f, 0.625f, 0.8f}, {0, 0, 0, 0, 5, 0, 1, 5, 0, 1, 5, 9}, 3});
  const auto r = import(d);
  ASSERT_TRUE(r.file) << issues_text(r.report);
  EXPECT_FALSE(r.report.has_errors()) << issues_text(r.report);
  const auto& c = channel(r.report, 0, "translation");
  EXPECT_EQ(c.rounded_keys, 2u);
  EXPECT_NEAR(c.max_time_shift, 0.75, 1e-6);  // 11.25 → 12
  EXPECT_LT(c.max_error_at_frames, 1e-6);     // exact on every integer frame
  EXPECT_NEAR(c.max_error, 5.0, 1e-6);        // in [11.25, 12) the 5-unit step is not there yet
  const auto& keys = r.file->anims()->elements[0].channels->translation;
  ASSERT_EQ(keys.size(), 4u);
  EXPECT_EQ(keys[1].key, 12u);
  EXPECT_EQ(keys[2].key, 19u);
  EXPECT_EQ(keys[3].key, 24u);
  // The spec's strict evaluation agrees (up to frame 23: at exactly frame 24 it is still
  // 3.6e-7 frames before float32 0.8 s).
  const auto [any, at_frames] = vec3_difference(keys, *d.nodes()[0].anim[0], kFps, 23);
  EXPECT_LT(at_frames, 1e-6);
  EXPECT_NEAR(any, 5.0, 1e-6);
  EXPECT_LE(any, c.max_error + 1e-6);
}

TEST(ImportGltf, CubicSplineTangentsBecomePerFrame) {
  GltfDoc d;
  const int n = d.node("Cubic");
  // Keys at 0, 1, 2 s; in-tangent == out-tangent at each key (units per second).
  d.animate(n, "translation",
            {"CUBICSPLINE",
             {0, 1, 2},
             {0,  0, 0, 0, 0,  0, 3,  0, -6,  // key 0: in, value, out
              -9, 6, 0, 5, 1,  2, -9, 6, 0,   // key 1
              1,  1, 1, 2, -1, 0, 1,  1, 1},  // key 2
             3});
  const auto r = import(d);
  ASSERT_TRUE(r.file) << issues_text(r.report);
  expect_valid(*r.file);
  const auto& c = channel(r.report, 0, "translation");
  EXPECT_EQ(c.interpolation, "CUBICSPLINE");
  EXPECT_EQ(c.tangent_splits, 0u);
  EXPECT_EQ(c.refined_keys, 0u);
  EXPECT_EQ(c.keys, 3u);
  EXPECT_LT(c.max_error, 1e-5);
  const auto& keys = r.file->anims()->elements[0].channels->translation;
  ASSERT_EQ(keys.size(), 3u);
  for (const auto& k : keys) EXPECT_EQ(k.interpolation, interp::kHermite);
  EXPECT_EQ(keys[1].key, 30u);
  EXPECT_FLOAT_EQ(keys[0].differential[0], 3.0f / 30);  // out-tangent of key 0, per frame
  EXPECT_FLOAT_EQ(keys[0].differential[2], -6.0f / 30);
  EXPECT_FLOAT_EQ(keys[1].differential[0], -9.0f / 30);
  EXPECT_FLOAT_EQ(keys[2].differential[1], 1.0f / 30);  // the last key: its in-tangent
  const auto [any, at_frames] = vec3_difference(keys, *d.nodes()[0].anim[0], kFps, 60);
  EXPECT_LE(any, c.max_error + 1e-6);
  EXPECT_LE(world_difference(*r.file, d, kFps, 60), r.report.max_world_error + 1e-6);
  EXPECT_LT(r.report.max_world_error, 1e-5);
}

TEST(ImportGltf, CubicSplineSplitTangentsAreRefinedAtIntegerFrames) {
  GltfDoc d;
  const int n = d.node("Kink");
  // Key 1 arrives with slope +6/s and leaves with −6/s: NIFF keeps one tangent per key.
  d.animate(n, "translation",
            {"CUBICSPLINE",
             {0, 1, 2},
             {0, 0, 0, 0, 0, 0, 6, 0, 0, 6, 0, 0, 6, 0, 0, -6, 0, 0, -6, 0, 0, 0, 0, 0, -6, 0, 0},
             3});
  const auto r = import(d);
  ASSERT_TRUE(r.file) << issues_text(r.report);
  expect_valid(*r.file);
  const auto& c = channel(r.report, 0, "translation");
  EXPECT_EQ(c.tangent_splits, 1u);
  EXPECT_GT(c.refined_keys, 0u);
  const auto& keys = r.file->anims()->elements[0].channels->translation;
  // The key at frame 30 keeps the out-tangent; the segment into it is split down to one frame,
  // and that frame is a straight line (the Hermite would end with the wrong slope).
  const Vec3Key* k30 = nullptr;
  const Vec3Key* k29 = nullptr;
  for (const auto& k : keys) {
    if (k.key == 30) k30 = &k;
    if (k.key == 29) k29 = &k;
  }
  ASSERT_NE(k30, nullptr);
  ASSERT_NE(k29, nullptr);
  EXPECT_FLOAT_EQ(k30->differential[0], -6.0f / 30);
  EXPECT_EQ(k29->interpolation, interp::kLinear);
  EXPECT_LT(c.max_error, 2e-3);  // a 1-frame chord of a curve bending 0.4 units/frame²
  const auto [any, at_frames] = vec3_difference(keys, *d.nodes()[0].anim[0], kFps, 60);
  EXPECT_LE(any, c.max_error + 1e-6);
  EXPECT_LT(at_frames, 1e-5);  // every key holds the curve's value at its frame
  EXPECT_LE(world_difference(*r.file, d, kFps, 60), r.report.max_world_error + 1e-6);
}

// ---- rotations -------------------------------------------------------------------------------

// Identity → 170° about Z → that plus 120° about X: slerp over large angles.
void add_big_rotation(GltfDoc& d, int n, const std::string& interpolation) {
  const auto q0 = quat(0, 0, 1, 0), q1 = quat(0, 0, 1, 170 * kPi / 180);
  // q2 = q1 · Rx(120°)
  const auto qx = quat(1, 0, 0, 120 * kPi / 180);
  const std::array<float, 4> q2 = {q1[3] * qx[0] + q1[0] * qx[3] + q1[1] * qx[2] - q1[2] * qx[1],
                                   q1[3] * qx[1] - q1[0] * qx[2] + q1[1] * qx[3] + q1[2] * qx[0],
                                   q1[3] * qx[2] + q1[0] * qx[1] - q1[1] * qx[0] + q1[2] * qx[3],
                                   q1[3] * qx[3] - q1[0] * qx[0] - q1[1] * qx[1] - q1[2] * qx[2]};
  std::vector<float> out;
  for (const auto& q : {q0, q1, q2}) {
    if (interpolation == "CUBICSPLINE") out.insert(out.end(), {0, 0, 0, 0});
    out.insert(out.end(), q.begin(), q.end());
    if (interpolation == "CUBICSPLINE") out.insert(out.end(), {0, 0, 0, 0});
  }
  d.animate(n, "rotation", {interpolation, {0, 1, 2}, out, 4});
}

TEST(ImportGltf, SlerpResampledIntoOrientationXY) {
  GltfDoc d;
  const int n = d.node("Spinner", {1, 2, 3});
  add_big_rotation(d, n, "LINEAR");
  const auto r = import(d);
  ASSERT_TRUE(r.file) << issues_text(r.report);
  EXPECT_FALSE(r.report.has_errors()) << issues_text(r.report);
  expect_valid(*r.file);
  const auto& c = channel(r.report, 0, "rotation");
  EXPECT_EQ(c.channel, "OrientationXY");
  EXPECT_TRUE(c.angular);
  EXPECT_GT(c.refined_keys, 0u);  // component-wise axes interpolation is not slerp
  EXPECT_EQ(c.keys, 3 + c.refined_keys);
  EXPECT_LT(c.max_error, 1.5e-4);  // tolerance 1e-4 (plus float storage)
  const auto& keys = r.file->anims()->elements[0].channels->orientation_xy;
  double worst = 0;
  for (int j = 0; j <= 60 * 16; ++j) {
    const double f = j / 16.0;
    const auto want = gltf_test::quat_matrix(gltf_test::sample(*d.nodes()[0].anim[1], f / kFps));
    worst = std::max(worst, angle_between(reference::orientation_xy_rotation(keys, f), want));
  }
  EXPECT_LE(worst, c.max_error + 1e-7);
  EXPECT_LE(world_difference(*r.file, d, kFps, 60), r.report.max_world_error + 1e-6);
  EXPECT_LT(r.report.max_world_error, 1e-3);
}

TEST(ImportGltf, SlerpResampledIntoEulerKeys) {
  GltfDoc d;
  const int n = d.node("Spinner");
  add_big_rotation(d, n, "LINEAR");
  gltf::ImportOptions o;
  o.rotation = gltf::RotationMode::kEuler;
  const auto r = import(d, o);
  ASSERT_TRUE(r.file) << issues_text(r.report);
  expect_valid(*r.file);
  const auto& c = channel(r.report, 0, "rotation");
  EXPECT_EQ(c.channel, "RotateX/Y/Z");
  EXPECT_LT(c.max_error, 1.5e-4);
  const ChannelBlock& b = *r.file->anims()->elements[0].channels;
  EXPECT_EQ(r.file->anims()->elements[0].rot_order, rot_order::kXYZ);
  EXPECT_TRUE(b.orientation_xy.empty());
  ASSERT_EQ(b.rotate_x.size(), c.keys);
  ASSERT_EQ(b.rotate_z.size(), c.keys);
  double worst = 0;
  for (int j = 0; j <= 60 * 16; ++j) {
    const double f = j / 16.0;
    const reference::Vec3 e = {(*reference::sample_keys(b.rotate_x, f))[0],
                               (*reference::sample_keys(b.rotate_y, f))[0],
                               (*reference::sample_keys(b.rotate_z, f))[0]};
    const auto want = gltf_test::quat_matrix(gltf_test::sample(*d.nodes()[0].anim[1], f / kFps));
    worst = std::max(worst, angle_between(reference::euler_rotation(e, rot_order::kXYZ), want));
  }
  EXPECT_LE(worst, c.max_error + 1e-7);
  EXPECT_LE(world_difference(*r.file, d, kFps, 60), r.report.max_world_error + 1e-6);
}

TEST(ImportGltf, EulerKeysUnwrapAFullTurn) {
  GltfDoc d;
  const int n = d.node("Wheel");
  std::vector<float> out;
  for (int k = 0; k <= 3; ++k) {
    const auto q = quat(0, 0, 1, k * 2 * kPi / 3);
    out.insert(out.end(), q.begin(), q.end());
  }
  d.animate(n, "rotation", {"LINEAR", {0, 1, 2, 3}, out, 4});
  gltf::ImportOptions o;
  o.rotation = gltf::RotationMode::kEuler;
  const auto r = import(d, o);
  ASSERT_TRUE(r.file) << issues_text(r.report);
  // About one axis, linear Euler angles are slerp: no refinement, and the angle keeps
  // climbing (0, 120°, 240°, 360°) instead of wrapping back to 0.
  const auto& c = channel(r.report, 0, "rotation");
  EXPECT_EQ(c.refined_keys, 0u);
  EXPECT_LT(c.max_error, 1e-6);
  const auto& z = r.file->anims()->elements[0].channels->rotate_z;
  ASSERT_EQ(z.size(), 4u);
  for (std::size_t i = 0; i < z.size(); ++i)
    EXPECT_NEAR(z[i].value[0], static_cast<double>(i) * 2 * kPi / 3, 1e-5) << "key " << i;
}

TEST(ImportGltf, EulerDecompositionRoundTripsEveryBranch) {
  // euler_xyz(R) composes back to R (R = Rz·Ry·Rx), gimbal lock included.
  for (double x : {0.0, 0.3, -2.5, kPi})
    for (double y : {0.0, 0.7, -1.2, kPi / 2, -kPi / 2})
      for (double z : {0.0, 1.1, -3.0}) {
        const auto r = reference::euler_rotation({x, y, z}, rot_order::kXYZ);
        const auto e = gltf::detail::euler_xyz(r, {0.1, 0.1, 0.1});
        EXPECT_LT(
            gltf::detail::rotation_angle_between(reference::euler_rotation(e, rot_order::kXYZ), r),
            1e-7)
            << x << " " << y << " " << z;
      }
}

// ---- hierarchy and scale --------------------------------------------------------------------

// Root (non-uniform scale, animated rotation) → Arm (cubic rotation, translation) → Hand
// (animated translation and scale).
void three_levels(GltfDoc& d) {
  const int root = d.node("Root", {0, 1, 0}, {0, 0, 0, 1}, {2, 1, 0.5});
  const int arm = d.node("Arm", {1, 0, 0}, {0, 0, 0, 1}, {1, 1, 1}, root);
  const int hand = d.node("Hand", {0, 1.5, 0}, {0, 0, 0, 1}, {1, 1, 1}, arm);
  std::vector<float> rq;
  for (double a : {0.0, 0.8, 1.6}) {
    const auto q = quat(0, 1, 0, a);
    rq.insert(rq.end(), q.begin(), q.end());
  }
  d.animate(root, "rotation", {"LINEAR", {0, 1, 2}, rq, 4});
  add_big_rotation(d, arm, "CUBICSPLINE");
  d.animate(hand, "translation", {"LINEAR", {0, 2}, {0, 1.5f, 0, 0, 3, 1}, 3});
  d.animate(hand, "scale", {"LINEAR", {0.5f, 1.5f}, {1, 1, 1, 3, 1, 1}, 3});
}

TEST(ImportGltf, ThreeLevelHierarchyMatchesTheMatrixStack) {
  GltfDoc d;
  three_levels(d);
  const auto r = import(d);
  ASSERT_TRUE(r.file) << issues_text(r.report);
  EXPECT_FALSE(r.report.has_errors()) << issues_text(r.report);
  expect_valid(*r.file);
  const File& f = *r.file;
  ASSERT_EQ(f.objs()->elements.size(), 3u);
  const auto& objs = f.objs()->elements;
  EXPECT_EQ(objs[0].parent_link, kNone);
  EXPECT_EQ(objs[1].parent_link, 0u);
  EXPECT_EQ(objs[2].parent_link, 1u);
  EXPECT_EQ(objs[0].child_links, std::vector<u32>{1});
  EXPECT_EQ(objs[1].child_links, std::vector<u32>{2});
  EXPECT_EQ(f.scene()->obj_links, std::vector<u32>{0});
  EXPECT_EQ(f.names()->elements[objs[2].name_index].str(), "Hand");
  EXPECT_EQ(f.names()->elements[f.scene()->name_index].str(), "TestScene");
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(objs[i].anim_link, i);
  EXPECT_EQ(r.report.nodes, 3u);
  EXPECT_EQ(r.report.animated_nodes, 3u);
  EXPECT_EQ(r.report.channels.size(), 4u);
  EXPECT_EQ(channel(r.report, 1, "rotation").interpolation, "CUBICSPLINE");

  const Scene scene(f, "x.niff");
  EXPECT_EQ(scene.node(scene.find({0, NodeList::kObj, 2})).parent,
            scene.find({0, NodeList::kObj, 1}));
  const double diff = world_difference(f, d, kFps, 60);
  EXPECT_LE(diff, r.report.max_world_error + 1e-6);
  EXPECT_LT(r.report.max_world_error, 2e-3);  // rotation errors ≤ 1e-4 rad, levered by ~5 units
}

TEST(ImportGltf, UniqueScaleIsReportedWhereItDiffersFromGltf) {
  GltfDoc d;
  three_levels(d);
  gltf::ImportOptions o;
  o.scale = gltf::ScaleMode::kUnique;
  const auto r = import(d, o);
  ASSERT_TRUE(r.file) << issues_text(r.report);
  expect_valid(*r.file);
  EXPECT_TRUE(has_issue(r.report, "unique-scale")) << issues_text(r.report);
  EXPECT_FALSE(r.file->anims()->elements[0].channels->unique_scale.empty());
  EXPECT_TRUE(r.file->anims()->elements[0].channels->classical_scale.empty());
  // Root's (2, 1, 0.5) no longer shears the rotated children: the world check sees it.
  EXPECT_GT(r.report.max_world_error, 0.1);
  EXPECT_LE(world_difference(*r.file, d, kFps, 60), r.report.max_world_error + 1e-6);
}

// ---- time ---------------------------------------------------------------------------------------

TEST(ImportGltf, KeyTimesOffIntegerFramesAreResampled) {
  // 24 fps keys imported at 30 fps: frames 0, 1.25, 2.5, ...
  GltfDoc d;
  const int n = d.node("Film");
  std::vector<float> times, tr, rq;
  for (int k = 0; k <= 24; ++k) {
    times.push_back(static_cast<float>(k / 24.0));
    tr.insert(tr.end(), {static_cast<float>(std::sin(k * 0.4)), static_cast<float>(k % 3), 0});
    const auto q = quat(1, 1, 0, k * 0.2 + ((k % 2) ? 0.3 : 0));
    rq.insert(rq.end(), q.begin(), q.end());
  }
  d.animate(n, "translation", {"LINEAR", times, tr, 3});
  d.animate(n, "rotation", {"LINEAR", times, rq, 4});
  const auto r = import(d);
  ASSERT_TRUE(r.file) << issues_text(r.report);
  expect_valid(*r.file);
  const auto& t = channel(r.report, 0, "translation");
  EXPECT_GT(t.rounded_keys, 10u);
  EXPECT_NEAR(t.max_time_shift, 0.5, 1e-3);
  EXPECT_GT(t.refined_keys, 0u);
  const auto& keys = r.file->anims()->elements[0].channels->translation;
  const auto [any, at_frames] = vec3_difference(keys, *d.nodes()[0].anim[0], kFps, 30);
  EXPECT_LE(any, t.max_error + 1e-6);
  EXPECT_LE(at_frames, t.max_error_at_frames + 1e-6);
  EXPECT_LT(at_frames, 1e-5);  // the keys hold the curve's value at their frames
  // Kinks between frames stay (a key can only sit on a frame): reported, not hidden.
  EXPECT_GT(t.max_error, 1e-3);
  const auto& rot = channel(r.report, 0, "rotation");
  EXPECT_GT(rot.rounded_keys, 10u);
  EXPECT_LE(world_difference(*r.file, d, kFps, 30), r.report.max_world_error + 1e-6);
}

TEST(ImportGltf, FpsScalesKeys) {
  GltfDoc d;
  const int n = d.node("Mover");
  d.animate(n, "translation", {"LINEAR", {0, 1}, {0, 0, 0, 1, 0, 0}, 3});
  gltf::ImportOptions o;
  o.fps = 60;
  const auto r = import(d, o);
  ASSERT_TRUE(r.file);
  EXPECT_EQ(r.file->anims()->elements[0].channels->translation.back().key, 60u);
  EXPECT_EQ(r.report.last_frame, 60);
  EXPECT_LE(world_difference(*r.file, d, 60, 60), r.report.max_world_error + 1e-6);
}

// ---- containers --------------------------------------------------------------------------------

TEST(ImportGltf, GlbAndGltfGiveTheSameFile) {
  GltfDoc d;
  three_levels(d);
  const auto a = gltf::import_bytes(d.bytes(), "", {});
  const auto b = gltf::import_bytes(d.glb(), "", {});
  ASSERT_TRUE(a.file);
  ASSERT_TRUE(b.file) << issues_text(b.report);
  EXPECT_EQ(write_file(*a.file), write_file(*b.file));
}

TEST(ImportGltf, ExternalBufferIsReadBesideTheFile) {
  GltfDoc d;
  const int n = d.node("Mover");
  d.animate(n, "translation", {"LINEAR", {0, 1}, {0, 0, 0, 1, 2, 3}, 3});
  // Move the embedded buffer to a .bin file next to the .gltf.
  gltf_test::json j = gltf_test::json::parse(d.text());
  const std::string uri = j["buffers"][0]["uri"];
  const std::string b64 = uri.substr(uri.find(',') + 1);
  const auto dir = std::filesystem::temp_directory_path() / "niff2_import_gltf_test";
  std::filesystem::create_directories(dir);
  {
    // Decode with the same alphabet (the test's own encoder wrote it).
    std::vector<std::uint8_t> bin;
    const std::string k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::uint32_t acc = 0;
    int bits = 0;
    for (char ch : b64) {
      if (ch == '=') break;
      acc = (acc << 6) | static_cast<std::uint32_t>(k.find(ch));
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        bin.push_back(static_cast<std::uint8_t>(acc >> bits));
      }
    }
    std::ofstream(dir / "anim.bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
  }
  j["buffers"][0]["uri"] = "anim.bin";
  std::ofstream(dir / "anim.gltf") << j.dump();
  const auto r = gltf::import_file(dir / "anim.gltf");
  ASSERT_TRUE(r.file) << issues_text(r.report);
  EXPECT_FALSE(r.report.has_errors()) << issues_text(r.report);
  EXPECT_FLOAT_EQ(r.file->anims()->elements[0].channels->translation.back().value[2], 3.0f);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace niff2
