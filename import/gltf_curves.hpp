// glTF animation samplers evaluated in frame time (glTF 2.0 §3.11 and Appendix C), and the
// rotation maths the importer needs. A FrameCurve is a SourceCurve with its times multiplied by
// fps and its CUBICSPLINE tangents divided by fps (per second → per frame), so that
// p(t) = h00·p_k + h10·d·b_k + h01·p_k+1 + h11·d·a_k+1 holds with d in frames, exactly the NIFF
// Hermite form of SEMANTICS §1. Times within 1e-4 frames of an integer frame are snapped to it.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "import/gltf_source.hpp"
#include "reference/rules.hpp"

namespace niff2::gltf::detail {

using reference::Mat3;
using reference::Vec3;
using Quat = std::array<double, 4>;  // x, y, z, w

Mat3 quat_to_matrix(const Quat& q);  // q normalised
Quat quat_normalize(const Quat& q);  // (0, 0, 0, 0): the identity (glTF leaves it undefined)
// q / |q| scaled by its largest component first (so a short q's squared length does not
// underflow), or nothing for (0, 0, 0, 0) or a non-finite q: for the file's own quaternions,
// whose zero the importer reports.
std::optional<Quat> unit_quat(Quat q);
Quat slerp(const Quat& a, Quat b, double tau);  // glTF's: the shorter way round
// Angle of the rotation a⁻¹·b, in [0, π].
double rotation_angle_between(const Mat3& a, const Mat3& b);
// Euler angles (x, y, z) with R = Rz(z)·Ry(y)·Rx(x) (NIFF XYZ order), the solution nearest to
// `reference` (both branches, 2π unwrapping, gimbal lock keeps reference x).
Vec3 euler_xyz(const Mat3& r, const Vec3& reference);

class FrameCurve {
 public:
  FrameCurve(const SourceCurve& c, double fps);

  Interp interp() const { return interp_; }
  int width() const { return width_; }
  std::size_t count() const { return times_.size(); }
  const std::vector<double>& times() const { return times_; }  // frames
  double first() const { return times_.front(); }
  double last() const { return times_.back(); }

  // The segment holding frame t: k with t_k ≤ t < t_k+1 (side +1, glTF's own choice at a key)
  // or t_k < t ≤ t_k+1 (side −1); -1 outside the keys (clamped, constant).
  long segment(double t, int side) const;
  // glTF value at frame t (width() numbers; quaternions normalised).
  void value(double t, double* out) const;
  // The formula of segment k at tau (tau may lie slightly outside [0, 1]: used for derivatives).
  void segment_value(std::size_t k, double tau, double* out) const;
  // Derivative per frame of a vec3 curve on side ±1 of t (0 where clamped and for STEP).
  void derivative(double t, int side, double* out) const;
  // Largest |component| of the values (for tolerances relative to the channel's size).
  double max_abs_value() const;
  // CUBICSPLINE keys (not the first or last) whose in- and out-tangents differ.
  std::size_t tangent_mismatches() const;

 private:
  Interp interp_;
  int width_;
  std::vector<double> times_, values_, in_, out_;
};

}  // namespace niff2::gltf::detail
