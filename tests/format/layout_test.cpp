// The layout sizes (engine/format/layout.hpp): how many bytes each part of a file occupies.
// Every expected size is worked out by hand from niff2-anim-format.md (§ numbers below), or is
// the base model's hand-worked layout (format_test_util.hpp).

#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "format/layout.hpp"
#include "format_test_util.hpp"
#include "niff2/file.hpp"

namespace niff2 {
namespace {

using format_test::base_model;

TEST(FormatLayout, AnimRecordsHaveTheirSection5Sizes) {
  EXPECT_EQ(format::anim_record_layout_bytes(tag::kAnimStatic), 52u);  // §5.1
  EXPECT_EQ(format::anim_record_layout_bytes(tag::kAnimFull), 52u);
  EXPECT_EQ(format::anim_record_layout_bytes(tag::kAnimKey), 64u);           // §5.2
  EXPECT_EQ(format::anim_record_layout_bytes(tag::kAnimBillboardObj), 20u);  // §5.3
  EXPECT_EQ(format::anim_record_layout_bytes(tag::kAnimFrame), 0u);          // §5.4: no layout
  AnimRecord raw;
  raw.tag = tag::kAnimFrame;
  raw.body = AnimRawBody{Bytes(8, 0)};
  raw.tail = Bytes(4, 0);
  EXPECT_EQ(format::anim_record_body_end(raw), 12u + 8u);  // the 12-byte head and the raw body
  EXPECT_EQ(format::anim_record_bytes(raw), 12u + 8u + 4u);
  AnimRecord key;
  key.body = AnimKeyBody{};
  key.tail = Bytes(4, 0);
  EXPECT_EQ(format::anim_record_body_end(key), 64u);
  EXPECT_EQ(format::anim_record_bytes(key), 68u);
}

TEST(FormatLayout, FileHeaderIs100BytesPlusItsBlocks) {
  FileHeader h;  // §2.1: 100 bytes in NIFF 1.0
  EXPECT_EQ(format::file_header_bytes(h), 100u);
  h.niff2_list_num_byte = std::array<u32, kNiff2ListCount>{};  // + the nine NIFF 2.0 words
  EXPECT_EQ(format::file_header_nintendo_block_bytes(h), 36u);
  EXPECT_EQ(format::file_header_bytes(h), 136u);
  h.neb_extra = Bytes(4, 0);
  h.ueb = Bytes(8, 0);
  h.tail = Bytes(4, 0);
  EXPECT_EQ(format::file_header_nintendo_block_bytes(h), 40u);
  EXPECT_EQ(format::file_header_bytes(h), 152u);
}

TEST(FormatLayout, NamesAreSixteenBytesAndTheirText) {
  Name n;  // §10: 16 + the padded text
  n.text = {'H', 'a', 'n', 'd'};
  EXPECT_EQ(format::element_bytes(n), 20u);
  n.text = {'B', 'o', 'd', 'y', '_', '1', '2', 0};
  EXPECT_EQ(format::element_bytes(n), 24u);
}

TEST(FormatLayout, IkNodesAreTheirFixedPartAndTheirArrays) {
  // §9.3–§9.5: ChainRoot 44, Joint 64, Effector 40 bytes, then 4 per obj_index, 8 per external
  // Obj (file name and name), the blocks, the slack.
  ChainRoot r;
  EXPECT_EQ(format::element_bytes(r), 44u);
  r.obj_index = {10, 11};
  r.external_objs = {{1, 2}};
  r.neb = Bytes(4, 0);
  r.ueb = Bytes(4, 0);
  EXPECT_EQ(format::element_bytes(r), 68u);
  Joint j;
  j.obj_index = {12};
  EXPECT_EQ(format::element_bytes(j), 68u);
  Effector e;
  e.obj_index = {13};
  e.external_objs = {{3, 5}, {4, 6}};
  e.tail = Bytes(4, 0);
  EXPECT_EQ(format::element_bytes(e), 64u);
}

TEST(FormatLayout, ObjsAndAnimGroupsCountTheirArraysAndBlocks) {
  Obj o;  // §9.1: 0x58 bytes, 8 per LOD, 4 per child; NIFF 2.0 block 28 + its arrays
  EXPECT_EQ(format::element_bytes(o), 88u);
  o.lods = {{Float32(1.f), 1}};
  o.child_links = {1, 2, 3};
  EXPECT_EQ(format::element_bytes(o), 88u + 8u + 12u);
  o.niff2 = ObjNiff2{};
  o.niff2->chain_root_links = {0};
  o.niff2->external_lods = {{Float32(2.f), {4, 5}}};
  o.niff2->external_objs = {{6, 7}};
  EXPECT_EQ(format::obj_nintendo_block_bytes(o), 28u + 4u + 12u + 8u);
  AnimGroup g;  // §4: 48-byte header, records; §6: the 148-byte block and the key arrays (§7.3)
  EXPECT_EQ(format::element_bytes(g), 48u);
  ChannelBlock c;
  c.rotate_axis.resize(1);      // 40
  c.orientation_xy.resize(1);   // 56
  c.classical_scale.resize(2);  // 2 · 32
  EXPECT_EQ(format::key_array_bytes(c), 40u + 56u + 64u);
  g.channels = c;
  EXPECT_EQ(format::anim_group_nintendo_block_bytes(g), 148u + 160u);
  EXPECT_EQ(format::element_bytes(g), 48u + 148u + 160u);
}

// The base model's hand-worked layout (format_test_util.hpp), from the layout functions alone:
// the model is never written or read here.
TEST(FormatLayout, TheBaseModelsSizesAreItsWorkedOutLayout) {
  const File f = base_model();
  EXPECT_EQ(format::file_header_bytes(f.header), 136u);
  EXPECT_EQ(format::scene_list_bytes(*f.scene()), 68u);
  EXPECT_EQ(format::element_bytes(f.objs()->elements[0]), 120u);
  EXPECT_EQ(format::element_bytes(f.objs()->elements[1]), 116u);
  EXPECT_EQ(format::element_list_bytes(*f.objs()), 268u);
  EXPECT_EQ(format::element_bytes(f.anims()->elements[0]), 260u);
  EXPECT_EQ(format::element_bytes(f.anims()->elements[1]), 324u);
  EXPECT_EQ(format::list_bytes(f.lists[2]), 616u);
  EXPECT_EQ(format::element_list_bytes(*f.names()), 80u);
  EXPECT_EQ(format::element_list_bytes(*f.chain_roots()), 24u);
  EXPECT_EQ(format::element_list_bytes(*f.external_names()), 24u);
  EXPECT_EQ(format::file_bytes(f), 1264u);
}

}  // namespace
}  // namespace niff2
