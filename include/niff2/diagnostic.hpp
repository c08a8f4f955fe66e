// A finding about a file or a scene: what is wrong (or suspicious, or worth knowing), and where.
//
// The one finding type of the library: the format validator (engine/format) and the Scene
// (engine/scene) report Diagnostics, read_file's error is one (io.hpp: ReadError), so is a glTF
// importer's finding (gltf_import.hpp: gltf::Issue), and the text form below is the one
// `niff2 validate` prints:
//
//   <severity> <code> <file>:<0xoffset> <path>: <message>
//
// Codes and severities are those of evaluation-rules.md (§8.17: a short list of warnings, every
// other code an error); kInfo is for tools that report what they did (an importer renaming a node).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "niff2/export.hpp"  // NIFF2_API: exported from a shared niff2 (docs/packaging.md)

namespace niff2 {

struct NIFF2_API Diagnostic {
  enum class Severity { kInfo, kWarning, kError };
  Severity severity = Severity::kError;
  std::string code;        // e.g. "constraint-cycle", "parent-conflict", "truncated"
  std::size_t file = 0;    // index of the file in the scene (or in the validate command line)
  std::size_t offset = 0;  // byte offset in that file of the field concerned (0: built in code)
  std::string path;        // e.g. "AnimList/AnimGroup[3]" or "ObjList/Obj[2]"
  std::string message;     // human-readable detail
};

// "error" / "warning" / "info".
NIFF2_API std::string_view severity_name(Diagnostic::Severity severity);

// The text form of shared/spec/CLI.md:
// `<severity> <code> <file>:<0xoffset> <path>: <message>`.
NIFF2_API std::string to_text(const Diagnostic& d, std::string_view file_name);

// The form for a finding with no byte offset (a path into a source that is not NIFF bytes, such
// as a glTF JSON path): `<severity> <code> <path>: <message>`, the path `-` when empty.
NIFF2_API std::string to_text(const Diagnostic& d);

// The pieces of those forms, for messages that quote words and offsets the same way.
NIFF2_API std::string hex_word(std::uint32_t word);    // "0x0000002a": a 32-bit word
NIFF2_API std::string hex_offset(std::size_t offset);  // "0x2a": a byte offset

// The absolute offset of a field `delta` bytes into a block read at `block`; 0 for a block built
// in code (block offset 0), so that a model built in code reports every offset as 0.
NIFF2_API std::size_t field_offset(std::size_t block, std::size_t delta);

}  // namespace niff2
