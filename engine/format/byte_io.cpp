#include "format/byte_io.hpp"

#include <string>

namespace niff2::format {

std::string PathStack::str() const {
  std::string s;
  for (const auto& seg : segments_) {
    if (!s.empty()) s += '/';
    s += seg;
  }
  return s;
}

void Cursor::fail(std::string_view code, std::size_t offset, std::string message) const {
  throw ReadFailure{ReadError{Diagnostic::Severity::kError, std::string(code), 0, offset,
                              path_.str(), std::move(message)}};
}

void Cursor::need(std::uint64_t n, const char* what) const {
  if (n > remaining()) {
    fail(read_error::kTruncated, pos_,
         std::string(what) + " needs " + std::to_string(n) + " bytes, " +
             std::to_string(remaining()) + " left");
  }
}

void Cursor::need_records(std::uint64_t count, std::uint64_t record_size, const char* what) const {
  // count < 2^32 and record_size is small, so the product fits in 64 bits.
  if (count * record_size > remaining()) {
    fail(read_error::kTruncated, pos_,
         std::string(what) + ": " + std::to_string(count) + " records of " +
             std::to_string(record_size) + " bytes do not fit in the " +
             std::to_string(remaining()) + " bytes left");
  }
}

u32 Cursor::u32_word() {
  need(4, "word");
  const u32 v = load_be32(input_.data() + pos_);
  pos_ += 4;
  return v;
}

Bytes Cursor::bytes(std::size_t n) {
  need(n, "bytes");
  Bytes b(input_.begin() + static_cast<std::ptrdiff_t>(pos_),
          input_.begin() + static_cast<std::ptrdiff_t>(pos_ + n));
  pos_ += n;
  return b;
}

Cursor Cursor::take(std::uint64_t n, const char* what) {
  need(n, what);
  Cursor sub(input_, pos_, pos_ + static_cast<std::size_t>(n), path_);
  pos_ += static_cast<std::size_t>(n);
  return sub;
}

u32 Cursor::peek_u32(std::size_t offset) const {
  if (offset < pos_ || offset + 4 > end_) {
    fail(read_error::kTruncated, offset, "word outside its block");
  }
  return load_be32(input_.data() + offset);
}

}  // namespace niff2::format

namespace niff2 {

bool is_read_error_code(std::string_view code) {
  for (std::string_view known :
       {read_error::kTooLarge, read_error::kTruncated, read_error::kFileSizeMismatch,
        read_error::kBadSize, read_error::kNotNiff, read_error::kUnreadable})
    if (code == known) return true;
  return false;
}

}  // namespace niff2
