// A finding about a file or a scene: what is wrong (or suspicious), and where.
//
// Shared by the format validator (engine/format) and the Scene (engine/scene), and printed by
// `niff2 validate` as `<severity> <code> <file>:<offset> <path>: <message>`. Codes and
// severities are those of SEMANTICS.md (§8.17: a short list of warnings, every other code an
// error).
#pragma once

#include <cstddef>
#include <string>

#include "niff2/export.hpp"  // NIFF2_API: exported from a shared niff2 (docs/packaging.md)

namespace niff2 {

struct NIFF2_API Diagnostic {
  enum class Severity { kWarning, kError } severity;
  std::string code;     // e.g. "constraint-cycle", "parent-conflict"
  std::size_t file;     // index of the file in the scene (or in the validate command line)
  std::size_t offset;   // byte offset in that file of the element concerned (0 when built in code)
  std::string path;     // e.g. "AnimList/AnimGroup[3]" or "ObjList/Obj[2]"
  std::string message;  // human-readable detail
};

}  // namespace niff2
