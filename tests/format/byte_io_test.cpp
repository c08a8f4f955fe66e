// Big-endian words in and out (engine/format/byte_io.hpp, byte_io.cpp): the reader's bounds-
// checked cursor, its path, and the writer's word sink. Every input is written out by hand.

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "format/byte_io.hpp"
#include "niff2/io.hpp"

namespace niff2 {
namespace {

using format::Cursor;
using format::PathScope;
using format::PathStack;
using format::ReadFailure;
using ByteVec = std::vector<std::uint8_t>;

// The error a cursor call throws, or a failure when it throws none.
template <class F>
ReadError failure_of(F&& f) {
  try {
    f();
  } catch (const ReadFailure& e) {
    return e.error;
  }
  ADD_FAILURE() << "no ReadFailure";
  return {};
}

TEST(FormatByteIo, CursorReadsBigEndianWordsAndMoves) {
  const ByteVec in = {0x12, 0x34, 0x56, 0x78, 0x3f, 0x80, 0x00, 0x00, 0xaa, 0xbb};
  PathStack path;
  Cursor c(in, 0, in.size(), path);
  EXPECT_EQ(c.u32_word(), 0x12345678u);
  EXPECT_EQ(c.pos(), 4u);
  EXPECT_EQ(c.f32(), Float32(1.0f));  // 0x3f800000
  EXPECT_EQ(c.remaining(), 2u);
  EXPECT_EQ(c.rest(), (ByteVec{0xaa, 0xbb}));
  EXPECT_EQ(c.remaining(), 0u);
  EXPECT_EQ(format::load_be32(in.data() + 1), 0x3456783fu);
}

TEST(FormatByteIo, AReadPastTheEndIsTruncatedAtThePositionWithThePath) {
  const ByteVec in = {0, 0, 0, 1, 0, 0};
  PathStack path;
  PathScope list(path, "AnimList");
  PathScope group(path, format::indexed("AnimGroup", 3));
  Cursor c(in, 0, in.size(), path);
  EXPECT_EQ(c.u32_word(), 1u);
  const ReadError e = failure_of([&] { c.u32_word(); });
  EXPECT_EQ(e.code, read_error::kTruncated);
  EXPECT_EQ(e.severity, Diagnostic::Severity::kError);
  EXPECT_EQ(e.offset, 4u);
  EXPECT_EQ(e.path, "AnimList/AnimGroup[3]");
  EXPECT_EQ(e.message, "word needs 4 bytes, 2 left");
}

TEST(FormatByteIo, PathScopesPopWhenTheyEnd) {
  PathStack path;
  EXPECT_EQ(path.str(), "");
  {
    PathScope a(path, "ObjList");
    {
      PathScope b(path, format::indexed("Obj", 12));
      EXPECT_EQ(path.str(), "ObjList/Obj[12]");
    }
    EXPECT_EQ(path.str(), "ObjList");
  }
  EXPECT_EQ(path.str(), "");
}

TEST(FormatByteIo, TakeGivesASubCursorBoundedByItsBlock) {
  const ByteVec in = {0, 0, 0, 7, 0, 0, 0, 8, 0, 0, 0, 9};
  PathStack path;
  Cursor c(in, 0, in.size(), path);
  Cursor sub = c.take(4, "block");
  EXPECT_EQ(c.pos(), 4u);
  EXPECT_EQ(sub.pos(), 0u);
  EXPECT_EQ(sub.end(), 4u);
  EXPECT_EQ(sub.u32_word(), 7u);
  EXPECT_EQ(failure_of([&] { sub.u32_word(); }).offset, 4u);  // 8 lies outside the block
  EXPECT_EQ(c.u32_word(), 8u);
  EXPECT_EQ(failure_of([&] { c.take(8, "block"); }).message, "block needs 8 bytes, 4 left");
}

TEST(FormatByteIo, NeedRecordsCountsWithoutOverflow) {
  const ByteVec in(8, 0);
  PathStack path;
  Cursor c(in, 0, in.size(), path);
  c.need_records(2, 4, "RotateX");  // exactly fits
  // 0xffffffff × 16 would wrap in 32 bits; it must not fit.
  EXPECT_EQ(failure_of([&] { c.need_records(0xffffffffu, 16, "RotateX"); }).message,
            "RotateX: 4294967295 records of 16 bytes do not fit in the 8 bytes left");
}

TEST(FormatByteIo, PeekReadsInsideTheBlockOnly) {
  const ByteVec in = {0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3};
  PathStack path;
  Cursor c(in, 0, 8, path);
  c.u32_word();
  EXPECT_EQ(c.peek_u32(4), 2u);
  EXPECT_EQ(c.pos(), 4u);  // peeking does not move
  EXPECT_EQ(failure_of([&] { c.peek_u32(0); }).message, "word outside its block");  // behind
  EXPECT_EQ(failure_of([&] { c.peek_u32(8); }).offset, 8u);  // past the block's end
}

TEST(FormatByteIo, ByteWriterWritesBigEndian) {
  format::ByteWriter w;
  w.u32_word(0x01020304);
  w.f32(Float32(1.0f));
  w.size_word(300);
  w.bytes({0xee});
  EXPECT_EQ(w.size(), 13u);
  EXPECT_EQ(w.data(), (ByteVec{1, 2, 3, 4, 0x3f, 0x80, 0, 0, 0, 0, 0x01, 0x2c, 0xee}));
}

TEST(FormatByteIo, ReadErrorCodesAreTheSixOfIoHpp) {
  for (const char* code :
       {"too-large", "truncated", "file-size-mismatch", "bad-size", "not-niff", "unreadable"})
    EXPECT_TRUE(is_read_error_code(code)) << code;
  for (const char* code : {"bad-tag", "size-mismatch", "", "Truncated"})
    EXPECT_FALSE(is_read_error_code(code)) << code;
}

}  // namespace
}  // namespace niff2
