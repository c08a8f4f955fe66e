// The real files in ../shared/samples and ../shared/thirdparty/blend2niff, through the reader,
// the writer, the validator and the Scene together. Every test skips, with a message, when the
// folder is absent.
//
// FormatSamples: each file reads, round-trips byte-exact, and reads back equal. The facts checked
// per file were taken from the bytes by a throw-away Python walker (struct.unpack '>I',
// independent of the C++ reader).
//
// ValidateSamples: what `niff2 validate` reports for every real sample: the format diagnostics of
// validate_file() and the scene-level codes of niff2::Scene (the set the command takes from it).
// The expected lists come from docs/validation.md, where each is argued from the bytes (checked
// with a throw-away byte walker independent of the C++ reader), not from this code's output.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <tuple>
#include <variant>
#include <vector>

#include "niff2/io.hpp"
#include "niff2/scene.hpp"
#include "niff2/validate.hpp"
#include "samples.hpp"

namespace niff2 {
namespace {

// ---- FormatSamples: read, write, read again; facts from an independent walker ------------------

namespace fs = std::filesystem;

struct Facts {
  u32 version;
  u32 header_bytes;
  std::size_t lists;
  int objs, groups, names, chain_roots, joints, effectors;  // -1: the list is absent
  std::array<std::size_t, 8> keys;     // keys per channel, summed over every AnimGroup
  std::array<std::size_t, 4> records;  // STATIC, FULL, KEY, BILLBOARD_OBJ records
  u32 channel_bits;                    // OR of every group's use_animation_channel
  int groups_with_header_196;
};

// clang-format off
const std::map<std::string, Facts> kFacts = {
  {"Bridge.niff",          {0x02010200u, 136, 28, 13, 12,  79,  0,  0,  0, {0, 10, 11, 10, 0, 24, 46, 0},     {0, 0, 0, 0},     0x56eu,  0}},
  {"ClusterBird.niff",     {0x02010200u, 136, 28, 11, 10,  55,  0,  0,  0, {0, 10, 10, 10, 0, 40, 40, 0},     {0, 0, 0, 0},     0x6eu,   0}},
  {"LMS-lod.niff",         {0x03000100u, 100, 19, 18,  3,  22, -1, -1, -1, {0, 0, 0, 0, 0, 0, 0, 0},          {3, 0, 0, 0},     0x0u,    0}},
  {"OyajiGirl.niff",       {0x02010200u, 136, 28, 48, 63, 285,  4,  8,  4, {0, 637, 641, 637, 0, 896, 63, 0}, {0, 0, 0, 0},     0x156eu, 0}},
  {"Rings.niff",           {0x02010200u, 136, 28,  7,  6,  35,  0,  0,  0, {0, 147, 147, 147, 0, 6, 6, 0},    {0, 0, 0, 0},     0x6eu,   0}},
  {"kirikobu.niff",        {0x02010200u, 136, 28,  7, 10,  50,  1,  2,  1, {0, 0, 0, 0, 0, 0, 0, 0},          {8, 0, 281, 0},   0x400u,  0}},
  {"walk.nif",             {0x05000100u, 100, 19, 22, 22, 118, -1, -1, -1, {0, 0, 0, 0, 0, 0, 0, 0},          {3, 589, 0, 0},   0x0u,    0}},
  {"yellow-cube.niff",     {0x03000200u, 136, 26,  2,  0,   8,  0,  0,  0, {0, 0, 0, 0, 0, 0, 0, 0},          {0, 0, 0, 0},     0x0u,    0}},
  {"1_empty_scene.nif",    {0xff000200u, 136, 28,  0,  0,   3,  0,  0,  0, {0, 0, 0, 0, 0, 0, 0, 0},          {0, 0, 0, 0},     0x0u,    0}},
  {"2_static_object.nif",  {0xff000200u, 136, 28,  1,  1,  10,  0,  0,  0, {0, 0, 0, 0, 0, 0, 0, 0},          {1, 0, 0, 0},     0x0u,    1}},
  {"3_hierarchy.nif",      {0xff000200u, 136, 28,  3,  3,  24,  0,  0,  0, {0, 0, 0, 0, 0, 0, 0, 0},          {3, 0, 0, 0},     0x0u,    3}},
  {"4_camera_light.nif",   {0xff000200u, 136, 28,  3,  3,  11,  0,  0,  0, {0, 0, 0, 0, 0, 0, 0, 0},          {3, 0, 0, 0},     0x0u,    3}},
  {"5_mesh_colors_uv.nif", {0xff000200u, 136, 28,  1,  1,  13,  0,  0,  0, {0, 0, 0, 0, 0, 0, 0, 0},          {1, 0, 0, 0},     0x0u,    1}},
  {"6_default_scene.nif",  {0xff000200u, 136, 28,  4,  4,  18,  0,  0,  0, {0, 0, 0, 0, 0, 0, 0, 0},          {4, 0, 0, 0},     0x0u,    4}},
};
// clang-format on

std::vector<fs::path> all_samples() {
  auto files = testlib::shared_files("samples");
  for (auto& f : testlib::shared_files("thirdparty/blend2niff")) files.push_back(f);
  return files;
}

template <class L>
int count_or_absent(const File& f) {
  const L* l = f.find<L>();
  return l ? static_cast<int>(l->elements.size()) : -1;
}

TEST(FormatSamples, EveryFileRoundTripsByteExact) {
  const auto files = all_samples();
  if (files.empty()) GTEST_SKIP() << "no ../shared/samples or ../shared/thirdparty/blend2niff";
  for (const auto& path : files) {
    SCOPED_TRACE(path.filename().string());
    const auto bytes = read_bytes(path);
    ASSERT_TRUE(bytes.ok());
    auto first = read_file(*bytes);
    ASSERT_TRUE(first.ok()) << first.error().path << ": " << first.error().message;
    const auto written = write_file(*first);
    EXPECT_TRUE(written == *bytes) << "write(read(b)) differs";
    auto second = read_file(written);
    ASSERT_TRUE(second.ok());
    EXPECT_TRUE(*second == *first) << "read(write(read(b))) differs";
  }
}

TEST(FormatSamples, FactsCheckedByAnIndependentWalker) {
  const auto files = all_samples();
  if (files.empty()) GTEST_SKIP() << "no ../shared/samples or ../shared/thirdparty/blend2niff";
  std::size_t checked = 0;
  for (const auto& path : files) {
    const auto it = kFacts.find(path.filename().string());
    if (it == kFacts.end()) continue;
    SCOPED_TRACE(it->first);
    const Facts& want = it->second;
    auto r = read_file(*read_bytes(path));
    ASSERT_TRUE(r.ok());
    const File& f = *r;
    EXPECT_EQ(f.header.version, want.version);
    EXPECT_EQ(f.header.is_niff2(), want.header_bytes == 136);
    EXPECT_EQ(f.header.niff2_list_num_byte.has_value(), want.header_bytes == 136);
    EXPECT_EQ(f.lists.size(), want.lists);
    EXPECT_EQ(count_or_absent<ObjList>(f), want.objs);
    EXPECT_EQ(count_or_absent<AnimList>(f), want.groups);
    EXPECT_EQ(count_or_absent<NameList>(f), want.names);
    EXPECT_EQ(count_or_absent<ChainRootList>(f), want.chain_roots);
    EXPECT_EQ(count_or_absent<JointList>(f), want.joints);
    EXPECT_EQ(count_or_absent<EffectorList>(f), want.effectors);
    std::array<std::size_t, 8> keys{};
    std::array<std::size_t, 4> records{};
    u32 bits = 0;
    int h196 = 0;
    for (const AnimGroup& g : f.anims()->elements) {
      if (g.header_size == 196) ++h196;
      for (const AnimRecord& rec : g.records) {
        if (rec.tag >= tag::kAnimFull && rec.tag <= tag::kAnimBillboardObj)
          ++records[rec.tag - tag::kAnimFull + 1];
        if (rec.tag == tag::kAnimStatic) ++records[0];
      }
      if (!g.channels) continue;
      bits |= g.channels->use_animation_channel;
      for (int c = 0; c < kChannelCount; ++c) keys[c] += g.channels->key_count(Channel(c));
    }
    EXPECT_EQ(keys, want.keys);
    EXPECT_EQ(records, want.records);
    EXPECT_EQ(bits, want.channel_bits);
    EXPECT_EQ(h196, want.groups_with_header_196);
    ++checked;
  }
  EXPECT_GT(checked, 0u) << "none of the known sample names was found";
}

std::optional<File> sample(const char* sub, const char* name) {
  const auto dir = testlib::shared_dir();
  if (!dir) return std::nullopt;
  const auto bytes = read_bytes(*dir / sub / name);
  if (!bytes) return std::nullopt;
  auto r = read_file(*bytes);
  if (!r.ok()) {
    ADD_FAILURE() << name << ": " << r.error().message;
    return std::nullopt;
  }
  return std::move(*r);
}

TEST(FormatSamples, OyajiGirlIkChains) {
  const auto f = sample("samples", "OyajiGirl.niff");
  if (!f) GTEST_SKIP() << "../shared/samples/OyajiGirl.niff absent";
  ASSERT_EQ(count(f->chain_roots()), 4u);
  ASSERT_EQ(count(f->joints()), 8u);
  ASSERT_EQ(count(f->effectors()), 4u);
  EXPECT_EQ(f->names()->elements[0].str(), "OyajiGirl");
  EXPECT_EQ(f->objs()->elements[0].name_index, 1u);
  EXPECT_EQ(f->names()->elements[1].str(), "NIFF_Scene_Root");
  const ChainRoot& r1 = f->chain_roots()->elements[1];
  EXPECT_EQ(r1.size_word, 48u);
  EXPECT_EQ(r1.name_index, 29u);
  EXPECT_EQ(r1.anim_index, 27u);
  EXPECT_EQ(r1.joint_index, 2u);
  EXPECT_EQ(r1.obj_index.size(), 1u);
  const Joint& j0 = f->joints()->elements[0];
  EXPECT_EQ(j0.joint_type, 0u);
  EXPECT_EQ(j0.length.bits, 0x40c38381u);
  EXPECT_EQ(j0.joint_index, 1u);
  EXPECT_EQ(j0.effector_index, kNone);
  EXPECT_EQ(j0.anim_index, 19u);
  const Joint& j1 = f->joints()->elements[1];
  EXPECT_EQ(j1.joint_type, 0x00010001u);
  EXPECT_EQ(j1.joint_index, kNone);
  EXPECT_EQ(j1.effector_index, 0u);
  EXPECT_EQ(j1.resplane_axis[2], Float32(1.0f));
  const Effector& e3 = f->effectors()->elements[3];
  EXPECT_EQ(e3.type, 1u);
  EXPECT_EQ(e3.size_word, 44u);
  EXPECT_EQ(e3.anim_index, 55u);
}

TEST(FormatSamples, YellowCubeHas26ListsWithClusterAndExternalNamesAbsent) {
  const auto f = sample("samples", "yellow-cube.niff");
  if (!f) GTEST_SKIP() << "../shared/samples/yellow-cube.niff absent";
  EXPECT_EQ(f->lists.size(), 26u);
  for (const auto& l : f->lists) {
    EXPECT_NE(list_tag(l), tag::kClusterList);
    EXPECT_NE(list_tag(l), tag::kExternalNameList);
  }
  EXPECT_EQ(f->external_names(), nullptr);
  EXPECT_EQ((*f->header.niff2_list_num_byte)[3], 0u) << "cluster_list_num_byte";
  EXPECT_EQ((*f->header.niff2_list_num_byte)[8], 0u) << "external_name_list_num_byte";
  EXPECT_EQ((*f->header.niff2_list_num_byte)[4], 24u) << "weight_list_num_byte";
  EXPECT_EQ(f->header.list_num_byte[18], 260u) << "name_list_num_byte";
  EXPECT_EQ(f->names()->elements[0].str(), "db");
}

TEST(FormatSamples, WalkIsNiff1WithFullGroupsAndUnpaddedNames) {
  const auto f = sample("samples", "walk.nif");
  if (!f) GTEST_SKIP() << "../shared/samples/walk.nif absent";
  EXPECT_FALSE(f->header.is_niff2());
  EXPECT_EQ(f->lists.size(), 19u);
  const AnimGroup& g0 = f->anims()->elements[0];
  EXPECT_EQ(g0.anim_type, 2u);
  EXPECT_EQ(g0.frame_rate, 2u);
  EXPECT_EQ(g0.records.size(), 31u);
  EXPECT_FALSE(g0.channels.has_value());
  EXPECT_EQ(f->scene()->obj_links.size(), 4u);
  EXPECT_EQ(f->objs()->elements[0].anim_link, 0u);
  std::size_t unpadded = 0;
  for (const Name& n : f->names()->elements)
    if (!n.text.empty() && n.text.back() != 0) ++unpadded;
  EXPECT_EQ(unpadded, 26u);
}

TEST(FormatSamples, KirikobuConstraintOnANiff1Group) {
  const auto f = sample("samples", "kirikobu.niff");
  if (!f) GTEST_SKIP() << "../shared/samples/kirikobu.niff absent";
  const AnimGroup& g4 = f->anims()->elements.at(4);
  ASSERT_TRUE(g4.channels.has_value());
  EXPECT_EQ(g4.channels->use_animation_channel, 0x400u);
  ASSERT_EQ(g4.records.size(), 1u);
  EXPECT_EQ(g4.records[0].tag, tag::kAnimStatic);
  const AnimGroup& g0 = f->anims()->elements[0];
  EXPECT_EQ(g0.anim_type, 3u);
  ASSERT_EQ(g0.records.size(), 122u);
  EXPECT_EQ(std::get<AnimKeyBody>(g0.records.back().body).next_key, kNone);
  EXPECT_EQ(g0.channels->use_animation_channel, 0u);
}

// ---- ValidateSamples: validate_file and the Scene's scene-level codes -------------------------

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
