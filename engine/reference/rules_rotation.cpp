// SEMANTICS.md §2 rotations: the axis rotations, anim_rot_mtx_order, RotateAxis (§8.4) and
// OrientationXY.
#include <cmath>

#include "reference/rules.hpp"

namespace niff2::reference {

// Right-handed rotations for column vectors (semantics research §1.2).
Mat3 rotation_x(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return Mat3::from_columns({1, 0, 0}, {0, c, s}, {0, -s, c});
}

Mat3 rotation_y(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return Mat3::from_columns({c, 0, -s}, {0, 1, 0}, {s, 0, c});
}

Mat3 rotation_z(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return Mat3::from_columns({c, s, 0}, {-s, c, 0}, {0, 0, 1});
}

// §2: byte 2 is the rank of X, byte 1 of Y, byte 0 of Z; rank 1 is applied first and
// R = R_rank3 · R_rank2 · R_rank1. A word that is not one of the six orders evaluates as XYZ.
Mat3 euler_rotation(const Vec3& angles, u32 order) {
  if (!is_rotation_order(order)) order = rot_order::kXYZ;
  const Mat3 axis_rotation[3] = {rotation_x(angles[0]), rotation_y(angles[1]),
                                 rotation_z(angles[2])};
  const u32 rank[3] = {(order >> 16) & 0xffu, (order >> 8) & 0xffu, order & 0xffu};
  Mat3 by_rank[3];  // by_rank[r - 1] is the rotation of rank r
  for (int axis = 0; axis < 3; ++axis) by_rank[rank[axis] - 1] = axis_rotation[axis];
  return by_rank[2] * by_rank[1] * by_rank[0];
}

namespace {

// R = cos θ·I + sin θ·[a]× + (1 − cos θ)·a aᵀ for a unit axis a (§2).
Mat3 rodrigues(const Vec3& a, double theta) {
  const double c = std::cos(theta), s = std::sin(theta), k = 1 - c;
  Mat3 r;
  r(0, 0) = c + k * a[0] * a[0];
  r(0, 1) = k * a[0] * a[1] - s * a[2];
  r(0, 2) = k * a[0] * a[2] + s * a[1];
  r(1, 0) = k * a[1] * a[0] + s * a[2];
  r(1, 1) = c + k * a[1] * a[1];
  r(1, 2) = k * a[1] * a[2] - s * a[0];
  r(2, 0) = k * a[2] * a[0] - s * a[1];
  r(2, 1) = k * a[2] * a[1] + s * a[0];
  r(2, 2) = c + k * a[2] * a[2];
  return r;
}

Vec3 stored_axis(const RotateAxisKey& k) {
  return {static_cast<double>(static_cast<float>(k.value[0])),
          static_cast<double>(static_cast<float>(k.value[1])),
          static_cast<double>(static_cast<float>(k.value[2]))};
}

}  // namespace

// §2 RotateAxis: interpolate (axis, angle) component-wise, a = n(axis); if |axis| < ε use key i's
// axis (§8.4: when t is clamped, key i is the key whose value is returned); if that is also
// shorter than ε, R = I.
Mat3 rotate_axis_rotation(const std::vector<RotateAxisKey>& keys, double t) {
  const auto v = sample_keys(keys, t);
  if (!v) return Mat3::identity();  // precondition violated: no usable keys
  const double theta = (*v)[3];
  Vec3 axis{(*v)[0], (*v)[1], (*v)[2]};
  if (length(axis) < kEpsilon) {
    axis = stored_axis(keys[segment_index(keys, t)]);
    if (length(axis) < kEpsilon) return Mat3::identity();
  }
  return rodrigues((1.0 / length(axis)) * axis, theta);
}

// §2 OrientationXY: x = n(X) (x̂ if |X| < ε), y = GS(Y, x), z = x × y, R = [x y z]. If the GS
// residual is shorter than ε, y = GS(e, x) with e the world axis with the smallest |e·x|.
Mat3 orientation_xy_rotation(const std::vector<OrientationXYKey>& keys, double t) {
  const auto v = sample_keys(keys, t);
  if (!v) return Mat3::identity();  // precondition violated: no usable keys
  const Vec3 X{(*v)[0], (*v)[1], (*v)[2]};
  const Vec3 Y{(*v)[3], (*v)[4], (*v)[5]};
  const Vec3 x = length(X) < kEpsilon ? unit_axis(0) : (1.0 / length(X)) * X;
  Vec3 y;
  if (const auto gs = gram_schmidt(Y, x, kEpsilon))
    y = *gs;
  else
    y = *gram_schmidt(least_aligned_axis(x), x, 0.0);  // |e·x| ≤ 1/√3: residual ≥ √(2/3)
  return Mat3::from_columns(x, y, cross(x, y));
}

}  // namespace niff2::reference
