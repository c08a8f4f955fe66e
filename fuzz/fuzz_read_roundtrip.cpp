// read → validate → write → read, on arbitrary bytes. For every input the reader accepts:
//   0. validate_file() runs to the end (no crash, no exception, no sanitizer report);
//   1. write(read(b)) == b, byte for byte;
//   2. read(write(read(b))) == read(b) (File::operator==, floats by bit pattern);
//   3. after finalize_sizes(), the written model reads back equal to itself (offsets aside).
// Anything else aborts with a message on stderr. Rejected inputs must fail cleanly (ASan/UBSan
// watch the reader); the reader never throws.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <vector>

#include "generate.hpp"
#include "niff2/io.hpp"
#include "niff2/validate.hpp"

namespace {

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_read_roundtrip: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  auto first = niff2::read_file(input);
  if (!first) return 0;
  (void)niff2::validate_file(*first);

  const std::vector<std::uint8_t> written = niff2::write_file(*first);
  if (!std::equal(written.begin(), written.end(), input.begin(), input.end())) {
    const auto diff = std::mismatch(written.begin(), written.end(), input.begin(), input.end());
    std::fprintf(stderr,
                 "fuzz_read_roundtrip: input %zu bytes, written %zu, first difference at %zu\n",
                 size, written.size(), static_cast<std::size_t>(diff.first - written.begin()));
    fail("write(read(b)) != b");
  }
  auto second = niff2::read_file(written);
  if (!second) {
    std::fprintf(stderr, "fuzz_read_roundtrip: %s at %zu: %s\n", second.error().path.c_str(),
                 second.error().offset, second.error().message.c_str());
    fail("the written bytes do not read");
  }
  if (!(*second == *first)) fail("read(write(read(b))) != read(b)");

  niff2::File built = *first;
  niff2::finalize_sizes(built);
  niff2::content::clear_offsets(built);
  auto third = niff2::read_file(niff2::write_file(built));
  if (!third) {
    std::fprintf(stderr, "fuzz_read_roundtrip: %s at %zu: %s\n", third.error().path.c_str(),
                 third.error().offset, third.error().message.c_str());
    fail("a finalized model does not read back");
  }
  niff2::content::clear_offsets(*third);
  if (!(*third == built)) fail("a finalized model reads back different");
  return 0;
}
