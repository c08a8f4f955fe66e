// Step 2 of compile: segment conditioning (segment_conditioning.hpp).
#include "compile/segment_conditioning.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace niff2::compiler {

namespace {

// A float Horner cubic with rounded coefficients errs by at most about 7·2^-24·T, T the sum of its
// term magnitudes |c0| + |c1|·δ + |c2|·δ² + |c3|·δ³ over a piece of length δ (γ_6 for the three
// multiply-adds, plus the coefficients' own rounding). A piece is kept whole while that bound
// stays within 1e-4 times the component's scale (Measure: §7's max(1, |p|) at its smallest |p|
// for a value, 1 for an angle, the length for a normalised vector): T <= kTermLimit times it.
constexpr double kTermLimit = 1e-4 / (7 * 0x1p-24);  // about 240
// A key record's cubic (crowd_bodies.hpp key_values) is built in float from the keys, which adds
// the rounding of its coefficients, w's own included (c2·u² at most 24·2^-24·K on the piece, c3·u³
// 16·2^-24·K), to the Horner steps' (6·2^-24·T, T <= 6K); u = t − k is exact (integer k below
// 2^24). K = |p_i| + |p_{i+1}| + d(|v_i| + |v_{i+1}|) is the keys' magnitude: 76·2^-24·K in all,
// and the limit allows 100, so K <= kKeyTermLimit times the scale.
constexpr double kKeyTermLimit = 1e-4 / (100 * 0x1p-24);  // about 16.8
// An angle's error turns the node's descendants about it: their positions move by the error times
// their distance, against §7's max(1, |p|) there, beside the positions' own rounding. So an
// angle's rounding is judged against 1/2, not 1: fuzz_fast_vs_reference found a child one unit
// from a 9,000-frame RotateZ segment, rounded within 1e-4 by the old rule, 1.08 times the
// tolerance off. Beyond 30 rad the angle's own |θ|/60 is the larger scale, as before.
constexpr double kAngleLever = 0.5;

double value_at(const Polynomial& c, double u) {
  return c[0] + u * (c[1] + u * (c[2] + u * c[3]));
}
double slope_at(const Polynomial& c, double u) {
  return c[1] + u * (2 * c[2] + u * 3 * c[3]);
}

// min |p(u)| over [a, b]: 0 across a sign change, else the least of the ends and the turning
// points inside.
double smallest_magnitude(const Polynomial& c, double a, double b) {
  std::array<double, 4> at = {a, b, b, b};               // the ends and up to two turning points
  const double qa = 3 * c[3], qb = 2 * c[2], qc = c[1];  // p'(u) = qa u² + qb u + qc
  if (qa != 0) {
    const double disc = qb * qb - 4 * qa * qc;
    if (disc >= 0) {
      const double q = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));
      if (q != 0) at[2] = q / qa, at[3] = qc / q;
    }
  } else if (qb != 0) {
    at[2] = -qc / qb;
  }
  std::sort(at.begin(), at.end());
  double least = std::fabs(value_at(c, a)), previous = value_at(c, a);
  for (double u : at) {
    if (!(u >= a && u <= b)) continue;
    const double v = value_at(c, u);
    if ((v < 0) != (previous < 0)) return 0;
    least = std::min(least, std::fabs(v));
    previous = v;
  }
  return least;
}

// A lower bound of |V| on [a, b] for the vector of cubics polys[first .. first + 3): over 16
// equal parts, the larger of two bounds on each (the largest of the components' smallest
// magnitudes, since |V| >= |V_j|; and |V| at the part's middle less the most V can move from
// there, by each component's Taylor terms about the middle), and the least over the parts.
double smallest_length(const std::vector<Polynomial>& polys, std::size_t first, double a,
                       double b) {
  constexpr int kParts = 16;
  const double half = (b - a) / (2 * kParts);
  double least = std::numeric_limits<double>::infinity();
  for (int part = 0; part < kParts; ++part) {
    const double lo = a + 2 * half * part, hi = part + 1 == kParts ? b : lo + 2 * half;
    double largest_least = 0, mid_squared = 0, reach_squared = 0;
    for (std::size_t c = first; c < first + 3; ++c) {
      largest_least = std::max(largest_least, smallest_magnitude(polys[c], lo, hi));
      const Polynomial m = shifted(polys[c], lo + half);
      const double reach =
          half * (std::fabs(m[1]) + half * (std::fabs(m[2]) + half * std::fabs(m[3])));
      mid_squared += m[0] * m[0];
      reach_squared += reach * reach;
    }
    least =
        std::min(least, std::max(largest_least, std::sqrt(mid_squared) - std::sqrt(reach_squared)));
  }
  return least;
}

}  // namespace

Polynomial shifted(const Polynomial& p, double at) {
  return {value_at(p, at), slope_at(p, at), p[2] + 3 * p[3] * at, p[3]};
}

namespace {

// Each component's scale on [a, b] (Measure): what 1e-4 of is its tolerance.
std::vector<double> scales(const std::vector<Polynomial>& polys, std::span<const Measure> measures,
                           double a, double b) {
  std::vector<double> scale(polys.size(), 1.0);
  for (std::size_t c = 0; c < polys.size(); ++c) {
    const Measure m = c < measures.size() ? measures[c] : Measure::kValue;
    if (m == Measure::kValue) scale[c] = std::max(1.0, smallest_magnitude(polys[c], a, b));
    if (m == Measure::kAngle)
      scale[c] = std::max(kAngleLever, smallest_magnitude(polys[c], a, b) / 60);
    if (m == Measure::kDirection && c + 3 <= polys.size()) {
      const double length = smallest_length(polys, c, a, b);
      scale[c] = scale[c + 1] = scale[c + 2] = length;
      c += 2;
    }
  }
  return scale;
}

}  // namespace

bool well_conditioned(const std::vector<Polynomial>& polys, std::span<const Measure> measures,
                      double a, double b) {
  const std::vector<double> scale = scales(polys, measures, a, b);
  const double d = b - a;
  for (std::size_t i = 0; i < polys.size(); ++i) {
    const Polynomial c = shifted(polys[i], a);
    const double terms =
        std::fabs(c[0]) + d * (std::fabs(c[1]) + d * (std::fabs(c[2]) + d * std::fabs(c[3])));
    if (terms > kTermLimit * scale[i]) return false;  // NaN passes: nothing to gain
  }
  return true;
}

bool keys_conditioned(const std::vector<Polynomial>& polys, std::span<const double> key_terms,
                      std::span<const Measure> measures, double d, double share) {
  const std::vector<double> scale = scales(polys, measures, 0, d);
  for (std::size_t i = 0; i < polys.size(); ++i)
    if (!(key_terms[i] <= share * kKeyTermLimit * scale[i])) return false;  // NaN fails
  return true;
}

bool quantisation_within(const std::vector<Polynomial>& polys, std::span<const double> key_errors,
                         std::span<const Measure> measures, double d, double share) {
  const std::vector<double> scale = scales(polys, measures, 0, d);
  for (std::size_t i = 0; i < polys.size(); ++i)
    if (!(key_errors[i] <= share * 1e-4 * scale[i])) return false;  // NaN fails
  return true;
}

}  // namespace niff2::compiler
