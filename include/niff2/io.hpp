// Reading and writing NIFF bytes.
//
//   auto result = niff2::read_file(bytes);
//   if (!result) report(result.error());        // a Diagnostic: code, byte offset, path, message
//   niff2::File& file = *result;
//   std::vector<std::uint8_t> out = niff2::write_file(file);   // == bytes
//
// The reader never throws, never reads past the span, and never allocates more than a small
// constant times the input size: a count is checked against the bytes left before anything is
// reserved.
//
//   auto result = niff2::read_file("walk.nif");  // from disk, size checked before reading
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "niff2/diagnostic.hpp"
#include "niff2/file.hpp"

#include "niff2/export.hpp"  // NIFF2_API: exported from a shared niff2 (docs/packaging.md)

namespace niff2 {

// Why read_file (or a checked write) failed: a Diagnostic of severity error whose offset is the
// byte offset in the input where the problem was found, whose path names the structure (e.g.
// "AnimList/AnimGroup[3]/RotateX[2]"), and whose code is one of read_error below.
using ReadError = Diagnostic;

namespace read_error {
inline constexpr std::string_view kTooLarge = "too-large";  // input over max_input_bytes
// A structure runs past the end of the input or of its enclosing block.
inline constexpr std::string_view kTruncated = "truncated";
// FileHeader.file_size differs from the input length.
inline constexpr std::string_view kFileSizeMismatch = "file-size-mismatch";
// A size field is smaller than its structure or not a multiple of 4.
inline constexpr std::string_view kBadSize = "bad-size";
// The input does not start with a NIFF FileHeader.
inline constexpr std::string_view kNotNiff = "not-niff";
// The file cannot be opened or read (missing, a directory, no permission).
inline constexpr std::string_view kUnreadable = "unreadable";
}  // namespace read_error
// One of the read_error codes.
NIFF2_API bool is_read_error_code(std::string_view code);

// Either a value or a ReadError.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}          // NOLINT: implicit by design
  Result(ReadError error) : v_(std::move(error)) {}  // NOLINT
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() { return std::get<0>(v_); }
  const T& value() const { return std::get<0>(v_); }
  T& operator*() { return value(); }
  const T& operator*() const { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  const ReadError& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, ReadError> v_;
};

struct NIFF2_API ReadOptions {
  std::size_t max_input_bytes = std::size_t{1} << 30;  // 1 GiB
};

NIFF2_API Result<File> read_file(std::span<const std::uint8_t> bytes,
                                 const ReadOptions& options = {});

// The bytes of a file on disk, with the size limit checked before they are read: a regular file
// larger than options.max_input_bytes is refused from its size alone; anything else (a pipe, a
// device such as /dev/zero) is read until the limit is passed by one byte, then refused. Errors
// have offset 0 and an empty path: read_error::kTooLarge over the limit, read_error::kUnreadable
// when the file cannot be opened or read (the message gives the system's reason, e.g. "No such file
// or directory").
NIFF2_API Result<std::vector<std::uint8_t>> read_bytes(const std::filesystem::path& path,
                                                       const ReadOptions& options = {});
// read_bytes, then read_file on the bytes.
NIFF2_API Result<File> read_file(const std::filesystem::path& path,
                                 const ReadOptions& options = {});

struct NIFF2_API WriteOptions {
  // Every size word of the format is 32 bits (the FileHeader's file_size among them): a file
  // longer than this cannot be described. A smaller limit refuses smaller files.
  std::size_t max_output_bytes = 0xffffffffu;
};

// Serialise a model, or refuse it: error too-large (offset 0, path "FileHeader") when the file
// would be longer than options.max_output_bytes, checked before anything is written.
NIFF2_API Result<std::vector<std::uint8_t>> try_write_file(const File& file,
                                                           const WriteOptions& options = {});

// Serialise a model that fits the format (any model the reader produced does: the output equals
// the input byte for byte). One that does not is refused with std::length_error, never written
// with truncated size words; use try_write_file for a model built from untrusted sizes.
NIFF2_API std::vector<std::uint8_t> write_file(const File& file);

// Recompute every descriptive word that a model built in code leaves to the library: element
// size words, header-size words (standard values), this_*_index = position, and the FileHeader's
// *_num_byte fields (0 for a list the file does not contain).
NIFF2_API void finalize_sizes(File& file);

// The size in bytes each list of the file will occupy when written.
NIFF2_API std::size_t written_size(const List& list);

}  // namespace niff2
