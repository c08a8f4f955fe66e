// Resampling glTF curves into NIFF keys (gltf_resample.hpp).
#include "import/gltf_resample.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <utility>

namespace niff2::gltf::detail {
namespace {

// Key times on integer frames are exact (FrameCurve snaps those within 1e-4 frames); this only
// absorbs rounding in t · fps.
constexpr double kIntegerFrame = 1e-9;

template <std::size_t D>
using Values = std::array<double, D>;

Quat quat_at(const FrameCurve& c, double t) {
  Quat q;
  c.value(t, q.data());
  return q;
}

Mat3 matrix_at(const FrameCurve& c, double t) {
  return quat_to_matrix(quat_at(c, t));
}

Values<6> xy_columns(const Mat3& r) {
  return {r(0, 0), r(1, 0), r(2, 0), r(0, 1), r(1, 1), r(2, 1)};
}

// How a target maps the glTF curve to NIFF key values and judges a NIFF sample.
template <std::size_t D>
struct Mapping {
  // The value a LINEAR / HERMITE key at integer frame f holds.
  std::function<Values<D>(long f)> at_frame;
  // The value a STEP key made of glTF key i holds (prev: the previous key's value).
  std::function<Values<D>(std::size_t i, const Values<D>& prev)> of_key;
  // Derivative per frame at t on side ±1; `here` is the value at t (Euler branch).
  std::function<Values<D>(double t, int side, const Values<D>& here)> derivative;
  // Error of the NIFF keys against the glTF curve at t.
  std::function<double(const std::vector<Key<D>>& keys, double t)> error;
};

// Derivative of g(segment value) on side ±1 of t, by a central difference inside the segment's
// own formula (so a kink at a key never mixes two segments).
template <std::size_t D, class G>
Values<D> numeric_derivative(const FrameCurve& c, double t, int side, G g) {
  Values<D> out{};
  const long k = c.segment(t, side);
  if (k < 0 || c.interp() == Interp::kStep) return out;
  const auto ks = static_cast<std::size_t>(k);
  const double t0 = c.times()[ks], d = c.times()[ks + 1] - t0;
  const double tau = (t - t0) / d, delta = 1e-5;
  Quat qa, qb;
  c.segment_value(ks, tau - delta, qa.data());
  c.segment_value(ks, tau + delta, qb.data());
  const Values<D> a = g(qa), b = g(qb);
  for (std::size_t i = 0; i < D; ++i) out[i] = (b[i] - a[i]) / (2 * delta * d);
  return out;
}

template <std::size_t D>
Key<D> make_key(u32 frame, u32 interpolation, const Values<D>& v, const Values<D>& dv) {
  Key<D> k;
  k.interpolation = interpolation;
  k.key = frame;
  for (std::size_t i = 0; i < D; ++i) {
    k.value[i] = static_cast<float>(v[i]);
    k.differential[i] = interpolation == interp::kHermite ? static_cast<float>(dv[i]) : 0.0f;
  }
  return k;
}

struct ErrorScan {
  double max = 0, at = 0, max_at_frames = 0;
};

// Error of `keys` over [lo, hi] (integers): every 1/spf frame plus the curve's key times. With
// `polish`, each grid sample that is a local maximum (and at least half the largest) is refined
// by a golden-section search between its neighbours, so the reported maximum is the curve's,
// not the grid's.
template <std::size_t D>
ErrorScan scan(const Mapping<D>& m, const std::vector<Key<D>>& keys, const FrameCurve& c, long lo,
               long hi, int spf, bool polish = false) {
  ErrorScan e;
  e.at = static_cast<double>(lo);
  // With more than two keys, each sample reads only the keys of the segment that holds t (§1:
  // the same value as all of them): sample_keys checks the order of every key it is given, and
  // the whole channel's scan would be quadratic in its length (fuzz_import_gltf: a 1.8 KB GLB
  // with 30720 frames took 4 s; a clip may have 1e6 frames).
  std::vector<Key<D>> window;
  auto error_at = [&](double t) {
    if (keys.size() <= 2) return m.error(keys, t);
    const auto next = std::upper_bound(keys.begin(), keys.end(), t, [](double x, const Key<D>& k) {
      return x < static_cast<double>(k.key);
    });
    const auto from = next == keys.begin() ? next : next - 1;
    window.assign(from, next == keys.end() || next == keys.begin() ? from + 1 : next + 1);
    return m.error(window, t);
  };
  auto visit = [&](double t, bool integer) {
    // NaN (an overflowing curve) compares false with everything: count it as infinite.
    const double e_at = error_at(t);
    const double err = std::isnan(e_at) ? std::numeric_limits<double>::infinity() : e_at;
    if (err > e.max) {
      e.max = err;
      e.at = t;
    }
    if (integer) e.max_at_frames = std::max(e.max_at_frames, err);
    return err;
  };
  const long steps = (hi - lo) * spf;
  auto grid_t = [&](long j) { return static_cast<double>(lo) + static_cast<double>(j) / spf; };
  std::vector<double> grid;
  if (polish) grid.reserve(static_cast<std::size_t>(steps + 1));
  for (long j = 0; j <= steps; ++j) {
    const double err = visit(grid_t(j), j % spf == 0);
    if (polish) grid.push_back(err);
  }
  for (double t : c.times())
    if (t > static_cast<double>(lo) && t < static_cast<double>(hi)) visit(t, false);
  if (!polish) return e;
  const double floor = 0.5 * e.max;
  constexpr double kGolden = 0.6180339887498949;
  for (long j = 1; j < steps; ++j) {
    const auto k = static_cast<std::size_t>(j);
    if (!(grid[k] > 0) || grid[k] < floor || grid[k] < grid[k - 1] || grid[k] < grid[k + 1])
      continue;
    double a = grid_t(j - 1), b = grid_t(j + 1);
    double x1 = b - kGolden * (b - a), x2 = a + kGolden * (b - a);
    double f1 = visit(x1, false), f2 = visit(x2, false);
    for (int it = 0; it < 24; ++it) {
      if (f1 >= f2) {
        b = x2;
        x2 = x1;
        f2 = f1;
        x1 = b - kGolden * (b - a);
        f1 = visit(x1, false);
      } else {
        a = x1;
        x1 = x2;
        f1 = f2;
        x2 = a + kGolden * (b - a);
        f2 = visit(x2, false);
      }
    }
  }
  return e;
}

template <std::size_t D>
std::vector<Key<D>> build_keys(const FrameCurve& c, const Mapping<D>& m, double tolerance, int spf,
                               ChannelReport& report) {
  const std::size_t n = c.count();
  std::map<long, Key<D>> keys;
  const auto& times = c.times();
  auto note_shift = [&](double shift) {
    report.max_time_shift = std::max(report.max_time_shift, std::abs(shift));
    if (std::abs(shift) > kIntegerFrame) ++report.rounded_keys;
  };

  if (c.interp() == Interp::kStep || n == 1) {
    Values<D> prev{};
    for (std::size_t i = 0; i < n; ++i) {
      const auto f = static_cast<long>(std::ceil(times[i] - kIntegerFrame));
      note_shift(static_cast<double>(f) - times[i]);
      prev = m.of_key(i, prev);
      keys[f] = make_key<D>(static_cast<u32>(f), interp::kConst, prev, {});  // a later key wins
    }
  } else {
    const u32 type = c.interp() == Interp::kLinear ? interp::kLinear : interp::kHermite;
    auto key_at = [&](long f, int side) {
      const Values<D> v = m.at_frame(f);
      return make_key<D>(static_cast<u32>(f), type, v,
                         m.derivative(static_cast<double>(f), side, v));
    };
    // Each glTF key at its nearest frame, and the ends held: glTF holds the first value before
    // the first key and the last after the last, so a key at floor(first) and one at
    // ceil(last) keep those clamp regions exact at every integer frame (a first key at 37.5
    // rounded to 38 alone would show frame 38's value from frame 37 down).
    std::vector<long> frames;
    auto add_frame = [&frames](long f) {
      if (frames.empty() || frames.back() != f) frames.push_back(f);
    };
    add_frame(static_cast<long>(std::floor(times.front() + kIntegerFrame)));
    for (double t : times) {
      const long f = std::lround(t);
      note_shift(static_cast<double>(f) - t);
      add_frame(f);
    }
    add_frame(static_cast<long>(std::ceil(times.back() - kIntegerFrame)));
    for (std::size_t i = 0; i < frames.size(); ++i)
      keys[frames[i]] = key_at(frames[i], i + 1 == frames.size() ? -1 : +1);
    report.tangent_splits = c.tangent_mismatches();

    // Refinement, segment by segment (a segment's samples depend on its two keys only).
    std::vector<std::pair<long, long>> work;
    for (std::size_t i = 0; i + 1 < frames.size(); ++i) work.push_back({frames[i], frames[i + 1]});
    std::vector<Key<D>> pair(2);
    while (!work.empty()) {
      const auto [a, b] = work.back();
      work.pop_back();
      pair[0] = keys[a];
      pair[1] = keys[b];
      const ErrorScan e = scan(m, pair, c, a, b, spf);
      if (e.max <= tolerance) continue;
      if (b - a < 2) {
        // One frame and still off (the key at b keeps an out-tangent that is not this
        // segment's end slope): a straight line may do better than the Hermite.
        if (type == interp::kHermite) {
          pair[0].interpolation = interp::kLinear;
          if (scan(m, pair, c, a, b, spf).max < e.max) keys[a].interpolation = interp::kLinear;
        }
        continue;
      }
      // At the worst sample, but not within an eighth of a long segment's ends: splitting one
      // frame off at a time scans the rest again each time, quadratic in the segment's length
      // (fuzz_import_gltf: a 2 KB GLB took minutes).
      const long margin = b - a >= 64 ? (b - a) / 8 : 1;
      const long mid = std::clamp(std::lround(e.at), a + margin, b - margin);
      keys[mid] = key_at(mid, +1);
      ++report.refined_keys;
      work.push_back({a, mid});
      work.push_back({mid, b});
    }
  }

  std::vector<Key<D>> out;
  out.reserve(keys.size());
  for (auto& [f, k] : keys) out.push_back(k);
  report.source_keys = n;
  report.keys = out.size();

  // The whole channel, clamped ends included.
  const double first = std::min(static_cast<double>(keys.begin()->first), c.first());
  const double last = std::max(static_cast<double>(keys.rbegin()->first), c.last());
  const long lo = std::max(0L, static_cast<long>(std::floor(first)) - 1);
  const long hi = static_cast<long>(std::ceil(last)) + 1;
  const ErrorScan e = scan(m, out, c, lo, hi, spf, true);
  report.max_error = e.max;
  report.max_error_frame = e.at;
  report.max_error_at_frames = e.max_at_frames;
  return out;
}

const char* interpolation_name(Interp i) {
  switch (i) {
    case Interp::kStep:
      return "STEP";
    case Interp::kLinear:
      return "LINEAR";
    case Interp::kCubic:
      return "CUBICSPLINE";
  }
  return "?";
}

}  // namespace

Resampled resample(const FrameCurve& c, Target target, double tolerance, int spf,
                   double absolute_tolerance) {
  Resampled r;
  r.report.interpolation = interpolation_name(c.interp());
  spf = std::max(spf, 1);

  if (target == Target::kVec3) {
    r.report.channel = "";  // set by the caller (Translation, ClassicalScale, UniqueScale)
    Mapping<3> m;
    m.at_frame = [&c](long f) {
      Values<3> v;
      c.value(static_cast<double>(f), v.data());
      return v;
    };
    m.of_key = [&c](std::size_t i, const Values<3>&) {
      Values<3> v;
      c.value(c.times()[i], v.data());
      return v;
    };
    m.derivative = [&c](double t, int side, const Values<3>&) {
      Values<3> d;
      c.derivative(t, side, d.data());
      return d;
    };
    m.error = [&c](const std::vector<Vec3Key>& keys, double t) {
      const auto s = reference::sample_keys(keys, t);
      Values<3> g;
      c.value(t, g.data());
      double e = 0;
      for (std::size_t i = 0; i < 3; ++i) e = std::max(e, std::abs((*s)[i] - g[i]));
      return e;
    };
    const double tol = std::min(tolerance * std::max(1.0, c.max_abs_value()), absolute_tolerance);
    r.vec3 = build_keys<3>(c, m, tol, spf, r.report);
    return r;
  }

  r.report.angular = true;
  if (target == Target::kOrientationXY) {
    r.report.channel = "OrientationXY";
    Mapping<6> m;
    m.at_frame = [&c](long f) { return xy_columns(matrix_at(c, static_cast<double>(f))); };
    m.of_key = [&c](std::size_t i, const Values<6>&) {
      return xy_columns(matrix_at(c, c.times()[i]));
    };
    m.derivative = [&c](double t, int side, const Values<6>&) {
      return numeric_derivative<6>(c, t, side,
                                   [](const Quat& q) { return xy_columns(quat_to_matrix(q)); });
    };
    m.error = [&c](const std::vector<OrientationXYKey>& keys, double t) {
      return rotation_angle_between(reference::orientation_xy_rotation(keys, t), matrix_at(c, t));
    };
    r.orientation = build_keys<6>(c, m, tolerance, spf, r.report);
    return r;
  }

  // Euler: a continuous track of angles at every integer frame, unwrapped over sub-frame steps
  // so that fast spins keep their branch.
  r.report.channel = "RotateX/Y/Z";
  const long f0 = std::lround(std::floor(c.first())), f1 = std::lround(std::ceil(c.last()));
  std::vector<Vec3> track(static_cast<std::size_t>(f1 - f0 + 1));
  Vec3 ref = euler_xyz(matrix_at(c, static_cast<double>(f0)), {0, 0, 0});
  track[0] = ref;
  for (long j = 1; j <= (f1 - f0) * spf; ++j) {
    ref = euler_xyz(matrix_at(c, static_cast<double>(f0) + static_cast<double>(j) / spf), ref);
    if (j % spf == 0) track[static_cast<std::size_t>(j / spf)] = ref;
  }
  Mapping<3> m;
  m.at_frame = [&track, f0, f1](long f) {
    const Vec3 v = track[static_cast<std::size_t>(std::clamp(f, f0, f1) - f0)];
    return Values<3>{v[0], v[1], v[2]};
  };
  m.of_key = [&c](std::size_t i, const Values<3>& prev) {
    const Vec3 v = euler_xyz(matrix_at(c, c.times()[i]), i == 0 ? Vec3{0, 0, 0} : prev);
    return Values<3>{v[0], v[1], v[2]};
  };
  m.derivative = [&c](double t, int side, const Values<3>& here) {
    const Vec3 h{here[0], here[1], here[2]};
    return numeric_derivative<3>(c, t, side, [h](const Quat& q) {
      const Vec3 v = euler_xyz(quat_to_matrix(q), h);
      return Values<3>{v[0], v[1], v[2]};
    });
  };
  m.error = [&c](const std::vector<Vec3Key>& keys, double t) {
    const auto s = reference::sample_keys(keys, t);
    const Mat3 r3 = reference::euler_rotation({(*s)[0], (*s)[1], (*s)[2]}, rot_order::kXYZ);
    return rotation_angle_between(r3, matrix_at(c, t));
  };
  const std::vector<Vec3Key> keys = build_keys<3>(c, m, tolerance, spf, r.report);
  for (const Vec3Key& k : keys)
    for (std::size_t a = 0; a < 3; ++a) {
      AngleKey e;
      e.interpolation = k.interpolation;
      e.key = k.key;
      e.value[0] = k.value[a];
      e.differential[0] = k.differential[a];
      r.euler[a].push_back(e);
    }
  return r;
}

Vec3Key constant_vec3(const Vec3& v) {
  return make_key<3>(0, interp::kConst, {v[0], v[1], v[2]}, {});
}

OrientationXYKey constant_orientation(const Mat3& r) {
  return make_key<6>(0, interp::kConst, xy_columns(r), {});
}

std::array<AngleKey, 3> constant_euler(const Mat3& r) {
  const Vec3 e = euler_xyz(r, {0, 0, 0});
  std::array<AngleKey, 3> out;
  for (std::size_t a = 0; a < 3; ++a) out[a] = make_key<1>(0, interp::kConst, {e[a]}, {});
  return out;
}

}  // namespace niff2::gltf::detail
