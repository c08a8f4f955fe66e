// What `niff2 validate` reports for every real sample: the format diagnostics of validate_file()
// and the scene-level codes of niff2::Scene (the set the command takes from it). The expected
// lists come from docs/validation.md, where each is argued from the bytes (checked with a
// throw-away byte walker independent of the C++ reader), not from this code's output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <ostream>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "niff2/io.hpp"
#include "niff2/scene.hpp"
#include "niff2/validate.hpp"
#include "samples.hpp"

namespace niff2 {
namespace {

constexpr auto W = Diagnostic::Severity::kWarning;

struct Expected {
  Diagnostic::Severity severity;
  std::string code;
  std::string path;
  std::size_t offset;
  friend bool operator==(const Expected&, const Expected&) = default;
  friend bool operator<(const Expected& a, const Expected& b) {
    return std::tie(a.offset, a.code, a.path, a.severity) <
           std::tie(b.offset, b.code, b.path, b.severity);
  }
  friend std::ostream& operator<<(std::ostream& os, const Expected& d) {
    char buf[24];
    std::snprintf(buf, sizeof buf, "0x%zx", d.offset);
    return os << (d.severity == W ? "warning " : "error ") << d.code << ' ' << buf << ' ' << d.path;
  }
};
using Multiset = std::vector<Expected>;

Multiset as_multiset(const std::vector<Diagnostic>& ds) {
  Multiset out;
  for (const Diagnostic& d : ds) out.push_back({d.severity, d.code, d.path, d.offset});
  std::sort(out.begin(), out.end());
  return out;
}

// blend2niff writes anim_group_header_size 196 in every AnimGroup (SEMANTICS §8.25): one warning
// per group at the group's offset + 8.
Multiset header_size_warnings(std::initializer_list<std::size_t> group_offsets) {
  Multiset out;
  std::size_t i = 0;
  for (std::size_t g : group_offsets)
    out.push_back(
        {W, "anim-group-header-size", "AnimList/AnimGroup[" + std::to_string(i++) + "]", g + 8});
  std::sort(out.begin(), out.end());
  return out;
}

// docs/validation.md, "Nintendo samples" and "blend2niff".
const std::map<std::string, Multiset>& expected_format() {
  static const std::map<std::string, Multiset> kExpected = {
      {"Bridge.niff", {}},
      {"ClusterBird.niff", {}},
      {"LMS-lod.niff", {}},
      {"OyajiGirl.niff", {}},  // UpVector + RotateY only: allowed by §6.2
      {"Rings.niff", {}},
      {"kirikobu.niff", {}},  // inconsistent joint FK is not a format fault
      {"walk.nif", {}},
      {"yellow-cube.niff", {}},  // ClusterList, ExternalNameList absent with num_byte 0
      {"1_empty_scene.nif", {}},
      {"2_static_object.nif", header_size_warnings({0x740})},
      {"3_hierarchy.nif", header_size_warnings({0xdb8, 0xeb0, 0xfa8})},
      {"4_camera_light.nif", header_size_warnings({0x64c, 0x744, 0x83c})},
      {"5_mesh_colors_uv.nif", header_size_warnings({0xb10})},
      {"6_default_scene.nif", header_size_warnings({0xdd8, 0xed0, 0xfc8, 0x10c0})},
  };
  return kExpected;
}

struct Loaded {
  std::string name;
  File file;
};

std::vector<Loaded> load_all(const std::string& sub) {
  std::vector<Loaded> out;
  for (const auto& path : testlib::shared_files(sub)) {
    const auto bytes = read_bytes(path);
    EXPECT_TRUE(bytes) << path;
    if (!bytes) continue;
    auto r = read_file(*bytes);
    EXPECT_TRUE(r.ok()) << path << ": " << (r.ok() ? "" : r.error().message);
    if (r.ok()) out.push_back({path.filename().string(), std::move(*r)});
  }
  return out;
}

void check_folder(const std::string& sub, std::size_t expected_count) {
  const auto files = load_all(sub);
  if (files.empty()) GTEST_SKIP() << "no shared/" << sub << " folder: sample tests skipped";
  EXPECT_EQ(files.size(), expected_count) << "a sample was added or removed: update the list";
  for (const Loaded& l : files) {
    const auto it = expected_format().find(l.name);
    ASSERT_NE(it, expected_format().end()) << l.name << " has no expectation";
    EXPECT_EQ(as_multiset(validate_file(l.file, 0)), it->second) << l.name;
    // Scene-level codes, the file alone.
    const Scene scene(l.file, l.name);
    std::vector<Diagnostic> scene_level;
    for (const Diagnostic& d : scene.diagnostics())
      if (niff2::is_scene_only_code(d.code)) scene_level.push_back(d);
    EXPECT_EQ(as_multiset(scene_level), Multiset{}) << l.name;
  }
  // All files of the folder as one scene, as `niff2 validate *.niff` would load them.
  std::vector<SceneFile> scene_files;
  for (const Loaded& l : files) scene_files.push_back({&l.file, l.name});
  const Scene scene(std::move(scene_files));
  std::vector<Diagnostic> scene_level;
  for (const Diagnostic& d : scene.diagnostics())
    if (niff2::is_scene_only_code(d.code)) scene_level.push_back(d);
  EXPECT_EQ(as_multiset(scene_level), Multiset{});
}

TEST(ValidateSamples, NintendoSamples) {
  check_folder("samples", 8);
}

TEST(ValidateSamples, Blend2Niff) {
  check_folder("thirdparty/blend2niff", 6);
}

}  // namespace
}  // namespace niff2
