// The structure checks of validate_file (engine/format/validate_structure.cpp), one test per
// diagnostic code. Each takes the base model of format_test_util.hpp, breaks one thing, writes it
// and reads it back (so elements carry real offsets), and checks the exact (severity, code,
// offset, path). Offsets were worked out by hand from the base model's layout
// (niff2-anim-format.md §2–§10).

#include <gtest/gtest.h>

#include <ios>
#include <utility>
#include <variant>
#include <vector>

#include "format_test_util.hpp"
#include "niff2/io.hpp"
#include "niff2/validate.hpp"

namespace niff2 {
namespace {

using format_test::base_model;
using format_test::D;
using format_test::diags;
using format_test::E;
using format_test::group;
using format_test::obj;
using format_test::opaque;
using format_test::reread;
using format_test::W;

// ---- tags, header sizes, size words ---------------------------------------------------------

TEST(FormatValidateStructure, BadTagOnAnElement) {
  File f = base_model();
  obj(f, 1).tag = 0x00020101;
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-tag", 0x164, "ObjList/Obj[1]"}}));
}

TEST(FormatValidateStructure, BadTagOnTheFileHeader) {
  File f = base_model();
  f.header.header_tag = 1;  // the reader refuses this file: judged on the model
  EXPECT_EQ(diags(f), (std::vector<D>{{E, "bad-tag", 0x08, "FileHeader"}}));
}

TEST(FormatValidateStructure, BadTagOnAnUnknownList) {
  File f = base_model();
  f.lists.push_back(opaque(0x00990000, {0x00990000, 24, 24, 0, 0, 0}));
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-tag", 0x4f0, "List(0x00990000)"}}));
}

TEST(FormatValidateStructure, OpaqueListElementsTagAndIndex) {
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

TEST(FormatValidateStructure, BadHeaderSizeOfAList) {
  File f = base_model();
  f.find<ObjList>()->frame.header_size = 28;
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-header-size", 0xd0, "ObjList"}}));
}

TEST(FormatValidateStructure, BadHeaderSizeOfANameAndOfTheSceneList) {
  File f = base_model();
  f.find<NameList>()->elements[0].header_size = 20;
  f.find<SceneList>()->header_size = 40;
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-header-size", 0x8c, "SceneList"},
                                              {E, "bad-header-size", 0x468, "NameList/Name[0]"}}));
}

TEST(FormatValidateStructure, EmptyColorListIs28Bytes) {
  File f = base_model();
  f.lists.insert(f.lists.begin() + 2,
                 opaque(tag::kColorList, {tag::kColorList, 28, 28, 0, 0, 0, 0}));
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), std::vector<D>{});
  std::get<OpaqueList>(f.lists[2]) = opaque(tag::kColorList, {tag::kColorList, 24, 24, 0, 0, 0});
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-header-size", 0x1d8, "ColorList"}}));
}

TEST(FormatValidateStructure, VectorListHeaderCountsBothKinds) {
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

TEST(FormatValidateStructure, NiffTwoVersionWithoutItsHeaderBlock) {
  File f = base_model();
  f.header.niff2_list_num_byte.reset();
  // bad-header-size for the block, and the four NIFF 2.0 lists present have no size field.
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-header-size", 0x5c, "FileHeader"},
                                              {E, "list-size-mismatch", 0x5c, "FileHeader"},
                                              {E, "list-size-mismatch", 0x5c, "FileHeader"},
                                              {E, "list-size-mismatch", 0x5c, "FileHeader"},
                                              {E, "list-size-mismatch", 0x5c, "FileHeader"}}));
}

TEST(FormatValidateStructure, SizeMismatchOfElementSizeWords) {
  File f = base_model();
  obj(f, 0).size_word = 124;
  group(f, 1).size_word = 0;
  f.find<NameList>()->elements[1].size_word = 16;
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "size-mismatch", 0xf4, "ObjList/Obj[0]"},
                                              {E, "size-mismatch", 0x308, "AnimList/AnimGroup[1]"},
                                              {E, "size-mismatch", 0x484, "NameList/Name[1]"}}));
}

TEST(FormatValidateStructure, SizeMismatchOfListLevelBlockWords) {
  File f = base_model();
  f.find<ObjList>()->frame.neb_size = 4;  // no trailer bytes follow the last Obj
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "size-mismatch", 0xdc, "ObjList"}}));
}

TEST(FormatValidateStructure, ListSizeMismatchAgainstTheFileHeader) {
  File f = base_model();
  f.header.list_num_byte[4] = 999;         // obj_list_num_byte: present, disagrees
  f.header.list_num_byte[1] = 84;          // env_list_num_byte: no EnvList
  (*f.header.niff2_list_num_byte)[8] = 0;  // external_name_list_num_byte: present
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "list-size-mismatch", 0x14, "FileHeader"},
                                              {E, "list-size-mismatch", 0x20, "FileHeader"},
                                              {E, "list-size-mismatch", 0x84, "FileHeader"}}));
}

TEST(FormatValidateStructure, AbsentListWithZeroSizeIsFine) {
  File f = base_model();
  f.lists.pop_back();  // no ExternalNameList
  finalize_sizes(f);
  EXPECT_EQ((*f.header.niff2_list_num_byte)[8], 0u);
  EXPECT_EQ(diags(reread(f)), std::vector<D>{});
}

// ---- list order, duplicates, indices, slack ----------------------------------------------------

TEST(FormatValidateStructure, ListOrder) {
  File f = base_model();
  std::swap(f.lists[2], f.lists[3]);  // NameList (0x1d8, 80 bytes) before AnimList (0x228)
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "list-order", 0x228, "AnimList"}}));
}

TEST(FormatValidateStructure, DuplicateList) {
  File f = base_model();
  f.lists.insert(f.lists.begin() + 5, ChainRootList{});  // a second one at 0x4a8
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "duplicate-list", 0x4a8, "ChainRootList"}}));
}

TEST(FormatValidateStructure, IndexMismatch) {
  File f = base_model();
  f.find<NameList>()->elements[1].index = 5;
  group(f, 1).records[1].index = 0;
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "index-mismatch", 0x370, "AnimList/AnimGroup[1]/Anim[1]"},
                            {E, "index-mismatch", 0x47c, "NameList/Name[1]"}}));
}

TEST(FormatValidateStructure, BlockSlackAfterTheKeyArrays) {
  File f = base_model();
  group(f, 0).neb_extra = Bytes(8, 0);  // 148 + 64 bytes of keys, then 8 more
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{W, "block-slack", 0x2fc, "AnimList/AnimGroup[0]"}}));
}

TEST(FormatValidateStructure, BadBlockSizeOfAShortObjBlockInNiffTwo) {
  File f = base_model();
  obj(f, 1).niff2.reset();
  obj(f, 1).neb_extra = Bytes(8, 0);  // 8 bytes cannot hold the 28-byte NIFF 2.0 fields
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "bad-block-size", 0x1b4, "ObjList/Obj[1]"}}));
}

// ---- names ------------------------------------------------------------------------------------

TEST(FormatValidateStructure, BadNameIsAWarning) {
  File f = base_model();
  f.find<NameList>()->elements[0].set("ro t");
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{W, "bad-name", 0x472, "NameList/Name[0]"}}));
  f.find<NameList>()->elements[0].text = {'r', 'o', 'o', 't'};  // no NUL: allowed (§10)
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), std::vector<D>{});
  f.find<NameList>()->elements[0].text = {'r', 0, 'x', 0};  // garbage after the NUL
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{W, "bad-name", 0x472, "NameList/Name[0]"}}));
}

// ---- the version --------------------------------------------------------------------------------

TEST(FormatValidateStructure, UnknownVersionIsAWarning) {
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

}  // namespace
}  // namespace niff2
