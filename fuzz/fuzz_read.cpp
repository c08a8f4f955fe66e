// read_file alone, on arbitrary bytes. It must return a File or a ReadError and never crash,
// throw or trip ASan/UBSan. A ReadError must be well formed (io.hpp, docs/validation.md):
//   - its code is one of the five read_error codes (is_read_error_code);
//   - its offset lies in the input (0 <= offset <= size: a truncation is reported at the end);
//   - its message is not empty, and its path is not empty except for kTooLarge (the input limit
//     and out-of-memory are about the whole input, everything else names a structure);
//   - kNotNiff and kFileSizeMismatch are true of the bytes (header_tag != 0, file_size != size).
// The same input with ReadOptions::max_input_bytes = size - 1 must fail with kTooLarge at offset
// 0. Anything else aborts with a message on stderr.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>

#include "niff2/io.hpp"

namespace {

[[noreturn]] void fail(const char* what, const niff2::ReadError& e) {
  std::fprintf(stderr, "fuzz_read: %s (code %s, offset %zu, path \"%s\", message \"%s\")\n", what,
               e.code.c_str(), e.offset, e.path.c_str(), e.message.c_str());
  std::abort();
}

niff2::u32 be32(std::span<const std::uint8_t> in, std::size_t at) {
  return (niff2::u32{in[at]} << 24) | (niff2::u32{in[at + 1]} << 16) |
         (niff2::u32{in[at + 2]} << 8) | niff2::u32{in[at + 3]};
}

void check_error(const niff2::ReadError& e, std::span<const std::uint8_t> in) {
  if (!niff2::is_read_error_code(e.code)) fail("unknown error code", e);
  if (e.offset > in.size()) fail("offset past the end of the input", e);
  if (e.message.empty()) fail("empty message", e);
  if (e.path.empty() && e.code != niff2::read_error::kTooLarge) fail("empty path", e);
  if (e.code == niff2::read_error::kNotNiff && (in.size() < 12 || be32(in, 8) == 0))
    fail("not-niff for a header_tag of 0", e);
  if (e.code == niff2::read_error::kFileSizeMismatch && (in.size() < 8 || be32(in, 4) == in.size()))
    fail("file-size-mismatch for a right file_size", e);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  const auto result = niff2::read_file(input);
  if (!result) check_error(result.error(), input);

  if (size > 0) {
    niff2::ReadOptions small;
    small.max_input_bytes = size - 1;
    const auto limited = niff2::read_file(input, small);
    if (limited) {
      std::fprintf(stderr, "fuzz_read: %zu bytes read with max_input_bytes %zu\n", size, size - 1);
      std::abort();
    }
    check_error(limited.error(), input);
    if (limited.error().code != niff2::read_error::kTooLarge || limited.error().offset != 0)
      fail("an input over max_input_bytes is not too-large at 0", limited.error());
  }
  return 0;
}
