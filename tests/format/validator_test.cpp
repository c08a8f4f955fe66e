// validate_file (engine/format/validator.cpp): the Validator's walk and its findings, on the base
// model of format_test_util.hpp; its checks are in validate_structure_test.cpp,
// validate_animation_test.cpp and validate_links_test.cpp.

#include <gtest/gtest.h>

#include <utility>
#include <vector>

#include "format_test_util.hpp"
#include "niff2/io.hpp"
#include "niff2/validate.hpp"

namespace niff2 {
namespace {

using format_test::base_model;
using format_test::D;
using format_test::diags;
using format_test::obj;
using format_test::reread;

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

// ---- the walk: order and file index ---------------------------------------------------------

TEST(FormatValidator, SortedByOffsetAndCarriesTheFileIndex) {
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

}  // namespace
}  // namespace niff2
