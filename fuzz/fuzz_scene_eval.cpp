// read → Scene → reference evaluation at a few frames, on arbitrary bytes. For every input the
// reader accepts, building the Scene and evaluating it must not crash (ASan/UBSan watch), and
// when every animation float of the file is finite and moderate (|x| ≤ 1e4, so double
// arithmetic cannot overflow), every output number must be finite: a NaN or infinity from
// finite inputs aborts.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <variant>

#include "niff2/io.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"

namespace {

bool moderate(float x) {
  return std::isfinite(x) && std::fabs(x) <= 1e4f;
}

template <std::size_t N>
bool moderate_keys(const std::vector<niff2::Key<N>>& keys) {
  for (const auto& k : keys) {
    for (float v : k.value)
      if (!moderate(v)) return false;
    for (float d : k.differential)
      if (!moderate(d)) return false;
  }
  return true;
}

bool moderate_transform(const niff2::AnimTransform& t) {
  for (const auto* v : {&t.translate, &t.rotate, &t.scale})
    for (float x : *v)
      if (!moderate(x)) return false;
  return true;
}

// True when every float the evaluator reads is finite and moderate.
bool well_conditioned(const niff2::File& file) {
  if (const auto* anims = file.anims()) {
    for (const auto& g : anims->elements) {
      for (const auto& r : g.records) {
        if (const auto* t = std::get_if<niff2::AnimTransform>(&r.body);
            t && !moderate_transform(*t))
          return false;
        if (const auto* k = std::get_if<niff2::AnimKeyBody>(&r.body);
            k && !moderate_transform(k->transform))
          return false;
      }
      if (!g.channels) continue;
      const auto& c = *g.channels;
      if (!moderate_keys(c.rotate_axis) || !moderate_keys(c.rotate_x) ||
          !moderate_keys(c.rotate_y) || !moderate_keys(c.rotate_z) ||
          !moderate_keys(c.orientation_xy) || !moderate_keys(c.translation) ||
          !moderate_keys(c.unique_scale) || !moderate_keys(c.classical_scale))
        return false;
    }
  }
  if (const auto* joints = file.joints()) {
    for (const auto& j : joints->elements) {
      if (!moderate(j.length)) return false;
      for (float x : j.resplane_axis)
        if (!moderate(x)) return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto file = niff2::read_file(std::span<const std::uint8_t>(data, size));
  if (!file) return 0;
  const niff2::Scene scene(*file, "fuzz.niff");
  const bool check_finite = well_conditioned(*file);
  const niff2::ClipRange range = niff2::clip_range(*file);
  const double frames[] = {
      -1.0, 0.0, 0.5, range.start + 0.25 * (range.end - range.start), range.end, range.end + 3.5};
  for (double frame : frames) {
    const auto poses = niff2::reference::evaluate(scene, frame);
    if (poses.size() != scene.nodes().size()) {
      std::fprintf(stderr, "fuzz_scene_eval: %zu poses for %zu nodes\n", poses.size(),
                   scene.nodes().size());
      std::abort();
    }
    if (!check_finite) continue;
    for (std::size_t n = 0; n < poses.size(); ++n) {
      for (double x : poses[n].world) {
        if (!std::isfinite(x)) {
          std::fprintf(stderr, "fuzz_scene_eval: node %zu not finite at frame %g\n", n, frame);
          std::abort();
        }
      }
    }
  }
  return 0;
}
