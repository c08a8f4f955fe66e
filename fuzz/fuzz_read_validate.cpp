// read → validate_file, on arbitrary bytes. For every input the reader accepts, validate_file
// must run to the end (no crash, no exception, no sanitizer report) and every diagnostic must be
// well formed (diagnostic_check.hpp): a validator code from docs/validation.md with the severity
// SEMANTICS §8.17 gives it, a non-empty path and message, the file index passed in, and the
// offset of a field inside the input; the list sorted by offset.
//
// Then the assumption `niff2 validate` rests on (niff2::is_scene_only_code,
// include/niff2/scene.hpp): of a one-file Scene's diagnostics it reports only the eight codes the
// Scene owns, because every other one repeats a validate_file diagnostic. So every Scene diagnostic
// with another code must have a validate_file diagnostic of the same code and path (the offsets may
// name different words of one field: a constraint slot's kind word or its index word). Anything
// else aborts.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string_view>

#include "diagnostic_check.hpp"
#include "niff2/io.hpp"
#include "niff2/scene.hpp"
#include "niff2/validate.hpp"

namespace {}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = niff2::read_file(std::span<const std::uint8_t>(data, size));
  if (!file) return 0;
  constexpr std::size_t kFileIndex = 3;
  const auto diagnostics = niff2::validate_file(*file, kFileIndex);
  niff2::fuzz::check_diagnostics("fuzz_read_validate", diagnostics, kFileIndex, size,
                                 /*validator=*/true);

  const niff2::Scene scene(*file, "fuzz.niff");
  for (const niff2::Diagnostic& d : scene.diagnostics()) {
    if (niff2::is_scene_only_code(d.code)) continue;
    const bool repeated =
        std::any_of(diagnostics.begin(), diagnostics.end(), [&](const niff2::Diagnostic& v) {
          return v.code == d.code && v.path == d.path && v.offset == d.offset;
        });
    if (!repeated) {
      std::fprintf(stderr,
                   "fuzz_read_validate: Scene diagnostic %s at 0x%zx (%s: %s) is not among "
                   "validate_file's, so niff2 validate drops it\n",
                   d.code.c_str(), static_cast<std::size_t>(d.offset), d.path.c_str(),
                   d.message.c_str());
      std::abort();
    }
  }
  return 0;
}
