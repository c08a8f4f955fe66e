// Shared helpers of the tests that run the fast engine (tests/crowd/, and tests/compile/'s
// long_segments_test.cpp): loading samples, the SEMANTICS §7 comparison of fast world
// matrices against reference::evaluate, and the ISA list.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "niff2/engine.hpp"
#include "niff2/io.hpp"
#include "niff2/isa.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"
#include "samples.hpp"
#include "tolerance.hpp"

namespace niff2::engine_test {

inline std::optional<File> load_file(const std::filesystem::path& path) {
  const auto bytes = read_bytes(path);
  if (!bytes) return std::nullopt;
  auto result = read_file(*bytes);
  if (!result) return std::nullopt;
  return std::move(*result);
}

// NIFF2_REQUIRE_SAMPLES=1 (set by .ci/run): a test that needs ../shared/samples fails without
// it instead of skipping, so a CI run without the real files is red, not silently green.
inline bool samples_required() {
  const char* value = std::getenv("NIFF2_REQUIRE_SAMPLES");
  return value != nullptr && std::string_view(value) == "1";
}

// The files of shared/samples (testlib::shared_files). With none, the calling test skips with a
// message, or fails when NIFF2_REQUIRE_SAMPLES=1. A macro because GTEST_SKIP and FAIL return
// from the test body.
#define NIFF2_SAMPLES_OR_SKIP(files)                                                       \
  do {                                                                                     \
    if (!(files).empty()) break;                                                           \
    if (::niff2::engine_test::samples_required())                                          \
      FAIL() << "no shared/samples folder, and NIFF2_REQUIRE_SAMPLES=1 requires it";       \
    GTEST_SKIP() << "no shared/samples folder (set NIFF2_SHARED_DIR): real files skipped"; \
  } while (false)

// The ISAs this CPU runs, by name ("scalar", "sse2", ...).
inline std::vector<std::string> isas() {
  std::vector<std::string> out;
  for (std::string_view s : supported_isa_names()) out.emplace_back(s);
  return out;
}

// Every record form (CompileOptions::records).
inline constexpr RecordForm kRecordForms[] = {RecordForm::kCubic, RecordForm::kKeys,
                                              RecordForm::kQuantisedKeys};
// "", "_keys", "_quantised": a form's suffix in test names.
inline std::string form_suffix(RecordForm form) {
  return form == RecordForm::kKeys            ? "_keys"
         : form == RecordForm::kQuantisedKeys ? "_quantised"
                                              : "";
}

// An ISA and a record form: the parameters of the differential tests, named "avx2",
// "avx2_keys" or "avx2_quantised".
struct Variant {
  std::string isa;
  RecordForm form = RecordForm::kCubic;
  CompileOptions options() const { return CompileOptions{form}; }
};
inline std::vector<Variant> variants() {
  std::vector<Variant> out;
  for (RecordForm form : kRecordForms)
    for (const std::string& isa : isas()) out.push_back({isa, form});
  return out;
}
inline std::string variant_name(const ::testing::TestParamInfo<Variant>& p) {
  return p.param.isa + form_suffix(p.param.form);
}

// The worst entry of a comparison, as a readable message.
struct Worst {
  double excess = 0;  // |fast − ref| / (1e-4·max(1, |ref|)); <= 1 passes
  std::string where;
};

// Compares fast world matrices (node_count·16 floats) with the reference poses.
inline void compare(const std::vector<reference::NodePose>& ref, const std::vector<float>& fast,
                    const std::string& what, Worst& worst) {
  for (std::size_t n = 0; n < ref.size(); ++n) {
    for (std::size_t k = 0; k < 16; ++k) {
      const double r = ref[n].world[k];
      const double f = fast[n * 16 + k];
      const double e = testlib::tolerance_excess(f, r);
      if (e > worst.excess) {
        std::ostringstream m;
        m << what << " node " << n << " entry " << k << ": fast " << f << " reference " << r;
        worst = {e, m.str()};
      }
    }
  }
}

// Fast vs reference for a scene at each frame (the same frame for every file, and looped).
inline Worst differential(const Scene& scene, const std::vector<double>& frames,
                          const std::string& isa = {}, const CompileOptions& options = {}) {
  const auto clip = compile(scene, options);
  Evaluator ev(clip, EvaluatorOptions{isa});
  std::vector<float> world(ev.world_floats());
  Worst worst;
  for (double t : frames) {
    ev.evaluate(t, world);
    compare(reference::evaluate(scene, t), world, "frame " + std::to_string(t), worst);
    ev.evaluate_looped(t, world);
    compare(reference::evaluate(scene, reference::looped_frames(scene, t)), world,
            "looped frame " + std::to_string(t), worst);
  }
  return worst;
}

// An Evaluator's matrices at every frame, plain then looped (evaluate, evaluate_looped), one
// frame after the other: what the ISA-equality tests compare bit for bit.
inline std::vector<float> evaluate_all(const std::shared_ptr<const CompiledClip>& clip,
                                       const EvaluatorOptions& options,
                                       const std::vector<double>& frames) {
  Evaluator ev(clip, options);
  std::vector<float> out, world(ev.world_floats());
  for (double t : frames) {
    ev.evaluate(t, world);
    out.insert(out.end(), world.begin(), world.end());
    ev.evaluate_looped(t, world);
    out.insert(out.end(), world.begin(), world.end());
  }
  return out;
}

// Frames that probe a clip: before the first key, keys, fractions, after the last key.
inline std::vector<double> probe_frames(const Scene& scene) {
  std::vector<double> out = {-7.5, -1, 0, 0.25, 0.5, 1, 1.5, 2.999, 3, 7.75, 10, 10.5, 12.125};
  for (std::size_t f = 0; f < scene.file_count(); ++f) {
    const ClipRange r = clip_range(scene.file(f));
    const double len = r.end - r.start;
    for (double x : {0.0, 0.1, 0.33, 0.5, 0.77, 0.999, 1.0}) out.push_back(r.start + x * len);
    out.push_back(r.end + 0.5);
    out.push_back(r.end + 100);
  }
  return out;
}

}  // namespace niff2::engine_test
