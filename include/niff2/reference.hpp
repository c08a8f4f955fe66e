// The reference evaluator: docs/evaluation-rules.md (the shared SEMANTICS.md) read line by line, in
// double precision.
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

#include "niff2/clip_range.hpp"  // ClipRange, clip_range, wrap_time (§7)
#include "niff2/file.hpp"
#include "niff2/scene.hpp"

#include "niff2/export.hpp"  // NIFF2_API: exported from a shared niff2 (docs/packaging.md)

namespace niff2 {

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
// One layer of a blend (docs/blending.md): a scene of the rig, its frame per file
// (file_frames.size() == scene->file_count()), its weight w (finite, >= 0) and its mask, a weight
// m in [0, 1] per node in Scene::nodes() order (empty: 1 at every node). The layers' scenes must
// be the same rig (the fast engine compares their compiled Layouts; here the node and file counts
// are checked).
// An additive layer (rule 7) also has its reference frame per file: the layer then adds, at
// weight W, its difference from its own values there to the blend of the other layers. Layer 0
// cannot be additive.
struct NIFF2_API BlendLayer {
  const Scene* scene = nullptr;
  std::span<const double> file_frames;
  double weight = 1;
  std::span<const float> mask;
  std::span<const double> reference_frames{};  // empty: blended (rules 3 to 6); else additive
};
// Every node with its local values blended over the layers (docs/blending.md): at node v, layer
// k weighs W_k = w_k · m_k(v); t and both scales are the W-weighted means, the rotation that of
// the W-weighted sum of the layers' quaternions in one hemisphere; where no W_k is positive, layer
// 0's own values; then each additive layer's difference. Layer 0's scene gives the hierarchy,
// constraints and IK, which act on the blended values. One layer:
// evaluate(*layers[0].scene, layers[0].file_frames) exactly. Throws std::invalid_argument for no
// layer, differing node or file counts, a mask of the wrong size, an additive layer 0 or
// reference frames of the wrong count.
NIFF2_API std::vector<NodePose> evaluate_blend(std::span<const BlendLayer> layers);
// The frame of each file for looped playback of `frame` (wrap_time with the file's clip range).
NIFF2_API std::vector<double> looped_frames(const Scene& scene, double frame);

}  // namespace reference
}  // namespace niff2
