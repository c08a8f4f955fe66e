// The format validator: every rule about the bytes of one file (docs/validation.md lists them).
//
//   auto result = niff2::read_file(bytes);
//   for (const niff2::Diagnostic& d : niff2::validate_file(*result, 0))
//     std::cout << niff2::to_text(d, "walk.nif") << '\n';
//
// It judges what the reader keeps "as read" (tags, this_*_index, header-size and element size
// words, the FileHeader's *_num_byte fields, list order) and what the bytes mean for the
// evaluator (key order, interpolation types, rotation orders, channel bits, constraint slots,
// links, NIFF 1.0 records, names). Codes and severities follow evaluation-rules.md §8.17; the codes
// of a whole scene (hierarchy-cycle, constraint-cycle, external-unresolved, parent-conflict,
// mixed-scale-modes, one-joint-chain, broken-chain, rotation-constraint-conflict) belong to
// niff2::Scene and are not reported here.
//
// Offsets are absolute byte offsets of the field concerned, from the `offset` each model element
// carries; for an element built in code (offset 0) they are 0. FileHeader fields always carry
// their real offsets.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "niff2/diagnostic.hpp"
#include "niff2/file.hpp"

#include "niff2/export.hpp"  // NIFF2_API: exported from a shared niff2 (docs/packaging.md)

namespace niff2 {

// Key frames above this (2^24) are past where a float holds every integer frame. The fast engine
// keeps frame numbers in float, so near such keys its result can differ from the reference
// engine's, which is the one to trust; validate_file warns (key-beyond-float-precision).
inline constexpr u32 kLargestExactFloatFrame = 1u << 24;

// True when any key of any AnimGroup (a NIFF 2.0 key or a NIFF 1.0 KEY record) is above
// kLargestExactFloatFrame.
NIFF2_API bool has_keys_beyond_float_precision(const File& file);

// Every format-level diagnostic of `file`, sorted by offset (ties keep the order of the checks).
// Each Diagnostic's `file` is `file_index`. Never throws on any model the reader produces.
NIFF2_API std::vector<Diagnostic> validate_file(const File& file, std::size_t file_index = 0);

}  // namespace niff2
