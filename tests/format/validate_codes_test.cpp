// validate_file(): one test per diagnostic code. Each builds a small model in code, breaks one
// thing, writes it and reads it back (so elements carry real offsets), and checks the exact
// (severity, code, offset, path). Offsets were worked out by hand from the layout below
// (niff2-anim-format.md §2–§10); BaseModel.LayoutIsAsWorkedOut pins the layout itself.
//
// The base model (NIFF 2.0, 1264 bytes):
//   0x000 FileHeader (136 bytes: 100 + the 36-byte NIFF 2.0 block)
//   0x088 SceneList (68): 44-byte header, scene_obj_link[0] = 0 at 0x0b4, 20-byte NEB at 0x0b8
//   0x0cc ObjList (268): header 32
//         0x0ec Obj[0] (120): name 0, anim 0, obj_child_link[0] = 1 at 0x144, NEB at 0x148
//         0x164 Obj[1] (116): name 1, parent 0 (0x1a0), anim 1 (0x1ac), NEB at 0x1bc
//   0x1d8 AnimList (616): header 32
//         0x1f8 AnimGroup[0] (260): NEB at 0x228 (use 0x22), keys at 0x2bc:
//               RotateX[0] 0x2bc (key 0), RotateX[1] 0x2cc (key 10), Translation[0] 0x2dc
//         0x2fc AnimGroup[1] (324): ANIM_TYPE_KEY, Anim[0] 0x32c (key 0 → 10),
//               Anim[1] 0x36c (key 10 → none), NEB at 0x3ac (use 0)
//   0x440 NameList (80): Name[0] "root" 0x460, Name[1] "leaf" 0x478
//   0x490 ChainRootList, 0x4a8 JointList, 0x4c0 EffectorList, 0x4d8 ExternalNameList (24 each)
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <ostream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "niff2/io.hpp"
#include "niff2/scene.hpp"
#include "niff2/validate.hpp"

namespace niff2 {
namespace {

constexpr auto E = Diagnostic::Severity::kError;
constexpr auto W = Diagnostic::Severity::kWarning;

struct D {
  Diagnostic::Severity severity;
  std::string code;
  std::size_t offset;
  std::string path;
  friend bool operator==(const D&, const D&) = default;
  friend bool operator<(const D& a, const D& b) {
    return std::tie(a.offset, a.code, a.path) < std::tie(b.offset, b.code, b.path);
  }
  friend std::ostream& operator<<(std::ostream& os, const D& d) {
    char buf[24];
    std::snprintf(buf, sizeof buf, "0x%zx", d.offset);
    return os << (d.severity == E ? "error " : "warning ") << d.code << ' ' << buf << ' ' << d.path;
  }
};

std::vector<D> diags(const File& f) {
  std::vector<D> out;
  for (const Diagnostic& d : validate_file(f))
    out.push_back({d.severity, d.code, d.offset, d.path});
  std::sort(out.begin(), out.end());
  return out;
}

Name make_name(u32 index, std::string_view s) {
  Name n;
  n.index = index;
  n.set(s);
  return n;
}

AngleKey angle_key(u32 interpolation, u32 key, float value) {
  AngleKey k;
  k.interpolation = interpolation;
  k.key = key;
  k.value = {Float32(value)};
  return k;
}

AnimRecord key_record(u32 index, u32 key, u32 next_key) {
  AnimRecord r;
  r.tag = tag::kAnimKey;
  r.index = index;
  AnimKeyBody body;
  body.key = key;
  body.next_key = next_key;
  body.interpolation = interp1::kLinear;
  r.body = body;
  return r;
}

File base_model() {
  File f;
  f.header.version = 0x02000200;
  f.header.niff2_list_num_byte = std::array<u32, kNiff2ListCount>{};

  SceneList scene;
  scene.obj_links = {0};
  scene.niff2 = SceneNiff2{};

  ObjList objs;
  Obj o0;
  o0.name_index = 0;
  o0.anim_link = 0;
  o0.child_links = {1};
  o0.niff2 = ObjNiff2{};
  Obj o1;
  o1.name_index = 1;
  o1.parent_link = 0;
  o1.anim_link = 1;
  o1.niff2 = ObjNiff2{};
  objs.elements = {o0, o1};

  AnimList anims;
  AnimGroup g0;
  g0.name_index = 0;
  ChannelBlock c0;
  c0.use_animation_channel = channel_bit(Channel::kRotateX) | channel_bit(Channel::kTranslation);
  c0.rotate_x = {angle_key(interp::kHermite, 0, 0.f), angle_key(interp::kHermite, 10, 1.f)};
  Vec3Key t;
  t.value = {Float32(1.f), Float32(2.f), Float32(3.f)};
  c0.translation = {t};
  g0.channels = c0;
  AnimGroup g1;
  g1.name_index = 1;
  g1.anim_type = static_cast<u32>(AnimType::kKey);
  g1.records = {key_record(0, 0, 10), key_record(1, 10, kNone)};
  g1.channels = ChannelBlock{};
  anims.elements = {g0, g1};

  NameList names;
  names.elements = {make_name(0, "root"), make_name(1, "leaf")};

  ExternalNameList external;
  f.lists = {scene,           objs,        anims,          names,
             ChainRootList{}, JointList{}, EffectorList{}, std::move(external)};
  finalize_sizes(f);
  return f;
}

// Write and read back: the model then carries the offsets where each element was read.
File reread(const File& f) {
  const auto bytes = write_file(f);
  auto r = read_file(bytes);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return r.ok() ? std::move(*r) : File{};
}

AnimGroup& group(File& f, std::size_t i) {
  return f.find<AnimList>()->elements[i];
}
Obj& obj(File& f, std::size_t i) {
  return f.find<ObjList>()->elements[i];
}
ChannelBlock& channels(File& f, std::size_t i) {
  return *group(f, i).channels;
}

OpaqueList opaque(u32 list_tag_word, std::vector<u32> words) {
  OpaqueList l;
  l.tag = list_tag_word;
  for (u32 w : words)
    for (int s = 24; s >= 0; s -= 8) l.bytes.push_back(static_cast<std::uint8_t>(w >> s));
  return l;
}

// ---- the base model -----------------------------------------------------------------------------

TEST(BaseModel, LayoutIsAsWorkedOut) {
  const File f = reread(base_model());
  EXPECT_EQ(write_file(f).size(), 1264u);
  EXPECT_EQ(f.scene()->offset, 0x88u);
  EXPECT_EQ(f.objs()->frame.offset, 0xccu);
  EXPECT_EQ(f.objs()->elements[0].offset, 0xecu);
  EXPECT_EQ(f.objs()->elements[1].offset, 0x164u);
  EXPECT_EQ(f.anims()->frame.offset, 0x1d8u);
  EXPECT_EQ(f.anims()->elements[0].offset, 0x1f8u);
  EXPECT_EQ(f.anims()->elements[0].channels->offset, 0x228u);
  EXPECT_EQ(f.anims()->elements[1].offset, 0x2fcu);
  EXPECT_EQ(f.anims()->elements[1].records[0].offset, 0x32cu);
  EXPECT_EQ(f.anims()->elements[1].records[1].offset, 0x36cu);
  EXPECT_EQ(f.anims()->elements[1].channels->offset, 0x3acu);
  EXPECT_EQ(f.names()->elements[0].offset, 0x460u);
  EXPECT_EQ(f.names()->elements[1].offset, 0x478u);
  EXPECT_EQ(f.chain_roots()->frame.offset, 0x490u);
  EXPECT_EQ(f.external_names()->frame.offset, 0x4d8u);
}

TEST(BaseModel, IsClean) {
  EXPECT_EQ(diags(reread(base_model())), std::vector<D>{});
  EXPECT_EQ(diags(base_model()), std::vector<D>{});  // the same model, never read
}

TEST(ValidateOutput, SortedByOffsetAndCarriesTheFileIndex) {
  File f = base_model();
  std::swap(f.lists[2], f.lists[3]);  // list-order at the AnimList, now at 0x228
  finalize_sizes(f);
  obj(f, 1).index = 9;            // 0x168
  f.header.list_num_byte[4] = 1;  // 0x20
  // Checked in the order list sequence (0x228, 0x20), then elements (0x168); reported sorted.
  const auto d = validate_file(reread(f), 7);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].offset, 0x20u);
  EXPECT_EQ(d[0].code, "list-size-mismatch");
  EXPECT_EQ(d[1].offset, 0x168u);
  EXPECT_EQ(d[1].code, "index-mismatch");
  EXPECT_EQ(d[2].offset, 0x228u);
  EXPECT_EQ(d[2].code, "list-order");
  for (const auto& x : d) EXPECT_EQ(x.file, 7u);
}

TEST(ValidateOutput, TextForm) {
  const Diagnostic d{E,
                     "keys-not-increasing",
                     0,
                     0x1a2c,
                     "AnimList/AnimGroup[3]/RotateX[2]",
                     "key 5 follows key 7"};
  EXPECT_EQ(to_text(d, "walk.nif"),
            "error keys-not-increasing walk.nif:0x1a2c AnimList/AnimGroup[3]/RotateX[2]: key 5 "
            "follows key 7");
  const Diagnostic w{W, "block-slack", 0, 0, "FileHeader", "m"};
  EXPECT_EQ(to_text(w, "a.niff"), "warning block-slack a.niff:0x0 FileHeader: m");
}

// ---- tags, header sizes, size words ---------------------------------------------------------

TEST(ValidateCodes, BadTagOnAnElement) {
  File f = base_model();
  obj(f, 1).tag = 0x00020101;
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-tag", 0x164, "ObjList/Obj[1]"}}));
}

TEST(ValidateCodes, BadTagOnTheFileHeader) {
  File f = base_model();
  f.header.header_tag = 1;  // the reader refuses this file: judged on the model
  EXPECT_EQ(diags(f), (std::vector<D>{{E, "bad-tag", 0x08, "FileHeader"}}));
}

TEST(ValidateCodes, BadTagOnAnUnknownList) {
  File f = base_model();
  f.lists.push_back(opaque(0x00990000, {0x00990000, 24, 24, 0, 0, 0}));
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-tag", 0x4f0, "List(0x00990000)"}}));
}

TEST(ValidateCodes, OpaqueListElementsTagAndIndex) {
  File f = base_model();
  // An EnvList with one 8-byte element, after the SceneList: list at 0xcc, element at 0xe8.
  f.lists.insert(f.lists.begin() + 1,
                 opaque(tag::kEnvList, {tag::kEnvList, 28, 36, 1, 0, 0, 8, 0x00100100, 0}));
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), std::vector<D>{});
  std::get<OpaqueList>(f.lists[1]).bytes[30] = 0x02;  // element tag 0x00100200
  std::get<OpaqueList>(f.lists[1]).bytes[35] = 0x01;  // element index 1
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-tag", 0xe8, "EnvList/Env[0]"},
                                              {E, "index-mismatch", 0xec, "EnvList/Env[0]"}}));
}

TEST(ValidateCodes, BadHeaderSizeOfAList) {
  File f = base_model();
  f.find<ObjList>()->frame.header_size = 28;
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-header-size", 0xd0, "ObjList"}}));
}

TEST(ValidateCodes, BadHeaderSizeOfANameAndOfTheSceneList) {
  File f = base_model();
  f.find<NameList>()->elements[0].header_size = 20;
  f.find<SceneList>()->header_size = 40;
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-header-size", 0x8c, "SceneList"},
                                              {E, "bad-header-size", 0x468, "NameList/Name[0]"}}));
}

TEST(ValidateCodes, EmptyColorListIs28Bytes) {
  File f = base_model();
  f.lists.insert(f.lists.begin() + 2,
                 opaque(tag::kColorList, {tag::kColorList, 28, 28, 0, 0, 0, 0}));
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), std::vector<D>{});
  std::get<OpaqueList>(f.lists[2]) = opaque(tag::kColorList, {tag::kColorList, 24, 24, 0, 0, 0});
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-header-size", 0x1d8, "ColorList"}}));
}

TEST(ValidateCodes, VectorListHeaderCountsBothKinds) {
  File f = base_model();
  // Two elements (one of each kind, 8 bytes each): header 28 + 4·2 = 36, list 52.
  f.lists.insert(f.lists.begin() + 2,
                 opaque(tag::kVectorList, {tag::kVectorList, 36, 52, 1, 1, 0, 0, 8, 8, 0x00060100,
                                           0, 0x00060200, 0}));
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), std::vector<D>{});
  std::get<OpaqueList>(f.lists[2]).bytes[7] = 32;  // list_header_size 32
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-header-size", 0x1dc, "VectorList"}}));
}

TEST(ValidateCodes, NiffTwoVersionWithoutItsHeaderBlock) {
  File f = base_model();
  f.header.niff2_list_num_byte.reset();
  // bad-header-size for the block, and the four NIFF 2.0 lists present have no size field.
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-header-size", 0x5c, "FileHeader"},
                                              {E, "list-size-mismatch", 0x5c, "FileHeader"},
                                              {E, "list-size-mismatch", 0x5c, "FileHeader"},
                                              {E, "list-size-mismatch", 0x5c, "FileHeader"},
                                              {E, "list-size-mismatch", 0x5c, "FileHeader"}}));
}

TEST(ValidateCodes, AnimGroupHeaderSizeIsAWarning) {
  File f = base_model();
  group(f, 0).header_size = 196;
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{W, "anim-group-header-size", 0x200, "AnimList/AnimGroup[0]"}}));
}

TEST(ValidateCodes, SizeMismatchOfElementSizeWords) {
  File f = base_model();
  obj(f, 0).size_word = 124;
  group(f, 1).size_word = 0;
  f.find<NameList>()->elements[1].size_word = 16;
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "size-mismatch", 0xf4, "ObjList/Obj[0]"},
                                              {E, "size-mismatch", 0x308, "AnimList/AnimGroup[1]"},
                                              {E, "size-mismatch", 0x484, "NameList/Name[1]"}}));
}

TEST(ValidateCodes, SizeMismatchOfListLevelBlockWords) {
  File f = base_model();
  f.find<ObjList>()->frame.neb_size = 4;  // no trailer bytes follow the last Obj
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "size-mismatch", 0xdc, "ObjList"}}));
}

TEST(ValidateCodes, ListSizeMismatchAgainstTheFileHeader) {
  File f = base_model();
  f.header.list_num_byte[4] = 999;         // obj_list_num_byte: present, disagrees
  f.header.list_num_byte[1] = 84;          // env_list_num_byte: no EnvList
  (*f.header.niff2_list_num_byte)[8] = 0;  // external_name_list_num_byte: present
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "list-size-mismatch", 0x14, "FileHeader"},
                                              {E, "list-size-mismatch", 0x20, "FileHeader"},
                                              {E, "list-size-mismatch", 0x84, "FileHeader"}}));
}

TEST(ValidateCodes, AbsentListWithZeroSizeIsFine) {
  File f = base_model();
  f.lists.pop_back();  // no ExternalNameList
  finalize_sizes(f);
  EXPECT_EQ((*f.header.niff2_list_num_byte)[8], 0u);
  EXPECT_EQ(diags(reread(f)), std::vector<D>{});
}

// ---- list order, duplicates, indices, slack ----------------------------------------------------

TEST(ValidateCodes, ListOrder) {
  File f = base_model();
  std::swap(f.lists[2], f.lists[3]);  // NameList (0x1d8, 80 bytes) before AnimList (0x228)
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "list-order", 0x228, "AnimList"}}));
}

TEST(ValidateCodes, DuplicateList) {
  File f = base_model();
  f.lists.insert(f.lists.begin() + 5, ChainRootList{});  // a second one at 0x4a8
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "duplicate-list", 0x4a8, "ChainRootList"}}));
}

TEST(ValidateCodes, IndexMismatch) {
  File f = base_model();
  f.find<NameList>()->elements[1].index = 5;
  group(f, 1).records[1].index = 0;
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "index-mismatch", 0x370, "AnimList/AnimGroup[1]/Anim[1]"},
                            {E, "index-mismatch", 0x47c, "NameList/Name[1]"}}));
}

TEST(ValidateCodes, BlockSlackAfterTheKeyArrays) {
  File f = base_model();
  group(f, 0).neb_extra = Bytes(8, 0);  // 148 + 64 bytes of keys, then 8 more
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{W, "block-slack", 0x2fc, "AnimList/AnimGroup[0]"}}));
}

TEST(ValidateCodes, BadBlockSizeOfAShortObjBlockInNiffTwo) {
  File f = base_model();
  obj(f, 1).niff2.reset();
  obj(f, 1).neb_extra = Bytes(8, 0);  // 8 bytes cannot hold the 28-byte NIFF 2.0 fields
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-block-size", 0x1b4, "ObjList/Obj[1]"}}));
}

// ---- links ------------------------------------------------------------------------------------

TEST(ValidateCodes, LinkOutOfRangeOnObjs) {
  File f = base_model();
  obj(f, 0).child_links[0] = 7;
  obj(f, 1).parent_link = 2;
  obj(f, 1).anim_link = 2;
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "link-out-of-range", 0x144, "ObjList/Obj[0]/obj_child_link[0]"},
                            {E, "link-out-of-range", 0x1a0, "ObjList/Obj[1]/obj_parent_link"},
                            {E, "link-out-of-range", 0x1ac, "ObjList/Obj[1]/obj_anim_link"}}));
}

TEST(ValidateCodes, LinkOutOfRangeOnSceneAndNames) {
  File f = base_model();
  f.find<SceneList>()->obj_links[0] = 3;
  group(f, 0).name_index = 9;
  obj(f, 1).name_index = kNone;  // no name: fine
  EXPECT_EQ(
      diags(reread(f)),
      (std::vector<D>{{E, "link-out-of-range", 0xb4, "SceneList/scene_obj_link[0]"},
                      {E, "link-out-of-range", 0x208, "AnimList/AnimGroup[0]/anim_name_index"}}));
}

TEST(ValidateCodes, LinkOutOfRangeOnIkNodes) {
  File f = base_model();
  ChainRoot root;        // at 0x490 + 28 = 0x4ac, 44 bytes
  root.joint_index = 0;  // no JointList elements
  root.obj_index = {1, 5};
  f.find<ChainRootList>()->elements = {root};
  finalize_sizes(f);
  EXPECT_EQ(
      diags(reread(f)),
      (std::vector<D>{{E, "link-out-of-range", 0x4cc, "ChainRootList/ChainRoot[0]/joint_index"},
                      {E, "link-out-of-range", 0x4dc, "ChainRootList/ChainRoot[0]/obj_index[1]"}}));
}

// ---- keys and records -------------------------------------------------------------------------

TEST(ValidateCodes, KeysNotIncreasingInAChannel) {
  File f = base_model();
  channels(f, 0).rotate_x[0].key = 20;
  const File r = reread(f);
  EXPECT_EQ(
      diags(r),
      (std::vector<D>{{E, "keys-not-increasing", 0x2d0, "AnimList/AnimGroup[0]/RotateX[1]"}}));
  EXPECT_EQ(validate_file(r)[0].message, "key 10 follows key 20");
}

TEST(ValidateCodes, KeysNotIncreasingInNiffOneKeyRecords) {
  File f = base_model();
  std::get<AnimKeyBody>(group(f, 1).records[1].body).key = 0;  // record 0 says next_key 10
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{W, "next-key-mismatch", 0x33c, "AnimList/AnimGroup[1]/Anim[0]"},
                            {E, "keys-not-increasing", 0x378, "AnimList/AnimGroup[1]/Anim[1]"}}));
}

TEST(ValidateCodes, BadInterpolation) {
  File f = base_model();
  channels(f, 0).rotate_x[1].interpolation = 4;  // the last key is checked too
  std::get<AnimKeyBody>(group(f, 1).records[0].body).interpolation = 3;  // NIFF1: not in 0,1,2,4,6
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "bad-interpolation", 0x2cc, "AnimList/AnimGroup[0]/RotateX[1]"},
                            {E, "bad-interpolation", 0x340, "AnimList/AnimGroup[1]/Anim[0]"}}));
}

TEST(ValidateCodes, BadRotationOrder) {
  File f = base_model();
  group(f, 0).rot_order = 0x00010204;
  group(f, 1).rot_order = rot_order::kZXY;  // a valid order: no diagnostic
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "bad-rotation-order", 0x21c, "AnimList/AnimGroup[0]"}}));
}

TEST(ValidateCodes, BadAnimRecordWhenTheTagDoesNotMatchTheType) {
  File f = base_model();
  group(f, 1).anim_type = static_cast<u32>(AnimType::kStatic);
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "bad-anim-record", 0x32c, "AnimList/AnimGroup[1]/Anim[0]"},
                            {E, "bad-anim-record", 0x36c, "AnimList/AnimGroup[1]/Anim[1]"}}));
}

TEST(ValidateCodes, BadAnimRecordWithAnUnknownTag) {
  File f = base_model();
  group(f, 1).records[0].tag = tag::kAnimFrame;  // no layout; read back as raw bytes
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "bad-anim-record", 0x32c, "AnimList/AnimGroup[1]/Anim[0]"}}));
}

TEST(ValidateCodes, BadAnimRecordThatIsTooShort) {
  File f = base_model();
  AnimRecord r;
  r.tag = tag::kAnimStatic;
  r.body = AnimRawBody{Bytes(8, 0)};  // 20 bytes instead of 52
  group(f, 1).anim_type = static_cast<u32>(AnimType::kStatic);
  group(f, 1).records = {r};
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "bad-anim-record", 0x32c, "AnimList/AnimGroup[1]/Anim[0]"}}));
}

TEST(ValidateCodes, BillboardLinkOutOfRange) {
  File f = base_model();
  AnimRecord r;
  r.tag = tag::kAnimBillboardObj;
  r.body = AnimBillboardBody{5, 1};  // look-at Obj 5 of 2
  group(f, 1).anim_type = static_cast<u32>(AnimType::kBillboardObj);
  group(f, 1).records = {r};
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "constraint-target-out-of-range", 0x338,
                                               "AnimList/AnimGroup[1]/Anim[0]"}}));
}

// S§8.6 gives the look-at and upper fields no "none" value: 0xffffffff is out of range like any
// index past the ObjList (the Scene evaluates it so, and reports it).
TEST(ValidateCodes, BillboardLinkOfAllOnesIsOutOfRange) {
  File f = base_model();
  AnimRecord r;
  r.tag = tag::kAnimBillboardObj;
  r.body = AnimBillboardBody{kNone, kNone};
  group(f, 1).anim_type = static_cast<u32>(AnimType::kBillboardObj);
  group(f, 1).records = {r};
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{
                {E, "constraint-target-out-of-range", 0x338, "AnimList/AnimGroup[1]/Anim[0]"},
                {E, "constraint-target-out-of-range", 0x33c, "AnimList/AnimGroup[1]/Anim[0]"}}));
}

// ---- channel bits
// ---------------------------------------------------------------------------------

TEST(ValidateCodes, ChannelCountMismatch) {
  File f = base_model();
  channels(f, 0).use_animation_channel = 0x24;  // RotateY set with no keys, RotateX clear
  EXPECT_EQ(
      diags(reread(f)),
      (std::vector<D>{{E, "channel-count-mismatch", 0x230, "AnimList/AnimGroup[0]/RotateX"},
                      {E, "channel-count-mismatch", 0x234, "AnimList/AnimGroup[0]/RotateY"}}));
}

TEST(ValidateCodes, ChannelConflictUpVectorWithRotateX) {
  File f = base_model();
  ChannelBlock& c = channels(f, 0);
  c.use_animation_channel |= constraint_bit(Constraint::kUpVector);
  c.targets[2] = {tag::kObjList, 1};
  const File r = reread(f);
  EXPECT_EQ(diags(r), (std::vector<D>{{E, "channel-conflict", 0x228, "AnimList/AnimGroup[0]"}}));
  EXPECT_EQ(validate_file(r)[0].message,
            "use_animation_channel 0x00000422: UpVectorConstraint excludes RotateX");
}

TEST(ValidateCodes, ChannelConflictIsReportedOncePerGroup) {
  File f = base_model();
  ChannelBlock& c = channels(f, 0);
  AngleKey z = angle_key(interp::kConst, 0, 0.f);
  c.rotate_z = {z};
  Vec3Key s;
  c.unique_scale = {s};
  c.classical_scale = {s};
  RotateAxisKey ra;
  c.rotate_axis = {ra};
  c.use_animation_channel = 0xeb | constraint_bit(Constraint::kPosition);
  c.targets[4] = {tag::kObjList, 1};
  finalize_sizes(f);
  const File r = reread(f);
  EXPECT_EQ(diags(r), (std::vector<D>{{E, "channel-conflict", 0x228, "AnimList/AnimGroup[0]"}}));
  EXPECT_EQ(validate_file(r)[0].message,
            "use_animation_channel 0x000010eb: more than one rotation representation "
            "(RotateAxis, RotateX/Y/Z); UniqueScale with ClassicalScale; PositionConstraint "
            "excludes Translation");
}

TEST(ValidateCodes, AllowedCombinationsAreNotConflicts) {
  // §6.2: each rotation constraint leaves one Euler channel usable; aim pairs are no conflict.
  const std::pair<Constraint, Channel> allowed[] = {
      {Constraint::kUpVector, Channel::kRotateY},
      {Constraint::kOrientation, Channel::kRotateX},
      {Constraint::kDirection, Channel::kRotateZ},
      {Constraint::kPreferredAxis, Channel::kRotateZ},
  };
  for (const auto& [constraint, channel] : allowed) {
    File f = base_model();
    ChannelBlock& c = channels(f, 0);
    c.rotate_x.clear();
    c.rotate_y.clear();
    c.rotate_z.clear();
    const AngleKey k = angle_key(interp::kConst, 0, 0.f);
    if (channel == Channel::kRotateX) c.rotate_x = {k};
    if (channel == Channel::kRotateY) c.rotate_y = {k};
    if (channel == Channel::kRotateZ) c.rotate_z = {k};
    c.use_animation_channel =
        channel_bit(channel) | channel_bit(Channel::kTranslation) | constraint_bit(constraint);
    c.targets[static_cast<std::size_t>(constraint)] = {tag::kObjList, 1};
    finalize_sizes(f);
    EXPECT_EQ(diags(reread(f)), std::vector<D>{}) << constraint_name(constraint);
  }
  File f = base_model();  // Direction + UpVector: an aim pair
  ChannelBlock& c = channels(f, 0);
  c.rotate_x.clear();
  c.use_animation_channel = channel_bit(Channel::kTranslation) |
                            constraint_bit(Constraint::kDirection) |
                            constraint_bit(Constraint::kUpVector);
  c.targets[1] = {tag::kObjList, 1};
  c.targets[2] = {tag::kObjList, 0};
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), std::vector<D>{});
}

// ---- constraint slots (group 1's block is at 0x3ac; slot 4 kind 0x3f0, index 0x3f4,
//      external file 0x428, external name 0x42c) -------------------------------------------------

TEST(ValidateCodes, ConstraintSlotUnusedIsAWarning) {
  File f = base_model();
  channels(f, 1).targets[4] = {tag::kObjList, 0};
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{W, "constraint-slot-unused", 0x3f0,
                                               "AnimList/AnimGroup[1]/PositionConstraint"}}));
}

TEST(ValidateCodes, ConstraintTargetMissing) {
  File f = base_model();
  channels(f, 1).use_animation_channel = constraint_bit(Constraint::kPosition);
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "constraint-target-missing", 0x3f0,
                                               "AnimList/AnimGroup[1]/PositionConstraint"}}));
  channels(f, 1).external[4].file_name_index = 0;  // only one of the two external names
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "constraint-target-missing", 0x428,
                                               "AnimList/AnimGroup[1]/PositionConstraint"}}));
}

TEST(ValidateCodes, ConstraintTargetOutOfRange) {
  const std::string path = "AnimList/AnimGroup[1]/PositionConstraint";
  auto with = [](ConstraintTarget t, ExternalRef e) {
    File f = base_model();
    channels(f, 1).use_animation_channel = constraint_bit(Constraint::kPosition);
    channels(f, 1).targets[4] = t;
    channels(f, 1).external[4] = e;
    return diags(reread(f));
  };
  EXPECT_EQ(with({tag::kObjList, 2}, {}),
            (std::vector<D>{{E, "constraint-target-out-of-range", 0x3f4, path}}));
  EXPECT_EQ(with({tag::kJointList, 0}, {}),
            (std::vector<D>{{E, "constraint-target-out-of-range", 0x3f4, path}}));
  EXPECT_EQ(with({0x00030000, 0}, {}),
            (std::vector<D>{{E, "constraint-target-out-of-range", 0x3f0, path}}));
  EXPECT_EQ(with({tag::kObjList, kNone}, {}),
            (std::vector<D>{{E, "constraint-target-out-of-range", 0x3f0, path}}));
  EXPECT_EQ(with({}, {0, 1}),  // the ExternalNameList is empty
            (std::vector<D>{{E, "constraint-target-out-of-range", 0x428, path},
                            {E, "constraint-target-out-of-range", 0x42c, path}}));
  EXPECT_EQ(with({tag::kObjList, 1}, {}), std::vector<D>{});  // in range
}

// `niff2 validate` shows validate_file's diagnostics and only the Scene-only codes of the Scene's
// (is_scene_only_code): the Scene's other diagnostics must be validate_file's, at the same word
// (format/link_offsets.hpp). Each broken model above, through a Scene.
TEST(ValidateCodes, SceneReportsItsLinkErrorsAtTheValidatorsWords) {
  auto scene_diags = [](const File& f) {
    std::vector<D> out;
    const Scene scene(f, "f.niff");
    for (const Diagnostic& d : scene.diagnostics())
      if (!is_scene_only_code(d.code)) out.push_back({d.severity, d.code, d.offset, d.path});
    std::sort(out.begin(), out.end());
    return out;
  };
  std::vector<File> broken;
  {
    File f = base_model();
    obj(f, 0).child_links[0] = 7;
    obj(f, 1).parent_link = 2;
    obj(f, 1).anim_link = 2;
    broken.push_back(reread(f));
  }
  {
    File f = base_model();
    ChainRoot root;
    root.anim_index = 9;
    root.obj_index = {1, 5};
    f.find<ChainRootList>()->elements = {root};
    finalize_sizes(f);
    broken.push_back(reread(f));
  }
  for (u32 lookat : {5u, kNone}) {
    File f = base_model();
    AnimRecord r;
    r.tag = tag::kAnimBillboardObj;
    r.body = AnimBillboardBody{lookat, 7};
    group(f, 1).anim_type = static_cast<u32>(AnimType::kBillboardObj);
    group(f, 1).records = {r};
    finalize_sizes(f);
    broken.push_back(reread(f));
  }
  for (auto [t, e] : {std::pair<ConstraintTarget, ExternalRef>{{tag::kObjList, 2}, {}},
                      {{0x00030000, 0}, {}},
                      {{tag::kObjList, kNone}, {}},
                      {{}, {0, 1}},
                      {{}, {kNone, 0}}}) {
    File f = base_model();
    channels(f, 1).use_animation_channel = constraint_bit(Constraint::kPosition);
    channels(f, 1).targets[4] = t;
    channels(f, 1).external[4] = e;
    broken.push_back(reread(f));
  }
  for (std::size_t i = 0; i < broken.size(); ++i) {
    SCOPED_TRACE("model " + std::to_string(i));
    const std::vector<D> scene = scene_diags(broken[i]);
    const std::vector<D> validator = diags(broken[i]);
    EXPECT_FALSE(scene.empty());
    for (const D& d : scene)
      EXPECT_NE(std::find(validator.begin(), validator.end(), d), validator.end())
          << d << " is not among validate_file's";
  }
}

// ---- names ------------------------------------------------------------------------------------

TEST(ValidateCodes, BadNameIsAWarning) {
  File f = base_model();
  f.find<NameList>()->elements[0].set("ro t");
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{W, "bad-name", 0x472, "NameList/Name[0]"}}));
  f.find<NameList>()->elements[0].text = {'r', 'o', 'o', 't'};  // no NUL: allowed (§10)
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), std::vector<D>{});
  f.find<NameList>()->elements[0].text = {'r', 0, 'x', 0};  // garbage after the NUL
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{W, "bad-name", 0x472, "NameList/Name[0]"}}));
}

}  // namespace
// ---- values the evaluator cannot use (S§8.26) and key frames past float precision -------------

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(ValidateCodes, NonFiniteKeyValueAndDifferential) {
  File f = base_model();
  channels(f, 0).rotate_x[1].value[0] = Float32(kNaN);            // RotateX[1] at 0x2cc, value +8
  channels(f, 0).translation[0].differential[2] = Float32(kInf);  // Translation[0] 0x2dc, +8+12+8
  const File r = reread(f);
  ASSERT_EQ(diags(r), (std::vector<D>{
                          {E, "non-finite-value", 0x2d4, "AnimList/AnimGroup[0]/RotateX[1]"},
                          {E, "non-finite-value", 0x2f8, "AnimList/AnimGroup[0]/Translation[0]"}}));
  EXPECT_EQ(validate_file(r)[0].message, "value[0] is NaN; the evaluator needs a finite number");
  EXPECT_EQ(validate_file(r)[1].message,
            "differential[2] is +inf; the evaluator needs a finite number");
}

TEST(ValidateCodes, NonFiniteNiffOneRecordTransform) {
  File f = base_model();
  // Anim[0] at 0x32c: head 12, key, next_key, interpolation, then the transform at +24:
  // translate +0, rotate +12, expand_flag +24, scale +28.
  std::get<AnimKeyBody>(group(f, 1).records[0].body).transform.scale[1] = Float32(-kInf);
  std::get<AnimKeyBody>(group(f, 1).records[1].body).transform.rotate[0] = Float32(kNaN);
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "non-finite-value", 0x364, "AnimList/AnimGroup[1]/Anim[0]"},
                            {E, "non-finite-value", 0x390, "AnimList/AnimGroup[1]/Anim[1]"}}));
}

TEST(ValidateCodes, NonFiniteJointLengthAndResplaneAxis) {
  File f = base_model();
  Joint joint;  // JointList at 0x4a8: header 24 + 4, Joint[0] at 0x4c4
  joint.length = Float32(kNaN);
  joint.resplane_axis[2] = Float32(kInf);
  f.find<JointList>()->elements = {joint};
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "non-finite-value", 0x4d8, "JointList/Joint[0]"},
                            {E, "non-finite-value", 0x4e4, "JointList/Joint[0]"}}));
}

TEST(ValidateCodes, KeyBeyondFloatPrecisionIsAWarningOncePerArray) {
  File f = base_model();
  channels(f, 0).rotate_x[0].key = kLargestExactFloatFrame;  // 2^24 itself is exact: fine
  channels(f, 0).rotate_x[1].key = kLargestExactFloatFrame + 1;
  const File clean_edge = reread(f);
  EXPECT_EQ(diags(clean_edge), (std::vector<D>{{W, "key-beyond-float-precision", 0x2d0,
                                                "AnimList/AnimGroup[0]/RotateX[1]"}}));
  EXPECT_TRUE(has_keys_beyond_float_precision(clean_edge));

  File g = base_model();
  auto& records = group(g, 1).records;
  std::get<AnimKeyBody>(records[0].body).next_key = 4294967295u;
  std::get<AnimKeyBody>(records[1].body).key = 4294967295u;  // Anim[1] at 0x36c, key at +12
  EXPECT_EQ(
      diags(reread(g)),
      (std::vector<D>{{W, "key-beyond-float-precision", 0x378, "AnimList/AnimGroup[1]/Anim[1]"}}));
  EXPECT_TRUE(has_keys_beyond_float_precision(g));
  EXPECT_FALSE(has_keys_beyond_float_precision(base_model()));
}

TEST(ValidateCodes, UnknownVersionIsAWarning) {
  for (u32 known : {0x02000200u, 0x02010200u, 0x03000200u, 0x03000100u, 0x05000100u, 0xff000200u})
    EXPECT_TRUE(is_known_version(known)) << std::hex << known;
  for (u32 unknown : {0xffffffffu, 0x02000120u, 0x00000098u, 0x02000300u})
    EXPECT_FALSE(is_known_version(unknown)) << std::hex << unknown;
  File f = base_model();
  f.header.version = 0xffffffff;
  ASSERT_EQ(diags(f), (std::vector<D>{{W, "unknown-version", 0, "FileHeader"}}));
  EXPECT_EQ(validate_file(f)[0].message,
            "version 0xffffffff is NIFF ff.ff, neither 1.00 nor 2.00; read with the NIFF 1.0 "
            "layout unless it says 2.xx");
}

}  // namespace niff2
