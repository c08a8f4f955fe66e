// What lossy keys cost in world space (SEMANTICS §7): a copy of a scene whose key values the
// caller overwrites (LossyScene), and the largest §7 ratio each node's world matrix then has
// against the exact scene's, both evaluated by the reference (world_error_ratios).
//
//   LossyScene lossy(exact);
//   const LocalSpec s = lossy.spec(id);
//   for (Vec3Key& k : lossy.mutable_keys(s.translation)) k.value = dequantised(k.value);
//   const auto frames = error_sample_frames(exact, 256);
//   const std::vector<double> ratio = world_error_ratios(exact, lossy.scene(), frames);  // <= 1
//
// A ratio is |lossy − exact| / (1e-4·max(1, |exact|)) per matrix entry, as the differential tests
// measure the fast engine (testlib/tolerance.hpp), so a quantisation error can be charged against
// the same budget as the float engine's rounding.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "compile/local_spec.hpp"
#include "niff2/file.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"

namespace niff2::compiler {

// A copy of a scene's Files and a Scene over the copies. The Scene's nodes point into the copies,
// so an edit through mutable_keys shows in the next evaluation of scene() without rebuilding.
class LossyScene {
 public:
  explicit LossyScene(const Scene& exact);  // same file names, same load order
  // The Scene points into files_: a copy would point into the original's files. A move keeps the
  // vector's buffer, so the pointers stay valid.
  LossyScene(const LossyScene&) = delete;
  LossyScene& operator=(const LossyScene&) = delete;
  LossyScene(LossyScene&&) = default;
  LossyScene& operator=(LossyScene&&) = default;

  const Scene& scene() const { return scene_; }
  // node_spec(scene().node(id)): its key vectors are the copies', never the exact scene's.
  LocalSpec spec(NodeId id) const { return node_spec(scene_.node(id)); }
  // The key vector `keys` (from spec()) as mutable. The copies are ours and not const, so the
  // const_cast is well-defined; a pointer that is not one of our key vectors (e.g. the exact
  // scene's) throws std::invalid_argument.
  template <std::size_t N>
  std::vector<Key<N>>& mutable_keys(const std::vector<Key<N>>* keys) {
    check_owned(keys);
    return const_cast<std::vector<Key<N>>&>(*keys);
  }

 private:
  void check_owned(const void* keys) const;

  std::vector<File> files_;
  Scene scene_;
};

// A ratio on a non-finite value, on one side only or unlike on both (NaN against infinity, +inf
// against -inf): it fails any bound.
inline constexpr double kNonFiniteRatio = 1e30;

// §7's ratio of one value against the reference value: |lossy − exact| / (1e-4·max(1, |exact|));
// 0 for the same non-finite value on both sides, kNonFiniteRatio for any other non-finite one.
double world_error_ratio(double lossy, double exact);

// The exact scene's poses at `frames` (every file at the same frame), to compare many lossy
// scenes against without evaluating the exact one again.
std::vector<std::vector<reference::NodePose>> exact_poses(const Scene& exact,
                                                          std::span<const double> frames);

// Per node (Scene::nodes() order), the largest ratio of the lossy scene's world matrix entries
// (NodePose::world, all 16) against the exact scene's, over `frames` (every file at the same
// frame). Both scenes must have the same nodes (std::invalid_argument otherwise).
std::vector<double> world_error_ratios(const Scene& exact, const Scene& lossy,
                                       std::span<const double> frames);
// The same against poses from exact_poses(exact, frames).
std::vector<double> world_error_ratios(std::span<const std::vector<reference::NodePose>> exact,
                                       const Scene& lossy, std::span<const double> frames);

// The frames at which to compare: every key frame of every NIFF 2.0 channel of every node's spec
// (node_spec), and the points one third and two thirds between consecutive distinct ones (a
// Hermite key error peaks inside a segment), sorted, unique; if there are more than `limit`,
// evenly thinned to `limit` keeping the first and last (limit 1: the first only).
std::vector<double> error_sample_frames(const Scene& scene, std::size_t limit);

}  // namespace niff2::compiler
