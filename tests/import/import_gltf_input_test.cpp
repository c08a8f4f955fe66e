// glTF import: what the importer accepts as input and how it says no. glTF versions other than
// 2.x, buffer URIs that leave the glTF's directory, curves beyond float32 and hierarchies whose
// world matrices overflow are errors with a clear message; errors about the whole input name the
// file (issue 14, items 9, 12, 13, 14).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "import_gltf_support.hpp"
#include "niff2/gltf_import.hpp"
#include "niff2/validate.hpp"

namespace niff2 {
namespace {

namespace fs = std::filesystem;
using gltf_test::find_issue;
using gltf_test::GltfDoc;
using gltf_test::issues_text;
using gltf_test::json;

GltfDoc one_animated_node() {
  GltfDoc d;
  const int n = d.node("Mover");
  d.animate(n, "translation", {"LINEAR", {0, 1}, {0, 0, 0, 1, 2, 3}, 3});
  return d;
}

// A fresh directory under the system's temporary one, removed at the end of the test.
class TempDir {
 public:
  explicit TempDir(const std::string& name) : path_(fs::temp_directory_path() / name) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// The embedded buffer of `d` as bytes (the test writer's own base64, decoded here).
std::vector<std::uint8_t> buffer_bytes(const GltfDoc& d) {
  const json j = json::parse(d.text());
  const std::string uri = j["buffers"][0]["uri"];
  const std::string b64 = uri.substr(uri.find(',') + 1);
  const std::string k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<std::uint8_t> bin;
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
  return bin;
}

// ---- versions (item 12) -----------------------------------------------------------------------

TEST(ImportGltfInput, AssetVersionOtherThan2xIsRefused) {
  for (const std::string version : {"1.0", "3.0", "2", "two", "2.0.1", ""}) {
    GltfDoc d = one_animated_node();
    d.doc()["asset"]["version"] = version;
    const auto r = gltf::import_bytes(d.bytes(), "", {});
    EXPECT_FALSE(r.file) << version;
    EXPECT_TRUE(r.report.has_errors()) << version;
    if (version.empty()) continue;  // (tinygltf's own parse error would do too)
    const gltf::Issue* i = find_issue(r.report, "unsupported-version");
    ASSERT_NE(i, nullptr) << version << "\n" << issues_text(r.report);
    EXPECT_EQ(i->severity, gltf::Issue::Severity::kError);
    EXPECT_EQ(i->path, "asset.version");
    EXPECT_NE(i->message.find("\"" + version + "\""), std::string::npos) << i->message;
    EXPECT_NE(i->message.find("only glTF 2.x"), std::string::npos) << i->message;
  }
  // 2.x minor versions are read (glTF 2.0 §3.2: minor versions are backward compatible) ...
  for (const std::string version : {"2.0", "2.1", "2.10"}) {
    GltfDoc d = one_animated_node();
    d.doc()["asset"]["version"] = version;
    const auto r = gltf::import_bytes(d.bytes(), "", {});
    EXPECT_TRUE(r.file) << version << "\n" << issues_text(r.report);
    EXPECT_FALSE(r.report.has_errors()) << version << "\n" << issues_text(r.report);
  }
  // ... unless minVersion asks for more than 2.0.
  GltfDoc d = one_animated_node();
  d.doc()["asset"]["version"] = "2.1";
  d.doc()["asset"]["minVersion"] = "2.1";
  const auto r = gltf::import_bytes(d.bytes(), "", {});
  EXPECT_FALSE(r.file);
  const gltf::Issue* i = find_issue(r.report, "unsupported-version");
  ASSERT_NE(i, nullptr) << issues_text(r.report);
  EXPECT_EQ(i->path, "asset.minVersion");
}

TEST(ImportGltfInput, GlbHeaderVersionOtherThan2IsRefused) {
  const GltfDoc d = one_animated_node();
  ASSERT_TRUE(gltf::import_bytes(d.glb(), "", {}).file);
  for (int version : {1, 3, 0}) {
    std::vector<std::uint8_t> glb = d.glb();
    glb[4] = static_cast<std::uint8_t>(version);  // the header's version word (LE)
    const auto r = gltf::import_bytes(glb, "", {});
    EXPECT_FALSE(r.file) << version;
    const gltf::Issue* i = find_issue(r.report, "unsupported-version");
    ASSERT_NE(i, nullptr) << version << "\n" << issues_text(r.report);
    EXPECT_NE(i->message.find("GLB header version " + std::to_string(version)), std::string::npos)
        << i->message;
  }
}

// ---- buffer paths (item 13) -------------------------------------------------------------------

TEST(ImportGltfInput, BufferUrisStayInTheGltfsDirectory) {
  const TempDir root("niff2_import_gltf_paths");
  const fs::path inner = root.path() / "model";
  fs::create_directories(inner / "sub");
  const GltfDoc d = one_animated_node();
  const std::vector<std::uint8_t> bin = buffer_bytes(d);
  auto write_bin = [&bin](const fs::path& p) {
    std::ofstream(p, std::ios::binary)
        .write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
  };
  write_bin(inner / "sub" / "anim.bin");
  write_bin(root.path() / "outside.bin");  // right size: only the refusal keeps it out
  const std::string secret = "secret-" + std::string(1000, 'x');
  write_text(root.path() / "secret.txt", secret);

  auto with_uri = [&](const std::string& uri) {
    json j = json::parse(d.text());
    j["buffers"][0]["uri"] = uri;
    const fs::path file = inner / "anim.gltf";
    write_text(file, j.dump());
    return file;
  };
  auto import = [](const fs::path& file, bool allow) {
    gltf::ImportOptions o;
    o.allow_external_paths = allow;
    return gltf::import_file(file, o);
  };

  // Inside the directory: read, whatever the current directory is.
  for (const std::string uri : {"sub/anim.bin", "./sub/anim.bin", "sub/../sub/anim.bin"}) {
    const auto r = import(with_uri(uri), false);
    ASSERT_TRUE(r.file) << uri << "\n" << issues_text(r.report);
    EXPECT_FALSE(r.report.has_errors()) << uri << "\n" << issues_text(r.report);
  }

  // Outside: refused from the URI alone, and the message says nothing about the file there.
  const std::string secret_abs = (root.path() / "secret.txt").string();
  const std::string outside_abs = (root.path() / "outside.bin").string();
  for (const std::string& uri :
       {std::string("../outside.bin"), std::string("../secret.txt"),
        std::string("sub/../../secret.txt"), outside_abs, secret_abs, std::string("/etc/passwd"),
        std::string("file:///etc/passwd"), std::string("%2E%2E/secret.txt")}) {
    const auto r = import(with_uri(uri), false);
    EXPECT_FALSE(r.file) << uri;
    const gltf::Issue* i = find_issue(r.report, "external-path");
    ASSERT_NE(i, nullptr) << uri << "\n" << issues_text(r.report);
    EXPECT_EQ(i->severity, gltf::Issue::Severity::kError);
    const std::string text = issues_text(r.report);
    EXPECT_EQ(text.find(std::to_string(secret.size())), std::string::npos) << text;
    EXPECT_EQ(text.find("size"), std::string::npos) << text;
    EXPECT_EQ(text.find("mismatch"), std::string::npos) << text;
  }

  // A symbolic link inside the directory that leads out of it.
  fs::create_symlink(root.path() / "outside.bin", inner / "link.bin");
  const auto link = import(with_uri("link.bin"), false);
  EXPECT_NE(find_issue(link.report, "external-path"), nullptr);

  // Allowed on request: absolute paths and .. escapes are then read (schemes still are not).
  for (const std::string& uri :
       {std::string("../outside.bin"), outside_abs, std::string("link.bin")}) {
    const auto r = import(with_uri(uri), true);
    ASSERT_TRUE(r.file) << uri << "\n" << issues_text(r.report);
    EXPECT_FALSE(r.report.has_errors()) << uri << "\n" << issues_text(r.report);
  }
  const auto scheme = import(with_uri("file:///etc/passwd"), true);
  EXPECT_NE(find_issue(scheme.report, "external-path"), nullptr);

  // Relative URIs are never looked up in the current directory.
  const fs::path cwd = fs::current_path();
  fs::current_path(inner / "sub");
  json j = json::parse(d.text());
  j["buffers"][0]["uri"] = "anim.bin";  // exists in the current directory, not beside the glTF
  write_text(inner / "here.gltf", j.dump());
  const auto r = import(inner / "here.gltf", false);
  fs::current_path(cwd);
  EXPECT_FALSE(r.file) << issues_text(r.report);
}

// ---- non-finite results (item 14) -------------------------------------------------------------

// fuzz/corpus/import_gltf/regress_refinement_split_quadratic.glb, rebuilt: a CUBICSPLINE scale
// whose tangents (3e38 per second over 100 s) carry its values past float32's range, so its NIFF
// keys would hold infinities ("max error inf", exit 0 before).
TEST(ImportGltfInput, ACurveBeyondFloat32IsAnErrorAndKeepsItsRestValue) {
  GltfDoc d;
  const int n = d.node("Root", {0, 0, 0}, {0, 0, 0, 1}, {2, 2, 2});
  const float big = 3e38f;
  d.animate(
      n, "scale",
      {"CUBICSPLINE", {0, 100}, {0, 0, 0, 1, 1, 1, big, big, big, 0, 0, 0, 1, 1, 1, 0, 0, 0}, 3});
  const int m = d.node("Fine");
  d.animate(m, "translation", {"LINEAR", {0, 1}, {0, 0, 0, 1, 2, 3}, 3});
  gltf::ImportOptions o;
  o.fps = 10;  // 1000 frames keep the test fast
  const auto r = gltf::import_bytes(d.bytes(), "", o);
  ASSERT_TRUE(r.file) << issues_text(r.report);
  EXPECT_TRUE(r.report.has_errors());
  const gltf::Issue* i = find_issue(r.report, "value-range");
  ASSERT_NE(i, nullptr) << issues_text(r.report);
  EXPECT_EQ(i->path, "animations[0].channels[0]");
  EXPECT_NE(i->message.find("Root"), std::string::npos) << i->message;
  const auto& scale = r.file->anims()->elements[0].channels->classical_scale;
  ASSERT_EQ(scale.size(), 1u);  // the rest value
  EXPECT_EQ(static_cast<float>(scale[0].value[0]), 2.0f);
  EXPECT_EQ(r.file->anims()->elements[1].channels->translation.size(), 2u);
  EXPECT_TRUE(std::isfinite(r.report.max_world_error));
  for (const auto& c : r.report.channels) EXPECT_TRUE(std::isfinite(c.max_error)) << c.path;
  for (const Diagnostic& dg : validate_file(*r.file))
    EXPECT_NE(dg.severity, Diagnostic::Severity::kError) << dg.code;
}

// Scales of 1e38 (each a finite float) down a chain of ten nodes: the world matrices overflow
// double on both sides, and |inf − inf| is NaN, which no "e > worst" comparison ever saw.
TEST(ImportGltfInput, AWorldMatrixThatIsNotFiniteIsAnError) {
  GltfDoc d;
  int parent = -1;
  for (const char* name : {"N0", "N1", "N2", "N3", "N4", "N5", "N6", "N7", "N8", "N9"})
    parent = d.node(name, {0, 1, 0}, {0, 0, 0, 1}, {1e38, 1e38, 1e38}, parent);
  const auto r = gltf::import_bytes(d.bytes(), "", {});
  ASSERT_TRUE(r.file) << issues_text(r.report);
  EXPECT_FALSE(std::isfinite(r.report.max_world_error)) << r.report.max_world_error;
  const gltf::Issue* i = find_issue(r.report, "non-finite-error");
  ASSERT_NE(i, nullptr) << issues_text(r.report);
  EXPECT_EQ(i->severity, gltf::Issue::Severity::kError);
  EXPECT_TRUE(r.report.has_errors());
}

// ---- the file's name (item 9) -----------------------------------------------------------------

TEST(ImportGltfInput, ErrorsAboutTheWholeInputNameTheFile) {
  const TempDir dir("niff2_import_gltf_names");
  const fs::path file = dir.path() / "broken.gltf";
  write_text(file, "not json at all");
  const auto r = gltf::import_file(file);
  ASSERT_TRUE(r.report.has_errors());
  const gltf::Issue* i = find_issue(r.report, "gltf-parse");
  ASSERT_NE(i, nullptr) << issues_text(r.report);
  EXPECT_EQ(i->path, file.string());
  const std::string text = gltf::to_text(*i);
  EXPECT_EQ(text.rfind("error gltf-parse " + file.string() + ": ", 0), 0u) << text;

  GltfDoc d = one_animated_node();
  d.doc()["asset"]["version"] = "1.0";
  const fs::path old = dir.path() / "old.gltf";
  write_text(old, d.text());
  std::vector<std::uint8_t> glb = d.glb();
  glb[4] = 1;
  const fs::path old_glb = dir.path() / "old.glb";
  std::ofstream(old_glb, std::ios::binary)
      .write(reinterpret_cast<const char*>(glb.data()), static_cast<std::streamsize>(glb.size()));
  const auto old_glb_result = gltf::import_file(old_glb);
  const gltf::Issue* v = find_issue(old_glb_result.report, "unsupported-version");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->path, old_glb.string());
  // A glTF JSON path stays a JSON path.
  const auto old_result = gltf::import_file(old);
  const gltf::Issue* a = find_issue(old_result.report, "unsupported-version");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->path, "asset.version");
}

}  // namespace
}  // namespace niff2
