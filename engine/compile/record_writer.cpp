// Step 3 of compile: the record writer (record_writer.hpp).
#include "compile/record_writer.hpp"

#include <cmath>
#include <cstring>
#include <variant>

#include "kernels/kernels.hpp"

namespace niff2::compiler {

namespace {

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

}  // namespace

void append_zero(std::size_t n, std::vector<Component>& out) {
  Component component;
  component.type.assign(n, interp::kConst);
  component.value.assign(n, 0.0);
  component.diff.assign(n, 0.0);
  out.push_back(std::move(component));
}

TrackRange RecordWriter::add(const std::vector<u32>& frames,
                             const std::vector<Component>& components,
                             const std::vector<std::vector<double>>* end_tangents) {
  const std::size_t n = frames.size();
  const std::int32_t first = next();
  std::vector<Polynomial> polys(components.size());
  for (std::size_t i = 0; i < n; ++i) {
    const double k0 = frames[i];
    const float lo = i == 0 ? -kBigTime : static_cast<float>(k0);
    if (i + 1 == n) {  // the last key's type is never used: its value from then on
      for (std::size_t c = 0; c < components.size(); ++c)
        polys[c] = {components[c].value[i], 0, 0, 0};
      push(lo, kBigTime, static_cast<float>(k0), polys);
      continue;
    }
    const double k1 = frames[i + 1];
    for (std::size_t c = 0; c < components.size(); ++c) {
      const Component& m = components[c];
      const double v1 = end_tangents ? (*end_tangents)[c][i] : m.diff[i + 1];
      polys[c] =
          kernels::segment_polynomial(m.type[i], k0, k1, m.value[i], m.value[i + 1], m.diff[i], v1);
    }
    const std::size_t records = out_.size();
    bool kept_whole = false;
    push_pieces(lo, k0, 0, k1 - k0, polys, kept_whole);
    if (out_.size() - records > static_cast<std::size_t>(written_stride(class_))) ++budget_.split;
    if (kept_whole) ++budget_.unsplit;
  }
  return {first, next() - written_stride(class_)};
}

bool keys_representable(const std::vector<u32>& frames, const std::vector<Component>& components,
                        std::span<const Measure> measures, double share) {
  const std::size_t n = frames.size();
  if (n == 0 || frames.back() >= (1u << 24)) return false;
  for (const Component& m : components)
    for (std::size_t i = 0; i < n; ++i)
      if (!(std::fabs(m.value[i]) <= 1e30 && std::fabs(m.diff[i]) <= 1e30)) return false;
  std::vector<Polynomial> polys(components.size());
  std::vector<double> terms(components.size());
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double d = double(frames[i + 1]) - double(frames[i]);
    for (std::size_t c = 0; c < components.size(); ++c) {
      const Component& m = components[c];
      const bool constant = m.value[i] == m.value[i + 1] && m.diff[i] == 0 && m.diff[i + 1] == 0;
      if (m.type[i] != interp::kHermite && !constant) return false;
      polys[c] = kernels::segment_polynomial(interp::kHermite, frames[i], frames[i + 1], m.value[i],
                                             m.value[i + 1], m.diff[i], m.diff[i + 1]);
      terms[c] = std::fabs(m.value[i]) + std::fabs(m.value[i + 1]) +
                 d * (std::fabs(m.diff[i]) + std::fabs(m.diff[i + 1]));
    }
    if (!keys_conditioned(polys, terms, measures, d, share)) return false;
  }
  return true;
}

// Key record i's bounds: lo, hi, k, w = 1 / (k_{i+1} − k_i) rounded once (0 on the last).
void RecordWriter::push_key_bounds(const std::vector<u32>& frames, std::size_t i) {
  const bool last = i + 1 == frames.size();
  out_.push_back(i == 0 ? -kBigTime : static_cast<float>(frames[i]));
  out_.push_back(last ? kBigTime : static_cast<float>(frames[i + 1]));
  out_.push_back(static_cast<float>(frames[i]));
  out_.push_back(last ? 0.0f
                      : static_cast<float>(1.0 / (double(frames[i + 1]) - double(frames[i]))));
}

TrackRange RecordWriter::add_keys(const std::vector<u32>& frames,
                                  const std::vector<Component>& components) {
  const std::size_t n = frames.size();
  const std::size_t m = components.size();
  const std::int32_t first = next();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t start = out_.size();
    push_key_bounds(frames, i);
    for (std::size_t c = 0; c < m; ++c) out_.push_back(static_cast<float>(components[c].value[i]));
    for (std::size_t c = 0; c < m; ++c) out_.push_back(static_cast<float>(components[c].diff[i]));
    out_.resize(start + static_cast<std::size_t>(written_stride(class_)), 0.0f);
  }
  return {first, next() - written_stride(class_)};
}

TrackRange RecordWriter::add_quantised_keys(const std::vector<u32>& frames,
                                            const std::vector<std::uint32_t>& index,
                                            const std::vector<std::int16_t>& diff) {
  const std::size_t n = frames.size();
  const auto m = static_cast<std::size_t>(class_components(class_));
  const std::int32_t first = next();
  for (std::size_t i = 0; i < n; ++i) {
    push_key_bounds(frames, i);
    // [lo16[m] u16][d16[m] i16][hi8[m] u8], zero-padded to whole floats, copied as bytes.
    std::vector<unsigned char> bytes(static_cast<std::size_t>(class_stride(class_)) * 4, 0);
    for (std::size_t c = 0; c < m; ++c) {
      const std::uint32_t at = index[i * m + c];
      const auto lo = static_cast<std::uint16_t>(at & 0xffff);
      const std::int16_t d = diff[i * m + c];
      std::memcpy(bytes.data() + 2 * c, &lo, sizeof lo);
      std::memcpy(bytes.data() + 2 * m + 2 * c, &d, sizeof d);
      bytes[4 * m + c] = static_cast<unsigned char>(at >> 16);
    }
    const std::size_t start = out_.size();
    out_.resize(start + static_cast<std::size_t>(class_stride(class_)));
    std::memcpy(out_.data() + start, bytes.data(), bytes.size());
  }
  return {first, next() - written_stride(class_)};
}

TrackRange RecordWriter::add_niff1_key(const AnimGroup& g) {
  const std::size_t n = g.records.size();
  auto body = [&](std::size_t i) -> const AnimKeyBody& {
    return std::get<AnimKeyBody>(g.records[i].body);
  };
  std::vector<u32> frames(n);
  std::vector<Component> components(9);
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
      components[c].type.push_back(type);
      components[c].value.push_back(p[c]);
      components[c].diff.push_back(v0);  // both tangents of segment i come from record i's type
      end_tangent[c].push_back(v1);
    }
  }
  return add(frames, components, &end_tangent);
}

TrackRange RecordWriter::add_niff1_hold(const AnimGroup& g) {
  const std::size_t n = g.anim_type == static_cast<u32>(AnimType::kStatic) ? 1 : g.records.size();
  const std::int32_t first = next();
  std::vector<Polynomial> hold(9);
  for (std::size_t i = 0; i < n; ++i) {
    const auto v = niff1_values(std::get<AnimTransform>(g.records[i].body));
    for (std::size_t c = 0; c < 9; ++c) hold[c] = {v[c], 0, 0, 0};
    push(i == 0 ? -kBigTime : static_cast<float>(i),
         i + 1 == n ? kBigTime : static_cast<float>(i + 1), static_cast<float>(i), hold);
  }
  return {first, next() - written_stride(class_)};
}

// Records for [k0 + a, k0 + b) of a segment starting at key k0 (a, b whole frames), halved at
// whole frames until each piece is well_conditioned or one frame long. Each piece's cubic is
// the segment's, re-expanded in double about the piece's start as its float will hold it.
void RecordWriter::push_pieces(float lo, double k0, double a, double b,
                               const std::vector<Polynomial>& polys, bool& kept_whole) {
  // One frame is the finest piece. A RotateAxis record's c0 of 0..2 must stay key i's axis
  // (the §8.4 fallback), so its segments are never split; nor are pieces whose halves would
  // not be distinct floats (frames beyond 2^24), nor any once the budget is spent.
  if (b - a >= 2 && !well_conditioned(polys, measures_, a, b)) {
    const double mid = a + std::floor((b - a) / 2);
    const float k_mid = static_cast<float>(k0 + mid);
    const bool splittable = class_ != TrackClass::kAxis && budget_.extra_records > 0 &&
                            k_mid > static_cast<float>(k0 + a) &&
                            k_mid < static_cast<float>(k0 + b);
    if (splittable) {
      --budget_.extra_records;
      push_pieces(lo, k0, a, mid, polys, kept_whole);
      push_pieces(k_mid, k0, mid, b, polys, kept_whole);
      return;
    }
    kept_whole = true;
  } else if (b - a < 2 && !well_conditioned(polys, measures_, a, b)) {
    ++budget_.coarse;  // no finer piece: counted, the reference's conditioning decides (§7)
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
void RecordWriter::push(float lo, float hi, float k, const std::vector<Polynomial>& polys) {
  const std::size_t start = out_.size();
  out_.push_back(lo);
  out_.push_back(hi);
  out_.push_back(k);
  const std::size_t powers = class_cubic(class_) ? 4 : 1;
  for (std::size_t p = 0; p < powers; ++p)
    for (const Polynomial& c : polys) out_.push_back(static_cast<float>(c[p]));
  out_.resize(start + static_cast<std::size_t>(written_stride(class_)), 0.0f);
}

}  // namespace niff2::compiler
