// The text form of a Diagnostic (engine/format/diagnostic_text.cpp, include/niff2/diagnostic.hpp).

#include <gtest/gtest.h>

#include <string>

#include "format_test_util.hpp"
#include "niff2/diagnostic.hpp"

namespace niff2 {
namespace {

using format_test::E;
using format_test::W;

TEST(FormatDiagnosticText, TextForm) {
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

TEST(FormatDiagnosticText, TextFormWithoutAnOffset) {
  const Diagnostic d{E, "bad-accessor", 0, 0, "accessors[3]", "count 0"};
  EXPECT_EQ(to_text(d), "error bad-accessor accessors[3]: count 0");
  const Diagnostic i{Diagnostic::Severity::kInfo, "resampled", 0, 0, "", "m"};
  EXPECT_EQ(to_text(i), "info resampled -: m");  // no path: "-"
}

TEST(FormatDiagnosticText, WordsOffsetsAndSeverities) {
  EXPECT_EQ(hex_word(0x00020000), "0x00020000");  // always eight digits
  EXPECT_EQ(hex_word(42), "0x0000002a");
  EXPECT_EQ(hex_word(0xffffffff), "0xffffffff");
  EXPECT_EQ(hex_offset(0), "0x0");  // as few digits as it takes
  EXPECT_EQ(hex_offset(0x1a2c), "0x1a2c");
  EXPECT_EQ(severity_name(E), "error");
  EXPECT_EQ(severity_name(W), "warning");
  EXPECT_EQ(severity_name(Diagnostic::Severity::kInfo), "info");
}

// A field's offset inside a block read from bytes; a model built in code (block offset 0) has
// no offsets, and its fields none either.
TEST(FormatDiagnosticText, FieldOffsetsOfReadAndBuiltBlocks) {
  EXPECT_EQ(field_offset(0x1f8, 0x24), 0x21cu);
  EXPECT_EQ(field_offset(0, 0x24), 0u);
}

}  // namespace
}  // namespace niff2
