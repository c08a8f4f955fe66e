// The reader (engine/format/reader.cpp): bytes → File.
//
// Decoding: field by field, on hand-built byte buffers (niff2-anim-format.md). Every buffer is
// written word by word below and every expected value is written by hand; the writer is only
// checked to give the same bytes back.
//
// Bad input: truncation at every byte, seeded random corruption, oversized counts (with the
// bytes it allocates counted), and ReadOptions::max_input_bytes.
//
// This file replaces the global operator new/delete for the whole test binary with a malloc-
// based pair that counts what the *current thread* requests while a count is active; outside
// count_allocations() it only forwards to malloc/free.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "generate.hpp"
#include "niff2/io.hpp"
#include "samples.hpp"

namespace {

thread_local bool t_counting = false;
thread_local std::size_t t_total = 0;
thread_local std::size_t t_largest = 0;

void* counted_alloc(std::size_t n, std::size_t align) {
  if (t_counting) {
    t_total += n;
    t_largest = std::max(t_largest, n);
  }
  if (n == 0) n = 1;
  void* p = align <= alignof(std::max_align_t)
                ? std::malloc(n)
                : std::aligned_alloc(align, (n + align - 1) / align * align);
  return p;
}

void* counted_alloc_or_throw(std::size_t n, std::size_t align) {
  if (void* p = counted_alloc(n, align)) return p;
  throw std::bad_alloc();
}

}  // namespace

// Every replaceable form, so no sanitizer runtime's own operator new is pulled in beside these.
void* operator new(std::size_t n) {
  return counted_alloc_or_throw(n, 0);
}
void* operator new[](std::size_t n) {
  return counted_alloc_or_throw(n, 0);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return counted_alloc(n, 0);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return counted_alloc(n, 0);
}
void* operator new(std::size_t n, std::align_val_t a) {
  return counted_alloc_or_throw(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted_alloc_or_throw(n, static_cast<std::size_t>(a));
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_alloc(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_alloc(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  std::free(p);
}

namespace niff2 {
namespace {

using content::be_element_list;
using content::be_file;
using content::be_niff2_header;
using content::BeBytes;
using ByteVec = std::vector<std::uint8_t>;

constexpr u32 kNaNPayload = 0x7fc00123;     // quiet NaN with a payload
constexpr u32 kSignallingNaN = 0x7fa00001;  // would be quieted by a float round trip
constexpr u32 kNegZero = 0x80000000;

ByteVec bytes_of(std::initializer_list<std::uint8_t> b) {
  return ByteVec(b);
}

// An element whose own size word (third word) is patched to its length.
BeBytes sized(BeBytes e) {
  e.patch(8, static_cast<u32>(e.size()));
  return e;
}

File read_ok(const ByteVec& bytes) {
  auto r = read_file(bytes);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().path + ": " + r.error().message);
  if (!r.ok()) return File{};
  EXPECT_EQ(write_file(*r), bytes) << "round trip";
  auto again = read_file(write_file(*r));
  EXPECT_TRUE(again.ok() && *again == *r) << "second read";
  return std::move(*r);
}

// ---- FileHeader --------------------------------------------------------------------------

TEST(FormatReader, FileHeaderNiff1Is100Bytes) {
  BeBytes h;
  h.words({0x05000100, 100, 0, 100});
  for (u32 i = 0; i < 19; ++i) h.u32_word(0x100 + 4 * i);
  h.words({0, 0});
  ASSERT_EQ(h.size(), 100u);
  const File f = read_ok(h.data());
  EXPECT_EQ(f.header.version, 0x05000100u);
  EXPECT_FALSE(f.header.is_niff2());
  EXPECT_EQ(f.header.header_tag, 0u);
  EXPECT_EQ(f.header.list_num_byte[0], 0x100u);
  EXPECT_EQ(f.header.list_num_byte[10], 0x128u);
  EXPECT_EQ(f.header.list_num_byte[18], 0x148u);
  EXPECT_FALSE(f.header.niff2_list_num_byte.has_value());
  EXPECT_TRUE(f.header.neb_extra.empty());
  EXPECT_TRUE(f.header.ueb.empty());
  EXPECT_TRUE(f.header.tail.empty());
  EXPECT_TRUE(f.lists.empty());
}

TEST(FormatReader, FileHeaderNiff2Is136Bytes) {
  BeBytes h;
  h.words({0x02010200, 136, 0, 136});
  for (u32 i = 0; i < 19; ++i) h.u32_word(10 + i);
  h.words({36, 0});
  for (u32 i = 0; i < 9; ++i) h.u32_word(0x200 + i);
  const File f = read_ok(h.data());
  EXPECT_TRUE(f.header.is_niff2());
  ASSERT_TRUE(f.header.niff2_list_num_byte.has_value());
  EXPECT_EQ((*f.header.niff2_list_num_byte)[0], 0x200u);  // ci_img_list_num_byte
  EXPECT_EQ((*f.header.niff2_list_num_byte)[3], 0x203u);  // cluster_list_num_byte
  EXPECT_EQ((*f.header.niff2_list_num_byte)[8], 0x208u);  // external_name_list_num_byte
  EXPECT_EQ(f.header.list_num_byte[18], 28u);             // name_list_num_byte
  EXPECT_TRUE(f.header.neb_extra.empty());
}

TEST(FormatReader, FileHeaderExtensionBlocksAndSlackAreKept) {
  BeBytes h;
  h.words({0x02010200, 0, 0, 152});  // 100 + NEB 40 + UEB 8 + 4 slack
  for (int i = 0; i < 19; ++i) h.u32_word(0);
  h.words({40, 8});
  for (u32 i = 0; i < 9; ++i) h.u32_word(i);
  h.words({0xaabbccdd, 0x11111111, 0x22222222, 0x33333333});
  h.patch(4, static_cast<u32>(h.size()));
  const File f = read_ok(h.data());
  ASSERT_TRUE(f.header.niff2_list_num_byte.has_value());
  EXPECT_EQ((*f.header.niff2_list_num_byte)[8], 8u);
  EXPECT_EQ(f.header.neb_extra, bytes_of({0xaa, 0xbb, 0xcc, 0xdd}));
  EXPECT_EQ(f.header.ueb, bytes_of({0x11, 0x11, 0x11, 0x11, 0x22, 0x22, 0x22, 0x22}));
  EXPECT_EQ(f.header.tail, bytes_of({0x33, 0x33, 0x33, 0x33}));
}

TEST(FormatReader, FileHeaderShortNintendoBlockIsKeptRaw) {
  BeBytes h;
  h.words({0x02010200, 108, 0, 108});
  for (int i = 0; i < 19; ++i) h.u32_word(0);
  h.words({8, 0, 0x01020304, 0x05060708});
  const File f = read_ok(h.data());
  EXPECT_FALSE(f.header.niff2_list_num_byte.has_value());
  EXPECT_EQ(f.header.neb_extra, bytes_of({1, 2, 3, 4, 5, 6, 7, 8}));
}

// ---- SceneList ---------------------------------------------------------------------------

TEST(FormatReader, SceneListWithNiff2Block) {
  BeBytes s;
  s.words({0x00010000, 44, 0, 7, 3, 2, 1, 1, 1, 64, 8});
  s.words({5, 6, 0, 0, 2});                   // obj, env, cam, light links
  s.words({2, 1, 1, 1, 1});                   // NEB counts
  s.words({0, 1});                            // scene_chain_root_link_index
  s.words({10, 11, 12, 13, 14, 15, 16, 17});  // (file, name) arrays for obj, env, cam, light
  s.words({0xdeadbeef});                      // other extension data
  s.words({0x01020304, 0x05060708});          // UEB
  s.patch(8, static_cast<u32>(s.size()));
  ASSERT_EQ(s.size(), 136u);
  const File f = read_ok(be_file(be_niff2_header(), {s}));
  ASSERT_EQ(f.lists.size(), 1u);
  const SceneList* sc = f.scene();
  ASSERT_NE(sc, nullptr);
  EXPECT_EQ(sc->offset, 136u);
  EXPECT_EQ(sc->header_size, 44u);
  EXPECT_EQ(sc->cfg, 7u);
  EXPECT_EQ(sc->name_index, 3u);
  EXPECT_EQ(sc->obj_links, (std::vector<u32>{5, 6}));
  EXPECT_EQ(sc->env_links, (std::vector<u32>{0}));
  EXPECT_EQ(sc->cam_links, (std::vector<u32>{0}));
  EXPECT_EQ(sc->light_links, (std::vector<u32>{2}));
  ASSERT_TRUE(sc->niff2.has_value());
  EXPECT_EQ(sc->niff2->chain_root_links, (std::vector<u32>{0, 1}));
  EXPECT_EQ(sc->niff2->external_objs, (std::vector<ExternalRef>{{10, 11}}));
  EXPECT_EQ(sc->niff2->external_envs, (std::vector<ExternalRef>{{12, 13}}));
  EXPECT_EQ(sc->niff2->external_cams, (std::vector<ExternalRef>{{14, 15}}));
  EXPECT_EQ(sc->niff2->external_lights, (std::vector<ExternalRef>{{16, 17}}));
  EXPECT_EQ(sc->neb_extra, bytes_of({0xde, 0xad, 0xbe, 0xef}));
  EXPECT_EQ(sc->ueb, bytes_of({1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_TRUE(sc->tail.empty());
}

TEST(FormatReader, SceneListNiff1HasNoBlock) {
  BeBytes s;
  s.words({0x00010000, 44, 48, 0, kNone, 1, 0, 0, 0, 0, 0, 9});
  BeBytes h;
  h.words({0x03000100, 0, 0, 100});
  for (int i = 0; i < 21; ++i) h.u32_word(0);
  const File f = read_ok(be_file(h, {s}));
  ASSERT_NE(f.scene(), nullptr);
  EXPECT_FALSE(f.scene()->niff2.has_value());
  EXPECT_EQ(f.scene()->name_index, kNone);
  EXPECT_EQ(f.scene()->obj_links, (std::vector<u32>{9}));
}

// ---- ObjList -----------------------------------------------------------------------------

TEST(FormatReader, ObjWithLodsChildrenAndNiff2Block) {
  BeBytes a;
  a.words({0x00020100, 0, 0, 9, 1, 1, 2, 3, 4, 5, 6, 7, 0, 2, 3, kNone, 8, 9, 10, 11, 64, 4});
  a.f32(10.0f).f32(20.0f).words({1, 2});  // obj_lod_dist[2], obj_lod_link[2]
  a.words({1, 2, 3});                     // obj_child_link[3]
  a.words({21, 22, 23, 24, 2, 1, 2});     // fog words, R, EL, EC
  a.words({0, 1});                        // obj_chain_root_link
  a.f32(30.5f).words({4, 5});             // external LOD: distance, file name, name
  a.words({6, 7, 8, 9});                  // external objs: file names, then names
  a.words({0xcafebabe});                  // UEB
  a = sized(a);
  ASSERT_EQ(a.size(), 184u);
  // A NIFF 1.0 style Obj with 8 bytes of slack and an own size word of 88 (kept as written).
  BeBytes b;
  b.words(
      {0x00020100, 1, 88, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, kNone, kNone, kNone, kNone, 0, 0});
  b.words({0x0f0f0f0f, 0xf0f0f0f0});
  const File f = read_ok(be_file(be_niff2_header(), {be_element_list(0x00020000, {a, b})}));
  const ObjList* list = f.objs();
  ASSERT_NE(list, nullptr);
  EXPECT_EQ(list->frame.offset, 136u);
  EXPECT_EQ(list->frame.header_size, 32u);
  ASSERT_EQ(list->elements.size(), 2u);
  const Obj& o = list->elements[0];
  EXPECT_EQ(o.offset, 136u + 32);
  EXPECT_EQ(o.tag, 0x00020100u);
  EXPECT_EQ(o.index, 0u);
  EXPECT_EQ(o.size_word, 184u);
  EXPECT_EQ(o.name_index, 9u);
  EXPECT_EQ(o.state, 1u);
  EXPECT_EQ(o.type, 1u);
  EXPECT_EQ(o.group, 2u);
  EXPECT_EQ(o.pri, 3u);
  EXPECT_EQ(o.render_cycle_type, 4u);
  EXPECT_EQ(o.render_pri, 5u);
  EXPECT_EQ(o.render_type0, 6u);
  EXPECT_EQ(o.render_type1, 7u);
  EXPECT_EQ(o.have_link_billboard, 0u);
  EXPECT_EQ(o.parent_link, kNone);
  EXPECT_EQ(o.shape_link, 8u);
  EXPECT_EQ(o.mat_link, 9u);
  EXPECT_EQ(o.anim_link, 10u);
  EXPECT_EQ(o.coll_link, 11u);
  EXPECT_EQ(o.lods, (std::vector<ObjLod>{{Float32(10.0f), 1}, {Float32(20.0f), 2}}));
  EXPECT_EQ(o.child_links, (std::vector<u32>{1, 2, 3}));
  ASSERT_TRUE(o.niff2.has_value());
  EXPECT_EQ(o.niff2->render_cycle_type_for_fog, 21u);
  EXPECT_EQ(o.niff2->render_pri_for_fog, 22u);
  EXPECT_EQ(o.niff2->render_type0_for_fog, 23u);
  EXPECT_EQ(o.niff2->render_type1_for_fog, 24u);
  EXPECT_EQ(o.niff2->chain_root_links, (std::vector<u32>{0, 1}));
  EXPECT_EQ(o.niff2->external_lods, (std::vector<ExternalLod>{{Float32(30.5f), {4, 5}}}));
  EXPECT_EQ(o.niff2->external_objs, (std::vector<ExternalRef>{{6, 8}, {7, 9}}));
  EXPECT_TRUE(o.neb_extra.empty());
  EXPECT_EQ(o.ueb, bytes_of({0xca, 0xfe, 0xba, 0xbe}));
  EXPECT_TRUE(o.tail.empty());

  const Obj& p = list->elements[1];
  EXPECT_EQ(p.offset, 136u + 32 + 184);
  EXPECT_EQ(p.index, 1u);
  EXPECT_EQ(p.size_word, 88u);
  EXPECT_EQ(p.pri, 0u);
  EXPECT_EQ(p.have_link_billboard, 1u);
  EXPECT_EQ(p.parent_link, 0u);
  EXPECT_EQ(p.anim_link, kNone);
  EXPECT_FALSE(p.niff2.has_value());
  EXPECT_EQ(p.tail, bytes_of({0x0f, 0x0f, 0x0f, 0x0f, 0xf0, 0xf0, 0xf0, 0xf0}));
}

// ---- AnimList ----------------------------------------------------------------------------

BeBytes transform_words(float t0, float r0, u32 expand, float s0) {
  BeBytes b;
  b.f32(t0).f32(t0 + 1).f32(t0 + 2).f32(r0).f32(-r0).f32(r0 / 2).u32_word(expand);
  b.f32(s0).f32(s0 * 2).f32(s0 * 3);
  return b;
}

AnimTransform transform_of(float t0, float r0, u32 expand, float s0) {
  AnimTransform t;
  t.translate = {Float32(t0), Float32(t0 + 1), Float32(t0 + 2)};
  t.rotate = {Float32(r0), Float32(-r0), Float32(r0 / 2)};
  t.expand_flag = expand;
  t.scale = {Float32(s0), Float32(s0 * 2), Float32(s0 * 3)};
  return t;
}

TEST(FormatReader, AnimGroupRecordsAndFullChannelBlock) {
  BeBytes g;
  g.words({0x000c0100, 0, 48, 752, 12, 3, 2, 7, 4, 0x00020301, 412, 4});
  // Records.
  g.words({0x000c0101, 0, 52}).append(transform_words(1, 0.5f, 7, 1));          // STATIC
  g.words({0x000c0103, 1, 52}).append(transform_words(4, 0.25f, 0, 2));         // FULL
  g.words({0x000c0104, 2, 64, 10, 20, 1}).append(transform_words(7, 1, 0, 3));  // KEY
  g.words({0x000c0105, 3, 20, 4, 5});                                           // BILLBOARD_OBJ
  g.words({0x000c0102, 4, 20, 0x11223344, 0x55667788});                         // no layout
  g.words({0x000c0101, 5, 56}).append(transform_words(0, 0, 0, 1)).u32_word(0x99999999);
  g.words({0x000c0104, 6, 24, 1, 2, 3});  // too short for a KEY record
  // NintendoExtensionBlock: fixed part.
  g.words({0x7fff, 1, 1, 2, 1, 1, 1, 1, 1});
  g.words({0x00020000, 1, 0x00240000, 2, 0x00250000, 3, 0x00260000, 4, 0x00020000, 5, kNone, kNone,
           0x00020000, 7});
  for (u32 k = 0; k < 7; ++k) g.words({100 + 2 * k, 101 + 2 * k});
  // Key arrays in §6.5 order.
  g.words({3, 0}).f32(0).f32(1).f32(0).f32(1.5f).f32(0.1f).f32(0.2f).f32(0.3f).f32(0.4f);
  g.words({0, 5, kNegZero, kNaNPayload});                            // RotateX
  g.words({1, 0}).f32(0.25f).f32(0).words({2, 3}).f32(0.5f).f32(0);  // RotateY ×2
  g.words({3, 7}).f32(1.25f).f32(0.125f);                            // RotateZ
  g.words({3, 1}).f32(1).f32(0).f32(0).f32(0).f32(1).f32(0);         // OrientationXY
  g.f32(0.01f).f32(0.02f).f32(0.03f).f32(0.04f).f32(0.05f).f32(0.06f);
  g.words({2, 2}).f32(1).f32(2).f32(3).f32(0.5f).f32(0.5f).f32(0.5f);  // Translation
  g.words({0, 4}).f32(2).f32(2).f32(2).f32(0).f32(0).f32(0);           // UniqueScale
  g.words({1, 6}).f32(3).f32(3).f32(3).f32(0).f32(0).f32(0);           // ClassicalScale
  g.words({0x0badf00d, 0x12345678});                                   // other extension data
  g.words({0xfeedface});                                               // UEB
  ASSERT_EQ(g.size(), 752u);
  const File f = read_ok(be_file(be_niff2_header(), {be_element_list(0x000c0000, {g})}));
  ASSERT_NE(f.anims(), nullptr);
  ASSERT_EQ(f.anims()->elements.size(), 1u);
  const AnimGroup& a = f.anims()->elements[0];
  EXPECT_EQ(a.offset, 136u + 28);
  EXPECT_EQ(a.tag, 0x000c0100u);
  EXPECT_EQ(a.index, 0u);
  EXPECT_EQ(a.header_size, 48u);
  EXPECT_EQ(a.size_word, 752u);
  EXPECT_EQ(a.name_index, 12u);
  EXPECT_EQ(a.anim_type, 3u);
  EXPECT_EQ(a.frame_rate, 2u);
  EXPECT_EQ(a.loop, 4u);
  EXPECT_EQ(a.rot_order, rot_order::kZXY);
  ASSERT_EQ(a.records.size(), 7u);

  EXPECT_EQ(a.records[0].tag, 0x000c0101u);
  EXPECT_EQ(a.records[0].offset, 136u + 28 + 48);
  EXPECT_EQ(std::get<AnimTransform>(a.records[0].body), transform_of(1, 0.5f, 7, 1));
  EXPECT_EQ(a.records[1].tag, 0x000c0103u);
  EXPECT_EQ(a.records[1].index, 1u);
  EXPECT_EQ(std::get<AnimTransform>(a.records[1].body), transform_of(4, 0.25f, 0, 2));
  const auto& key = std::get<AnimKeyBody>(a.records[2].body);
  EXPECT_EQ(key.key, 10u);
  EXPECT_EQ(key.next_key, 20u);
  EXPECT_EQ(key.interpolation, interp1::kLinear);
  EXPECT_EQ(key.transform, transform_of(7, 1, 0, 3));
  const auto& bb = std::get<AnimBillboardBody>(a.records[3].body);
  EXPECT_EQ(bb.lookat_obj, 4u);
  EXPECT_EQ(bb.upper_obj, 5u);
  EXPECT_EQ(a.records[4].tag, 0x000c0102u);
  EXPECT_EQ(std::get<AnimRawBody>(a.records[4].body).bytes,
            bytes_of({0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88}));
  EXPECT_EQ(std::get<AnimTransform>(a.records[5].body), transform_of(0, 0, 0, 1));
  EXPECT_EQ(a.records[5].tail, bytes_of({0x99, 0x99, 0x99, 0x99}));
  EXPECT_EQ(a.records[6].tag, 0x000c0104u);
  EXPECT_EQ(std::get<AnimRawBody>(a.records[6].body).bytes,
            bytes_of({0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3}));

  ASSERT_TRUE(a.channels.has_value());
  const ChannelBlock& c = *a.channels;
  EXPECT_EQ(c.offset, 136u + 28 + 48 + 288);
  EXPECT_EQ(c.use_animation_channel, 0x7fffu);
  const std::array<ConstraintTarget, 7> targets = {{{0x00020000, 1},
                                                    {0x00240000, 2},
                                                    {0x00250000, 3},
                                                    {0x00260000, 4},
                                                    {0x00020000, 5},
                                                    {kNone, kNone},
                                                    {0x00020000, 7}}};
  EXPECT_EQ(c.targets, targets);
  for (u32 k = 0; k < 7; ++k) EXPECT_EQ(c.external[k], (ExternalRef{100 + 2 * k, 101 + 2 * k}));
  ASSERT_EQ(c.rotate_axis.size(), 1u);
  EXPECT_EQ(c.rotate_axis[0].interpolation, interp::kHermite);
  EXPECT_EQ(c.rotate_axis[0].key, 0u);
  EXPECT_EQ(c.rotate_axis[0].value,
            (std::array<Float32, 4>{Float32(0.f), Float32(1.f), Float32(0.f), Float32(1.5f)}));
  EXPECT_EQ(c.rotate_axis[0].differential,
            (std::array<Float32, 4>{Float32(0.1f), Float32(0.2f), Float32(0.3f), Float32(0.4f)}));
  ASSERT_EQ(c.rotate_x.size(), 1u);
  EXPECT_EQ(c.rotate_x[0].interpolation, interp::kConst);
  EXPECT_EQ(c.rotate_x[0].key, 5u);
  EXPECT_EQ(c.rotate_x[0].value[0].bits, kNegZero) << "-0.0 is kept";
  EXPECT_EQ(c.rotate_x[0].differential[0].bits, kNaNPayload) << "NaN payload is kept";
  ASSERT_EQ(c.rotate_y.size(), 2u);
  EXPECT_EQ(c.rotate_y[0].interpolation, interp::kFull);
  EXPECT_EQ(c.rotate_y[1].interpolation, interp::kLinear);
  EXPECT_EQ(c.rotate_y[1].key, 3u);
  EXPECT_EQ(c.rotate_y[1].value[0], Float32(0.5f));
  ASSERT_EQ(c.rotate_z.size(), 1u);
  EXPECT_EQ(c.rotate_z[0].key, 7u);
  EXPECT_EQ(c.rotate_z[0].value[0], Float32(1.25f));
  EXPECT_EQ(c.rotate_z[0].differential[0], Float32(0.125f));
  ASSERT_EQ(c.orientation_xy.size(), 1u);
  EXPECT_EQ(c.orientation_xy[0].key, 1u);
  EXPECT_EQ(c.orientation_xy[0].value[4], Float32(1.f));
  EXPECT_EQ(c.orientation_xy[0].differential[0], Float32(0.01f));
  EXPECT_EQ(c.orientation_xy[0].differential[5], Float32(0.06f));
  ASSERT_EQ(c.translation.size(), 1u);
  EXPECT_EQ(c.translation[0].interpolation, interp::kLinear);
  EXPECT_EQ(c.translation[0].value, (Vec3f{Float32(1.f), Float32(2.f), Float32(3.f)}));
  ASSERT_EQ(c.unique_scale.size(), 1u);
  EXPECT_EQ(c.unique_scale[0].key, 4u);
  EXPECT_EQ(c.unique_scale[0].value, (Vec3f{Float32(2.f), Float32(2.f), Float32(2.f)}));
  ASSERT_EQ(c.classical_scale.size(), 1u);
  EXPECT_EQ(c.classical_scale[0].key, 6u);
  EXPECT_EQ(c.classical_scale[0].value[2], Float32(3.f));
  EXPECT_EQ(a.neb_extra, bytes_of({0x0b, 0xad, 0xf0, 0x0d, 0x12, 0x34, 0x56, 0x78}));
  EXPECT_EQ(a.ueb, bytes_of({0xfe, 0xed, 0xfa, 0xce}));
  EXPECT_TRUE(a.tail.empty());
}

TEST(FormatReader, AnimGroupShortNintendoBlockIsKeptRaw) {
  BeBytes g;
  g.words({0x000c0100, 0, 48, 56, kNone, 0, 0, 0, 0, 0x00010203, 8, 0, 0x1, 0x2});
  const File f = read_ok(be_file(be_niff2_header(), {be_element_list(0x000c0000, {g})}));
  const AnimGroup& a = f.anims()->elements[0];
  EXPECT_FALSE(a.channels.has_value());
  EXPECT_TRUE(a.records.empty());
  EXPECT_EQ(a.neb_extra, bytes_of({0, 0, 0, 1, 0, 0, 0, 2}));
}

TEST(FormatReader, AnimGroupHeaderSize196QuirkStillPlacesRecordsAt48) {
  BeBytes g;
  g.words({0x000c0100, 0, 196, 248, 2, 0, 0, 1, 0, 0x00010203, 148, 0});
  g.words({0x000c0101, 0, 52}).append(transform_words(3, 0.75f, 0, 1));
  g.words({0, 0, 0, 0, 0, 0, 0, 0, 0});
  for (int i = 0; i < 28; ++i) g.u32_word(kNone);
  ASSERT_EQ(g.size(), 248u);
  const File f = read_ok(be_file(be_niff2_header(0xff000200), {be_element_list(0x000c0000, {g})}));
  const AnimGroup& a = f.anims()->elements[0];
  EXPECT_EQ(a.header_size, 196u) << "kept as written";
  ASSERT_EQ(a.records.size(), 1u);
  EXPECT_EQ(a.records[0].offset, 136u + 28 + 48);
  EXPECT_EQ(std::get<AnimTransform>(a.records[0].body), transform_of(3, 0.75f, 0, 1));
  ASSERT_TRUE(a.channels.has_value());
  EXPECT_EQ(a.channels->use_animation_channel, 0u);
  EXPECT_EQ(a.channels->targets[6], (ConstraintTarget{kNone, kNone}));
  EXPECT_EQ(a.channels->external[0], (ExternalRef{kNone, kNone}));
}

// ---- NameList and ExternalNameList --------------------------------------------------------

TEST(FormatReader, NamesWithAndWithoutNulPadding) {
  BeBytes hand, arm, body, neck;
  hand.words({0x00110100, 0, 16, 20}).text("Hand");           // a multiple of 4: no NUL
  arm.words({0x00110100, 1, 16, 20}).text("Arm").bytes({0});  // padded to 4
  body.words({0x00110100, 2, 16, 24}).text("Body_12").bytes({0});
  neck.words({0x00110100, 3, 16, 24}).text("Neck").bytes({0, 0, 0, 0});
  const File f =
      read_ok(be_file(be_niff2_header(), {be_element_list(0x00110000, {hand, arm, body, neck})}));
  ASSERT_NE(f.names(), nullptr);
  const auto& n = f.names()->elements;
  ASSERT_EQ(n.size(), 4u);
  EXPECT_EQ(n[0].str(), "Hand");
  EXPECT_EQ(n[0].text, bytes_of({'H', 'a', 'n', 'd'}));
  EXPECT_EQ(n[0].size_word, 20u);
  EXPECT_EQ(n[0].header_size, 16u);
  EXPECT_EQ(n[1].str(), "Arm");
  EXPECT_EQ(n[1].text, bytes_of({'A', 'r', 'm', 0}));
  EXPECT_EQ(n[2].str(), "Body_12");
  EXPECT_EQ(n[2].index, 2u);
  EXPECT_EQ(n[3].str(), "Neck");
  EXPECT_EQ(n[3].text.size(), 8u) << "the padding is kept";
}

TEST(FormatReader, ExternalNameList) {
  BeBytes file, obj;
  file.words({0x00270100, 0, 16, 24}).text("a.niff").bytes({0, 0});
  obj.words({0x00270100, 1, 16, 20}).text("Obj1");
  const File f = read_ok(be_file(be_niff2_header(), {be_element_list(0x00270000, {file, obj})}));
  const ExternalNameList* ext = f.external_names();
  ASSERT_NE(ext, nullptr);
  ASSERT_EQ(ext->elements.size(), 2u);
  EXPECT_EQ(ext->elements[0].tag, 0x00270100u);
  EXPECT_EQ(ext->elements[0].str(), "a.niff");
  EXPECT_EQ(ext->elements[1].str(), "Obj1");
  EXPECT_EQ(f.names(), nullptr) << "an ExternalNameList is not a NameList";
}

TEST(FormatReader, ListLevelBlocksAndHeaderSizeWordAreKept) {
  BeBytes name;
  name.words({0x00110100, 0, 16, 20}).text("Root");
  BeBytes trailer;
  trailer.words({0xa1a2a3a4, 0xb1b2b3b4});
  BeBytes list = be_element_list(0x00110000, {name}, trailer, 4, 4);
  list.patch(4, 0);  // header_size word: descriptive, kept as written
  const File f = read_ok(be_file(be_niff2_header(), {list}));
  const NameList* n = f.names();
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->frame.header_size, 0u);
  EXPECT_EQ(n->frame.neb_size, 4u);
  EXPECT_EQ(n->frame.ueb_size, 4u);
  EXPECT_EQ(n->frame.trailer, bytes_of({0xa1, 0xa2, 0xa3, 0xa4, 0xb1, 0xb2, 0xb3, 0xb4}));
  EXPECT_EQ(n->elements[0].str(), "Root");
}

// ---- IK lists ----------------------------------------------------------------------------

TEST(FormatReader, ChainRootJointEffector) {
  BeBytes root;
  root.words({0x00240100, 0, 0, 7, 0, 2, 1, 3, 0, 4, 4});
  root.words({10, 11, 1, 2, 0xaaaaaaaa, 0xbbbbbbbb});
  root = sized(root);
  ASSERT_EQ(root.size(), 68u);
  BeBytes j0, j1;
  j0.words({0x00250100, 0, 0, 8, 0x00010001}).f32(6.5f).f32(0).f32(0).f32(1);
  j0.words({1, 0, kNone, 0, 5, 0, 0, 12});
  j0 = sized(j0);
  j1.words({0x00250100, 1, 0, 9, 0, kNegZero, kSignallingNaN, kNaNPayload, kNegZero});
  j1.words({0, 0, 0, kNone, kNone, 0, 0});
  j1 = sized(j1);
  BeBytes eff;
  eff.words({0x00260100, 0, 0, 9, 1, 1, 2, 6, 0, 0});
  eff.words({13, 3, 4, 5, 6});
  eff = sized(eff);
  const File f = read_ok(be_file(be_niff2_header(), {be_element_list(0x00240000, {root}),
                                                     be_element_list(0x00250000, {j0, j1}),
                                                     be_element_list(0x00260000, {eff})}));
  ASSERT_NE(f.chain_roots(), nullptr);
  const ChainRoot& r = f.chain_roots()->elements.at(0);
  EXPECT_EQ(r.size_word, 68u);
  EXPECT_EQ(r.name_index, 7u);
  EXPECT_EQ(r.type, 0u);
  EXPECT_EQ(r.anim_index, 3u);
  EXPECT_EQ(r.joint_index, 0u);
  EXPECT_EQ(r.obj_index, (std::vector<u32>{10, 11}));
  EXPECT_EQ(r.external_objs, (std::vector<ExternalRef>{{1, 2}}));
  EXPECT_EQ(r.neb, bytes_of({0xaa, 0xaa, 0xaa, 0xaa}));
  EXPECT_EQ(r.ueb, bytes_of({0xbb, 0xbb, 0xbb, 0xbb}));

  ASSERT_NE(f.joints(), nullptr);
  ASSERT_EQ(f.joints()->elements.size(), 2u);
  const Joint& a = f.joints()->elements[0];
  EXPECT_EQ(a.size_word, 68u);
  EXPECT_EQ(a.joint_type, kJointSecond | kJointDown);
  EXPECT_EQ(a.length, Float32(6.5f));
  EXPECT_EQ(a.resplane_axis, (Vec3f{Float32(0.f), Float32(0.f), Float32(1.f)}));
  EXPECT_EQ(a.joint_index, kNone);
  EXPECT_EQ(a.effector_index, 0u);
  EXPECT_EQ(a.anim_index, 5u);
  EXPECT_EQ(a.obj_index, (std::vector<u32>{12}));
  EXPECT_TRUE(a.external_objs.empty());
  const Joint& b = f.joints()->elements[1];
  EXPECT_EQ(b.length.bits, kNegZero);
  EXPECT_EQ(b.resplane_axis[0].bits, kSignallingNaN) << "a signalling NaN is not quieted";
  EXPECT_EQ(b.resplane_axis[1].bits, kNaNPayload);
  EXPECT_EQ(b.resplane_axis[2].bits, kNegZero);
  EXPECT_EQ(b.joint_index, 0u);
  EXPECT_EQ(b.effector_index, kNone);
  EXPECT_EQ(b.anim_index, kNone);

  ASSERT_NE(f.effectors(), nullptr);
  const Effector& e = f.effectors()->elements.at(0);
  EXPECT_EQ(e.size_word, 60u);
  EXPECT_EQ(e.name_index, 9u);
  EXPECT_EQ(e.type, 1u);
  EXPECT_EQ(e.anim_index, 6u);
  EXPECT_EQ(e.obj_index, (std::vector<u32>{13}));
  EXPECT_EQ(e.external_objs, (std::vector<ExternalRef>{{3, 5}, {4, 6}}));
}

// ---- opaque and absent lists --------------------------------------------------------------

TEST(FormatReader, OpaqueUnknownAndRepeatedListsAreKeptWhole) {
  BeBytes env;
  env.words({0x00100000, 28, 40, 1, 0, 0, 12, 0x00100100, 0, 12});
  BeBytes unknown;
  unknown.words({0x00990000, 24, 28, 0, 0, 0, 0x12345678});
  const BeBytes objs = be_element_list(0x00020000, {});
  const BeBytes objs_again = be_element_list(0x00020000, {});
  const File f = read_ok(be_file(be_niff2_header(), {env, unknown, objs, objs_again}));
  ASSERT_EQ(f.lists.size(), 4u);
  const auto* e = std::get_if<OpaqueList>(&f.lists[0]);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->tag, 0x00100000u);
  EXPECT_EQ(e->offset, 136u);
  EXPECT_EQ(e->bytes, env.data());
  const auto* u = std::get_if<OpaqueList>(&f.lists[1]);
  ASSERT_NE(u, nullptr);
  EXPECT_EQ(u->tag, 0x00990000u);
  EXPECT_EQ(u->bytes, unknown.data());
  EXPECT_NE(std::get_if<ObjList>(&f.lists[2]), nullptr) << "the first ObjList is decoded";
  const auto* again = std::get_if<OpaqueList>(&f.lists[3]);
  ASSERT_NE(again, nullptr) << "a repeated ObjList is kept opaque";
  EXPECT_EQ(again->bytes, objs_again.data());
}

TEST(FormatReader, AbsentListsHaveNumByteZero) {
  // Like yellow-cube.niff: cluster_list_num_byte and external_name_list_num_byte are 0 and the
  // two lists are not in the file. Here only three lists are present at all.
  BeBytes h = be_niff2_header();
  BeBytes scene;
  scene.words({0x00010000, 44, 64, 0, kNone, 0, 0, 0, 0, 20, 0, 0, 0, 0, 0, 0});
  const BeBytes objs = be_element_list(0x00020000, {});
  const BeBytes joints = be_element_list(0x00250000, {});
  h.patch(0x10, 64);          // scene_list_num_byte
  h.patch(0x20, 24);          // obj_list_num_byte
  h.patch(0x64 + 4 * 6, 24);  // joint_list_num_byte
  h.patch(0x64 + 4 * 3, 0);   // cluster: absent
  h.patch(0x64 + 4 * 8, 0);   // external names: absent
  const File f = read_ok(be_file(h, {scene, objs, joints}));
  ASSERT_EQ(f.lists.size(), 3u);
  EXPECT_EQ(f.header.list_num_byte[0], 64u);
  EXPECT_EQ(f.header.list_num_byte[4], 24u);
  EXPECT_EQ((*f.header.niff2_list_num_byte)[3], 0u);
  EXPECT_EQ(f.external_names(), nullptr);
  EXPECT_EQ(f.anims(), nullptr);
  ASSERT_NE(f.joints(), nullptr);
  EXPECT_TRUE(f.joints()->elements.empty());
  // finalize_sizes leaves absent lists at 0 and recomputes the present ones.
  File g = f;
  g.header.list_num_byte[4] = 999;
  finalize_sizes(g);
  EXPECT_EQ(g.header.list_num_byte[4], 24u);
  EXPECT_EQ(g.header.list_num_byte[1], 0u) << "EnvList is absent";
  EXPECT_EQ((*g.header.niff2_list_num_byte)[6], 24u);
  EXPECT_EQ((*g.header.niff2_list_num_byte)[8], 0u);
}

// ---- bad input: helpers -------------------------------------------------------------------

struct AllocStats {
  std::size_t total = 0, largest = 0;
};

template <class F>
AllocStats count_allocations(F&& f) {
  t_total = t_largest = 0;
  t_counting = true;
  f();
  t_counting = false;
  return {t_total, t_largest};
}

ByteVec prefix(const ByteVec& b, std::size_t n) {
  return ByteVec(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));
}

// The offsets where a list starts or the file ends, walked with our own loads (§2.2).
std::vector<std::size_t> list_boundaries(const ByteVec& b) {
  std::vector<std::size_t> out;
  std::size_t pos = content::load_be32(b, 12);
  out.push_back(pos);
  while (pos < b.size()) {
    pos += content::load_be32(b, pos + 8);
    out.push_back(pos);
  }
  return out;
}

struct Input {
  std::string name;
  ByteVec bytes;
};

std::vector<Input> small_inputs() {
  std::vector<Input> in = {{"minimal_niff2", write_file(content::make_minimal_niff2())},
                           {"minimal_niff1", write_file(content::make_minimal_niff1())},
                           {"demo", write_file(content::make_demo_file())},
                           {"random_3", write_file(content::make_random_file(3))}};
  if (const auto dir = testlib::shared_dir()) {
    if (auto b = read_bytes(*dir / "samples" / "yellow-cube.niff"))
      in.push_back({"yellow-cube.niff", std::move(*b)});
  }
  return in;
}

// ---- truncation ----------------------------------------------------------------------------

TEST(FormatReader, TruncationAtEveryOffsetIsAnError) {
  for (const Input& in : small_inputs()) {
    SCOPED_TRACE(in.name);
    for (std::size_t n = 0; n < in.bytes.size(); ++n) {
      const auto r = read_file(prefix(in.bytes, n));
      ASSERT_FALSE(r.ok()) << "cut at " << n;
      // Below 16 bytes the FileHeader cannot be placed; from there on file_size no longer
      // matches, which also catches a cut that falls exactly on a list boundary.
      EXPECT_EQ(r.error().code, n < 16 ? read_error::kTruncated : read_error::kFileSizeMismatch)
          << "cut at " << n;
    }
  }
}

TEST(FormatReader, TruncationWithFileSizePatchedFailsInsideAStructure) {
  for (const Input& in : small_inputs()) {
    SCOPED_TRACE(in.name);
    const auto boundaries = list_boundaries(in.bytes);
    for (std::size_t n = 8; n < in.bytes.size(); ++n) {
      ByteVec cut = prefix(in.bytes, n);
      content::store_be32(cut, 4, static_cast<u32>(n));
      const auto r = read_file(cut);
      const auto at = std::find(boundaries.begin(), boundaries.end(), n);
      if (at == boundaries.end()) {
        ASSERT_FALSE(r.ok()) << "cut at " << n;
        EXPECT_EQ(r.error().code, read_error::kTruncated) << "cut at " << n;
      } else {
        // A cut between two lists is a well-formed file with fewer lists.
        ASSERT_TRUE(r.ok()) << "cut at list boundary " << n;
        EXPECT_EQ(r->lists.size(), static_cast<std::size_t>(at - boundaries.begin()));
        EXPECT_EQ(write_file(*r), cut);
      }
    }
  }
}

// Fewer than 12 bytes after the last list: the error names the list by its tag word, or "List"
// when not even the tag is there, so no ReadError but too-large has an empty path. fuzz_read
// found the empty path (fuzz/corpus/read/regress_cut_list_head_path.niff).
TEST(FormatReader, CutListHeadHasAPath) {
  const ByteVec whole = content::be_file(content::be_niff2_header(), {});
  ASSERT_EQ(whole.size(), 136u);
  for (std::size_t extra : {1u, 3u, 4u, 8u}) {
    SCOPED_TRACE(extra);
    ByteVec b = whole;
    for (std::size_t i = 0; i < extra; ++i) b.push_back(i % 4 == 1 ? 0x02 : 0x00);  // ObjList
    content::store_be32(b, 4, static_cast<u32>(b.size()));
    const auto r = read_file(b);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, read_error::kTruncated);
    EXPECT_EQ(r.error().offset, 136u);
    EXPECT_EQ(r.error().path, extra >= 4 ? "ObjList" : "List");
  }
}

// ---- random corruption -------------------------------------------------------------------

using Rng = content::SplitMix64;

void corrupt(ByteVec& b, Rng& rng) {
  const std::size_t mutations = 1 + rng.below(4);
  for (std::size_t m = 0; m < mutations; ++m) {
    const std::size_t kind = rng.below(5);
    if (kind == 0) {
      b[rng.below(b.size())] ^= static_cast<std::uint8_t>(1 + rng.below(255));
      continue;
    }
    const std::size_t at = 4 * rng.below(b.size() / 4);
    const u32 words[4] = {0, 0xffffffffu, 0x7fffffffu, static_cast<u32>(rng.next())};
    content::store_be32(b, at, words[kind - 1]);
  }
}

void expect_survives_corruption(const Input& in, std::size_t trials, std::uint64_t seed) {
  SCOPED_TRACE(in.name);
  Rng rng(seed);
  std::size_t accepted = 0;
  for (std::size_t t = 0; t < trials; ++t) {
    ByteVec b = in.bytes;
    corrupt(b, rng);
    const auto r = read_file(b);
    if (!r.ok()) continue;
    ++accepted;
    ASSERT_EQ(write_file(*r), b) << "trial " << t;
    const auto again = read_file(b);
    ASSERT_TRUE(again.ok() && *again == *r) << "trial " << t;
  }
  // Most corruptions land in data the reader keeps as it is (floats, opaque lists).
  EXPECT_GT(accepted, 0u);
}

TEST(FormatReader, RandomCorruptionOfGeneratedFiles) {
  std::vector<Input> inputs = {{"minimal_niff2", write_file(content::make_minimal_niff2())},
                               {"minimal_niff1", write_file(content::make_minimal_niff1())},
                               {"demo", write_file(content::make_demo_file())}};
  for (std::uint64_t seed = 0; seed < 10; ++seed)
    inputs.push_back(
        {"random_" + std::to_string(seed), write_file(content::make_random_file(seed))});
  for (std::size_t i = 0; i < inputs.size(); ++i) expect_survives_corruption(inputs[i], 400, i);
}

TEST(FormatReader, RandomCorruptionOfSamples) {
  auto files = testlib::shared_files("samples");
  for (auto& f : testlib::shared_files("thirdparty/blend2niff")) files.push_back(f);
  if (files.empty()) GTEST_SKIP() << "no ../shared/samples or ../shared/thirdparty/blend2niff";
  for (std::size_t i = 0; i < files.size(); ++i) {
    Input in{files[i].filename().string(), *read_bytes(files[i])};
    const std::size_t trials = in.bytes.size() > 500'000 ? 20 : in.bytes.size() > 50'000 ? 80 : 300;
    expect_survives_corruption(in, trials, 1000 + i);
  }
}

// ---- oversized counts --------------------------------------------------------------------

BeBytes anim_group_with_block(u32 anim_num, const std::vector<u32>& counts, u32 neb_size = 148) {
  BeBytes g;
  g.words({0x000c0100, 0, 48, 0, kNone, 0, 1, anim_num, 0, 0x00010203, neb_size, 0});
  g.u32_word(0x2);  // use_animation_channel: RotateX
  for (u32 c : counts) g.u32_word(c);
  for (int i = 0; i < 28; ++i) g.u32_word(kNone);
  g.patch(12, static_cast<u32>(g.size()));
  return g;
}

BeBytes obj(u32 lod_num, u32 child_num, u32 neb_size, std::vector<u32> neb) {
  BeBytes o;
  o.words({0x00020100, 0, 0,       kNone,     1,     0,     0,     0,     0,     0,        0,
           0,          0, lod_num, child_num, kNone, kNone, kNone, kNone, kNone, neb_size, 0});
  for (u32 w : neb) o.u32_word(w);
  o.patch(8, static_cast<u32>(o.size()));
  return o;
}

struct Oversized {
  const char* what;
  ByteVec bytes;
  const char* path;
};

std::vector<Oversized> oversized_cases() {
  std::vector<Oversized> cases;
  auto file = [](const std::vector<BeBytes>& lists) { return be_file(be_niff2_header(), lists); };
  cases.push_back({"rotate_x_num = 0xffffffff",
                   file({be_element_list(
                       0x000c0000, {anim_group_with_block(0, {0, 0xffffffff, 0, 0, 0, 0, 0, 0})})}),
                   "AnimList/AnimGroup[0]/NintendoExtensionBlock"});
  cases.push_back({"translation_num = 0x10000000 (fits in 32 bits × 32)",
                   file({be_element_list(
                       0x000c0000, {anim_group_with_block(0, {0, 0, 0, 0, 0, 0x10000000, 0, 0})})}),
                   "AnimList/AnimGroup[0]/NintendoExtensionBlock"});
  cases.push_back({"anim_num = 0xffffffff",
                   file({be_element_list(
                       0x000c0000, {anim_group_with_block(0xffffffff, {0, 0, 0, 0, 0, 0, 0, 0})})}),
                   "AnimList/AnimGroup[0]"});
  cases.push_back(
      {"AnimGroup NEB size 0xfffffffc",
       file({be_element_list(0x000c0000,
                             {anim_group_with_block(0, {0, 0, 0, 0, 0, 0, 0, 0}, 0xfffffffc)})}),
       "AnimList/AnimGroup[0]/NintendoExtensionBlock"});
  {
    BeBytes g;
    g.words({0x000c0100, 0, 48, 0, kNone, 0, 1, 1, 0, 0x00010203, 0, 0});
    g.words({0x000c0101, 0, 0x7ffffffc});
    cases.push_back({"anim_size = 0x7ffffffc", file({be_element_list(0x000c0000, {g})}),
                     "AnimList/AnimGroup[0]/Anim[0]"});
  }
  {
    BeBytes list;
    list.words({0x00020000, 24, 24, 0x40000000, 0, 0});
    cases.push_back({"ObjList count = 0x40000000", file({list}), "ObjList"});
  }
  {
    BeBytes list;
    list.words({0x00270000, 24, 24, 0xffffffff, 0, 0});
    cases.push_back({"ExternalNameList count = 0xffffffff", file({list}), "ExternalNameList"});
  }
  {
    BeBytes list;
    list.words({0x00020000, 24, 0xfffffffc, 0, 0, 0});
    cases.push_back({"ObjList size = 0xfffffffc", file({list}), "ObjList"});
  }
  cases.push_back({"obj_child_num = 0xffffffff",
                   file({be_element_list(0x00020000, {obj(0, 0xffffffff, 0, {})})}),
                   "ObjList/Obj[0]"});
  cases.push_back({"obj_lod_num = 0xffffffff",
                   file({be_element_list(0x00020000, {obj(0xffffffff, 0, 0, {})})}),
                   "ObjList/Obj[0]"});
  cases.push_back(
      {"external_obj_num = 0xffffffff",
       file({be_element_list(0x00020000, {obj(0, 0, 28, {0, 0, 0, 0, 0, 0, 0xffffffff})})}),
       "ObjList/Obj[0]/NintendoExtensionBlock"});
  cases.push_back(
      {"external_obj_lod_num = 0x40000000",
       file({be_element_list(0x00020000, {obj(0, 0, 28, {0, 0, 0, 0, 0, 0x40000000, 0})})}),
       "ObjList/Obj[0]/NintendoExtensionBlock"});
  {
    BeBytes list;
    list.words({0x00110000, 28, 28, 1, 0, 0, 0x7ffffffc});
    cases.push_back({"name size = 0x7ffffffc", file({list}), "NameList/Name[0]"});
  }
  {
    BeBytes s;
    s.words({0x00010000, 44, 44, 0, kNone, 0xffffffff, 0, 0, 0, 0, 0});
    cases.push_back({"scene_obj_link_num = 0xffffffff", file({s}), "SceneList"});
  }
  {
    BeBytes s;
    s.words({0x00010000, 44, 64, 0, kNone, 0, 0, 0, 0, 20, 0, 0xffffffff, 0, 0, 0, 0});
    cases.push_back(
        {"scene_chain_root_link_num = 0xffffffff", file({s}), "SceneList/NintendoExtensionBlock"});
  }
  {
    BeBytes r;
    r.words({0x00240100, 0, 44, kNone, 0, 0xffffffff, 0, kNone, kNone, 0, 0});
    cases.push_back({"ChainRoot obj_num = 0xffffffff", file({be_element_list(0x00240000, {r})}),
                     "ChainRootList/ChainRoot[0]"});
  }
  {
    BeBytes j;
    j.words({0x00250100, 0, 64, kNone, 0, 0, 0, 0, 0x3f800000, 0, 0xffffffff, kNone, kNone, kNone,
             0, 0});
    cases.push_back({"Joint external_obj_num = 0xffffffff",
                     file({be_element_list(0x00250000, {j})}), "JointList/Joint[0]"});
  }
  {
    BeBytes e;
    e.words({0x00260100, 0, 40, kNone, 1, 0x40000000, 0, kNone, 0, 0});
    cases.push_back({"Effector obj_num = 0x40000000", file({be_element_list(0x00260000, {e})}),
                     "EffectorList/Effector[0]"});
  }
  return cases;
}

std::size_t allocation_bound(std::size_t input) {
  return 16 * input + 64 * 1024;
}

TEST(FormatReader, OversizedCountsFailAsTruncatedWithoutLargeAllocations) {
  for (const Oversized& c : oversized_cases()) {
    SCOPED_TRACE(c.what);
    std::optional<Result<File>> r;
    const AllocStats stats = count_allocations([&] { r.emplace(read_file(c.bytes)); });
    ASSERT_FALSE(r->ok());
    EXPECT_EQ(r->error().code, read_error::kTruncated) << r->error().message;
    EXPECT_EQ(r->error().path, c.path) << r->error().message;
    EXPECT_LE(stats.largest, allocation_bound(c.bytes.size()));
    EXPECT_LE(stats.total, allocation_bound(c.bytes.size()));
  }
}

// The error offsets of three of the cases, worked out by hand: the list starts at 136, the
// AnimGroup at 136 + 28, its NEB at 164 + 48 and its key arrays at 212 + 148.
TEST(FormatReader, OversizedCountErrorOffsets) {
  const auto cases = oversized_cases();
  auto offset_of = [&](std::string_view what) {
    for (const auto& c : cases)
      if (c.what == what) return read_file(c.bytes).error().offset;
    ADD_FAILURE() << "no case " << what;
    return std::size_t{0};
  };
  EXPECT_EQ(offset_of("rotate_x_num = 0xffffffff"), 360u);
  EXPECT_EQ(offset_of("anim_num = 0xffffffff"), 212u);
  EXPECT_EQ(offset_of("ObjList count = 0x40000000"), 160u);
}

// A count small enough for its size array, with every element size 0: the size array fits,
// the elements do not. The reader must not reserve count × sizeof(element) first.
TEST(FormatReader, ElementCountFittingOnlyTheSizeArrayAllocatesLittle) {
  const u32 n = 4096;
  struct Case {
    u32 list_tag;
    const char* path;
  };
  for (const Case& c :
       {Case{0x000c0000, "AnimList/AnimGroup[0]"}, Case{0x00020000, "ObjList/Obj[0]"},
        Case{0x00250000, "JointList/Joint[0]"}, Case{0x00110000, "NameList/Name[0]"}}) {
    BeBytes list;
    list.words({c.list_tag, 24 + 4 * n, 24 + 4 * n, n, 0, 0});
    for (u32 i = 0; i < n; ++i) list.u32_word(0);
    const ByteVec bytes = be_file(be_niff2_header(), {list});
    std::optional<Result<File>> r;
    const AllocStats stats = count_allocations([&] { r.emplace(read_file(bytes)); });
    SCOPED_TRACE(c.path);
    ASSERT_FALSE(r->ok());
    EXPECT_EQ(r->error().code, read_error::kTruncated);
    EXPECT_EQ(r->error().path, c.path);
    EXPECT_LE(stats.largest, allocation_bound(bytes.size()));
    EXPECT_LE(stats.total, allocation_bound(bytes.size()));
  }
}

TEST(FormatReader, AllocationCounterSeesTheReadersAllocations) {
  // The counter is live: reading a real file allocates at least its opaque list bytes.
  const ByteVec b = write_file(content::make_demo_file());
  const AllocStats stats = count_allocations([&] { ASSERT_TRUE(read_file(b).ok()); });
  EXPECT_GT(stats.total, b.size() / 2);
  EXPECT_LE(stats.total, allocation_bound(b.size()));
}

// ---- ReadOptions -------------------------------------------------------------------------

TEST(FormatReader, MaxInputBytesIsHonoured) {
  const ByteVec b = write_file(content::make_minimal_niff2());
  ASSERT_EQ(b.size(), 856u);
  EXPECT_TRUE(read_file(b, ReadOptions{856}).ok());
  const auto r = read_file(b, ReadOptions{855});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, read_error::kTooLarge);
  EXPECT_EQ(r.error().offset, 0u);
  EXPECT_FALSE(read_file(b, ReadOptions{0}).ok());
  // The limit is checked before anything else: bytes that are not NIFF at all.
  const ByteVec junk(1000, 0xee);
  EXPECT_EQ(read_file(junk, ReadOptions{999}).error().code, read_error::kTooLarge);
  EXPECT_EQ(read_file(junk).error().code, read_error::kNotNiff);
}

}  // namespace
}  // namespace niff2
