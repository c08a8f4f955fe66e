// The scalar helpers of kernels.hpp (segment cubics, Euler order words). Baseline TU.
#include "kernels/kernels.hpp"

#include "niff2/file.hpp"

namespace niff2::kernels {

std::array<double, 4> segment_polynomial(std::uint32_t type, double k0, double k1, double p0,
                                         double p1, double v0, double v1) {
  std::array<double, 4> c = {p0, 0, 0, 0};
  const double d = k1 - k0;
  if (!(d > 0)) return c;
  if (type == interp::kLinear) {
    c[1] = (p1 - p0) / d;
  } else if (type == interp::kHermite) {
    // h00·p0 + h01·p1 + d·(h10·v0 + h11·v1) expanded in u = τ·d.
    c[1] = v0;
    c[2] = (3.0 * (p1 - p0) / d - 2.0 * v0 - v1) / d;
    c[3] = (2.0 * (p0 - p1) / d + v0 + v1) / (d * d);
  }
  return c;
}

SegmentCubic make_segment_cubic(std::uint32_t type, double k0, double k1, double p0, double p1,
                                double v0, double v1) {
  const std::array<double, 4> c = segment_polynomial(type, k0, k1, p0, p1, v0, v1);
  SegmentCubic s;
  s.k0 = static_cast<float>(k0);
  for (std::size_t i = 0; i < 4; ++i) s.c[i] = static_cast<float>(c[i]);
  return s;
}

namespace {

constexpr std::array<std::array<int, 3>, kEulerOrderCount> kEulerAxes = {{
    {0, 1, 2},  // XYZ
    {0, 2, 1},  // XZY
    {1, 0, 2},  // YXZ
    {1, 2, 0},  // YZX
    {2, 0, 1},  // ZXY
    {2, 1, 0},  // ZYX
}};

}  // namespace

std::array<int, 3> euler_axes(EulerOrder order) {
  const int i = static_cast<int>(order);
  return i >= 0 && i < kEulerOrderCount ? kEulerAxes[i] : kEulerAxes[0];
}

std::uint32_t euler_order_word(EulerOrder order) {
  const std::array<int, 3> axes = euler_axes(order);
  std::uint32_t rank[3] = {0, 0, 0};
  for (std::uint32_t r = 0; r < 3; ++r) rank[axes[r]] = r + 1;
  return rank[0] << 16 | rank[1] << 8 | rank[2];
}

EulerOrder euler_order_from_word(std::uint32_t word, bool* valid) {
  if (valid) *valid = is_rotation_order(word);
  for (int i = 0; i < kEulerOrderCount; ++i) {
    const auto order = static_cast<EulerOrder>(i);
    if (euler_order_word(order) == word) return order;
  }
  return EulerOrder::kXYZ;
}

}  // namespace niff2::kernels
