// Big-endian words in and out. The reader side checks every access against the end of the
// block it is reading; a failure is thrown as ReadFailure and turned into a ReadError at the
// public boundary (read_file), so no exception escapes the API.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "niff2/file.hpp"
#include "niff2/io.hpp"

namespace niff2::format {

struct ReadFailure {
  ReadError error;
};

inline u32 load_be32(const std::uint8_t* p) {
  return (u32{p[0]} << 24) | (u32{p[1]} << 16) | (u32{p[2]} << 8) | u32{p[3]};
}

// "AnimGroup[3]": a path segment naming an element of a list or an array.
inline std::string indexed(std::string_view name, std::uint64_t index) {
  return std::string(name) + "[" + std::to_string(index) + "]";
}

// Where the reader is: a stack of path segments ("AnimList", "AnimGroup[3]", "RotateX[2]").
class PathStack {
 public:
  void push(std::string segment) { segments_.push_back(std::move(segment)); }
  void pop() { segments_.pop_back(); }
  std::string str() const;

 private:
  std::vector<std::string> segments_;
};

class PathScope {
 public:
  PathScope(PathStack& stack, std::string segment) : stack_(stack) {
    stack_.push(std::move(segment));
  }
  ~PathScope() { stack_.pop(); }
  PathScope(const PathScope&) = delete;
  PathScope& operator=(const PathScope&) = delete;

 private:
  PathStack& stack_;
};

// A bounds-checked cursor over [pos, end) of the input. Offsets are absolute in the input.
class Cursor {
 public:
  Cursor(std::span<const std::uint8_t> input, std::size_t begin, std::size_t end, PathStack& path)
      : input_(input), pos_(begin), end_(end), path_(path) {}

  std::size_t pos() const { return pos_; }
  std::size_t end() const { return end_; }
  std::size_t remaining() const { return end_ - pos_; }

  [[noreturn]] void fail(std::string_view code, std::size_t offset, std::string message) const;

  // Fail unless n more bytes are available; `what` names the structure for the message.
  void need(std::uint64_t n, const char* what) const;
  // Fail unless count records of record_size bytes fit in what is left.
  void need_records(std::uint64_t count, std::uint64_t record_size, const char* what) const;

  u32 u32_word();
  Float32 f32() { return Float32::from_bits(u32_word()); }
  Bytes bytes(std::size_t n);
  Bytes rest() { return bytes(remaining()); }
  // A sub-cursor over the next n bytes; this cursor moves past them.
  Cursor take(std::uint64_t n, const char* what);

  // A word at an absolute offset inside this cursor's block, without moving.
  u32 peek_u32(std::size_t offset) const;

  PathStack& path() const { return path_; }

 private:
  std::span<const std::uint8_t> input_;
  std::size_t pos_;
  std::size_t end_;
  PathStack& path_;
};

// Appends big-endian words.
class ByteWriter {
 public:
  void u32_word(u32 v) {
    out_.push_back(static_cast<std::uint8_t>(v >> 24));
    out_.push_back(static_cast<std::uint8_t>(v >> 16));
    out_.push_back(static_cast<std::uint8_t>(v >> 8));
    out_.push_back(static_cast<std::uint8_t>(v));
  }
  void f32(Float32 f) { u32_word(f.bits); }
  void bytes(const Bytes& b) { out_.insert(out_.end(), b.begin(), b.end()); }
  void size_word(std::size_t n) { u32_word(static_cast<u32>(n)); }
  std::size_t size() const { return out_.size(); }
  void reserve(std::size_t n) { out_.reserve(n); }
  Bytes& data() { return out_; }

 private:
  Bytes out_;
};

}  // namespace niff2::format
