// Layer blending (docs/blending.md, the project's extension of the evaluation rules): the local
// values of several clips of one rig, weighted per node, before the hierarchy.
#include <cmath>

#include "reference/rules.hpp"

namespace niff2::reference {

// Shepperd's method: the largest of 4w², 4x², 4y², 4z² (the first of them on a tie) gives the
// component computed by a square root, the other three follow from the off-diagonal sums and
// differences divided by it. Either sign is a valid answer; the blend aligns signs itself.
Quat quaternion_of(const Mat3& r) {
  const double r00 = r(0, 0), r11 = r(1, 1), r22 = r(2, 2);
  const double t[4] = {1 + r00 + r11 + r22, 1 + r00 - r11 - r22, 1 - r00 + r11 - r22,
                       1 - r00 - r11 + r22};
  int big = 0;
  for (int i = 1; i < 4; ++i)
    if (t[i] > t[big]) big = i;
  const double h = 0.5 * std::sqrt(t[big]);
  const double f = 0.25 / h;
  const double wx = r(2, 1) - r(1, 2), wy = r(0, 2) - r(2, 0), wz = r(1, 0) - r(0, 1);
  const double xy = r(0, 1) + r(1, 0), xz = r(0, 2) + r(2, 0), yz = r(1, 2) + r(2, 1);
  switch (big) {
    case 0:
      return {h, f * wx, f * wy, f * wz};
    case 1:
      return {f * wx, h, f * xy, f * xz};
    case 2:
      return {f * wy, f * xy, h, f * yz};
    default:
      return {f * wz, f * xz, f * yz, h};
  }
}

Mat3 rotation_of(const Quat& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double s = 2 / (w * w + x * x + y * y + z * z);
  Mat3 r;
  r(0, 0) = 1 - s * (y * y + z * z);
  r(0, 1) = s * (x * y - w * z);
  r(0, 2) = s * (x * z + w * y);
  r(1, 0) = s * (x * y + w * z);
  r(1, 1) = 1 - s * (x * x + z * z);
  r(1, 2) = s * (y * z - w * x);
  r(2, 0) = s * (x * z - w * y);
  r(2, 1) = s * (y * z + w * x);
  r(2, 2) = 1 - s * (x * x + y * y);
  return r;
}

namespace {

// Rule 7: the additive layer's difference from its reference, a fraction w of it, added to out.
void add_difference(LocalTransform& out, const LocalTransform& local, const LocalTransform& ref,
                    double w) {
  const auto scaled = [w](double v, double v_ref) {
    return 1 + w * ((v_ref != 0 ? v / v_ref : 1) - 1);
  };
  for (int i = 0; i < 3; ++i) {
    out.t[i] += w * (local.t[i] - ref.t[i]);
    out.u[i] *= scaled(local.u[i], ref.u[i]);
    out.c[i] *= scaled(local.c[i], ref.c[i]);
  }
  Quat d = quaternion_of(ref.R.transposed() * local.R);  // the rotation from the reference
  if (d[0] < 0)
    for (double& v : d) v = -v;  // the short way from the identity
  const Quat p{(1 - w) + w * d[0], w * d[1], w * d[2], w * d[3]};
  out.R = out.R * rotation_of(p);
}

}  // namespace

LocalTransform blend_locals(std::span<const WeightedLocal> layers) {
  LocalTransform out = *layers.front().local;  // S = 0: layer 0 as it is
  double sum = 0;
  Vec3 t{0, 0, 0}, u{0, 0, 0}, c{0, 0, 0};
  Quat q{0, 0, 0, 0}, ref{0, 0, 0, 0};
  for (const WeightedLocal& layer : layers) {
    if (!(layer.weight > 0) || layer.reference != nullptr) continue;
    const double w = layer.weight;
    Quat qk = quaternion_of(layer.local->R);
    if (sum == 0) ref = qk;  // the hemisphere of the first layer that counts
    const double d = qk[0] * ref[0] + qk[1] * ref[1] + qk[2] * ref[2] + qk[3] * ref[3];
    if (d < 0)
      for (double& v : qk) v = -v;
    for (int i = 0; i < 3; ++i) {
      t[i] += w * layer.local->t[i];
      u[i] += w * layer.local->u[i];
      c[i] += w * layer.local->c[i];
    }
    for (int i = 0; i < 4; ++i) q[i] += w * qk[i];
    sum += w;
  }
  if (sum > 0) {
    for (int i = 0; i < 3; ++i) {
      out.t[i] = t[i] / sum;
      out.u[i] = u[i] / sum;
      out.c[i] = c[i] / sum;
    }
    out.R = rotation_of(q);
  }
  for (const WeightedLocal& layer : layers)
    if (layer.weight > 0 && layer.reference != nullptr)
      add_difference(out, *layer.local, *layer.reference, layer.weight);
  return out;
}

}  // namespace niff2::reference
