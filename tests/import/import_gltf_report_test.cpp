// glTF import report: unsupported parts (morph-target weights, meshes, skins, cameras, other
// animations, extensions) are reported and the rest still imports; broken input is an error.
#include <gtest/gtest.h>

#include <cmath>
#include <type_traits>

#include "import_gltf_support.hpp"
#include "niff2/gltf_import.hpp"
#include "niff2/validate.hpp"

namespace niff2 {
namespace {

using gltf_test::find_issue;
using gltf_test::GltfDoc;
using gltf_test::issues_text;
using gltf_test::json;

gltf::ImportResult import_json(const std::string& text) {
  const std::vector<std::uint8_t> bytes(text.begin(), text.end());
  return gltf::import_bytes(bytes, "", {});
}

TEST(ImportGltfReport, MorphTargetWeightsAreReportedNotDropped) {
  GltfDoc d;
  const int n = d.node("Face", {0, 1, 0});
  // A mesh with one morph target, its default weight, and an animation of the weight.
  const int pos = d.accessor({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", 3);
  const int delta = d.accessor({0, 0, 0.1f, 0, 0, 0.1f, 0, 0, 0.1f}, "VEC3", 3);
  d.doc()["meshes"] = json::array({json{
      {"name", "FaceMesh"},
      {"primitives", json::array({json{{"attributes", {{"POSITION", pos}}},
                                       {"targets", json::array({json{{"POSITION", delta}}})}}})},
      {"weights", {0.0}}}});
  d.doc()["nodes"][0]["mesh"] = 0;
  d.animate(n, "translation", {"LINEAR", {0, 1}, {0, 1, 0, 0, 2, 0}, 3});
  // The weights channel: one float per key (SCALAR-shaped VEC3 is not used; write it by hand).
  const int in = d.accessor({0, 1}, "SCALAR", 1);
  const int out = d.accessor({0, 1}, "SCALAR", 1);
  auto& a = d.doc()["animations"][0];
  a["samplers"].push_back({{"input", in}, {"output", out}, {"interpolation", "LINEAR"}});
  a["channels"].push_back(
      {{"sampler", a["samplers"].size() - 1}, {"target", {{"node", n}, {"path", "weights"}}}});

  const auto r = gltf::import_bytes(d.bytes(), "", {});
  ASSERT_TRUE(r.file) << issues_text(r.report);
  EXPECT_FALSE(r.report.has_errors()) << issues_text(r.report);
  const gltf::Issue* w = find_issue(r.report, "unsupported-morph-weights");
  ASSERT_NE(w, nullptr) << issues_text(r.report);
  EXPECT_EQ(w->severity, gltf::Issue::Severity::kWarning);
  EXPECT_EQ(w->path, "animations[0].channels[1]");
  EXPECT_NE(w->message.find("Face"), std::string::npos);
  EXPECT_NE(w->message.find("2 keys"), std::string::npos);
  EXPECT_NE(find_issue(r.report, "unsupported-morph-targets"), nullptr);
  EXPECT_NE(find_issue(r.report, "unsupported-mesh"), nullptr);
  // The translation channel beside it is imported.
  ASSERT_EQ(r.report.channels.size(), 1u);
  EXPECT_EQ(r.report.channels[0].path, "translation");
  EXPECT_EQ(r.file->anims()->elements[0].channels->translation.size(), 2u);
  for (const Diagnostic& dg : validate_file(*r.file))
    EXPECT_NE(dg.severity, Diagnostic::Severity::kError) << dg.code;
}

TEST(ImportGltfReport, SkinsCamerasAnimationsAndExtensionsAreReported) {
  GltfDoc d;
  const int hips = d.node("Hips");
  const int spine = d.node("Spine", {0, 1, 0}, {0, 0, 0, 1}, {1, 1, 1}, hips);
  const int cam = d.node("Camera", {0, 0, 5});
  d.doc()["skins"] = json::array({json{{"name", "Rig"}, {"joints", {hips, spine}}}});
  d.doc()["cameras"] = json::array(
      {json{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}}});
  d.doc()["nodes"][static_cast<std::size_t>(cam)]["camera"] = 0;
  d.doc()["extensionsUsed"] = {"KHR_lights_punctual"};
  d.animate(spine, "rotation", {"LINEAR", {0, 1}, {0, 0, 0, 1, 0, 0.7071068f, 0, 0.7071068f}, 4});
  // A second animation.
  d.doc()["animations"].push_back(
      {{"name", "Run"}, {"channels", json::array()}, {"samplers", json::array()}});
  const auto r = gltf::import_bytes(d.bytes(), "", {});
  ASSERT_TRUE(r.file) << issues_text(r.report);
  EXPECT_FALSE(r.report.has_errors()) << issues_text(r.report);
  for (const char* code :
       {"unsupported-skin", "unsupported-camera", "unsupported-animation", "unsupported-extension"})
    EXPECT_NE(find_issue(r.report, code), nullptr) << code << "\n" << issues_text(r.report);
  EXPECT_NE(find_issue(r.report, "unsupported-animation")->message.find("--animation 1"),
            std::string::npos);
  EXPECT_EQ(r.report.animation, std::optional<std::size_t>(0));
  EXPECT_EQ(r.report.animation_name, "Take");
  EXPECT_EQ(r.file->objs()->elements.size(), 3u);  // skin joints and the camera node are Objs
  EXPECT_EQ(r.file->scene()->obj_links, (std::vector<u32>{0, 2}));
}

TEST(ImportGltfReport, SecondAnimationByIndex) {
  GltfDoc d;
  const int n = d.node("Mover");
  d.animate(n, "translation", {"LINEAR", {0, 1}, {0, 0, 0, 1, 0, 0}, 3});
  gltf::ImportOptions o;
  o.animation = 1;
  const auto missing = gltf::import_bytes(d.bytes(), "", o);
  EXPECT_FALSE(missing.file);
  const gltf::Issue* bad = find_issue(missing.report, "bad-option");
  ASSERT_NE(bad, nullptr);
  EXPECT_EQ(bad->severity, gltf::Issue::Severity::kError);
  o.animation = 0;
  EXPECT_FALSE(gltf::import_bytes(d.bytes(), "", o).report.has_errors());
}

// An importer finding is a Diagnostic: one type and one Severity for every finding of the
// library, one text form (the path `-` when empty), no file and no byte offset.
TEST(ImportGltfReport, IssuesAreDiagnostics) {
  static_assert(std::is_same_v<gltf::Issue, Diagnostic>);
  static_assert(std::is_same_v<gltf::Issue::Severity, Diagnostic::Severity>);
  GltfDoc d;
  const int n = d.node("Left Arm");
  d.animate(n, "translation", {"LINEAR", {0, 1}, {0, 0, 0, 1, 0, 0}, 3});
  gltf::ImportOptions o;
  o.max_error = -1;  // a bad option: about no part of the input, so no path
  const auto r = gltf::import_bytes(d.bytes(), "", o);
  const gltf::Issue* bad = find_issue(r.report, "bad-option");
  ASSERT_NE(bad, nullptr) << issues_text(r.report);
  EXPECT_EQ(bad->file, 0u);
  EXPECT_EQ(bad->offset, 0u);
  EXPECT_EQ(gltf::to_text(*bad), "error bad-option -: max_error must be positive and finite");
  EXPECT_EQ(to_text(*bad), gltf::to_text(*bad));
  const auto renamed = gltf::import_bytes(d.bytes(), "", {});
  const gltf::Issue* info = find_issue(renamed.report, "renamed-node");
  ASSERT_NE(info, nullptr) << issues_text(renamed.report);
  EXPECT_EQ(to_text(*info), "info renamed-node nodes[0]: " + info->message);
}

// ImportOptions::max_frame bounds the work an untrusted file can ask for: a channel ending after
// it is a frame-range error and keeps its rest value; the option itself is checked.
TEST(ImportGltfReport, ChannelsPastMaxFrameKeepTheirRestValue) {
  GltfDoc d;
  const int n = d.node("Mover");
  d.animate(n, "translation", {"LINEAR", {0, 1}, {0, 0, 0, 1, 0, 0}, 3});  // frames 0..30
  gltf::ImportOptions o;
  o.max_frame = 30;
  EXPECT_FALSE(gltf::import_bytes(d.bytes(), "", o).report.has_errors());
  o.max_frame = 29.5;
  const auto cut = gltf::import_bytes(d.bytes(), "", o);
  const gltf::Issue* range = find_issue(cut.report, "frame-range");
  ASSERT_NE(range, nullptr);
  EXPECT_EQ(range->path, "animations[0].channels[0]");
  ASSERT_TRUE(cut.file);
  EXPECT_EQ(cut.file->anims()->elements[0].channels->translation.size(), 1u);  // the rest value
  for (double bad : {-1.0, 2e6, std::nan("")}) {
    o.max_frame = bad;
    const auto r = gltf::import_bytes(d.bytes(), "", o);
    EXPECT_FALSE(r.file);
    EXPECT_NE(find_issue(r.report, "bad-option"), nullptr) << bad;
  }
}

TEST(ImportGltfReport, NamesOutsideNiffCharactersAreRenamed) {
  GltfDoc d;
  d.node("Left Arm");
  d.node("");
  const auto r = gltf::import_bytes(d.bytes(), "", {});
  ASSERT_TRUE(r.file);
  const auto& names = r.file->names()->elements;
  EXPECT_EQ(names[r.file->objs()->elements[0].name_index].str(), "Left_Arm");
  EXPECT_EQ(names[r.file->objs()->elements[1].name_index].str(), "node1");
  ASSERT_NE(find_issue(r.report, "renamed-node"), nullptr);
  EXPECT_EQ(find_issue(r.report, "renamed-node")->severity, gltf::Issue::Severity::kInfo);
  for (const Diagnostic& dg : validate_file(*r.file)) EXPECT_NE(dg.code, "bad-name");
}

TEST(ImportGltfReport, NoAnimationImportsTheRestPose) {
  GltfDoc d;
  d.node("Static", {1, 2, 3}, {0, 0, 0, 1}, {4, 5, 6});
  const auto r = gltf::import_bytes(d.bytes(), "", {});
  ASSERT_TRUE(r.file);
  EXPECT_NE(find_issue(r.report, "no-animation"), nullptr);
  const ChannelBlock& b = *r.file->anims()->elements[0].channels;
  ASSERT_EQ(b.translation.size(), 1u);
  EXPECT_EQ(b.translation[0].interpolation, interp::kConst);
  EXPECT_EQ(static_cast<float>(b.translation[0].value[2]), 3.0f);
  EXPECT_EQ(static_cast<float>(b.classical_scale[0].value[0]), 4.0f);
  EXPECT_LT(r.report.max_world_error, 1e-6);
}

TEST(ImportGltfReport, NodeMatrixIsDecomposed) {
  GltfDoc d;
  d.node("M");
  // T(1,2,3) · Rz(90°) · S(2,3,4), column-major.
  d.doc()["nodes"][0]["matrix"] = {0, 2, 0, 0, -3, 0, 0, 0, 0, 0, 4, 0, 1, 2, 3, 1};
  const auto r = gltf::import_bytes(d.bytes(), "", {});
  ASSERT_TRUE(r.file) << issues_text(r.report);
  EXPECT_EQ(find_issue(r.report, "matrix-decomposition"), nullptr) << issues_text(r.report);
  const ChannelBlock& b = *r.file->anims()->elements[0].channels;
  EXPECT_FLOAT_EQ(b.classical_scale[0].value[1], 3.0f);
  EXPECT_NEAR(b.orientation_xy[0].value[1], 1.0, 1e-6);  // X axis → +Y
  EXPECT_FLOAT_EQ(b.translation[0].value[0], 1.0f);
}

// ---- errors ----------------------------------------------------------------------------------

TEST(ImportGltfReport, NotGltfIsAParseError) {
  for (const std::string text : {"", "not json", "{\"asset\": {}}", "[1, 2, 3]"}) {
    const auto r = import_json(text);
    EXPECT_FALSE(r.file) << text;
    ASSERT_NE(find_issue(r.report, "gltf-parse"), nullptr) << text << "\n" << issues_text(r.report);
    EXPECT_TRUE(r.report.has_errors());
  }
  const std::vector<std::uint8_t> truncated_glb = {'g', 'l', 'T', 'F', 2, 0, 0, 0};
  EXPECT_FALSE(gltf::import_bytes(truncated_glb, "", {}).file);
}

TEST(ImportGltfReport, DamagedInputIsReportedNeverACrash) {
  GltfDoc d;
  const int root = d.node("Root", {0, 1, 0});
  const int arm = d.node("Arm", {1, 0, 0}, {0, 0, 0, 1}, {1, 1, 1}, root);
  d.animate(root, "translation", {"LINEAR", {0, 0.5f, 1}, {0, 0, 0, 1, 0, 0, 1, 1, 0}, 3});
  d.animate(arm, "rotation",
            {"CUBICSPLINE",
             {0, 1},
             {0, 0, 0, 0, 0, 0,          0, 1,          0, 0, 0, 0,  //
              0, 0, 0, 0, 0, 0.7071068f, 0, 0.7071068f, 0, 0, 0, 0},
             4});
  for (const auto& original : {d.glb(), d.bytes()}) {
    std::uint64_t state = 12345;
    auto next = [&state] {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      return static_cast<std::size_t>(state >> 33);
    };
    for (int round = 0; round < 300; ++round) {
      std::vector<std::uint8_t> bytes = original;
      if (round % 3 == 0) {
        bytes.resize(next() % bytes.size());  // truncated
      } else {
        for (int k = 0; k < 1 + round % 7; ++k)
          bytes[next() % bytes.size()] ^= static_cast<std::uint8_t>(1 + next() % 255);
      }
      const auto r = gltf::import_bytes(bytes, "", {});
      // Either a file (then a valid one) or an error saying why not.
      if (r.file) {
        for (const Diagnostic& dg : validate_file(*r.file))
          EXPECT_NE(dg.severity, Diagnostic::Severity::kError) << dg.code << " round " << round;
      } else {
        EXPECT_TRUE(r.report.has_errors()) << "round " << round;
      }
    }
  }
}

TEST(ImportGltfReport, ANodeWithTwoParentsIsRejected) {
  GltfDoc d;
  const int a = d.node("A");
  const int b = d.node("B");
  d.node("C", {0, 0, 0}, {0, 0, 0, 1}, {1, 1, 1}, a);
  d.doc()["nodes"][static_cast<std::size_t>(b)]["children"] = {2};
  const auto r = gltf::import_bytes(d.bytes(), "", {});
  EXPECT_FALSE(r.file);
  const gltf::Issue* i = find_issue(r.report, "bad-hierarchy");
  ASSERT_NE(i, nullptr) << issues_text(r.report);
  EXPECT_EQ(i->path, "nodes[2]");
}

TEST(ImportGltfReport, ACycleIsRejected) {
  GltfDoc d;
  d.node("A");
  d.doc()["nodes"][0]["children"] = {0};
  const auto r = gltf::import_bytes(d.bytes(), "", {});
  EXPECT_FALSE(r.file);
  EXPECT_NE(find_issue(r.report, "bad-hierarchy"), nullptr) << issues_text(r.report);
}

TEST(ImportGltfReport, ABadSamplerKeepsTheRestValue) {
  GltfDoc d;
  const int n = d.node("Broken", {7, 0, 0});
  d.animate(n, "translation", {"LINEAR", {0, 1}, {0, 0, 0}, 3});  // 1 value for 2 keys
  const int m = d.node("Fine");
  d.animate(m, "translation", {"LINEAR", {0, 1}, {0, 0, 0, 1, 1, 1}, 3});
  const int k = d.node("Backwards");
  d.animate(k, "translation", {"LINEAR", {1, 0.5f}, {0, 0, 0, 1, 1, 1}, 3});
  const auto r = gltf::import_bytes(d.bytes(), "", {});
  ASSERT_TRUE(r.file) << issues_text(r.report);
  EXPECT_TRUE(r.report.has_errors());
  std::size_t bad = 0;
  for (const auto& i : r.report.issues) bad += i.code == "bad-sampler";
  EXPECT_EQ(bad, 2u) << issues_text(r.report);
  const auto& t0 = r.file->anims()->elements[0].channels->translation;
  ASSERT_EQ(t0.size(), 1u);
  EXPECT_EQ(static_cast<float>(t0[0].value[0]), 7.0f);
  EXPECT_EQ(r.file->anims()->elements[1].channels->translation.size(), 2u);
  ASSERT_EQ(r.report.channels.size(), 1u);
  EXPECT_EQ(r.report.channels[0].node, 1u);
}

// A rotation key of (0, 0, 0, 0) is no rotation. It was normalised to the identity at that key
// alone, so the importer's own world check saw a jump there that the glTF evaluation (NaN at
// the key) did not (fuzz/corpus/import_gltf/regress_zero_quaternion_key.glb).
TEST(ImportGltfReport, AZeroQuaternionKeyIsABadSampler) {
  for (const std::string interpolation : {"LINEAR", "STEP", "CUBICSPLINE"}) {
    GltfDoc d;
    const int n = d.node("Spinner", {0, 0, 0}, {0, 0.6, 0, 0.8});
    std::vector<float> keys = {0, 0, 0, 1, 0, 1, 0, 0, 0, 0, 0, 0};
    if (interpolation == "CUBICSPLINE") {  // [in-tangent, value, out-tangent] per key
      std::vector<float> cubic;
      for (std::size_t k = 0; k < 3; ++k) {
        cubic.insert(cubic.end(), 4, 0.0f);
        cubic.insert(cubic.end(), keys.begin() + 4 * k, keys.begin() + 4 * k + 4);
        cubic.insert(cubic.end(), 4, 0.0f);
      }
      keys = cubic;
    }
    d.animate(n, "rotation", {interpolation, {0, 1, 2}, keys, 4});
    const auto r = gltf::import_bytes(d.bytes(), "", {});
    ASSERT_TRUE(r.file) << issues_text(r.report);
    const auto* bad = find_issue(r.report, "bad-sampler");
    ASSERT_NE(bad, nullptr) << interpolation << "\n" << issues_text(r.report);
    EXPECT_NE(bad->message.find("key 2 is the quaternion (0, 0, 0, 0)"), std::string::npos)
        << bad->message;
    EXPECT_TRUE(r.report.channels.empty()) << interpolation;
    const ChannelBlock& b = *r.file->anims()->elements[0].channels;
    ASSERT_EQ(b.orientation_xy.size(), 1u) << interpolation;  // the rest rotation, 73.7° about Y
    EXPECT_NEAR(b.orientation_xy[0].value[0], 0.28, 1e-6);
    EXPECT_NEAR(b.orientation_xy[0].value[2], -0.96, 1e-6);
  }
}

// A rest rotation of (0, 0, 0, 0) becomes the identity, and the report says so.
TEST(ImportGltfReport, AZeroRestRotationIsTheIdentityWithAWarning) {
  GltfDoc d;
  d.node("Flat", {0, 0, 0}, {0, 0, 0, 0});
  d.node("Short", {0, 0, 0}, {0, 1e-200, 0, 1e-200});  // no underflow: 90° about Y
  const auto r = gltf::import_bytes(d.bytes(), "", {});
  ASSERT_TRUE(r.file) << issues_text(r.report);
  const auto* w = find_issue(r.report, "zero-rotation");
  ASSERT_NE(w, nullptr) << issues_text(r.report);
  EXPECT_EQ(w->severity, gltf::Issue::Severity::kWarning);
  EXPECT_EQ(w->path, "nodes[0]");
  EXPECT_FALSE(r.report.has_errors()) << issues_text(r.report);
  const auto& flat = r.file->anims()->elements[0].channels->orientation_xy;
  ASSERT_EQ(flat.size(), 1u);
  EXPECT_FLOAT_EQ(flat[0].value[0], 1.0f);  // X axis unturned
  const auto& turned = r.file->anims()->elements[1].channels->orientation_xy;
  ASSERT_EQ(turned.size(), 1u);
  EXPECT_NEAR(turned[0].value[2], -1.0, 1e-6);  // X axis → −Z
}

TEST(ImportGltfReport, TextFormListsChannelsWorldAndIssues) {
  GltfDoc d;
  const int n = d.node("Mover");
  d.animate(n, "translation", {"LINEAR", {0, 1}, {0, 0, 0, 1, 0, 0}, 3});
  d.doc()["extensionsUsed"] = {"KHR_materials_unlit"};
  const auto r = gltf::import_bytes(d.bytes(), "", {});
  const std::string text = gltf::to_text(r.report);
  EXPECT_NE(text.find("nodes 1 (1 animated), animation 0 \"Take\", 30 fps, frames 0..30"),
            std::string::npos)
      << text;
  EXPECT_NE(
      text.find("channel nodes[0] \"Mover\" translation: LINEAR 2 keys -> Translation 2 keys"),
      std::string::npos)
      << text;
  EXPECT_NE(text.find("world max error"), std::string::npos) << text;
  EXPECT_NE(text.find("warning unsupported-extension extensionsUsed: KHR_materials_unlit"),
            std::string::npos)
      << text;
}

}  // namespace
}  // namespace niff2
