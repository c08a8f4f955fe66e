// The model generators of testlib/generate.hpp, and finalize_sizes() on the models they build.
//
// Expected sizes and words are worked out by hand from niff2-anim-format.md; the list walk below
// reads the written bytes with its own big-endian loads, not with the reader.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <set>
#include <variant>
#include <vector>

#include "generate.hpp"
#include "niff2/io.hpp"
#include "niff2/scene.hpp"
#include "niff2/validate.hpp"

namespace niff2 {
namespace {

using content::clear_offsets;
using content::make_demo_file;
using content::make_minimal_niff1;
using content::make_minimal_niff2;
using content::make_random_file;

u32 be32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return content::load_be32(b, at);
}

// §2.2, written out again here rather than taken from kListTagPhysicalOrder.
constexpr std::array<u32, 28> kPhysicalOrder = {
    0x00010000, 0x00100000, 0x000e0000, 0x000f0000, 0x00020000, 0x00030000, 0x00040000,
    0x00080000, 0x00050000, 0x00060000, 0x00070000, 0x00090000, 0x000a0000, 0x000b0000,
    0x00120000, 0x000c0000, 0x000d0000, 0x00130000, 0x00110000, 0x00200000, 0x00210000,
    0x00220000, 0x00280000, 0x00230000, 0x00240000, 0x00250000, 0x00260000, 0x00270000};
// FileHeader field (0x10 + 4·i, then 0x64 + 4·(i − 19)) of each physical list: TriList is
// field 10, ColorList 7, VectorList 8, StList 9.
constexpr std::array<int, 28> kFieldOfPhysical = {0,  1,  2,  3,  4,  5,  6,  10, 7,  8,
                                                  9,  11, 12, 13, 14, 15, 16, 17, 18, 19,
                                                  20, 21, 22, 23, 24, 25, 26, 27};

struct WalkedList {
  u32 tag;
  std::size_t offset, size;
};

// Walks the written bytes list by list (§2.2) and checks the framing words on the way.
std::vector<WalkedList> walk(const std::vector<std::uint8_t>& b) {
  std::vector<WalkedList> lists;
  EXPECT_EQ(be32(b, 4), b.size()) << "file_size";
  std::size_t pos = be32(b, 12);
  while (pos + 12 <= b.size()) {
    const std::size_t size = be32(b, pos + 8);
    lists.push_back({be32(b, pos), pos, size});
    if (size < 12) break;
    pos += size;
  }
  EXPECT_EQ(pos, b.size()) << "lists end at the end of the file";
  return lists;
}

void expect_header_sizes_match(const std::vector<std::uint8_t>& b) {
  const auto lists = walk(b);
  const bool niff2 = be32(b, 0x5c) >= 36;
  ASSERT_EQ(lists.size(), niff2 ? 28u : 19u);
  for (std::size_t i = 0; i < lists.size(); ++i) {
    EXPECT_EQ(lists[i].tag, kPhysicalOrder[i]) << "list " << i;
    const int field = kFieldOfPhysical[i];
    const std::size_t at = field < 19 ? 0x10 + 4 * field : 0x64 + 4 * (field - 19);
    EXPECT_EQ(be32(b, at), lists[i].size) << "num_byte field of list " << i;
  }
}

TEST(FormatGenerate, MinimalNiff2IsAll28EmptyListsInPhysicalOrder) {
  const File f = make_minimal_niff2();
  ASSERT_EQ(f.lists.size(), 28u);
  for (std::size_t i = 0; i < 28; ++i) EXPECT_EQ(list_tag(f.lists[i]), kPhysicalOrder[i]) << i;
  const auto b = write_file(f);
  // 136 header + SceneList 44 + 20 (NIFF2 block) + ColorList and VectorList 28 each + 25 × 24.
  ASSERT_EQ(b.size(), 136u + 64 + 56 + 25 * 24);
  EXPECT_EQ(be32(b, 0), 0x02000200u);
  EXPECT_EQ(be32(b, 12), 136u);
  EXPECT_EQ(be32(b, 0x5c), 36u);
  EXPECT_EQ(be32(b, 0x60), 0u);
  // SceneList: tag, header 44, size 64, cfg 0, no name, four empty link arrays, NEB 20, UEB 0.
  const std::array<u32, 16> scene = {0x00010000, 44, 64, 0, kNone, 0, 0, 0,
                                     0,          20, 0,  0, 0,     0, 0, 0};
  for (std::size_t i = 0; i < scene.size(); ++i) EXPECT_EQ(be32(b, 136 + 4 * i), scene[i]) << i;
  // EnvList right after: tag, 24, 24, 0, 0, 0.
  const std::array<u32, 6> env = {0x00100000, 24, 24, 0, 0, 0};
  for (std::size_t i = 0; i < env.size(); ++i) EXPECT_EQ(be32(b, 200 + 4 * i), env[i]) << i;
  expect_header_sizes_match(b);
  EXPECT_EQ(be32(b, 0x10 + 4 * 7), 28u) << "color_list_num_byte";
  EXPECT_EQ(be32(b, 0x10 + 4 * 8), 28u) << "vector_list_num_byte";
}

TEST(FormatGenerate, MinimalNiff1IsAll19EmptyLists) {
  const File f = make_minimal_niff1();
  EXPECT_FALSE(f.header.is_niff2());
  const auto b = write_file(f);
  ASSERT_EQ(b.size(), 100u + 44 + 56 + 16 * 24);
  EXPECT_EQ(be32(b, 12), 100u);
  EXPECT_EQ(be32(b, 0x5c), 0u);
  EXPECT_EQ(be32(b, 100 + 8), 44u) << "SceneList without a NIFF2 block";
  expect_header_sizes_match(b);
}

TEST(FormatGenerate, DemoFileElementSizesAreComputedByHand) {
  const File f = make_demo_file(4, 5);
  ASSERT_NE(f.objs(), nullptr);
  ASSERT_EQ(f.objs()->elements.size(), 4u);
  ASSERT_EQ(f.anims()->elements.size(), 4u);
  // Obj: 0x58 fixed + 4 per child + 28-byte NIFF2 block. Obj 0 has children 1, 2; Obj 1 has 3.
  EXPECT_EQ(f.objs()->elements[0].size_word, 88u + 8 + 28);
  EXPECT_EQ(f.objs()->elements[1].size_word, 88u + 4 + 28);
  EXPECT_EQ(f.objs()->elements[3].size_word, 88u + 28);
  EXPECT_EQ(f.objs()->elements[3].parent_link, 1u);
  EXPECT_EQ(f.objs()->elements[0].child_links, (std::vector<u32>{1, 2}));
  // AnimGroup: 48 + 148 + 5 keys × (3 × 16 angle + 2 × 32 vec3) = 756; the constrained last
  // group has one angle channel: 48 + 148 + 5 × (16 + 64) = 596.
  EXPECT_EQ(f.anims()->elements[0].size_word, 756u);
  EXPECT_EQ(f.anims()->elements[3].size_word, 596u);
  const ChannelBlock& c0 = *f.anims()->elements[0].channels;
  EXPECT_EQ(c0.use_animation_channel, 0x6eu);  // RotateX|Y|Z|Translation|UniqueScale
  ASSERT_EQ(c0.rotate_x.size(), 5u);
  EXPECT_EQ(c0.rotate_x[4].key, 40u);
  EXPECT_EQ(c0.rotate_x[4].interpolation, interp::kHermite);
  EXPECT_EQ(c0.rotate_x[4].differential[0], Float32(0.0f));
  const ChannelBlock& c3 = *f.anims()->elements[3].channels;
  EXPECT_EQ(c3.use_animation_channel, 0x162u);  // RotateX|Translation|UniqueScale|Orientation
  EXPECT_EQ(c3.targets[0].kind, tag::kObjList);
  EXPECT_EQ(c3.targets[0].index, 0u);
  EXPECT_EQ(f.names()->elements[f.objs()->elements[2].name_index].str(), "obj2");
  const auto b = write_file(f);
  expect_header_sizes_match(b);
}

// finalize_sizes on a generated model: the written file reads back as the same model.
void expect_reads_back(const File& model, const char* what) {
  const auto bytes = write_file(model);
  auto back = read_file(bytes);
  ASSERT_TRUE(back.ok()) << what << ": " << back.error().path << ": " << back.error().message;
  clear_offsets(*back);
  EXPECT_TRUE(*back == model) << what;
  EXPECT_EQ(write_file(*back), bytes) << what;
  expect_header_sizes_match(bytes);
}

TEST(FormatGenerate, FinalizedModelsReadBackEqual) {
  expect_reads_back(make_minimal_niff2(), "minimal NIFF2");
  expect_reads_back(make_minimal_niff1(), "minimal NIFF1");
  expect_reads_back(make_demo_file(), "demo");
  expect_reads_back(make_demo_file(1, 1), "demo 1×1");
  expect_reads_back(make_demo_file(9, 12), "demo 9×12");
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    SCOPED_TRACE(seed);
    expect_reads_back(make_random_file(seed), "random");
  }
}

TEST(FormatGenerate, FinalizeSizesRepairsEditedDescriptiveWords) {
  File f = make_demo_file();
  auto* objs = f.find<ObjList>();
  objs->elements[1].size_word = 7;
  objs->elements[1].index = 99;
  objs->frame.header_size = 0;
  f.header.list_num_byte[4] = 0;
  const File expected = make_demo_file();
  EXPECT_FALSE(f == expected);
  finalize_sizes(f);
  EXPECT_TRUE(f == expected);
}

TEST(FormatGenerate, RandomFilesAreDeterministicAndDiffer) {
  EXPECT_EQ(write_file(make_random_file(7)), write_file(make_random_file(7)));
  std::vector<std::vector<std::uint8_t>> files;
  for (std::uint64_t seed = 0; seed < 20; ++seed)
    files.push_back(write_file(make_random_file(seed)));
  for (std::size_t a = 0; a < files.size(); ++a)
    for (std::size_t b = a + 1; b < files.size(); ++b)
      EXPECT_NE(files[a], files[b]) << a << " " << b;
}

// ---- validity, checked here without the validator ----------------------------------------

template <std::size_t N>
void expect_keys_valid(const std::vector<Key<N>>& keys, const char* channel) {
  for (std::size_t i = 0; i < keys.size(); ++i) {
    EXPECT_LE(keys[i].interpolation, interp::kHermite) << channel << "[" << i << "]";
    if (i > 0) {
      EXPECT_LT(keys[i - 1].key, keys[i].key) << channel << "[" << i << "]";
    }
  }
}

bool is_node_list(u32 kind) {
  return kind == tag::kObjList || kind == tag::kChainRootList || kind == tag::kJointList ||
         kind == tag::kEffectorList;
}

std::size_t node_count(const File& f, u32 kind) {
  if (kind == tag::kObjList) return count(f.objs());
  if (kind == tag::kChainRootList) return count(f.chain_roots());
  if (kind == tag::kJointList) return count(f.joints());
  return count(f.effectors());
}

void expect_valid(const File& f) {
  const std::size_t names = count(f.names()), groups = count(f.anims()), objs = count(f.objs());
  const std::size_t externals = count(f.external_names());
  auto in = [](u32 i, std::size_t n) { return i == kNone || i < n; };
  for (const Obj& o : f.objs()->elements) {
    EXPECT_LT(o.name_index, names);
    EXPECT_TRUE(in(o.anim_link, groups));
    for (u32 c : o.child_links) EXPECT_LT(c, objs);
    for (const ObjLod& l : o.lods) {
      EXPECT_NE(std::find(o.child_links.begin(), o.child_links.end(), l.link), o.child_links.end())
          << "a LOD is one of the Obj's children";
    }
    for (u32 c : o.niff2->chain_root_links) EXPECT_LT(c, count(f.chain_roots()));
  }
  for (const AnimGroup& g : f.anims()->elements) {
    ASSERT_TRUE(g.channels.has_value()) << "every NIFF2 group has a channel block";
    const ChannelBlock& b = *g.channels;
    EXPECT_LT(g.name_index, names);
    for (int c = 0; c < kChannelCount; ++c) {
      const bool bit = (b.use_animation_channel & channel_bit(static_cast<Channel>(c))) != 0;
      EXPECT_EQ(bit, b.key_count(static_cast<Channel>(c)) > 0) << channel_name(Channel(c));
    }
    expect_keys_valid(b.rotate_axis, "RotateAxis");
    expect_keys_valid(b.rotate_x, "RotateX");
    expect_keys_valid(b.rotate_y, "RotateY");
    expect_keys_valid(b.rotate_z, "RotateZ");
    expect_keys_valid(b.orientation_xy, "OrientationXY");
    expect_keys_valid(b.translation, "Translation");
    expect_keys_valid(b.unique_scale, "UniqueScale");
    expect_keys_valid(b.classical_scale, "ClassicalScale");
    const u32 u = b.use_animation_channel;
    if (u & 0xff) {
      EXPECT_TRUE(g.records.empty()) << "channels or NIFF 1.0 records, not both";
    }
    // §6.2 exclusions.
    const int reps = ((u & 0x01) != 0) + ((u & 0x0e) != 0) + ((u & 0x10) != 0);
    EXPECT_LE(reps, 1) << "one rotation representation";
    EXPECT_NE(u & 0xc0, 0xc0u) << "UniqueScale with ClassicalScale";
    if (u & 0x100) {
      EXPECT_EQ(u & 0x1d, 0u) << "Orientation";
    }
    if (u & 0x200) {
      EXPECT_EQ(u & 0x17, 0u) << "Direction";
    }
    if (u & 0x400) {
      EXPECT_EQ(u & 0x1b, 0u) << "UpVector";
    }
    if (u & 0x800) {
      EXPECT_EQ(u & 0x17, 0u) << "PreferredAxis";
    }
    if (u & 0x1000) {
      EXPECT_EQ(u & 0x20, 0u) << "Position";
    }
    if (u & 0x2000) {
      EXPECT_EQ(u & 0x40c0, 0u) << "UniqueScaleConstraint";
    }
    if (u & 0x4000) {
      EXPECT_EQ(u & 0x20c0, 0u) << "ClassicalScaleConstraint";
    }
    for (int k = 0; k < kConstraintCount; ++k) {
      const bool bit = (u & constraint_bit(static_cast<Constraint>(k))) != 0;
      const ConstraintTarget& t = b.targets[k];
      const ExternalRef& e = b.external[k];
      if (!bit) {
        EXPECT_EQ(t, ConstraintTarget{}) << "unused slot " << k;
        EXPECT_EQ(e, ExternalRef{}) << "unused slot " << k;
      } else if (t.kind == kNone) {
        EXPECT_EQ(t.index, kNone);
        EXPECT_LT(e.file_name_index, externals);
        EXPECT_LT(e.name_index, externals);
      } else {
        EXPECT_TRUE(is_node_list(t.kind));
        EXPECT_LT(t.index, node_count(f, t.kind));
      }
    }
    // NIFF 1.0 records match anim_type (§2.1) and KEY records increase.
    const u32 want = g.anim_type == 0   ? tag::kAnimStatic
                     : g.anim_type == 2 ? tag::kAnimFull
                     : g.anim_type == 3 ? tag::kAnimKey
                                        : tag::kAnimBillboardObj;
    for (std::size_t r = 0; r < g.records.size(); ++r) {
      EXPECT_EQ(g.records[r].tag, want);
      if (const auto* k = std::get_if<AnimKeyBody>(&g.records[r].body)) {
        EXPECT_TRUE(k->interpolation == 0 || k->interpolation == 1 || k->interpolation == 2 ||
                    k->interpolation == 4 || k->interpolation == 6);
        if (r + 1 < g.records.size()) {
          const auto& next = std::get<AnimKeyBody>(g.records[r + 1].body);
          EXPECT_LT(k->key, next.key);
          EXPECT_EQ(k->next_key, next.key);
        } else {
          EXPECT_EQ(k->next_key, kNone);
        }
      }
      if (const auto* bb = std::get_if<AnimBillboardBody>(&g.records[r].body)) {
        EXPECT_LT(bb->lookat_obj, objs);
        EXPECT_LT(bb->upper_obj, objs);
      }
    }
  }
  // Every chain is ChainRoot → Joint → Joint → Effector.
  for (const ChainRoot& r : f.chain_roots()->elements) {
    ASSERT_LT(r.joint_index, count(f.joints()));
    const Joint& j0 = f.joints()->elements[r.joint_index];
    EXPECT_EQ(j0.joint_type & kJointSecond, 0u);
    ASSERT_LT(j0.joint_index, count(f.joints()));
    const Joint& j1 = f.joints()->elements[j0.joint_index];
    EXPECT_EQ(j1.joint_index, kNone);
    EXPECT_LT(j1.effector_index, count(f.effectors()));
    EXPECT_TRUE(in(r.anim_index, groups));
  }
}

TEST(FormatGenerate, RandomFilesAreValidAndCoverTheFormat) {
  std::set<int> channels, slots, interps, interp1s, record_types, rot_orders;
  std::set<u32> target_kinds;
  bool external_target = false, chain_on_scene = false, chain_on_obj = false;
  bool obj_on_ik = false, lod = false, external_lod = false, negative_zero = false;
  bool name_without_nul = false;
  for (std::uint64_t seed = 0; seed < 64; ++seed) {
    SCOPED_TRACE(seed);
    const File f = make_random_file(seed);
    expect_valid(f);
    EXPECT_LT(write_file(f).size(), 24u * 1024) << "random files stay small";
    if (!f.scene()->niff2->chain_root_links.empty()) chain_on_scene = true;
    for (const Obj& o : f.objs()->elements) {
      if (!o.niff2->chain_root_links.empty()) chain_on_obj = true;
      if (!o.lods.empty()) lod = true;
      if (!o.niff2->external_lods.empty()) external_lod = true;
    }
    for (const Name& n : f.names()->elements)
      if (!n.text.empty() && n.text.back() != 0) name_without_nul = true;
    for (const Joint& j : f.joints()->elements)
      if (!j.obj_index.empty()) obj_on_ik = true;
    for (const Effector& e : f.effectors()->elements)
      if (!e.obj_index.empty()) obj_on_ik = true;
    for (const AnimGroup& g : f.anims()->elements) {
      rot_orders.insert(static_cast<int>(g.rot_order));
      for (const AnimRecord& r : g.records) {
        record_types.insert(static_cast<int>(r.tag));
        if (const auto* k = std::get_if<AnimKeyBody>(&r.body))
          interp1s.insert(static_cast<int>(k->interpolation));
      }
      const ChannelBlock& b = *g.channels;
      for (int c = 0; c < kChannelCount; ++c)
        if (b.key_count(static_cast<Channel>(c)) > 0) channels.insert(c);
      auto note = [&](const auto& keys) {
        for (const auto& k : keys) {
          interps.insert(static_cast<int>(k.interpolation));
          for (Float32 v : k.value)
            if (v.bits == 0x80000000u) negative_zero = true;
        }
      };
      note(b.rotate_axis), note(b.rotate_x), note(b.rotate_y), note(b.rotate_z);
      note(b.orientation_xy), note(b.translation), note(b.unique_scale), note(b.classical_scale);
      for (int k = 0; k < kConstraintCount; ++k) {
        if (!(b.use_animation_channel & constraint_bit(static_cast<Constraint>(k)))) continue;
        slots.insert(k);
        if (b.targets[k].kind == kNone) {
          external_target = true;
        } else {
          target_kinds.insert(b.targets[k].kind);
        }
      }
    }
  }
  EXPECT_EQ(channels.size(), 8u);
  EXPECT_EQ(slots.size(), 7u);
  EXPECT_EQ(interps, (std::set<int>{0, 1, 2, 3}));
  EXPECT_EQ(interp1s, (std::set<int>{0, 1, 2, 4, 6}));
  EXPECT_EQ(record_types, (std::set<int>{0x000c0101, 0x000c0103, 0x000c0104, 0x000c0105}));
  EXPECT_EQ(rot_orders.size(), 6u);
  EXPECT_EQ(target_kinds, (std::set<u32>{tag::kObjList, tag::kChainRootList, tag::kJointList,
                                         tag::kEffectorList}));
  EXPECT_TRUE(external_target);
  EXPECT_TRUE(chain_on_scene);
  EXPECT_TRUE(chain_on_obj);
  EXPECT_TRUE(obj_on_ik);
  EXPECT_TRUE(lod);
  EXPECT_TRUE(external_lod);
  EXPECT_TRUE(negative_zero);
  EXPECT_TRUE(name_without_nul);
}

// The validator and the Scene (other rooms' code) agree that the generated files are valid: no
// diagnostic at all, except that external constraint targets name files that are not loaded.
TEST(FormatGenerate, GeneratedFilesHaveNoValidatorOrSceneDiagnostics) {
  std::vector<std::pair<std::string, File>> files = {{"minimal_niff2", make_minimal_niff2()},
                                                     {"minimal_niff1", make_minimal_niff1()},
                                                     {"demo", make_demo_file()},
                                                     {"demo 1x1", make_demo_file(1, 1)}};
  for (std::uint64_t seed = 0; seed < 200; ++seed)
    files.emplace_back("random " + std::to_string(seed), make_random_file(seed));
  std::size_t unresolved = 0;
  for (const auto& [what, f] : files) {
    for (const Diagnostic& d : validate_file(f)) ADD_FAILURE() << what << ": " << to_text(d, what);
    const Scene scene(f, what);
    for (const Diagnostic& d : scene.diagnostics()) {
      if (d.severity == Diagnostic::Severity::kWarning && d.code == "external-unresolved") {
        ++unresolved;
        continue;
      }
      ADD_FAILURE() << what << ": " << to_text(d, what);
    }
  }
  EXPECT_GT(unresolved, 0u) << "the Scene sees the external targets";
}

}  // namespace
}  // namespace niff2
