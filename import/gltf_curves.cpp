// glTF sampler evaluation in frame time and rotation helpers (gltf_curves.hpp).
#include "import/gltf_curves.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace niff2::gltf::detail {

Quat quat_normalize(const Quat& q) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 0)) return {0, 0, 0, 1};
  return {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
}

std::optional<Quat> unit_quat(Quat q) {
  const double m = std::max({std::abs(q[0]), std::abs(q[1]), std::abs(q[2]), std::abs(q[3])});
  if (!(m > 0) || !std::isfinite(m)) return std::nullopt;
  for (double& c : q) c /= m;
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (double& c : q) c /= n;
  return q;
}

Mat3 quat_to_matrix(const Quat& q) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  Mat3 r;
  r(0, 0) = 1 - 2 * (y * y + z * z);
  r(0, 1) = 2 * (x * y - z * w);
  r(0, 2) = 2 * (x * z + y * w);
  r(1, 0) = 2 * (x * y + z * w);
  r(1, 1) = 1 - 2 * (x * x + z * z);
  r(1, 2) = 2 * (y * z - x * w);
  r(2, 0) = 2 * (x * z - y * w);
  r(2, 1) = 2 * (y * z + x * w);
  r(2, 2) = 1 - 2 * (x * x + y * y);
  return r;
}

Quat slerp(const Quat& a, Quat b, double tau) {
  double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  if (d < 0) {  // the shorter way round
    for (double& c : b) c = -c;
    d = -d;
  }
  Quat r;
  if (d > 1 - 1e-12) {
    for (std::size_t i = 0; i < 4; ++i) r[i] = a[i] + tau * (b[i] - a[i]);
    return quat_normalize(r);
  }
  const double theta = std::acos(std::min(d, 1.0));
  const double s = std::sin(theta);
  const double wa = std::sin((1 - tau) * theta) / s, wb = std::sin(tau * theta) / s;
  for (std::size_t i = 0; i < 4; ++i) r[i] = wa * a[i] + wb * b[i];
  return quat_normalize(r);
}

double rotation_angle_between(const Mat3& a, const Mat3& b) {
  // M = aᵀ·b; cos θ = (tr M − 1)/2, sin θ = |axial(M)|/2.
  double m[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += a(k, i) * b(k, j);
      m[i][j] = s;
    }
  const double c = (m[0][0] + m[1][1] + m[2][2] - 1) / 2;
  const double sx = m[2][1] - m[1][2], sy = m[0][2] - m[2][0], sz = m[1][0] - m[0][1];
  const double s = std::sqrt(sx * sx + sy * sy + sz * sz) / 2;
  return std::atan2(s, c);
}

namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

double unwrap(double angle, double reference) {
  return angle + kTwoPi * std::round((reference - angle) / kTwoPi);
}

Vec3 unwrap(const Vec3& a, const Vec3& reference) {
  return {unwrap(a[0], reference[0]), unwrap(a[1], reference[1]), unwrap(a[2], reference[2])};
}

double distance2(const Vec3& a, const Vec3& b) {
  const double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
  return x * x + y * y + z * z;
}

}  // namespace

Vec3 euler_xyz(const Mat3& r, const Vec3& ref) {
  // R = Rz(c)·Ry(b)·Rx(a): R20 = −sin b, R21 = cos b sin a, R22 = cos b cos a,
  // R10 = sin c cos b, R00 = cos c cos b.
  const double cb = std::hypot(r(0, 0), r(1, 0));
  if (cb < 1e-9) {  // gimbal lock: only a − c (b = π/2) or a + c (b = −π/2) is defined
    const double a = ref[0];
    if (-r(2, 0) > 0) {
      const double c = a - std::atan2(r(0, 1), r(1, 1));
      return {a, unwrap(std::numbers::pi / 2, ref[1]), unwrap(c, ref[2])};
    }
    const double c = std::atan2(-r(0, 1), r(1, 1)) - a;
    return {a, unwrap(-std::numbers::pi / 2, ref[1]), unwrap(c, ref[2])};
  }
  const double b = std::atan2(-r(2, 0), cb);
  const double a = std::atan2(r(2, 1), r(2, 2));
  const double c = std::atan2(r(1, 0), r(0, 0));
  const Vec3 one = unwrap(Vec3{a, b, c}, ref);
  const Vec3 two =
      unwrap(Vec3{a + std::numbers::pi, std::numbers::pi - b, c + std::numbers::pi}, ref);
  return distance2(one, ref) <= distance2(two, ref) ? one : two;
}

// ---- FrameCurve ------------------------------------------------------------------------------

FrameCurve::FrameCurve(const SourceCurve& c, double fps)
    : interp_(c.interp), width_(c.width), values_(c.values) {
  // A time within kOnFrame of an integer frame is on it: float32 seconds cannot hold k/30 s
  // exactly, and an exporter that wrote 0.8f meant frame 24 (not 24.0000004). Snapping never
  // makes two keys meet.
  constexpr double kOnFrame = 1e-4;
  times_.reserve(c.times.size());
  for (double t : c.times) {
    double f = t * fps;
    const double r = std::round(f);
    if (std::abs(f - r) <= kOnFrame && (times_.empty() || r > times_.back())) f = r;
    times_.push_back(f);
  }
  in_.reserve(c.in_tangents.size());
  out_.reserve(c.out_tangents.size());
  for (double v : c.in_tangents) in_.push_back(v / fps);
  for (double v : c.out_tangents) out_.push_back(v / fps);
}

long FrameCurve::segment(double t, int side) const {
  const std::size_t n = times_.size();
  if (n < 2) return -1;
  if (side >= 0) {
    if (t < times_.front() || t >= times_.back()) return -1;
    const auto it = std::upper_bound(times_.begin(), times_.end(), t);  // first key > t
    return static_cast<long>(it - times_.begin()) - 1;
  }
  if (t <= times_.front() || t > times_.back()) return -1;
  const auto it = std::lower_bound(times_.begin(), times_.end(), t);  // first key >= t
  return static_cast<long>(it - times_.begin()) - 1;
}

void FrameCurve::segment_value(std::size_t k, double tau, double* out) const {
  const auto w = static_cast<std::size_t>(width_);
  const double* p0 = &values_[k * w];
  const double* p1 = &values_[(k + 1) * w];
  switch (interp_) {
    case Interp::kStep:
      std::copy(p0, p0 + w, out);
      return;
    case Interp::kLinear:
      if (w == 4) {
        const Quat q = slerp({p0[0], p0[1], p0[2], p0[3]}, {p1[0], p1[1], p1[2], p1[3]}, tau);
        std::copy(q.begin(), q.end(), out);
      } else {
        for (std::size_t i = 0; i < w; ++i) out[i] = p0[i] + tau * (p1[i] - p0[i]);
      }
      return;
    case Interp::kCubic: {
      const double d = times_[k + 1] - times_[k];
      const double t2 = tau * tau, t3 = t2 * tau;
      const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + tau;
      const double h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
      const double* b0 = &out_[k * w];       // out-tangent of key k
      const double* a1 = &in_[(k + 1) * w];  // in-tangent of key k+1
      for (std::size_t i = 0; i < w; ++i)
        out[i] = h00 * p0[i] + h10 * d * b0[i] + h01 * p1[i] + h11 * d * a1[i];
      if (w == 4) {
        const Quat q = quat_normalize({out[0], out[1], out[2], out[3]});
        std::copy(q.begin(), q.end(), out);
      }
      return;
    }
  }
}

void FrameCurve::value(double t, double* out) const {
  const auto w = static_cast<std::size_t>(width_);
  const long k = segment(t, +1);
  if (k < 0) {
    const std::size_t key = t < times_.front() ? 0 : times_.size() - 1;
    std::copy(&values_[key * w], &values_[key * w] + w, out);
    if (w == 4) {
      const Quat q = quat_normalize({out[0], out[1], out[2], out[3]});
      std::copy(q.begin(), q.end(), out);
    }
    return;
  }
  const auto ks = static_cast<std::size_t>(k);
  segment_value(ks, (t - times_[ks]) / (times_[ks + 1] - times_[ks]), out);
}

void FrameCurve::derivative(double t, int side, double* out) const {
  const auto w = static_cast<std::size_t>(width_);
  std::fill(out, out + w, 0.0);
  const long k = segment(t, side);
  if (k < 0 || interp_ == Interp::kStep) return;
  const auto ks = static_cast<std::size_t>(k);
  const double d = times_[ks + 1] - times_[ks];
  const double* p0 = &values_[ks * w];
  const double* p1 = &values_[(ks + 1) * w];
  if (interp_ == Interp::kLinear) {
    for (std::size_t i = 0; i < w; ++i) out[i] = (p1[i] - p0[i]) / d;
    return;
  }
  const double tau = (t - times_[ks]) / d, t2 = tau * tau;
  const double d00 = 6 * t2 - 6 * tau, d10 = 3 * t2 - 4 * tau + 1;
  const double d01 = -6 * t2 + 6 * tau, d11 = 3 * t2 - 2 * tau;
  const double* b0 = &out_[ks * w];
  const double* a1 = &in_[(ks + 1) * w];
  for (std::size_t i = 0; i < w; ++i)
    out[i] = (d00 * p0[i] + d01 * p1[i]) / d + d10 * b0[i] + d11 * a1[i];
}

double FrameCurve::max_abs_value() const {
  double m = 0;
  for (double v : values_) m = std::max(m, std::abs(v));
  return m;
}

std::size_t FrameCurve::tangent_mismatches() const {
  if (interp_ != Interp::kCubic) return 0;
  const auto w = static_cast<std::size_t>(width_);
  std::size_t n = 0;
  for (std::size_t k = 1; k + 1 < times_.size(); ++k)
    for (std::size_t i = 0; i < w; ++i) {
      const double a = in_[k * w + i], b = out_[k * w + i];
      if (std::abs(a - b) > 1e-9 * (1 + std::abs(a) + std::abs(b))) {
        ++n;
        break;
      }
    }
  return n;
}

}  // namespace niff2::gltf::detail
