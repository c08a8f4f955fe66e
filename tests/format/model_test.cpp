// The tables and small helpers of the file model (engine/format/model.cpp, include/niff2/file.hpp).
// Expected values come from niff2-anim-format.md (§ numbers below).

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "niff2/file.hpp"

namespace niff2 {
namespace {

using ByteVec = std::vector<std::uint8_t>;

// §10: NUL-padded to a multiple of 4; like Nintendo's NIFF 2.0 exporter, set() always adds at
// least one NUL, so a 12-character name takes 16 bytes.
TEST(FormatModel, NameSetAddsANulAndPadsToFourBytes) {
  Name n;
  n.set("Arm");
  EXPECT_EQ(n.text, (ByteVec{'A', 'r', 'm', 0}));
  n.set("Hand");
  EXPECT_EQ(n.text, (ByteVec{'H', 'a', 'n', 'd', 0, 0, 0, 0}));
  n.set("Body_12");
  EXPECT_EQ(n.text, (ByteVec{'B', 'o', 'd', 'y', '_', '1', '2', 0}));
  n.set("");
  EXPECT_EQ(n.text, (ByteVec{0, 0, 0, 0}));
  n.set("twelve_chars");
  EXPECT_EQ(n.text.size(), 16u);
}

TEST(FormatModel, NameStrEndsAtTheFirstNulOrTheText) {
  Name n;
  n.text = {'H', 'a', 'n', 'd'};  // a multiple of 4: no NUL (§10)
  EXPECT_EQ(n.str(), "Hand");
  n.text = {'r', 0, 'x', 0};
  EXPECT_EQ(n.str(), "r");
  n.text = {};
  EXPECT_EQ(n.str(), "");
}

// §2.1: the *_num_byte fields from 0x10 on, one word each; §2.2: the physical order differs
// (TriList comes right after VtxList).
TEST(FormatModel, HeaderFieldsFollowTheNumByteWordsNotThePhysicalOrder) {
  EXPECT_EQ(header_field_of_list(tag::kSceneList), 0);          // 0x10
  EXPECT_EQ(header_field_of_list(tag::kObjList), 4);            // 0x20
  EXPECT_EQ(header_field_of_list(tag::kColorList), 7);          // 0x2c
  EXPECT_EQ(header_field_of_list(tag::kTriList), 10);           // 0x38
  EXPECT_EQ(header_field_of_list(tag::kAnimList), 15);          // 0x4c
  EXPECT_EQ(header_field_of_list(tag::kNameList), 18);          // 0x58
  EXPECT_EQ(header_field_of_list(tag::kCiImgList), 19);         // 0x64, the NIFF 2.0 block
  EXPECT_EQ(header_field_of_list(tag::kClusterList), 22);       // 0x70
  EXPECT_EQ(header_field_of_list(tag::kExternalNameList), 27);  // 0x84
  EXPECT_EQ(header_field_of_list(0x00990000), -1);
  EXPECT_EQ(kListTagPhysicalOrder[6], tag::kVtxList);
  EXPECT_EQ(kListTagPhysicalOrder[7], tag::kTriList);
  EXPECT_EQ(kListTagPhysicalOrder[8], tag::kColorList);
  EXPECT_EQ(kListTagByHeaderField[7], tag::kColorList);
}

TEST(FormatModel, ListNamesAndTags) {
  EXPECT_EQ(list_name(0x00020000), "ObjList");
  EXPECT_EQ(list_name(0x00080000), "TriList");
  EXPECT_EQ(list_name(0x00270000), "ExternalNameList");
  EXPECT_EQ(list_name(0x00990000), "List(0x00990000)");
  EXPECT_EQ(list_tag(List{NameList{}}), 0x00110000u);
  EXPECT_EQ(list_tag(List{JointList{}}), 0x00250000u);
  OpaqueList env;
  env.tag = 0x00100000;
  EXPECT_EQ(list_tag(List{env}), 0x00100000u);
}

// §7.3: RotateAxis 40, RotateX/Y/Z 16, OrientationXY 56, Translation and both scales 32 bytes.
TEST(FormatModel, ChannelRecordSizesAreTheKeyLayouts) {
  EXPECT_EQ(channel_record_size(Channel::kRotateAxis), 40u);
  EXPECT_EQ(channel_record_size(Channel::kRotateX), 16u);
  EXPECT_EQ(channel_record_size(Channel::kRotateY), 16u);
  EXPECT_EQ(channel_record_size(Channel::kRotateZ), 16u);
  EXPECT_EQ(channel_record_size(Channel::kOrientationXY), 56u);
  EXPECT_EQ(channel_record_size(Channel::kTranslation), 32u);
  EXPECT_EQ(channel_record_size(Channel::kUniqueScale), 32u);
  EXPECT_EQ(channel_record_size(Channel::kClassicalScale), 32u);
}

TEST(FormatModel, KeyCountIsPerChannel) {
  ChannelBlock c;
  c.rotate_x.resize(2);
  c.translation.resize(3);
  c.classical_scale.resize(1);
  EXPECT_EQ(c.key_count(Channel::kRotateX), 2u);
  EXPECT_EQ(c.key_count(Channel::kTranslation), 3u);
  EXPECT_EQ(c.key_count(Channel::kClassicalScale), 1u);
  EXPECT_EQ(c.key_count(Channel::kRotateY), 0u);
  EXPECT_EQ(c.key_count(Channel::kUniqueScale), 0u);
}

}  // namespace
}  // namespace niff2
