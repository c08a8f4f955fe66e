// The escape of bytes that are not UTF-8 in the CLI's JSON output (tools/niff2/json_text.hpp):
// the UTF-8 check follows RFC 3629, the escape is per byte, and the _hex sibling appears only
// when something was escaped.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "tools/niff2/json_text.hpp"

namespace niff2::cli {
namespace {

TEST(CliJsonText, Utf8CheckFollowsRfc3629) {
  EXPECT_TRUE(is_utf8(""));
  EXPECT_TRUE(is_utf8("Hips"));
  EXPECT_TRUE(is_utf8("\xe3\x82\xa2"));       // ア
  EXPECT_TRUE(is_utf8("\xf0\x9f\x98\x80"));   // U+1F600
  EXPECT_TRUE(is_utf8("\xf4\x8f\xbf\xbf"));   // U+10FFFF
  EXPECT_FALSE(is_utf8("\x83\x41"));          // Shift-JIS ア
  EXPECT_FALSE(is_utf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(is_utf8("\xe0\x80\xaf"));      // overlong
  EXPECT_FALSE(is_utf8("\xed\xa0\x80"));      // surrogate U+D800
  EXPECT_FALSE(is_utf8("\xf4\x90\x80\x80"));  // above U+10FFFF
  EXPECT_FALSE(is_utf8("\xe3\x82"));          // cut short
  EXPECT_FALSE(is_utf8("\xff"));
}

TEST(CliJsonText, EachBadByteBecomesTheCodePointOfItsValue) {
  EXPECT_EQ(utf8_escaped("\x83\x41j0"),
            "\xc2\x83"
            "Aj0");
  EXPECT_EQ(utf8_escaped("a\xe3\x82\xa2\xff"), "a\xe3\x82\xa2\xc3\xbf");
  EXPECT_EQ(utf8_escaped("\xe3\x82"), "\xc3\xa3\xc2\x82");
  EXPECT_TRUE(is_utf8(utf8_escaped("\xc0\xaf\xed\xa0\x80\xf8")));
}

TEST(CliJsonText, HexSiblingOnlyWhenEscaped) {
  nlohmann::json j = nlohmann::json::object();
  put_text(j, "name", "Hips");
  put_text(j, "file", "p\xffq");
  EXPECT_EQ(j["name"], "Hips");
  EXPECT_FALSE(j.contains("name_hex"));
  EXPECT_EQ(j["file"], "p\xc3\xbfq");
  EXPECT_EQ(j["file_hex"], "70ff71");
  EXPECT_NO_THROW((void)j.dump());  // nlohmann's strict handler finds nothing to refuse

  nlohmann::json list = nlohmann::json::object();
  put_texts(list, "files", std::vector<std::string>{"a", "b\x82"});
  EXPECT_EQ(list["files_hex"], (nlohmann::json{"61", "6282"}));
  nlohmann::json clean = nlohmann::json::object();
  put_texts(clean, "files", std::vector<std::string>{"a", "b"});
  EXPECT_FALSE(clean.contains("files_hex"));
}

}  // namespace
}  // namespace niff2::cli
