// The writer (engine/format/writer.cpp): File → bytes. Round trips of read files are checked
// with the reader (reader_test.cpp, samples_test.cpp); here what only the writer decides.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "generate.hpp"
#include "niff2/io.hpp"

namespace niff2 {
namespace {

// The writer refuses a model its 32-bit size words cannot describe, before writing anything; a
// smaller limit stands in for 4 GiB here (the same comparison), and the default is the format's.
TEST(FormatWriter, RefusesAModelOverTheSizeLimit) {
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

// A model built in code, written: every word of the output, from §2.1 (FileHeader), §2.3 (the
// list header) and §10 (Name). finalize_sizes fills the size words the writer then writes.
TEST(FormatWriter, AModelBuiltInCodeIsWrittenWordByWord) {
  File f;
  f.header.niff2_list_num_byte = std::array<u32, kNiff2ListCount>{};
  NameList names;
  Name n;
  n.set("Arm");
  names.elements = {n};
  f.lists = {std::move(names)};
  finalize_sizes(f);
  content::BeBytes want;
  want.words({0x02000200, 184, 0, 136});          // version, file_size, TAG_HEADER, header bytes
  for (int i = 0; i < 18; ++i) want.u32_word(0);  // scene_list_num_byte … switch_list_num_byte
  want.words({48, 36, 0});                        // name_list_num_byte, NEB 36, UEB 0
  for (int i = 0; i < 9; ++i) want.u32_word(0);   // the NIFF 2.0 lists: absent
  want.words({0x00110000, 28, 48, 1, 0, 0, 20});  // NameList: 24 + 4, 28 + 20, one name
  want.words({0x00110100, 0, 16, 20}).text("Arm").bytes({0});
  ASSERT_EQ(want.size(), 184u);
  EXPECT_EQ(write_file(f), want.data());
}

// finalize_sizes: the descriptive words (indices, header sizes, size words, *_num_byte) agree
// with the layout afterwards, whatever they said before; absent lists stay at 0.
TEST(FormatWriter, FinalizeSizesRewritesEveryDescriptiveWord) {
  File f;
  f.header.niff2_list_num_byte = std::array<u32, kNiff2ListCount>{};
  f.header.list_num_byte[1] = 7;           // env_list_num_byte: no EnvList
  (*f.header.niff2_list_num_byte)[8] = 9;  // external_name_list_num_byte: no list
  NameList names;
  Name a, b;
  a.set("root");  // 5 bytes with the NUL, padded to 8
  b.set("leaf");
  a.index = 5;
  a.header_size = 3;
  a.size_word = 999;
  names.elements = {a, b};
  names.frame.header_size = 1;
  AnimList anims;
  AnimGroup g;
  g.header_size = 196;
  AnimRecord r;
  r.tag = tag::kAnimStatic;
  r.index = 4;
  r.body = AnimTransform{};
  g.records = {r, r};
  anims.elements = {g};
  f.lists = {std::move(anims), std::move(names)};
  finalize_sizes(f);
  const NameList& nl = *f.names();
  EXPECT_EQ(nl.frame.header_size, 32u);  // 24 + 4 · 2
  EXPECT_EQ(nl.elements[0].index, 0u);
  EXPECT_EQ(nl.elements[0].header_size, 16u);
  EXPECT_EQ(nl.elements[0].size_word, 24u);  // 16 + 8
  EXPECT_EQ(nl.elements[1].index, 1u);
  const AnimGroup& ag = f.anims()->elements[0];
  EXPECT_EQ(ag.header_size, 48u);
  EXPECT_EQ(ag.records[0].index, 0u);
  EXPECT_EQ(ag.records[1].index, 1u);
  EXPECT_EQ(ag.size_word, 152u);                           // 48 + 2 · 52, no NIFF 2.0 block
  EXPECT_EQ(f.header.list_num_byte[15], 28u + 152u);       // anim_list_num_byte: 24 + 4, one group
  EXPECT_EQ(f.header.list_num_byte[18], 32u + 24u + 24u);  // name_list_num_byte
  EXPECT_EQ(f.header.list_num_byte[1], 0u);
  EXPECT_EQ((*f.header.niff2_list_num_byte)[8], 0u);
}

}  // namespace
}  // namespace niff2
