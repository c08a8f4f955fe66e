// What every Diagnostic must satisfy (diagnostic.hpp, validate.hpp, docs/validation.md,
// SEMANTICS.md §8.17), shared by the fuzz targets that see diagnostics. A failure prints the
// diagnostic and aborts.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string_view>

#include "niff2/diagnostic.hpp"
#include "niff2/validate.hpp"

namespace niff2::fuzz {

// The warnings: SEMANTICS §8.17 and §8.25, and the validator's own (docs/validation.md).
inline bool is_warning_code(std::string_view code) {
  constexpr std::string_view kWarnings[] = {
      "constraint-slot-unused",
      "parent-conflict",
      "mixed-scale-modes",
      "one-joint-chain",
      "external-unresolved",
      "anim-group-header-size",
      "block-slack",
      "next-key-mismatch",
      "key-beyond-float-precision",
      "unknown-version",
      "bad-name",
  };
  return std::find(std::begin(kWarnings), std::end(kWarnings), code) != std::end(kWarnings);
}

// The validator's codes (docs/validation.md, "Codes").
inline bool is_validator_code(std::string_view code) {
  constexpr std::string_view kCodes[] = {
      "bad-tag",
      "bad-header-size",
      "anim-group-header-size",
      "size-mismatch",
      "list-size-mismatch",
      "list-order",
      "duplicate-list",
      "index-mismatch",
      "bad-block-size",
      "block-slack",
      "link-out-of-range",
      "keys-not-increasing",
      "next-key-mismatch",
      "bad-interpolation",
      "bad-rotation-order",
      "bad-anim-record",
      "channel-count-mismatch",
      "channel-conflict",
      "constraint-slot-unused",
      "constraint-target-missing",
      "constraint-target-out-of-range",
      "non-finite-value",
      "key-beyond-float-precision",
      "unknown-version",
      "bad-name",
  };
  return std::find(std::begin(kCodes), std::end(kCodes), code) != std::end(kCodes);
}

[[noreturn]] inline void diagnostic_failure(const char* target, const char* what,
                                            const Diagnostic& d) {
  std::fprintf(stderr, "%s: %s: %s %s file %zu offset %zu path \"%s\": %s\n", target, what,
               d.severity == Diagnostic::Severity::kWarning ? "warning" : "error", d.code.c_str(),
               d.file, d.offset, d.path.c_str(), d.message.c_str());
  std::abort();
}

// Every diagnostic of one file of `input_size` bytes, read from bytes (so offsets are real):
// code, path and message set, the severity that of its code, the file index, and an offset of
// a field inside the input. `validator`: the codes must be the validator's and sorted by offset.
inline void check_diagnostics(const char* target, std::span<const Diagnostic> diagnostics,
                              std::size_t file_index, std::size_t input_size, bool validator) {
  for (std::size_t i = 0; i < diagnostics.size(); ++i) {
    const Diagnostic& d = diagnostics[i];
    if (d.code.empty()) diagnostic_failure(target, "empty code", d);
    if (d.path.empty()) diagnostic_failure(target, "empty path", d);
    if (d.message.empty()) diagnostic_failure(target, "empty message", d);
    if (d.file != file_index) diagnostic_failure(target, "wrong file index", d);
    if (d.offset >= input_size) diagnostic_failure(target, "offset outside the input", d);
    const bool warning = d.severity == Diagnostic::Severity::kWarning;
    if (d.severity != Diagnostic::Severity::kWarning && d.severity != Diagnostic::Severity::kError)
      diagnostic_failure(target, "bad severity", d);
    if (warning != is_warning_code(d.code))
      diagnostic_failure(target, "severity does not match the code (SEMANTICS 8.17)", d);
    if (validator && !is_validator_code(d.code))
      diagnostic_failure(target, "not a validator code", d);
    if (validator && i > 0 && diagnostics[i - 1].offset > d.offset)
      diagnostic_failure(target, "not sorted by offset", d);
    // to_text must format any diagnostic.
    if (to_text(d, "fuzz.niff").empty()) diagnostic_failure(target, "empty to_text", d);
  }
}

}  // namespace niff2::fuzz
