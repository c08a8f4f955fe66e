// read → validate_file, on arbitrary bytes. For every input the reader accepts, validate_file
// must run to the end (no crash, no exception, no sanitizer report) and every diagnostic must be
// well formed (diagnostic_check.hpp): a validator code from docs/validation.md with the severity
// SEMANTICS §8.17 gives it, a non-empty path and message, the file index passed in, and the
// offset of a field inside the input; the list sorted by offset. Anything else aborts.

#include <cstddef>
#include <cstdint>
#include <span>

#include "diagnostic_check.hpp"
#include "niff2/io.hpp"
#include "niff2/validate.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = niff2::read_file(std::span<const std::uint8_t>(data, size));
  if (!file) return 0;
  constexpr std::size_t kFileIndex = 3;
  const auto diagnostics = niff2::validate_file(*file, kFileIndex);
  niff2::fuzz::check_diagnostics("fuzz_read_validate", diagnostics, kFileIndex, size,
                                 /*validator=*/true);
  return 0;
}
