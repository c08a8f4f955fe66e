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
// as absent) and the keys strictly increase (§8.1). Returns the sample, or nullopt when absent.
template <std::size_t N>
std::optional<std::array<double, N>> sample_channel(const ChannelBlock& cb, Channel c,
                                                    const std::vector<Key<N>>& keys, double t) {
  if ((cb.use_animation_channel & channel_bit(c)) == 0) return std::nullopt;
  return sample_keys(keys, t);  // nullopt for an empty or non-increasing array
}

template <std::size_t N>
bool channel_present(const ChannelBlock& cb, Channel c, const std::vector<Key<N>>& keys) {
  return (cb.use_animation_channel & channel_bit(c)) != 0 && !keys.empty() && keys_increasing(keys);
}

void set_used(LocalTransform& out, Channel c) {
  out.channel_used[static_cast<std::size_t>(c)] = true;
}

Vec3 vec3(const std::array<double, 3>& a) {
  return {a[0], a[1], a[2]};
}

LocalTransform sample_channels(const ChannelBlock& cb, u32 rot_order, double t) {
  LocalTransform out;
  out.path = LocalPath::kChannels;

  if (const auto v = sample_channel(cb, Channel::kTranslation, cb.translation, t)) {
    out.t = vec3(*v);
    set_used(out, Channel::kTranslation);
  }

  // Rotation precedence (§2): RotateAxis > OrientationXY > RotateX/Y/Z.
  if (channel_present(cb, Channel::kRotateAxis, cb.rotate_axis)) {
    out.R = rotate_axis_rotation(cb.rotate_axis, t);
    set_used(out, Channel::kRotateAxis);
  } else if (channel_present(cb, Channel::kOrientationXY, cb.orientation_xy)) {
    out.R = orientation_xy_rotation(cb.orientation_xy, t);
    set_used(out, Channel::kOrientationXY);
  } else {
    // Three independent scalar curves; an absent one is angle 0, combined by the order word.
    Vec3 angles{0, 0, 0};
    bool any = false;
    const Channel axes[3] = {Channel::kRotateX, Channel::kRotateY, Channel::kRotateZ};
    const std::vector<AngleKey>* keys[3] = {&cb.rotate_x, &cb.rotate_y, &cb.rotate_z};
    for (std::size_t k = 0; k < 3; ++k) {
      if (const auto v = sample_channel(cb, axes[k], *keys[k], t)) {
        angles[k] = (*v)[0];
        set_used(out, axes[k]);
        any = true;
      }
    }
    if (any) out.R = euler_rotation(angles, rot_order);
  }

  // Scale precedence (§2): UniqueScale > ClassicalScale.
  if (const auto u = sample_channel(cb, Channel::kUniqueScale, cb.unique_scale, t)) {
    out.u = vec3(*u);
    set_used(out, Channel::kUniqueScale);
  } else if (const auto c = sample_channel(cb, Channel::kClassicalScale, cb.classical_scale, t)) {
    out.c = vec3(*c);
    set_used(out, Channel::kClassicalScale);
  }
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

// §2.1 KEY: segment search over `key` exactly as in §1, interpolated by record i's type.
LocalTransform sample_niff1_key(const std::vector<AnimRecord>& records, u32 rot_order, double t) {
  const std::size_t n = records.size();
  auto body = [&](std::size_t i) -> const AnimKeyBody& {
    return std::get<AnimKeyBody>(records[i].body);
  };
  for (std::size_t i = 1; i < n; ++i)
    if (!(body(i - 1).key < body(i).key)) {
      LocalTransform identity;  // §8.1: non-increasing KEY records evaluate to identity
      identity.path = LocalPath::kNiff1;
      return identity;
    }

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

LocalTransform sample_niff1(const AnimGroup& g, double t) {
  LocalTransform identity;
  identity.path = LocalPath::kNiff1;
  const std::size_t n = g.records.size();
  if (n == 0) return identity;  // anim_num = 0
  for (const AnimRecord& r : g.records)
    if (!record_matches(r, g.anim_type)) return identity;  // bad-anim-record (§2.1, §8.7)

  switch (g.anim_type) {
    case static_cast<u32>(AnimType::kStatic):
      return from_values(values_of(std::get<AnimTransform>(g.records[0].body)), g.rot_order);
    case static_cast<u32>(AnimType::kFull): {
      // Record clamp(floor(t), 0, anim_num − 1); a t that is not a number gives record 0.
      std::size_t i = 0;
      if (t >= static_cast<double>(n - 1))
        i = n - 1;
      else if (t >= 1)
        i = static_cast<std::size_t>(std::floor(t));
      return from_values(values_of(std::get<AnimTransform>(g.records[i].body)), g.rot_order);
    }
    case static_cast<u32>(AnimType::kKey):
      return sample_niff1_key(g.records, g.rot_order, t);
    default: {  // kBillboardObj (record_matches rejected every other type)
      // t = 0, scale 1, R = I here: the caller builds the aim frame from the links (§8.6).
      const auto& bb = std::get<AnimBillboardBody>(g.records[0].body);
      LocalTransform out;
      out.path = LocalPath::kBillboard;
      out.lookat_obj = bb.lookat_obj;
      out.upper_obj = bb.upper_obj;
      return out;
    }
  }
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
  if (group == nullptr) return LocalTransform{};  // no AnimGroup: identity
  // §2.1: bits 0–7 all clear, or no NIFF2 block, selects the NIFF 1.0 path.
  if (group->channels && (group->channels->use_animation_channel & 0xffu) != 0)
    return sample_channels(*group->channels, group->rot_order, t);
  return sample_niff1(*group, t);
}

}  // namespace niff2::reference
