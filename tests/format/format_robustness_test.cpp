// The reader on bad input: truncation at every byte, seeded random corruption, oversized counts
// (with the bytes it allocates counted), and ReadOptions::max_input_bytes.
//
// This file replaces the global operator new/delete for the whole test binary with a malloc-
// based pair that counts what the *current thread* requests while a count is active; outside
// count_allocations() it only forwards to malloc/free.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <optional>
#include <string>
#include <string_view>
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

TEST(FormatRobustness, TruncationAtEveryOffsetIsAnError) {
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

TEST(FormatRobustness, TruncationWithFileSizePatchedFailsInsideAStructure) {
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
TEST(FormatRobustness, CutListHeadHasAPath) {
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

TEST(FormatRobustness, RandomCorruptionOfGeneratedFiles) {
  std::vector<Input> inputs = {{"minimal_niff2", write_file(content::make_minimal_niff2())},
                               {"minimal_niff1", write_file(content::make_minimal_niff1())},
                               {"demo", write_file(content::make_demo_file())}};
  for (std::uint64_t seed = 0; seed < 10; ++seed)
    inputs.push_back(
        {"random_" + std::to_string(seed), write_file(content::make_random_file(seed))});
  for (std::size_t i = 0; i < inputs.size(); ++i) expect_survives_corruption(inputs[i], 400, i);
}

TEST(FormatRobustness, RandomCorruptionOfSamples) {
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

TEST(FormatRobustness, OversizedCountsFailAsTruncatedWithoutLargeAllocations) {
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
TEST(FormatRobustness, OversizedCountErrorOffsets) {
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
TEST(FormatRobustness, ElementCountFittingOnlyTheSizeArrayAllocatesLittle) {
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

TEST(FormatRobustness, AllocationCounterSeesTheReadersAllocations) {
  // The counter is live: reading a real file allocates at least its opaque list bytes.
  const ByteVec b = write_file(content::make_demo_file());
  const AllocStats stats = count_allocations([&] { ASSERT_TRUE(read_file(b).ok()); });
  EXPECT_GT(stats.total, b.size() / 2);
  EXPECT_LE(stats.total, allocation_bound(b.size()));
}

// ---- ReadOptions -------------------------------------------------------------------------

TEST(FormatRobustness, MaxInputBytesIsHonoured) {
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

// The writer refuses a model its 32-bit size words cannot describe, before writing anything; a
// smaller limit stands in for 4 GiB here (the same comparison), and the default is the format's.
TEST(FormatWrite, RefusesAModelOverTheSizeLimit) {
  File f;
  f.header.niff2_list_num_byte = std::array<u32, kNiff2ListCount>{};
  NameList names;
  Name n;
  n.set("a name");
  names.elements = {n};
  f.lists = {std::move(names)};
  finalize_sizes(f);
  const std::vector<std::uint8_t> bytes = write_file(f);
  const auto exact = try_write_file(f, WriteOptions{bytes.size()});
  ASSERT_TRUE(exact.ok());
  EXPECT_EQ(*exact, bytes);
  const auto over = try_write_file(f, WriteOptions{bytes.size() - 1});
  ASSERT_FALSE(over.ok());
  EXPECT_EQ(over.error().code, read_error::kTooLarge);
  EXPECT_EQ(over.error().severity, Diagnostic::Severity::kError);
  EXPECT_EQ(over.error().path, "FileHeader");
  EXPECT_EQ(WriteOptions{}.max_output_bytes, std::size_t{0xffffffffu});
  // A limit above what the size words hold is the format's limit still.
  EXPECT_TRUE(try_write_file(f, WriteOptions{std::size_t{1} << 40}).ok());
}

}  // namespace
}  // namespace niff2
