// Scene → CompiledClip (docs/fast-engine.md, docs/data-layout.md "Compiled clips").
//
// Every node's local-transform inputs become tracks of segment records (one cubic per key
// segment in local time, SEMANTICS §1 and §2.1), laid out so that each run of slots with the same
// inputs is fed by one section of consecutive tracks. Which channels count follows
// reference::sample_local exactly: presence (§2, §8.1), precedence (RotateAxis > OrientationXY >
// RotateX/Y/Z, UniqueScale > ClassicalScale), the NIFF 1.0 path (§2.1, §8.7) and the IK rules of
// §6 (Joint channels ignored but UniqueScale with more than one key). Channels of one node whose
// keys fall on the same frames are merged into one track.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <span>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <variant>
#include <vector>

#include "compile/clip_data.hpp"
#include "kernels/kernels.hpp"
#include "niff2/engine.hpp"
#include "reference/rules.hpp"

namespace niff2 {

namespace engine {

std::size_t Layout::bytes() const {
  return sizeof(Layout) + sections.size() * sizeof(Section) +
         rotations.size() * sizeof(RotationRun) + batched.size() * sizeof(BatchedNode) +
         special.size() * sizeof(SpecialNode) + chains.size() * sizeof(ChainLayout) +
         levels.size() * sizeof(Level) + slot_linear_is_q.size();
}

namespace {

// ---- what a node's local transform is made of (reference::sample_local) -------------------------

enum class Source : std::uint8_t { kNone, kChannels, kNiff1Key, kNiff1Hold };

// Channels whose keys fall on the same frames share one track (clip_data.hpp).
enum class Merge : std::uint8_t {
  kNone,   // one track per channel
  kEuler,  // RotateX/Y/Z in one 3-component track (absent axes: 0)
  kTR,     // Translation + Euler angles (6)
  kTRS,    // Translation + Euler angles + UniqueScale or ClassicalScale (9)
};

struct LocalSpec {
  Source source = Source::kNone;
  Merge merge = Merge::kNone;
  const AnimGroup* group = nullptr;  // dedup key of the tracks
  RotationKind rot = RotationKind::kNone;
  std::uint8_t euler_order = 0;
  std::uint8_t flags = 0;
  // Channel path.
  const std::vector<Vec3Key>* translation = nullptr;
  const std::vector<Vec3Key>* unique_scale = nullptr;
  const std::vector<Vec3Key>* classical_scale = nullptr;
  const std::vector<AngleKey>* angle[3] = {nullptr, nullptr, nullptr};  // absent: angle 0
  const std::vector<RotateAxisKey>* axis = nullptr;
  const std::vector<OrientationXYKey>* oxy = nullptr;
};

template <std::size_t A, std::size_t B>
bool same_frames(const std::vector<Key<A>>& a, const std::vector<Key<B>>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].key != b[i].key) return false;
  return true;
}

std::uint8_t euler_order_of(u32 word) {
  return static_cast<std::uint8_t>(kernels::euler_order_from_word(word));  // invalid: XYZ (§2)
}

// Decides which channels share a track.
void choose_merge(LocalSpec& s) {
  if (s.rot != RotationKind::kEuler) return;
  const std::vector<AngleKey>* ref = nullptr;
  for (const auto* a : s.angle) {
    if (!a) continue;
    if (ref && !same_frames(*ref, *a)) return;
    ref = a;
  }
  s.merge = Merge::kEuler;
  if (!s.translation || !same_frames(*s.translation, *ref)) return;
  const std::vector<Vec3Key>* scale = s.unique_scale ? s.unique_scale : s.classical_scale;
  if (!scale) {
    s.merge = Merge::kTR;
  } else if (same_frames(*scale, *ref)) {
    s.merge = Merge::kTRS;
  }
}

// The channel path: the channels reference::local_sources chose, as tracks.
LocalSpec channel_spec(const AnimGroup& g, const reference::LocalSources& sources) {
  const ChannelBlock& cb = *g.channels;
  LocalSpec s;
  s.source = Source::kChannels;
  s.group = &g;
  if (sources.translation) {
    s.translation = &cb.translation;
    s.flags |= kHasT;
  }
  switch (sources.rotation) {
    case reference::RotationSource::kRotateAxis:
      s.rot = RotationKind::kAxis;
      s.axis = &cb.rotate_axis;
      break;
    case reference::RotationSource::kOrientationXY:
      s.rot = RotationKind::kOxy;
      s.oxy = &cb.orientation_xy;
      break;
    case reference::RotationSource::kEuler: {
      const std::vector<AngleKey>* keys[3] = {&cb.rotate_x, &cb.rotate_y, &cb.rotate_z};
      for (std::size_t k = 0; k < 3; ++k)
        if (sources.euler_axes[k]) s.angle[k] = keys[k];
      s.rot = RotationKind::kEuler;
      s.euler_order = euler_order_of(g.rot_order);
      break;
    }
    case reference::RotationSource::kNone:
      break;
  }
  if (s.rot != RotationKind::kNone) s.flags |= kHasR;
  if (sources.scale == reference::ScaleSource::kUnique) {
    s.unique_scale = &cb.unique_scale;
    s.flags |= kHasU;
  } else if (sources.scale == reference::ScaleSource::kClassical) {
    s.classical_scale = &cb.classical_scale;
    s.flags |= kHasC;
  }
  if (s.flags == 0) return LocalSpec{};
  choose_merge(s);
  return s;
}

// The NIFF 1.0 path: one 9-component track of the records (t, Euler angles, classical scale).
LocalSpec niff1_spec(const AnimGroup& g, reference::Niff1Source source) {
  LocalSpec s;
  switch (source) {
    case reference::Niff1Source::kStatic:
    case reference::Niff1Source::kFull:
      s.source = Source::kNiff1Hold;
      break;
    case reference::Niff1Source::kKey:
      s.source = Source::kNiff1Key;
      break;
    case reference::Niff1Source::kNone:
      return s;
  }
  s.group = &g;
  s.rot = RotationKind::kEuler;
  s.euler_order = euler_order_of(g.rot_order);
  s.flags = kHasT | kHasR | kHasC;
  return s;
}

// A BILLBOARD_OBJ group's local transform is the identity: its aim frame is the node's special
// step.
LocalSpec local_spec(const AnimGroup* g) {
  const reference::LocalSources sources = reference::local_sources(g);
  switch (sources.path) {
    case reference::LocalPath::kChannels:
      return channel_spec(*g, sources);
    case reference::LocalPath::kNiff1:
      return niff1_spec(*g, sources.niff1);
    case reference::LocalPath::kBillboard:
    case reference::LocalPath::kIdentity:
      break;
  }
  return {};
}

// SEMANTICS §6: s_k is the Joint's UniqueScale when that channel feeds its transform and has
// more than one key.
bool joint_scaled(const AnimGroup* g) {
  return reference::local_sources(g).scale == reference::ScaleSource::kUnique &&
         g->channels->unique_scale.size() > 1;
}

LocalSpec joint_spec(const AnimGroup* g) {
  LocalSpec s;
  if (!joint_scaled(g)) return s;
  s.source = Source::kChannels;
  s.group = g;
  s.unique_scale = &g->channels->unique_scale;
  s.flags = kHasU;
  return s;
}

// The effector's goal (own translation) and R_E; its scale is unused.
LocalSpec effector_spec(const AnimGroup* g) {
  LocalSpec s = local_spec(g);
  if (s.source != Source::kChannels) return s;
  s.flags &= static_cast<std::uint8_t>(~(kHasU | kHasC));
  s.unique_scale = s.classical_scale = nullptr;
  if (s.flags == 0) return LocalSpec{};
  s.merge = Merge::kNone;
  choose_merge(s);
  return s;
}

// ---- segment records ----------------------------------------------------------------------------

// One component of a track: its keys' frames, interpolation types, values and differentials.
struct Component {
  const u32* frames = nullptr;  // shared by every component of a track
  std::vector<u32> type;
  std::vector<double> value, diff;
};

template <std::size_t N>
void append_components(const std::vector<Key<N>>& keys, std::vector<Component>& out) {
  for (std::size_t c = 0; c < N; ++c) {
    Component comp;
    for (const Key<N>& k : keys) {
      comp.type.push_back(k.interpolation);
      comp.value.push_back(static_cast<float>(k.value[c]));
      comp.diff.push_back(static_cast<float>(k.differential[c]));
    }
    out.push_back(std::move(comp));
  }
}

void append_zero(std::size_t n, std::vector<Component>& out) {
  Component comp;
  comp.type.assign(n, interp::kConst);
  comp.value.assign(n, 0.0);
  comp.diff.assign(n, 0.0);
  out.push_back(std::move(comp));
}

// NIFF 1.0 record values: translate xyz, rotate xyz, scale xyz.
std::array<double, 9> niff1_values(const AnimTransform& tr) {
  std::array<double, 9> v{};
  for (std::size_t j = 0; j < 3; ++j) {
    v[j] = static_cast<double>(static_cast<float>(tr.translate[j]));
    v[3 + j] = static_cast<double>(static_cast<float>(tr.rotate[j]));
    v[6 + j] = static_cast<double>(static_cast<float>(tr.scale[j]));
  }
  return v;
}

// Extra records that splitting ill-conditioned segments may add to a clip (RecordWriter), and what
// it did. The budget keeps a clip's size proportional to its input on adversarial files.
struct SplitBudget {
  std::size_t extra_records = 0;  // left to spend
  std::size_t split = 0;          // segments stored as several records
  std::size_t unsplit = 0;        // segments with a piece that needed splitting but was kept whole
};

// A float Horner cubic with rounded coefficients errs by at most about 7·2^-24·T, T the sum of its
// term magnitudes |c0| + |c1|·δ + |c2|·δ² + |c3|·δ³ over a piece of length δ (γ_6 for the three
// multiply-adds, plus the coefficients' own rounding). A piece is kept whole while that bound
// stays within 1e-4 times the component's scale (Measure: §7's max(1, |p|) at its smallest |p|
// for a value, 1 for an angle, the length for a normalised vector): T <= kTermLimit times it.
constexpr double kTermLimit = 1e-4 / (7 * 0x1p-24);  // about 240

using Polynomial = std::array<double, 4>;  // c0 + u(c1 + u(c2 + u c3)), u from the segment's key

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

// The cubic about a new origin: p(at + w) as c0 + w(c1 + w(c2 + w c3)).
Polynomial shifted(const Polynomial& p, double at) {
  return {value_at(p, at), slope_at(p, at), p[2] + 3 * p[3] * at, p[3]};
}

// How a component's rounding is judged (well_conditioned).
enum class Measure : std::uint8_t {
  kValue,      // translations, scales: against §7's max(1, |p|)
  kAngle,      // radians: a rotation's entries move by its absolute error, so against 1, or
               // for a large angle against |θ|/60 (splitting cannot beat its own rounding)
  kDirection,  // x, y, z (three in a row) of a vector §2 normalises: against its length
};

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

// Whether each component's cubic on the piece [a, b] of its segment, re-expanded about a, keeps
// the rounding bound above within the tolerance everywhere on the piece. A long HERMITE segment
// whose tangents are large against its values (196852 frames, |v| = 0.4) has terms thousands of
// times its values near its ends, where the reference is exact, and one float cubic missed §7
// there (corpus regress_long_hermite_segment.niff); so does a cubic from a large value to near
// 0, whose c0 alone is large against the value at its end. A vector §2 normalises (n(·), GS(·))
// needs its rounding small against its length, however short: an OrientationXY Y going linearly
// from unit length to 0 over 31264 frames missed by 7.5× near its end, where §7's max(1, |p|)
// had passed it (regress_vanishing_y.niff).
bool well_conditioned(const std::vector<Polynomial>& polys, std::span<const Measure> measures,
                      double a, double b) {
  std::vector<double> scale(polys.size(), 1.0);
  for (std::size_t c = 0; c < polys.size(); ++c) {
    const Measure m = c < measures.size() ? measures[c] : Measure::kValue;
    if (m == Measure::kValue) scale[c] = std::max(1.0, smallest_magnitude(polys[c], a, b));
    if (m == Measure::kAngle) scale[c] = std::max(1.0, smallest_magnitude(polys[c], a, b) / 60);
    if (m == Measure::kDirection && c + 3 <= polys.size()) {
      const double length = smallest_length(polys, c, a, b);
      scale[c] = scale[c + 1] = scale[c + 2] = length;
      c += 2;
    }
  }
  const double d = b - a;
  for (std::size_t i = 0; i < polys.size(); ++i) {
    const Polynomial c = shifted(polys[i], a);
    const double terms =
        std::fabs(c[0]) + d * (std::fabs(c[1]) + d * (std::fabs(c[2]) + d * std::fabs(c[3])));
    if (terms > kTermLimit * scale[i]) return false;  // NaN passes: nothing to gain
  }
  return true;
}

class RecordWriter {
 public:
  // measures: how each component's rounding is judged (well_conditioned; kValue if absent).
  RecordWriter(TrackClass cls, std::vector<float>& out, SplitBudget& budget,
               std::vector<Measure> measures = {})
      : cls_(cls), out_(out), budget_(budget), measures_(std::move(measures)) {}

  // A cubic track over `frames` (strictly increasing) from per-component keys. Segment i ends
  // with key i+1's differential (NIFF 2.0, §8.3) or, given end_tangents, with
  // end_tangents[c][i] (NIFF 1.0, whose record i sets both tangents of its segment).
  std::pair<std::int32_t, std::int32_t> add(
      const std::vector<u32>& frames, const std::vector<Component>& comps,
      const std::vector<std::vector<double>>* end_tangents = nullptr) {
    const std::size_t n = frames.size();
    const std::int32_t first = next();
    std::vector<Polynomial> polys(comps.size());
    for (std::size_t i = 0; i < n; ++i) {
      const double k0 = frames[i];
      const float lo = i == 0 ? -kBigTime : static_cast<float>(k0);
      if (i + 1 == n) {  // the last key's type is never used: its value from then on
        for (std::size_t c = 0; c < comps.size(); ++c) polys[c] = {comps[c].value[i], 0, 0, 0};
        push(lo, kBigTime, static_cast<float>(k0), polys);
        continue;
      }
      const double k1 = frames[i + 1];
      for (std::size_t c = 0; c < comps.size(); ++c) {
        const Component& m = comps[c];
        const double v1 = end_tangents ? (*end_tangents)[c][i] : m.diff[i + 1];
        polys[c] = kernels::segment_polynomial(m.type[i], k0, k1, m.value[i], m.value[i + 1],
                                               m.diff[i], v1);
      }
      const std::size_t records = out_.size();
      bool kept_whole = false;
      push_pieces(lo, k0, 0, k1 - k0, polys, kept_whole);
      if (out_.size() - records > static_cast<std::size_t>(class_stride(cls_))) ++budget_.split;
      if (kept_whole) ++budget_.unsplit;
    }
    return {first, next() - class_stride(cls_)};
  }

  // NIFF 1.0 KEY records (increasing keys), §2.1.
  std::pair<std::int32_t, std::int32_t> add_niff1_key(const AnimGroup& g) {
    const std::size_t n = g.records.size();
    auto body = [&](std::size_t i) -> const AnimKeyBody& {
      return std::get<AnimKeyBody>(g.records[i].body);
    };
    std::vector<u32> frames(n);
    std::vector<Component> comps(9);
    std::vector<std::vector<double>> end_tangent(9);
    for (std::size_t i = 0; i < n; ++i) frames[i] = body(i).key;
    for (std::size_t i = 0; i < n; ++i) {
      const auto p = niff1_values(body(i).transform);
      const auto q = i + 1 < n ? niff1_values(body(i + 1).transform) : p;
      const double d = i + 1 < n ? double(frames[i + 1]) - double(frames[i]) : 1;
      for (std::size_t c = 0; c < 9; ++c) {
        const double m = (q[c] - p[c]) / d;
        u32 type = interp::kConst;  // STATIC 0 and unknown types hold (§8.2)
        double v0 = 0, v1 = 0;
        switch (body(i).interpolation) {
          case interp1::kLinear:
            type = interp::kLinear;
            break;
          case interp1::kSlowIn:  // Hermite, v_i = m, v_{i+1} = 0
            type = interp::kHermite;
            v0 = m;
            break;
          case interp1::kSlowOut:  // v_i = 0, v_{i+1} = m
            type = interp::kHermite;
            v1 = m;
            break;
          case interp1::kSlow:  // both 0
            type = interp::kHermite;
            break;
          default:
            break;
        }
        comps[c].type.push_back(type);
        comps[c].value.push_back(p[c]);
        comps[c].diff.push_back(v0);  // both tangents of segment i come from record i's type
        end_tangent[c].push_back(v1);
      }
    }
    return add(frames, comps, &end_tangent);
  }

  // NIFF 1.0 STATIC (record 0) and FULL (record clamp(floor(t), 0, n − 1): [i, i + 1)).
  std::pair<std::int32_t, std::int32_t> add_niff1_hold(const AnimGroup& g) {
    const std::size_t n = g.anim_type == static_cast<u32>(AnimType::kStatic) ? 1 : g.records.size();
    const std::int32_t first = next();
    std::vector<Polynomial> hold(9);
    for (std::size_t i = 0; i < n; ++i) {
      const auto v = niff1_values(std::get<AnimTransform>(g.records[i].body));
      for (std::size_t c = 0; c < 9; ++c) hold[c] = {v[c], 0, 0, 0};
      push(i == 0 ? -kBigTime : static_cast<float>(i),
           i + 1 == n ? kBigTime : static_cast<float>(i + 1), static_cast<float>(i), hold);
    }
    return {first, next() - class_stride(cls_)};
  }

 private:
  std::int32_t next() const { return static_cast<std::int32_t>(out_.size()); }

  // Records for [k0 + a, k0 + b) of a segment starting at key k0 (a, b whole frames), halved at
  // whole frames until each piece is well_conditioned or one frame long. Each piece's cubic is
  // the segment's, re-expanded in double about the piece's start as its float will hold it.
  void push_pieces(float lo, double k0, double a, double b, const std::vector<Polynomial>& polys,
                   bool& kept_whole) {
    // One frame is the finest piece. A RotateAxis record's c0 of 0..2 must stay key i's axis
    // (the §8.4 fallback), so its segments are never split; nor are pieces whose halves would
    // not be distinct floats (frames beyond 2^24), nor any once the budget is spent.
    if (b - a >= 2 && !well_conditioned(polys, measures_, a, b)) {
      const double mid = a + std::floor((b - a) / 2);
      const float k_mid = static_cast<float>(k0 + mid);
      const bool splittable = cls_ != TrackClass::kAxis && budget_.extra_records > 0 &&
                              k_mid > static_cast<float>(k0 + a) &&
                              k_mid < static_cast<float>(k0 + b);
      if (splittable) {
        --budget_.extra_records;
        push_pieces(lo, k0, a, mid, polys, kept_whole);
        push_pieces(k_mid, k0, mid, b, polys, kept_whole);
        return;
      }
      kept_whole = true;
    }
    // The piece's cubic about its start as the record's float k holds it; a track's first
    // record keeps the segment's own (u = max(t − k, 0) then gives p_0 before the first key
    // even where float(k_0) != k_0, above 2^24).
    const float k = static_cast<float>(k0 + a);
    const double at = lo == -kBigTime ? 0.0 : static_cast<double>(k) - k0;
    std::vector<Polynomial> piece(polys.size());
    for (std::size_t c = 0; c < polys.size(); ++c) piece[c] = shifted(polys[c], at);
    push(lo, static_cast<float>(k0 + b), k, piece);
  }

  // One record: lo, hi, k, then each power of u for every component, each coefficient rounded
  // once to float (a hold class keeps only c0).
  void push(float lo, float hi, float k, const std::vector<Polynomial>& polys) {
    const std::size_t start = out_.size();
    out_.push_back(lo);
    out_.push_back(hi);
    out_.push_back(k);
    const std::size_t powers = class_cubic(cls_) ? 4 : 1;
    for (std::size_t p = 0; p < powers; ++p)
      for (const Polynomial& c : polys) out_.push_back(static_cast<float>(c[p]));
    out_.resize(start + static_cast<std::size_t>(class_stride(cls_)), 0.0f);
  }
  TrackClass cls_;
  std::vector<float>& out_;
  SplitBudget& budget_;
  std::vector<Measure> measures_;
};

std::size_t group_key_bytes(const AnimGroup& g) {
  std::size_t bytes = 0;
  if (g.channels) {
    const ChannelBlock& cb = *g.channels;
    for (int c = 0; c < kChannelCount; ++c)
      bytes += cb.key_count(static_cast<Channel>(c)) * channel_record_size(static_cast<Channel>(c));
  }
  for (const AnimRecord& r : g.records) {
    if (std::holds_alternative<AnimTransform>(r.body))
      bytes += 52;
    else if (std::holds_alternative<AnimKeyBody>(r.body))
      bytes += 64;
    else if (std::holds_alternative<AnimBillboardBody>(r.body))
      bytes += 20;
    else
      bytes += 12 + std::get<AnimRawBody>(r.body).bytes.size();
  }
  return bytes;
}

// Key record bytes of every AnimGroup a node uses, each group counted once (ClipStats).
std::size_t scene_key_record_bytes(const Scene& scene) {
  std::vector<const AnimGroup*> groups;
  for (const SceneNode& n : scene.nodes())
    if (n.group) groups.push_back(n.group);
  std::sort(groups.begin(), groups.end());
  groups.erase(std::unique(groups.begin(), groups.end()), groups.end());
  std::size_t bytes = 0;
  for (const AnimGroup* g : groups) bytes += group_key_bytes(*g);
  return bytes;
}

// ---- roles: which tracks a slot needs -----------------------------------------------------------

enum Role : int {
  kRoleT,
  kRoleU,
  kRoleC,
  kRoleRX,
  kRoleRY,
  kRoleRZ,
  kRoleEuler,
  kRoleTR,
  kRoleTRU,
  kRoleTRC,
  kRoleAxis,
  kRoleOxy,
  kRoleNiff1Key,
  kRoleNiff1Hold,
  kRoleCount
};

constexpr TrackClass kRoleClass[kRoleCount] = {
    TrackClass::kVec3,   TrackClass::kVec3,   TrackClass::kVec3, TrackClass::kScalar,
    TrackClass::kScalar, TrackClass::kScalar, TrackClass::kVec3, TrackClass::kVec6,
    TrackClass::kVec9,   TrackClass::kVec9,   TrackClass::kAxis, TrackClass::kVec6,
    TrackClass::kVec9,   TrackClass::kHold9};

// The first input plane a role's track writes (clip_data.hpp, InputPlane).
std::uint8_t role_plane(Role r) {
  switch (r) {
    case kRoleT:
    case kRoleTR:
    case kRoleTRU:
    case kRoleTRC:
    case kRoleNiff1Key:
    case kRoleNiff1Hold:
      return kPlaneT;
    case kRoleU:
    case kRoleC:
      return kPlaneScale;
    case kRoleRX:
    case kRoleEuler:
      return kPlaneEuler;
    case kRoleRY:
      return kPlaneEuler + 1;
    case kRoleRZ:
      return kPlaneEuler + 2;
    case kRoleAxis:
    case kRoleOxy:
    default:
      return kPlaneAux;
  }
}

bool has_role(const LocalSpec& s, Role r) {
  if (s.source == Source::kNiff1Key) return r == kRoleNiff1Key;
  if (s.source == Source::kNiff1Hold) return r == kRoleNiff1Hold;
  if (s.source != Source::kChannels) return false;
  const bool full = s.merge == Merge::kTR || s.merge == Merge::kTRS;
  switch (r) {
    case kRoleT:
      return !full && (s.flags & kHasT);
    case kRoleU:
      return s.merge != Merge::kTRS && (s.flags & kHasU);
    case kRoleC:
      return s.merge != Merge::kTRS && (s.flags & kHasC);
    case kRoleRX:
    case kRoleRY:
    case kRoleRZ:
      return s.rot == RotationKind::kEuler && s.merge == Merge::kNone;
    case kRoleEuler:
      return s.merge == Merge::kEuler;
    case kRoleTR:
      return s.merge == Merge::kTR;
    case kRoleTRU:
      return s.merge == Merge::kTRS && (s.flags & kHasU);
    case kRoleTRC:
      return s.merge == Merge::kTRS && (s.flags & kHasC);
    case kRoleAxis:
      return s.rot == RotationKind::kAxis;
    case kRoleOxy:
      return s.rot == RotationKind::kOxy;
    default:
      return false;
  }
}

// The key frames of a track of role r.
template <std::size_t N>
std::vector<u32> frames_of(const std::vector<Key<N>>& keys) {
  std::vector<u32> f;
  for (const auto& k : keys) f.push_back(k.key);
  return f;
}

const std::vector<AngleKey>* first_angle(const LocalSpec& s) {
  for (const auto* a : s.angle)
    if (a) return a;
  return nullptr;
}

void append_angles(const LocalSpec& s, std::size_t n, std::vector<Component>& comps) {
  for (const auto* a : s.angle) {
    if (a)
      append_components(*a, comps);
    else
      append_zero(n, comps);
  }
}

struct Compiler {
  const Scene& scene;
  std::vector<LocalSpec> spec;       // per node
  std::vector<std::uint32_t> slot;   // per node
  std::vector<NodeId> node_of_slot;  // per slot
  Layout layout;
  std::unique_ptr<ClipData> data = std::make_unique<ClipData>();
  std::array<std::vector<float>, kTrackClassCount> records;
  std::map<std::pair<const void*, int>, std::pair<std::int32_t, std::int32_t>> dedup;
  std::pair<std::int32_t, std::int32_t> zero_angle{-1, -1};
  std::size_t key_record_bytes = 0;
  // Splitting may add one record per 32 bytes of key records (a key is 16 to 56), plus 256.
  SplitBudget split_budget;

  explicit Compiler(const Scene& s) : scene(s), key_record_bytes(scene_key_record_bytes(s)) {
    split_budget.extra_records = 256 + key_record_bytes / 32;
  }

  bool is_special(const SceneNode& n) const {
    if (n.ik != IkMode::kOrdinary) return true;
    if (n.billboard.enabled) return true;
    for (const ConstraintSlot& c : n.constraints)
      if (c.active()) return true;
    return false;
  }

  LocalSpec spec_of(const SceneNode& n) const {
    switch (n.ik) {
      case IkMode::kOrdinary:
        return n.billboard.enabled ? LocalSpec{} : local_spec(n.group);
      case IkMode::kJoint0:
      case IkMode::kJoint1:
        return joint_spec(n.group);
      case IkMode::kEffector:
        return effector_spec(n.group);
      case IkMode::kParentFrame:
      case IkMode::kRootFrame:
      default:
        return {};
    }
  }

  // How each component of a role's track is judged when compile splits segments.
  static std::vector<Measure> measures_of(Role r) {
    constexpr Measure V = Measure::kValue, A = Measure::kAngle, D = Measure::kDirection;
    switch (r) {
      case kRoleRX:
      case kRoleRY:
      case kRoleRZ:
        return {A};
      case kRoleEuler:
        return {A, A, A};
      case kRoleTR:
        return {V, V, V, A, A, A};
      case kRoleTRU:
      case kRoleTRC:
      case kRoleNiff1Key:
        return {V, V, V, A, A, A, V, V, V};
      case kRoleAxis:
        return {D, D, D, A};
      case kRoleOxy:
        return {D, D, D, D, D, D};
      default:
        return {};  // translations and scales: kValue
    }
  }

  // Records of the track of role r for a node with spec s: [first, last] offsets.
  std::pair<std::int32_t, std::int32_t> track_for(const LocalSpec& s, Role r) {
    const TrackClass cls = kRoleClass[r];
    RecordWriter w(cls, records[static_cast<int>(cls)], split_budget, measures_of(r));
    if (r >= kRoleRX && r <= kRoleRZ && s.angle[r - kRoleRX] == nullptr) {
      if (zero_angle.first < 0) {
        std::vector<Component> zero;
        append_zero(1, zero);
        zero_angle = w.add({0}, zero);
      }
      return zero_angle;
    }
    const auto key = std::make_pair(static_cast<const void*>(s.group), static_cast<int>(r));
    if (auto it = dedup.find(key); it != dedup.end()) return it->second;
    std::vector<Component> comps;
    std::vector<u32> frames;
    std::pair<std::int32_t, std::int32_t> range;
    switch (r) {
      case kRoleT:
        append_components(*s.translation, comps);
        range = w.add(frames_of(*s.translation), comps);
        break;
      case kRoleU:
        append_components(*s.unique_scale, comps);
        range = w.add(frames_of(*s.unique_scale), comps);
        break;
      case kRoleC:
        append_components(*s.classical_scale, comps);
        range = w.add(frames_of(*s.classical_scale), comps);
        break;
      case kRoleRX:
      case kRoleRY:
      case kRoleRZ: {
        const auto& keys = *s.angle[r - kRoleRX];
        append_components(keys, comps);
        range = w.add(frames_of(keys), comps);
        break;
      }
      case kRoleEuler:
        frames = frames_of(*first_angle(s));
        append_angles(s, frames.size(), comps);
        range = w.add(frames, comps);
        break;
      case kRoleTR:
      case kRoleTRU:
      case kRoleTRC:
        frames = frames_of(*s.translation);
        append_components(*s.translation, comps);
        append_angles(s, frames.size(), comps);
        if (r == kRoleTRU) append_components(*s.unique_scale, comps);
        if (r == kRoleTRC) append_components(*s.classical_scale, comps);
        range = w.add(frames, comps);
        break;
      case kRoleAxis:
        append_components(*s.axis, comps);
        range = w.add(frames_of(*s.axis), comps);
        break;
      case kRoleOxy:
        append_components(*s.oxy, comps);
        range = w.add(frames_of(*s.oxy), comps);
        break;
      case kRoleNiff1Key:
        range = w.add_niff1_key(*s.group);
        break;
      case kRoleNiff1Hold:
      default:
        range = w.add_niff1_hold(*s.group);
        break;
    }
    dedup.emplace(key, range);
    return range;
  }

  void assign_slots() {
    const std::size_t n = scene.nodes().size();
    spec.resize(n);
    for (NodeId v = 0; v < n; ++v) spec[v] = spec_of(scene.node(v));
    node_of_slot.resize(n);
    for (NodeId v = 0; v < n; ++v) node_of_slot[v] = v;
    // Slots sorted so that nodes with the same inputs are neighbours (one section, one rotation
    // kernel call per run); the hierarchy pass does not care where a slot is.
    auto key = [&](NodeId v) {
      const LocalSpec& s = spec[v];
      return std::make_tuple(scene.node(v).ref.file, static_cast<int>(s.source),
                             static_cast<int>(s.merge), static_cast<int>(s.rot), s.euler_order,
                             (s.flags & kHasT) ? 0 : 1, (s.flags & kHasU) ? 0 : 1,
                             (s.flags & kHasC) ? 0 : 1, v);
    };
    std::sort(node_of_slot.begin(), node_of_slot.end(),
              [&](NodeId a, NodeId b) { return key(a) < key(b); });
    slot.resize(n);
    for (std::uint32_t s = 0; s < n; ++s) slot[node_of_slot[s]] = s;
    layout.node_count = static_cast<std::uint32_t>(n);
    layout.slot_count = static_cast<std::uint32_t>(n);
    layout.padded_slots = static_cast<std::uint32_t>(
        std::max<std::size_t>(kSlotPadding, (n + kSlotPadding - 1) / kSlotPadding * kSlotPadding));
    layout.file_count = static_cast<std::uint32_t>(scene.file_count());
  }

  void build_sections() {
    std::array<std::vector<std::int32_t>, kTrackClassCount> first, last;
    for (int r = 0; r < kRoleCount; ++r) {
      const Role role = static_cast<Role>(r);
      const TrackClass cls = kRoleClass[r];
      const int ci = static_cast<int>(cls);
      std::uint32_t s = 0;
      while (s < layout.slot_count) {
        const NodeId v = node_of_slot[s];
        if (!has_role(spec[v], role)) {
          ++s;
          continue;
        }
        Section sec;
        sec.cls = cls;
        sec.file = static_cast<std::uint16_t>(scene.node(v).ref.file);
        sec.track_begin = static_cast<std::uint32_t>(first[ci].size());
        sec.slot_begin = s;
        sec.plane = role_plane(role);
        while (s < layout.slot_count && has_role(spec[node_of_slot[s]], role) &&
               scene.node(node_of_slot[s]).ref.file == sec.file) {
          const auto [f, l] = track_for(spec[node_of_slot[s]], role);
          first[ci].push_back(f);
          last[ci].push_back(l);
          ++s;
        }
        sec.count = static_cast<std::uint32_t>(s - sec.slot_begin);
        layout.sections.push_back(sec);
      }
    }
    for (int ci = 0; ci < kTrackClassCount; ++ci) {
      layout.track_count[ci] = static_cast<std::uint32_t>(first[ci].size());
      TrackTable& t = data->tracks[ci];
      if (!records[ci].empty()) {
        t.records.assign(records[ci].size() + kRecordPadding, 0.0f);
        std::copy(records[ci].begin(), records[ci].end(), t.records.begin());
      }
      t.first = std::move(first[ci]);
      t.last = std::move(last[ci]);
      const std::size_t stride =
          static_cast<std::size_t>(class_stride(static_cast<TrackClass>(ci)));
      t.start.resize(records[ci].size() / stride);
      for (std::size_t r = 0; r < t.start.size(); ++r)
        t.start[r] = records[ci][r * stride + kRecordLo];
    }
  }

  void build_rotations() {
    std::uint32_t s = 0;
    while (s < layout.slot_count) {
      const LocalSpec& a = spec[node_of_slot[s]];
      if (a.rot == RotationKind::kNone) {
        ++s;
        continue;
      }
      RotationRun run;
      run.kind = a.rot;
      run.euler_order = a.euler_order;
      run.slot_begin = s;
      while (s < layout.slot_count && spec[node_of_slot[s]].rot == a.rot &&
             spec[node_of_slot[s]].euler_order == a.euler_order)
        ++s;
      run.count = s - run.slot_begin;
      layout.rotations.push_back(run);
    }
  }

  std::uint32_t parent_slot(const SceneNode& n) const {
    return n.parent == kNoNode ? layout.root_slot() : slot[n.parent];
  }
  std::int32_t slot_or_none(NodeId v) const {
    return v == kNoNode ? kNoSlot : static_cast<std::int32_t>(slot[v]);
  }
  std::int32_t active_target(const SceneNode& n, Constraint c) const {
    const ConstraintSlot& cs = n.constraints[static_cast<std::size_t>(c)];
    return cs.active() ? slot_or_none(cs.target) : kNoSlot;
  }

  void build_schedule() {
    layout.slot_linear_is_q.assign(layout.padded_slots + 1, 0);
    layout.slot_linear_is_q[layout.root_slot()] = 1;
    for (const SceneNode& n : scene.nodes())
      if (n.ik == IkMode::kOrdinary &&
          n.constraints[static_cast<std::size_t>(Constraint::kClassicalScale)].active())
        layout.needs_kappa = true;
    for (const std::vector<NodeId>& level : scene.levels()) {
      Level lv;
      lv.batched_begin = static_cast<std::uint32_t>(layout.batched.size());
      lv.special_begin = static_cast<std::uint32_t>(layout.special.size());
      for (NodeId v : level) {
        const SceneNode& n = scene.node(v);
        const bool parent_lq = layout.slot_linear_is_q[parent_slot(n)] != 0;
        if (!is_special(n)) {
          const bool lq = parent_lq && (spec[v].flags & kHasC) == 0;
          layout.slot_linear_is_q[slot[v]] = lq ? 1 : 0;
          layout.batched.push_back(
              {v, slot[v], parent_slot(n),
               static_cast<std::uint8_t>(spec[v].flags | (lq ? kLinearIsQ : 0) |
                                         (parent_lq ? kParentLinearIsQ : 0))});
          continue;
        }
        layout.slot_linear_is_q[slot[v]] = special_linear_is_q(n, spec[v].flags, parent_lq);
        SpecialNode sp;
        sp.node = v;
        sp.slot = slot[v];
        sp.parent_slot = parent_slot(n);
        sp.flags = spec[v].flags;
        sp.target.fill(kNoSlot);
        sp.kind = n.ik;
        switch (n.ik) {
          case IkMode::kOrdinary:
            for (int c = 0; c < kConstraintCount; ++c)
              sp.target[static_cast<std::size_t>(c)] = active_target(n, static_cast<Constraint>(c));
            sp.billboard = n.billboard.enabled;
            sp.lookat_slot = slot_or_none(n.billboard.lookat);
            sp.upper_slot = slot_or_none(n.billboard.upper);
            break;
          case IkMode::kJoint0:
          case IkMode::kJoint1:
          case IkMode::kEffector:
            sp.chain = n.chain;
            break;
          case IkMode::kParentFrame:
          case IkMode::kRootFrame:
            break;
        }
        layout.special.push_back(sp);
      }
      lv.batched_end = static_cast<std::uint32_t>(layout.batched.size());
      lv.special_end = static_cast<std::uint32_t>(layout.special.size());
      layout.levels.push_back(lv);
    }
  }

  // Whether a special node's L equals its Q (playback.cpp, evaluate.cpp): IK frames set L = Q,
  // a parent frame copies the parent's, and an ordinary node has L = base · diag(c) with base
  // = Q under a rotation constraint or L_p R otherwise.
  static bool special_linear_is_q(const SceneNode& n, std::uint8_t flags, bool parent_lq) {
    switch (n.ik) {
      case IkMode::kJoint0:
      case IkMode::kJoint1:
      case IkMode::kEffector:
      case IkMode::kRootFrame:
        return true;
      case IkMode::kParentFrame:
        return parent_lq;
      case IkMode::kOrdinary:
      default: {
        auto active = [&](Constraint c) {
          return n.constraints[static_cast<std::size_t>(c)].active();
        };
        if ((flags & kHasC) != 0 || active(Constraint::kClassicalScale)) return false;
        const bool rotation_constraint = active(Constraint::kOrientation) ||
                                         active(Constraint::kDirection) ||
                                         active(Constraint::kUpVector) ||
                                         active(Constraint::kPreferredAxis) || n.billboard.enabled;
        return rotation_constraint || parent_lq;
      }
    }
  }

  void build_chains() {
    for (const IkChain& c : scene.chains()) {
      ChainLayout cl;
      ChainParams cp;
      if (!c.broken && c.joint0 != kNoNode && c.effector != kNoNode) {
        const SceneNode& j0 = scene.node(c.joint0);
        const SceneNode& e = scene.node(c.effector);
        cl.root_slot = slot[c.chain_root];
        cl.joint0_slot = slot_or_none(c.joint0);
        cl.joint1_slot = slot_or_none(c.joint1);
        cl.effector_slot = slot_or_none(c.effector);
        cl.effector_flags = spec[c.effector].flags;
        cl.goal_slot = active_target(e, Constraint::kPosition);
        if (const std::int32_t up = active_target(j0, Constraint::kUpVector); up != kNoSlot) {
          cl.plane = PlaneSource::kUpVector;
          cl.plane_slot = up;
        } else if (const std::int32_t pref = active_target(j0, Constraint::kPreferredAxis);
                   pref != kNoSlot) {
          cl.plane = PlaneSource::kPreferredAxis;
          cl.plane_slot = pref;
        }
        cl.joint0_scaled = (spec[c.joint0].flags & kHasU) != 0;
        const Joint& joint0 = scene.file(j0.ref.file).joints()->elements[j0.ref.index];
        cp.length0 = joint0.length;
        for (std::size_t k = 0; k < 3; ++k) cp.resplane[k] = joint0.resplane_axis[k];
        cp.bend_down = (joint0.joint_type & kJointDown) != 0;
        if (c.joint1 != kNoNode) {
          const SceneNode& j1 = scene.node(c.joint1);
          cl.joint1_scaled = (spec[c.joint1].flags & kHasU) != 0;
          cp.length1 = scene.file(j1.ref.file).joints()->elements[j1.ref.index].length;
        }
      }
      layout.chains.push_back(cl);
      data->chains.push_back(cp);
    }
  }

  void build_stats() {
    ClipStats& st = data->stats;
    st.nodes = layout.node_count;
    st.batched_nodes = layout.batched.size();
    st.special_nodes = layout.special.size();
    st.key_record_bytes = key_record_bytes;
    st.split_segments = split_budget.split;
    st.unsplit_segments = split_budget.unsplit;
    for (int ci = 0; ci < kTrackClassCount; ++ci) {
      const TrackTable& t = data->tracks[ci];
      st.tracks += t.first.size();
      st.segments +=
          records[ci].size() / static_cast<std::size_t>(class_stride(static_cast<TrackClass>(ci)));
      st.segment_bytes += (t.records.size() + t.start.size()) * sizeof(float);
      st.track_bytes += (t.first.size() + t.last.size()) * sizeof(std::int32_t);
    }
    st.layout_bytes = layout.bytes() + data->chains.size() * sizeof(ChainParams) +
                      data->ranges.size() * sizeof(ClipRange);
    st.instance_state_bytes = st.tracks * sizeof(std::int32_t);
  }

  std::unique_ptr<ClipData> run() {
    assign_slots();
    build_sections();
    build_rotations();
    build_schedule();
    build_chains();
    for (std::size_t f = 0; f < scene.file_count(); ++f)
      data->ranges.push_back(clip_range(scene.file(f)));
    build_stats();
    data->layout = std::make_shared<const Layout>(std::move(layout));
    return std::move(data);
  }
};

}  // namespace
}  // namespace engine

CompiledClip::CompiledClip(std::unique_ptr<engine::ClipData> data) : data_(std::move(data)) {}
CompiledClip::~CompiledClip() = default;

std::size_t CompiledClip::node_count() const {
  return data_->layout->node_count;
}
std::size_t CompiledClip::file_count() const {
  return data_->layout->file_count;
}
ClipRange CompiledClip::range(std::size_t file) const {
  return data_->ranges.at(file);
}
const ClipStats& CompiledClip::stats() const {
  return data_->stats;
}

std::shared_ptr<const CompiledClip> compile(const Scene& scene) {
  engine::Compiler c(scene);
  return std::shared_ptr<const CompiledClip>(new CompiledClip(c.run()));
}

}  // namespace niff2
