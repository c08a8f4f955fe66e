// glTF import from memory, on arbitrary bytes (.glb when they start with "glTF", else .gltf
// JSON text), through gltf::import_memory, which never opens a file (external buffer URIs are
// errors; images are never decoded). The rotation and scale modes come from the input size, so
// both modes of each are exercised; max_world_samples and samples_per_frame are small to keep
// an input fast. For every input:
//   1. the import returns (no crash, no escaping exception, no sanitizer report);
//   2. the report is well formed: every issue has a code and a message; without a File it holds
//      an error; world_samples <= 2 · max_world_samples (gltf_import.hpp); to_text works;
//   3. a File writes, reads back (read(write(f)) == f, offsets aside), and the read-back file's
//      validate_file and Scene diagnostics are each in the report (an error as "invalid-output",
//      a warning as "output-warning", message "<code>: ...") — clean, or its errors reported.
// Anything else aborts with a message on stderr. With NIFF2_FUZZ_VERBOSE set, each input prints
// its import report.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include "generate.hpp"
#include "niff2/gltf_import.hpp"
#include "niff2/io.hpp"
#include "niff2/scene.hpp"
#include "niff2/validate.hpp"

namespace {

using niff2::gltf::Issue;

[[noreturn]] void fail(const char* what, const std::string& detail = {}) {
  std::fprintf(stderr, "fuzz_import_gltf: %s%s%s\n", what, detail.empty() ? "" : ": ",
               detail.c_str());
  std::abort();
}

bool reported(const niff2::gltf::ImportReport& report, const niff2::Diagnostic& d) {
  const bool error = d.severity == niff2::Diagnostic::Severity::kError;
  const std::string prefix = d.code + ": ";
  return std::any_of(report.issues.begin(), report.issues.end(), [&](const Issue& i) {
    return i.severity == (error ? Issue::Severity::kError : Issue::Severity::kWarning) &&
           i.code == (error ? "invalid-output" : "output-warning") &&
           i.message.compare(0, prefix.size(), prefix) == 0;
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  niff2::gltf::ImportOptions options;
  options.rotation =
      (size & 1) ? niff2::gltf::RotationMode::kEuler : niff2::gltf::RotationMode::kOrientationXY;
  options.scale = (size & 2) ? niff2::gltf::ScaleMode::kUnique : niff2::gltf::ScaleMode::kClassical;
  options.samples_per_frame = 2;
  options.max_world_samples = 8;
  // Import time grows with a clip's frames; longer clips are frame-range errors (still checked).
  options.max_frame = 4096;
  const auto result =
      niff2::gltf::import_memory(std::span<const std::uint8_t>(data, size), options);
  const auto& report = result.report;

  for (const Issue& i : report.issues) {
    if (i.code.empty()) fail("an issue without a code", to_text(i));
    if (i.message.empty()) fail("an issue without a message", to_text(i));
  }
  if (!result.file && !report.has_errors()) fail("no file and no error");
  if (report.world_samples > 2 * options.max_world_samples)
    fail("more world samples than max_world_samples allows", std::to_string(report.world_samples));
  const std::string text = niff2::gltf::to_text(report);
  static const bool verbose = std::getenv("NIFF2_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "fuzz_import_gltf: %s\n", text.c_str());
  if (!result.file) return 0;

  const std::vector<std::uint8_t> bytes = niff2::write_file(*result.file);
  auto back = niff2::read_file(bytes);
  if (!back)
    fail("the imported file does not read back", back.error().path + ": " + back.error().message);
  niff2::File copy = *back;
  niff2::content::clear_offsets(copy);
  if (!(copy == *result.file)) fail("the imported file reads back different");

  for (const niff2::Diagnostic& d : niff2::validate_file(*back))
    if (!reported(report, d))
      fail("a validate_file diagnostic is not in the report", to_text(d, "import.niff"));
  const niff2::Scene scene(*back, "import.niff");
  for (const niff2::Diagnostic& d : scene.diagnostics())
    if (!reported(report, d))
      fail("a Scene diagnostic is not in the report", to_text(d, "import.niff"));
  return 0;
}
