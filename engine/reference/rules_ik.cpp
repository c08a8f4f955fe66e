// SEMANTICS.md §6 two-bone IK: plane, resplane tilt, knee, reach cases, frames, tip (§8.22, §8.23).
// Bone-length scaling and goal selection are the caller's: IkInput carries a, b and g.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "reference/rules.hpp"

namespace niff2::reference {

namespace {

// Root-Z base normal: Ẑb = GS(Q_C·ẑ, X̂), falling back to X̂ × GS(Q_C·ŷ, X̂), then
// X̂ × GS(Q_C·x̂, X̂); these use the absolute ε (§8.23). For an orthonormal Q_C one of the three
// always succeeds; the last resort (the world axis least aligned with X̂, as in the IK research
// §3.6) is reached only with a degenerate Q_C.
Vec3 root_z_normal(const Mat3& q_c, const Vec3& x_hat) {
  if (const auto z = gram_schmidt(q_c * unit_axis(2), x_hat, kEpsilon)) return *z;
  if (const auto y = gram_schmidt(q_c * unit_axis(1), x_hat, kEpsilon)) return cross(x_hat, *y);
  if (const auto y = gram_schmidt(q_c * unit_axis(0), x_hat, kEpsilon)) return cross(x_hat, *y);
  return *gram_schmidt(least_aligned_axis(x_hat), x_hat, 0.0);
}

}  // namespace

IkSolution solve_two_bone(const IkInput& in) {
  const Vec3& p = in.root_position;
  const Mat3& q_c = in.root_rotation;
  const double a = in.length0, b = in.length1;

  // Plane: A = g − p, d = |A|, X̂ = A/d; if d ≤ 1e-6·max(1, a+b): X̂ = Q_C·x̂, d = 0.
  const Vec3 A = in.goal - p;
  double d = length(A);
  Vec3 x_hat;
  if (d <= 1e-6 * std::max(1.0, a + b)) {
    x_hat = q_c * unit_axis(0);
    d = 0;
  } else {
    x_hat = (1.0 / d) * A;
  }

  // Base frame from Joint0's AnimGroup: UpVector, PreferredAxis, else root-Z. A target residual
  // shorter than ε·max(1, |target − p|) falls to root-Z.
  Vec3 y_b, z_b;
  bool have_base = false;
  if (in.plane != PlaneSource::kRootZ) {
    const Vec3 to_target = in.plane_target - p;
    const double min_residual = kEpsilon * std::max(1.0, length(to_target));
    if (const auto r = gram_schmidt(to_target, x_hat, min_residual)) {
      if (in.plane == PlaneSource::kUpVector) {
        y_b = *r;  // Ŷb = GS(p_U − p, X̂), Ẑb = X̂ × Ŷb
        z_b = cross(x_hat, y_b);
      } else {
        z_b = *r;  // Ẑb = GS(p_P − p, X̂), Ŷb = Ẑb × X̂
        y_b = cross(z_b, x_hat);
      }
      have_base = true;
    }
  }
  if (!have_base) {
    z_b = root_z_normal(q_c, x_hat);
    y_b = cross(z_b, x_hat);
  }

  // Tilt by resplane_axis (ax, ay, az): Ẑ = n(ay·Ŷb + az·Ẑb) (Ẑb if shorter than ε), Ŷ = Ẑ × X̂.
  const Vec3 tilt = in.resplane_axis[1] * y_b + in.resplane_axis[2] * z_b;
  const Vec3 z_hat = length(tilt) < kEpsilon ? z_b : (1.0 / length(tilt)) * tilt;
  const Vec3 y_hat = cross(z_hat, x_hat);

  // Knee: s = +1 (UP) unless Joint0's DOWN flag; α by reach case; k = p + x·X̂ − s·h·Ŷ.
  const double s = in.bend_down ? -1.0 : 1.0;
  const double pi = std::numbers::pi;
  double alpha;
  if (d >= a + b)
    alpha = 0;  // out of reach (or a = b = 0): straight toward the goal
  else if (d <= std::abs(a - b))
    alpha = a >= b ? 0 : pi;  // too close
  else
    alpha = std::acos(std::clamp((a * a + d * d - b * b) / (2 * a * d), -1.0, 1.0));
  const double x = a * std::cos(alpha);
  const double h = a * std::sin(alpha);
  const Vec3 bone0 = x * x_hat - (s * h) * y_hat;
  const Vec3 k = p + bone0;

  // Frames: X0 = (x·X̂ − s·h·Ŷ)/a (X̂ when a = 0 exactly), R0 = [X0, Ẑ×X0, Ẑ].
  const Vec3 x0 = a == 0 ? x_hat : (1.0 / a) * bone0;
  const Mat3 r0 = Mat3::from_columns(x0, cross(z_hat, x0), z_hat);
  // cos γ = clamp((a²+b²−d²)/(2ab), −1, 1) (γ = π when ab = 0), β = π − γ, R1 = R0·Rz(s·β).
  const double ab = a * b;
  const double gamma =
      ab == 0 ? pi : std::acos(std::clamp((a * a + b * b - d * d) / (2 * ab), -1.0, 1.0));
  const double beta = pi - gamma;
  const Mat3 r1 = r0 * rotation_z(s * beta);

  IkSolution out;
  out.joint0_position = p;
  out.joint0_rotation = r0;
  out.joint1_position = k;
  out.joint1_rotation = r1;
  out.tip = k + b * r1.column(0);  // q = k + b·X1
  return out;
}

}  // namespace niff2::reference
