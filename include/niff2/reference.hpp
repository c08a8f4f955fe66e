// The reference evaluator: SEMANTICS.md read line by line, in double precision.
//
//   niff2::Scene scene(file, "walk.niff");
//   std::vector<niff2::reference::NodePose> pose = niff2::reference::evaluate(scene, 12.5);
//   pose[id].world  // node id's world matrix, column-major
//
// evaluate() is a pure function of (scene, frame): nothing is kept between calls. It is slow and
// obviously right; every fast path is tested against it.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "niff2/file.hpp"
#include "niff2/scene.hpp"

#include "niff2/export.hpp"  // NIFF2_API: exported from a shared niff2 (docs/packaging.md)

namespace niff2 {

// §7: a file's clip range [start, end] in frames.
struct NIFF2_API ClipRange {
  double start = 0;
  double end = 0;
  friend bool operator==(const ClipRange&, const ClipRange&) = default;
};
// [min key, max key] over every key array of every AnimGroup (absent and Joint channels
// included), every NIFF 1.0 KEY record, and frames 0 … anim_num−1 of every FULL group;
// [0, 0] when there is none.
NIFF2_API ClipRange clip_range(const File& file);
// Looped playback: start + ((t − start) mod (end − start)) when end > start, else t.
NIFF2_API double wrap_time(double t, ClipRange range);

namespace reference {

// One node's final world state (§3, §4, §6).
struct NIFF2_API NodePose {
  std::array<double, 16> world{};           // W, column-major: world[col * 4 + row]
  std::array<double, 3> position{};         // p (the translation column of W)
  std::array<double, 9> rotation{};         // Q, pure world rotation, column-major 3×3
  std::array<double, 9> linear{};           // L, rotation and classical scale, column-major 3×3
  std::array<double, 3> unique_scale{};     // σ
  std::array<double, 3> classical_scale{};  // κ
};

// Every node of the scene (indexed by NodeId, i.e. in Scene::nodes() order) at one frame.
NIFF2_API std::vector<NodePose> evaluate(const Scene& scene, double frame);
// The same with a frame per file (file_frames.size() == scene.file_count()), e.g. looped
// playback where each file wraps into its own clip range.
NIFF2_API std::vector<NodePose> evaluate(const Scene& scene, std::span<const double> file_frames);
// The frame of each file for looped playback of `frame` (wrap_time with the file's clip range).
NIFF2_API std::vector<double> looped_frames(const Scene& scene, double frame);

}  // namespace reference
}  // namespace niff2
