// Step 1 of compile: what each node's local transform is made of, as tracks to build.
//
// Invariant: a LocalSpec names exactly the inputs reference::local_sources chose for the node's
// AnimGroup (presence, precedence, the NIFF 1.0 path: SEMANTICS §2, §2.1), narrowed by the IK
// rules of §6 (a Joint keeps only a UniqueScale with more than one key, an Effector no scale),
// so that the compiled clip samples what the reference samples. Channels of one node whose keys
// fall on the same frames are merged into one track (Merge).
#pragma once

#include <cstdint>
#include <vector>

#include "compile/clip_data.hpp"
#include "niff2/file.hpp"
#include "niff2/scene.hpp"

namespace niff2::compiler {

enum class Source : std::uint8_t { kNone, kChannels, kNiff1Key, kNiff1Hold };

// Channels whose keys fall on the same frames share one track (clip_data.hpp).
enum class Merge : std::uint8_t {
  kNone,                   // one track per channel
  kEuler,                  // RotateX/Y/Z in one 3-component track (absent axes: 0)
  kTranslationEuler,       // Translation + Euler angles (6)
  kTranslationEulerScale,  // Translation + Euler angles + UniqueScale or ClassicalScale (9)
};

struct LocalSpec {
  Source source = Source::kNone;
  Merge merge = Merge::kNone;
  const AnimGroup* group = nullptr;  // dedup key of the tracks
  RotationKind rotation = RotationKind::kNone;
  std::uint8_t euler_order = 0;  // kernels::EulerOrder, for RotationKind::kEuler
  std::uint8_t flags = 0;        // LocalFlags
  // Channel path.
  const std::vector<Vec3Key>* translation = nullptr;
  const std::vector<Vec3Key>* unique_scale = nullptr;
  const std::vector<Vec3Key>* classical_scale = nullptr;
  const std::vector<AngleKey>* angle[3] = {nullptr, nullptr, nullptr};  // absent: angle 0
  const std::vector<RotateAxisKey>* rotate_axis = nullptr;
  const std::vector<OrientationXYKey>* orientation_xy = nullptr;
};

// The spec of a node: its own channels (an ordinary node), the IK subsets of §6, or nothing
// (a billboard, whose aim frame is its special step; a parent or root frame).
LocalSpec node_spec(const SceneNode& node);

}  // namespace niff2::compiler
