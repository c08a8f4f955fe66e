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
//      a warning as "output-warning", message "<code>: ...") — clean, or its errors reported;
//   4. a max_world_error that is not finite comes with a non-finite-error; a finite one is an
//      error an independent evaluation finds: the glTF as the importer's loader decodes it
//      (detail::load_source; the channels the import took, which the report lists), evaluated
//      by the tests' glTF-spec evaluator (tests/import/import_gltf_support.hpp, which shares no
//      line with the importer's sampling or matrix stack), against reference::evaluate on the
//      read-back file. At the frame the report names, that evaluation's largest 3×4 entry
//      difference equals max_world_error; at the clip's first and last frame (always among the
//      world check's frames) it is at most max_world_error. Both within a slack:
//      1e-6·max(1, |entry|) for the two evaluators' rounding, plus how far the independent
//      evaluation moves within 1e-4 frames (the importer snaps key times that close to an
//      integer frame; gltf_curves.hpp). An entry that is not finite on either side is an
//      infinite error, as in the importer's world check.
// Anything else aborts with a message on stderr. With NIFF2_FUZZ_VERBOSE set, each input prints
// its import report.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "generate.hpp"
#include "gltf_source.hpp"
#include "import_gltf_support.hpp"
#include "niff2/gltf_import.hpp"
#include "niff2/io.hpp"
#include "niff2/reference.hpp"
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

// The glTF nodes and samplers of `src` in the tests' evaluator's form (times in seconds, tangents
// per second, CUBICSPLINE outputs as [in-tangent, value, out-tangent] per key).
struct SpecModel {
  std::vector<niff2::gltf_test::Node> nodes;
  std::vector<std::unique_ptr<niff2::gltf_test::Sampler>> samplers;
};

// Only the channels the import took (`imported`: their indices in animations[a].channels, from
// the report's channels): one it left at its rest value is a reported error (frame-range,
// value-range), and the world check measures the import against the glTF without it.
SpecModel spec_model(const niff2::gltf::detail::SourceModel& src,
                     const std::vector<std::size_t>& imported) {
  using niff2::gltf::detail::Interp;
  SpecModel m;
  for (const auto& n : src.nodes) {
    niff2::gltf_test::Node node;
    node.name = n.name;
    node.t = n.translation;
    node.r = n.rotation;
    node.s = n.scale;
    node.parent = n.parent;
    node.children = n.children;
    m.nodes.push_back(node);
  }
  for (const auto& c : src.channels) {
    if (std::find(imported.begin(), imported.end(), c.gltf_channel) == imported.end()) continue;
    auto s = std::make_unique<niff2::gltf_test::Sampler>();
    const auto& curve = c.curve;
    s->interpolation = curve.interp == Interp::kStep     ? "STEP"
                       : curve.interp == Interp::kLinear ? "LINEAR"
                                                         : "CUBICSPLINE";
    s->width = curve.width;
    const auto w = static_cast<std::size_t>(curve.width);
    for (std::size_t k = 0; k < curve.count(); ++k) {
      s->times.push_back(static_cast<float>(curve.times[k]));
      for (int part = 0; part < (curve.interp == Interp::kCubic ? 3 : 1); ++part) {
        const std::vector<double>& from = curve.interp != Interp::kCubic ? curve.values
                                          : part == 0                    ? curve.in_tangents
                                          : part == 1                    ? curve.values
                                                                         : curve.out_tangents;
        for (std::size_t i = 0; i < w; ++i)
          s->output.push_back(static_cast<float>(from[k * w + i]));
      }
    }
    if (c.node >= 0 && static_cast<std::size_t>(c.node) < m.nodes.size())
      m.nodes[static_cast<std::size_t>(c.node)].anim[static_cast<int>(c.path)] = s.get();
    m.samplers.push_back(std::move(s));
  }
  return m;
}

// World matrices of every node at `seconds` (parents memoised).
std::vector<niff2::gltf_test::Mat4> spec_world(const SpecModel& m, double seconds) {
  std::vector<std::optional<niff2::gltf_test::Mat4>> memo(m.nodes.size());
  auto world = [&](auto& self, std::size_t i) -> niff2::gltf_test::Mat4 {
    if (memo[i]) return *memo[i];
    const auto local = niff2::gltf_test::local_matrix(m.nodes[i], seconds);
    const int p = m.nodes[i].parent;
    memo[i] = p < 0 ? local : niff2::gltf_test::mul(self(self, static_cast<std::size_t>(p)), local);
    return *memo[i];
  };
  std::vector<niff2::gltf_test::Mat4> out;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) out.push_back(world(world, i));
  return out;
}

// Check 4 at `frame`: the largest entry difference, and the slack that comparison allows.
struct WorldDifference {
  double error = 0, slack = 0;
};
WorldDifference world_difference(const niff2::Scene& scene, const SpecModel& m, double fps,
                                 double frame) {
  const auto pose = niff2::reference::evaluate(scene, frame);
  const auto at = spec_world(m, frame / fps);
  const auto before = spec_world(m, (frame - 1e-4) / fps);
  const auto after = spec_world(m, (frame + 1e-4) / fps);
  WorldDifference d;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const niff2::NodeId id = scene.find({0, niff2::NodeList::kObj, static_cast<niff2::u32>(i)});
    if (id == niff2::kNoNode) continue;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 3; ++r) {
        const auto k = static_cast<std::size_t>(c * 4 + r);
        const double want = at[i][k];
        // As the importer's world check: a matrix that is not finite has an infinite error
        // (std::max alone would drop a NaN).
        const double got = pose[id].world[k];
        d.error = std::max(d.error, std::isfinite(got) && std::isfinite(want)
                                        ? std::abs(got - want)
                                        : std::numeric_limits<double>::infinity());
        d.slack = std::max({d.slack, 1e-6 * std::max(1.0, std::abs(want)),
                            std::abs(before[i][k] - want), std::abs(after[i][k] - want)});
      }
  }
  return d;
}

void check_world_error(const std::uint8_t* data, std::size_t size,
                       const niff2::gltf::ImportOptions& options,
                       const niff2::gltf::ImportReport& report, const niff2::File& back) {
  if (report.world_samples == 0) return;
  if (!std::isfinite(report.max_world_error)) {  // measures nothing: it must be an error
    if (!std::any_of(report.issues.begin(), report.issues.end(), [](const Issue& i) {
          return i.code == "non-finite-error" && i.severity == Issue::Severity::kError;
        }))
      fail("a world error that is not finite without a non-finite-error",
           std::to_string(report.max_world_error));
    return;
  }
  std::vector<Issue> ignored;
  const auto src = niff2::gltf::detail::load_source(std::span<const std::uint8_t>(data, size),
                                                    std::nullopt, options, ignored);
  if (!src.ok) fail("the importer's loader fails on an input it imported");
  std::vector<std::size_t> imported;
  for (const auto& c : report.channels) imported.push_back(c.gltf_channel);
  const SpecModel m = spec_model(src, imported);
  const niff2::Scene scene(back, "import.niff");
  const auto worst = world_difference(scene, m, report.fps, report.world_error_frame);
  if (!(std::abs(worst.error - report.max_world_error) <= worst.slack + 1e-6 * worst.error))
    fail("max_world_error is not the error at its frame",
         "reported " + std::to_string(report.max_world_error) + ", evaluated " +
             std::to_string(worst.error) + " at frame " + std::to_string(report.world_error_frame));
  for (double frame : {report.first_frame, report.last_frame}) {
    const auto d = world_difference(scene, m, report.fps, frame);
    if (!(d.error <= report.max_world_error + d.slack))
      fail("a world error above max_world_error at the end of the clip",
           "reported " + std::to_string(report.max_world_error) + ", evaluated " +
               std::to_string(d.error) + " at frame " + std::to_string(frame));
  }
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
  check_world_error(data, size, options, report, *back);
  return 0;
}
