// SEMANTICS.md §2 and §2.1: a node's channels (or NIFF 1.0 Anim records) → its local transform,
// plus the small vector algebra the other rules share.
#include "reference/rules.hpp"

#include <cmath>
#include <cstddef>
#include <variant>

namespace niff2::reference {

// ---- vector algebra ---------------------------------------------------------------------------

Mat3 Mat3::from_columns(const Vec3& x, const Vec3& y, const Vec3& z) {
  Mat3 r;
  r.m = {x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]};
  return r;
}

Mat3 Mat3::diagonal(const Vec3& d) {
  Mat3 r;
  r.m = {d[0], 0, 0, 0, d[1], 0, 0, 0, d[2]};
  return r;
}

Mat3 Mat3::transposed() const {
  Mat3 r;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) r(row, col) = (*this)(col, row);
  return r;
}

Vec3 operator+(const Vec3& a, const Vec3& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
Vec3 operator-(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec3 operator*(double s, const Vec3& a) {
  return {s * a[0], s * a[1], s * a[2]};
}

Vec3 operator*(const Mat3& m, const Vec3& v) {
  Vec3 r{};
  for (int row = 0; row < 3; ++row) r[row] = m(row, 0) * v[0] + m(row, 1) * v[1] + m(row, 2) * v[2];
  return r;
}

Mat3 operator*(const Mat3& a, const Mat3& b) {
  Mat3 r;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col)
      r(row, col) = a(row, 0) * b(0, col) + a(row, 1) * b(1, col) + a(row, 2) * b(2, col);
  return r;
}

double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

double length(const Vec3& a) {
  return std::sqrt(dot(a, a));
}

Vec3 hadamard(const Vec3& a, const Vec3& b) {
  return {a[0] * b[0], a[1] * b[1], a[2] * b[2]};
}

Vec3 unit_axis(int i) {
  Vec3 e{0, 0, 0};
  e[static_cast<std::size_t>(i)] = 1;
  return e;
}

std::optional<Vec3> gram_schmidt(const Vec3& v, const Vec3& a, double min_residual) {
  const Vec3 r = v - dot(v, a) * a;
  const double len = length(r);
  if (len < min_residual || len == 0) return std::nullopt;
  return (1.0 / len) * r;
}

Vec3 least_aligned_axis(const Vec3& a) {
  int best = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(a[static_cast<std::size_t>(i)]) < std::abs(a[static_cast<std::size_t>(best)]))
      best = i;
  return unit_axis(best);
}

// ---- §2 the channel path ----------------------------------------------------------------------

namespace {

// §2: a channel is present when its bit is set, it has keys (else channel-count-mismatch, treated
// as absent) and the keys strictly increase (§8.1).
template <std::size_t N>
bool channel_present(const ChannelBlock& cb, Channel c, const std::vector<Key<N>>& keys) {
  return (cb.use_animation_channel & channel_bit(c)) != 0 && !keys.empty() && keys_increasing(keys);
}

// §2.1: bits 0–7 all clear, or no NIFF2 block, selects the NIFF 1.0 path.
bool on_channel_path(const AnimGroup& g) {
  return g.channels && (g.channels->use_animation_channel & 0xffu) != 0;
}

LocalSources channel_sources(const ChannelBlock& cb) {
  LocalSources s;
  s.path = LocalPath::kChannels;
  s.translation = channel_present(cb, Channel::kTranslation, cb.translation);
  if (channel_present(cb, Channel::kRotateAxis, cb.rotate_axis)) {
    s.rotation = RotationSource::kRotateAxis;
  } else if (channel_present(cb, Channel::kOrientationXY, cb.orientation_xy)) {
    s.rotation = RotationSource::kOrientationXY;
  } else {
    s.euler_axes = {channel_present(cb, Channel::kRotateX, cb.rotate_x),
                    channel_present(cb, Channel::kRotateY, cb.rotate_y),
                    channel_present(cb, Channel::kRotateZ, cb.rotate_z)};
    if (s.euler_axes[0] || s.euler_axes[1] || s.euler_axes[2]) s.rotation = RotationSource::kEuler;
  }
  if (channel_present(cb, Channel::kUniqueScale, cb.unique_scale))
    s.scale = ScaleSource::kUnique;
  else if (channel_present(cb, Channel::kClassicalScale, cb.classical_scale))
    s.scale = ScaleSource::kClassical;
  return s;
}

// §2.1, §8.7: the records a NIFF 1.0 group's anim_type selects, when they all fit it.
LocalSources niff1_sources(const AnimGroup& g) {
  LocalSources s;
  s.path = LocalPath::kNiff1;
  if (g.records.empty()) return s;  // anim_num = 0
  for (const AnimRecord& r : g.records)
    if (!record_matches(r, g.anim_type)) return s;  // bad-anim-record
  switch (g.anim_type) {
    case static_cast<u32>(AnimType::kStatic):
      s.niff1 = Niff1Source::kStatic;
      break;
    case static_cast<u32>(AnimType::kFull):
      s.niff1 = Niff1Source::kFull;
      break;
    case static_cast<u32>(AnimType::kKey):
      for (std::size_t i = 1; i < g.records.size(); ++i)
        if (!(std::get<AnimKeyBody>(g.records[i - 1].body).key <
              std::get<AnimKeyBody>(g.records[i].body).key))
          return s;  // §8.1: non-increasing KEY records evaluate to identity
      s.niff1 = Niff1Source::kKey;
      break;
    default:  // BILLBOARD_OBJ (record_matches rejected every other type)
      s.path = LocalPath::kBillboard;
      break;
  }
  return s;
}

}  // namespace

bool LocalSources::uses(Channel c) const {
  if (path != LocalPath::kChannels) return false;
  switch (c) {
    case Channel::kTranslation:
      return translation;
    case Channel::kRotateAxis:
      return rotation == RotationSource::kRotateAxis;
    case Channel::kOrientationXY:
      return rotation == RotationSource::kOrientationXY;
    case Channel::kRotateX:
      return rotation == RotationSource::kEuler && euler_axes[0];
    case Channel::kRotateY:
      return rotation == RotationSource::kEuler && euler_axes[1];
    case Channel::kRotateZ:
      return rotation == RotationSource::kEuler && euler_axes[2];
    case Channel::kUniqueScale:
      return scale == ScaleSource::kUnique;
    case Channel::kClassicalScale:
      return scale == ScaleSource::kClassical;
  }
  return false;
}

LocalSources local_sources(const AnimGroup* group) {
  if (group == nullptr) return LocalSources{};  // no AnimGroup: identity
  if (on_channel_path(*group)) return channel_sources(*group->channels);
  return niff1_sources(*group);
}

namespace {

Vec3 vec3(const std::array<double, 3>& a) {
  return {a[0], a[1], a[2]};
}

// The sample of a channel local_sources found present (non-empty, strictly increasing).
template <std::size_t N>
std::array<double, N> sample_present(const std::vector<Key<N>>& keys, double t) {
  return sample_increasing_keys(keys, t);
}

LocalTransform sample_channels(const LocalSources& s, const ChannelBlock& cb, u32 rot_order,
                               double t) {
  LocalTransform out;
  out.path = LocalPath::kChannels;
  for (int c = 0; c < kChannelCount; ++c)
    out.channel_used[static_cast<std::size_t>(c)] = s.uses(static_cast<Channel>(c));

  if (s.translation) out.t = vec3(sample_present(cb.translation, t));
  switch (s.rotation) {
    case RotationSource::kRotateAxis:
      out.R = rotate_axis_rotation(cb.rotate_axis, t);
      break;
    case RotationSource::kOrientationXY:
      out.R = orientation_xy_rotation(cb.orientation_xy, t);
      break;
    case RotationSource::kEuler: {
      // Three independent scalar curves; an absent one is angle 0, combined by the order word.
      Vec3 angles{0, 0, 0};
      const std::vector<AngleKey>* keys[3] = {&cb.rotate_x, &cb.rotate_y, &cb.rotate_z};
      for (std::size_t k = 0; k < 3; ++k)
        if (s.euler_axes[k]) angles[k] = sample_present(*keys[k], t)[0];
      out.R = euler_rotation(angles, rot_order);
      break;
    }
    case RotationSource::kNone:
      break;
  }
  if (s.scale == ScaleSource::kUnique) out.u = vec3(sample_present(cb.unique_scale, t));
  if (s.scale == ScaleSource::kClassical) out.c = vec3(sample_present(cb.classical_scale, t));
  return out;
}

// ---- §2.1 the NIFF 1.0 path -------------------------------------------------------------------

// translate xyz, rotate xyz (Euler angles), scale xyz.
using Niff1Values = std::array<double, 9>;

Niff1Values values_of(const AnimTransform& tr) {
  Niff1Values v{};
  for (std::size_t j = 0; j < 3; ++j) {
    v[j] = static_cast<double>(static_cast<float>(tr.translate[j]));
    v[3 + j] = static_cast<double>(static_cast<float>(tr.rotate[j]));
    v[6 + j] = static_cast<double>(static_cast<float>(tr.scale[j]));
  }
  return v;
}

LocalTransform from_values(const Niff1Values& v, u32 rot_order) {
  LocalTransform out;
  out.path = LocalPath::kNiff1;
  out.t = {v[0], v[1], v[2]};
  out.R = euler_rotation({v[3], v[4], v[5]}, rot_order);  // R_loc of §4.2 (§8.8)
  out.c = {v[6], v[7], v[8]};                             // NIFF 1.0 scale is classical; u = 1
  return out;
}

// §2.1 KEY (increasing keys): segment search over `key` exactly as in §1, interpolated by record
// i's type.
LocalTransform sample_niff1_key(const std::vector<AnimRecord>& records, u32 rot_order, double t) {
  const std::size_t n = records.size();
  auto body = [&](std::size_t i) -> const AnimKeyBody& {
    return std::get<AnimKeyBody>(records[i].body);
  };
  // §1 clamping and segment search (as segment_index, on the records' keys).
  std::size_t i = 0;
  if (!(t > static_cast<double>(body(0).key))) {
    i = 0;
  } else if (t >= static_cast<double>(body(n - 1).key)) {
    i = n - 1;
  } else {
    while (i + 1 < n && static_cast<double>(body(i + 1).key) <= t) ++i;
  }
  const Niff1Values pi = values_of(body(i).transform);
  if (i == n - 1 || !(t > static_cast<double>(body(i).key))) return from_values(pi, rot_order);

  const Niff1Values pn = values_of(body(i + 1).transform);
  const double d = static_cast<double>(body(i + 1).key) - static_cast<double>(body(i).key);
  const double tau = (t - static_cast<double>(body(i).key)) / d;
  const double h00 = 2 * tau * tau * tau - 3 * tau * tau + 1;
  const double h01 = -2 * tau * tau * tau + 3 * tau * tau;
  const double h10 = tau * tau * tau - 2 * tau * tau + tau;
  const double h11 = tau * tau * tau - tau * tau;
  // Hermite with per-frame tangents v_i, v_{i+1} (§1), here given as fractions of m.
  auto hermite = [&](double p0, double p1, double v0, double v1) {
    return h00 * p0 + h01 * p1 + d * (h10 * v0 + h11 * v1);
  };

  Niff1Values out = pi;
  const u32 type = body(i).interpolation;
  for (std::size_t j = 0; j < out.size(); ++j) {
    const double m = (pn[j] - pi[j]) / d;
    switch (type) {
      case interp1::kStatic:  // holds
        break;
      case interp1::kLinear:
        out[j] = pi[j] + tau * (pn[j] - pi[j]);
        break;
      case interp1::kSlowIn:  // v_i = m, v_{i+1} = 0
        out[j] = hermite(pi[j], pn[j], m, 0);
        break;
      case interp1::kSlowOut:  // v_i = 0, v_{i+1} = m
        out[j] = hermite(pi[j], pn[j], 0, m);
        break;
      case interp1::kSlow:  // both 0
        out[j] = hermite(pi[j], pn[j], 0, 0);
        break;
      default:  // §8.2: an unknown type holds p_i
        break;
    }
  }
  return from_values(out, rot_order);
}

LocalTransform sample_niff1(Niff1Source source, const AnimGroup& g, double t) {
  switch (source) {
    case Niff1Source::kStatic:
      return from_values(values_of(std::get<AnimTransform>(g.records[0].body)), g.rot_order);
    case Niff1Source::kFull: {
      // Record clamp(floor(t), 0, anim_num − 1); a t that is not a number gives record 0.
      const std::size_t n = g.records.size();
      std::size_t i = 0;
      if (t >= static_cast<double>(n - 1))
        i = n - 1;
      else if (t >= 1)
        i = static_cast<std::size_t>(std::floor(t));
      return from_values(values_of(std::get<AnimTransform>(g.records[i].body)), g.rot_order);
    }
    case Niff1Source::kKey:
      return sample_niff1_key(g.records, g.rot_order, t);
    case Niff1Source::kNone:
      break;
  }
  LocalTransform identity;
  identity.path = LocalPath::kNiff1;
  return identity;
}

// t = 0, scale 1, R = I here: the caller builds the aim frame from the links (§8.6).
LocalTransform billboard_links(const AnimGroup& g) {
  const auto& bb = std::get<AnimBillboardBody>(g.records[0].body);
  LocalTransform out;
  out.path = LocalPath::kBillboard;
  out.lookat_obj = bb.lookat_obj;
  out.upper_obj = bb.upper_obj;
  return out;
}

}  // namespace

// The record tag and body layout each anim_type expects (§2.1, §8.7).
bool record_matches(const AnimRecord& r, u32 anim_type) {
  switch (anim_type) {
    case static_cast<u32>(AnimType::kStatic):
      return r.tag == tag::kAnimStatic && std::holds_alternative<AnimTransform>(r.body);
    case static_cast<u32>(AnimType::kFull):
      return r.tag == tag::kAnimFull && std::holds_alternative<AnimTransform>(r.body);
    case static_cast<u32>(AnimType::kKey):
      return r.tag == tag::kAnimKey && std::holds_alternative<AnimKeyBody>(r.body);
    case static_cast<u32>(AnimType::kBillboardObj):
      return r.tag == tag::kAnimBillboardObj && std::holds_alternative<AnimBillboardBody>(r.body);
    default:
      return false;  // an anim_type outside {0, 2, 3, 4}: every record is a mismatch (§8.7)
  }
}

LocalTransform sample_local(const AnimGroup* group, double t) {
  const LocalSources sources = local_sources(group);
  switch (sources.path) {
    case LocalPath::kChannels:
      return sample_channels(sources, *group->channels, group->rot_order, t);
    case LocalPath::kNiff1:
      return sample_niff1(sources.niff1, *group, t);
    case LocalPath::kBillboard:
      return billboard_links(*group);
    case LocalPath::kIdentity:
      break;
  }
  return LocalTransform{};
}

}  // namespace niff2::reference
