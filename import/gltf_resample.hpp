// One glTF TRS curve → NIFF keys at integer frames, refined to a tolerance, with its error
// measured against the glTF curve (docs/gltf-import.md §"Keys").
//
//  * STEP → CONST keys at ceil(frame): exact at every integer frame; between frames a step that
//    glTF takes at a fractional frame comes up to one frame late (measured as sub-frame error).
//  * LINEAR → LINEAR and CUBICSPLINE → HERMITE keys at round(frame), each holding the glTF
//    curve's value at its integer frame and (HERMITE) its derivative per frame there: the
//    out-tangent (tangent per second / fps) on the segment that starts at the key, the
//    in-tangent for the last key. NIFF keeps one tangent per key, so where a glTF key's in- and
//    out-tangents differ, the segment before it ends with the wrong slope: refinement then
//    splits that segment at integer frames until it meets the tolerance or is one frame long
//    (the "split the key" choice), and a one-frame segment still off becomes LINEAR when a
//    straight line does better.
//  * Refinement: any segment at least two frames long whose error exceeds the tolerance gets a
//    key at the integer frame nearest its worst sample; repeated. This also turns slerp into
//    NIFF's component-wise interpolation of OrientationXY axes or Euler angles.
//  * The reported error is measured over the whole channel: every 1/samples_per_frame frame and
//    every glTF key time, each local maximum polished by a golden-section search.
#pragma once

#include <array>
#include <limits>
#include <vector>

#include "import/gltf_curves.hpp"

namespace niff2::gltf::detail {

enum class Target { kVec3, kOrientationXY, kEuler };

struct Resampled {
  std::vector<Vec3Key> vec3;                   // kVec3
  std::vector<OrientationXYKey> orientation;   // kOrientationXY
  std::array<std::vector<AngleKey>, 3> euler;  // kEuler: RotateX, RotateY, RotateZ
  ChannelReport report;  // key counts, rounding, tangents and errors (no node fields)
};

// `tolerance`: radians for rotations; for kVec3 it is scaled by max(1, largest |value|), and
// never more than `absolute_tolerance` (units).
Resampled resample(const FrameCurve& curve, Target target, double tolerance, int samples_per_frame,
                   double absolute_tolerance = std::numeric_limits<double>::infinity());

// Keys of a constant value (a node's rest pose): one CONST key at frame 0.
Vec3Key constant_vec3(const Vec3& v);
OrientationXYKey constant_orientation(const Mat3& r);
std::array<AngleKey, 3> constant_euler(const Mat3& r);

}  // namespace niff2::gltf::detail
