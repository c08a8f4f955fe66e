// Test support for the glTF importer: a small glTF writer (JSON with an embedded base64 buffer,
// or GLB) and an independent evaluator of what the file means, written from the glTF 2.0 spec
// (§3.11 and Appendix C, times in seconds and tangents per second, as in the file): sampler
// interpolation (STEP, LINEAR with slerp, CUBICSPLINE) and the node matrix stack
// W = W_parent · T · R · S. The importer's own evaluator (engine/import) works in frames; this one
// does not share a line with it.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "niff2/gltf_import.hpp"

namespace niff2::gltf_test {

using json = nlohmann::json;
using Mat4 = std::array<double, 16>;  // column-major

inline std::string base64(const std::vector<std::uint8_t>& data) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string s;
  std::size_t i = 0;
  for (; i + 2 < data.size(); i += 3) {
    const std::uint32_t v =
        (std::uint32_t{data[i]} << 16) | (std::uint32_t{data[i + 1]} << 8) | data[i + 2];
    s += k[(v >> 18) & 63];
    s += k[(v >> 12) & 63];
    s += k[(v >> 6) & 63];
    s += k[v & 63];
  }
  if (i + 1 == data.size()) {
    const std::uint32_t v = std::uint32_t{data[i]} << 16;
    s += k[(v >> 18) & 63];
    s += k[(v >> 12) & 63];
    s += "==";
  } else if (i + 2 == data.size()) {
    const std::uint32_t v = (std::uint32_t{data[i]} << 16) | (std::uint32_t{data[i + 1]} << 8);
    s += k[(v >> 18) & 63];
    s += k[(v >> 12) & 63];
    s += k[(v >> 6) & 63];
    s += '=';
  }
  return s;
}

// One animation sampler as the file holds it.
struct Sampler {
  std::string interpolation;  // "STEP", "LINEAR", "CUBICSPLINE"
  std::vector<float> times;   // seconds
  std::vector<float> output;  // CUBICSPLINE: [in-tangent, value, out-tangent] per key
  int width = 3;              // 3, or 4 for rotation quaternions (x, y, z, w)
};

struct Node {
  std::string name;
  std::array<double, 3> t{0, 0, 0};
  std::array<double, 4> r{0, 0, 0, 1};
  std::array<double, 3> s{1, 1, 1};
  int parent = -1;
  std::vector<int> children;
  const Sampler* anim[3] = {nullptr, nullptr, nullptr};  // translation, rotation, scale
};

class GltfDoc {
 public:
  GltfDoc() {
    doc_["asset"] = {{"version", "2.0"}, {"generator", "niff2 tests"}};
    doc_["scene"] = 0;
    doc_["scenes"] = json::array({json{{"name", "TestScene"}, {"nodes", json::array()}}});
    doc_["nodes"] = json::array();
  }

  // A node; `root` lists it in the scene.
  int node(const std::string& name, std::array<double, 3> t = {0, 0, 0},
           std::array<double, 4> r = {0, 0, 0, 1}, std::array<double, 3> s = {1, 1, 1},
           int parent = -1) {
    const int i = static_cast<int>(nodes_.size());
    Node n;
    n.name = name;
    n.t = t;
    n.r = r;
    n.s = s;
    n.parent = parent;
    nodes_.push_back(n);
    json j = {{"name", name}};
    if (t != std::array<double, 3>{0, 0, 0}) j["translation"] = t;
    if (r != std::array<double, 4>{0, 0, 0, 1}) j["rotation"] = r;
    if (s != std::array<double, 3>{1, 1, 1}) j["scale"] = s;
    doc_["nodes"].push_back(j);
    if (parent < 0) {
      doc_["scenes"][0]["nodes"].push_back(i);
    } else {
      nodes_[static_cast<std::size_t>(parent)].children.push_back(i);
      auto& pj = doc_["nodes"][static_cast<std::size_t>(parent)];
      if (!pj.contains("children")) pj["children"] = json::array();
      pj["children"].push_back(i);
    }
    return i;
  }

  // An accessor over new float data ("SCALAR", "VEC3", "VEC4").
  int accessor(const std::vector<float>& data, const char* type, int ncomp) {
    while (bin_.size() % 4) bin_.push_back(0);
    const std::size_t offset = bin_.size();
    for (float f : data) {
      std::uint32_t bits;
      std::memcpy(&bits, &f, 4);
      for (int b = 0; b < 4; ++b) bin_.push_back(static_cast<std::uint8_t>(bits >> (8 * b)));
    }
    json view = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", data.size() * 4}};
    doc_["bufferViews"].push_back(view);
    json acc = {{"bufferView", doc_["bufferViews"].size() - 1},
                {"componentType", 5126},
                {"count", data.size() / static_cast<std::size_t>(ncomp)},
                {"type", type}};
    if (ncomp == 1 && !data.empty()) {
      acc["min"] = {*std::min_element(data.begin(), data.end())};
      acc["max"] = {*std::max_element(data.begin(), data.end())};
    }
    doc_["accessors"].push_back(acc);
    return static_cast<int>(doc_["accessors"].size() - 1);
  }

  // A channel of animation 0 animating `path` of node `n`.
  void animate(int n, const std::string& path, Sampler sampler) {
    if (!doc_.contains("animations"))
      doc_["animations"] = json::array(
          {json{{"name", "Take"}, {"channels", json::array()}, {"samplers", json::array()}}});
    auto& a = doc_["animations"][0];
    const int in = accessor(sampler.times, "SCALAR", 1);
    const int out = accessor(sampler.output, sampler.width == 4 ? "VEC4" : "VEC3", sampler.width);
    a["samplers"].push_back(
        {{"input", in}, {"output", out}, {"interpolation", sampler.interpolation}});
    a["channels"].push_back(
        {{"sampler", a["samplers"].size() - 1}, {"target", {{"node", n}, {"path", path}}}});
    samplers_.push_back(std::make_unique<Sampler>(std::move(sampler)));
    const int p = path == "translation" ? 0 : path == "rotation" ? 1 : path == "scale" ? 2 : -1;
    if (p >= 0) nodes_[static_cast<std::size_t>(n)].anim[p] = samplers_.back().get();
  }

  json& doc() { return doc_; }
  const std::vector<Node>& nodes() const { return nodes_; }

  std::string text() const {
    json d = doc_;
    if (!bin_.empty())  // glTF buffers hold at least one byte
      d["buffers"] =
          json::array({json{{"byteLength", bin_.size()},
                            {"uri", "data:application/octet-stream;base64," + base64(bin_)}}});
    return d.dump();
  }
  std::vector<std::uint8_t> bytes() const {
    const std::string t = text();
    return {t.begin(), t.end()};
  }
  // The same document as GLB: header, JSON chunk, BIN chunk (the buffer has no uri).
  std::vector<std::uint8_t> glb() const {
    json d = doc_;
    std::vector<std::uint8_t> bin = bin_;
    while (bin.size() % 4) bin.push_back(0);
    if (!bin.empty()) d["buffers"] = json::array({json{{"byteLength", bin_.size()}}});
    std::string js = d.dump();
    while (js.size() % 4) js += ' ';
    std::vector<std::uint8_t> out;
    auto u32 = [&out](std::uint32_t v) {
      for (int b = 0; b < 4; ++b) out.push_back(static_cast<std::uint8_t>(v >> (8 * b)));
    };
    u32(0x46546C67);  // "glTF"
    u32(2);
    u32(static_cast<std::uint32_t>(12 + 8 + js.size() + (bin.empty() ? 0 : 8 + bin.size())));
    u32(static_cast<std::uint32_t>(js.size()));
    u32(0x4E4F534A);  // "JSON"
    out.insert(out.end(), js.begin(), js.end());
    if (!bin.empty()) {
      u32(static_cast<std::uint32_t>(bin.size()));
      u32(0x004E4942);  // "BIN\0"
      out.insert(out.end(), bin.begin(), bin.end());
    }
    return out;
  }

 private:
  json doc_;
  std::vector<std::uint8_t> bin_;
  std::vector<Node> nodes_;
  std::vector<std::unique_ptr<Sampler>> samplers_;
};

// ---- the glTF spec's evaluation -------------------------------------------------------------

// glTF leaves a quaternion of length 0 undefined (one between the keys q and −q of a
// CUBICSPLINE, say); this evaluator takes the identity there, as the importer does
// (docs/gltf-import.md).
inline std::vector<double> normalized(std::vector<double> q) {
  double n = 0;
  for (double c : q) n += c * c;
  n = std::sqrt(n);
  if (!(n > 0)) return {0, 0, 0, 1};
  for (double& c : q) c /= n;
  return q;
}

// Appendix C "Interpolation": the value of the sampler at time t (seconds).
inline std::vector<double> sample(const Sampler& s, double t) {
  const std::size_t w = static_cast<std::size_t>(s.width), n = s.times.size();
  const bool cubic = s.interpolation == "CUBICSPLINE";
  auto value = [&](std::size_t k) {
    std::vector<double> v(w);
    for (std::size_t c = 0; c < w; ++c) v[c] = s.output[(cubic ? 3 * k + 1 : k) * w + c];
    return v;
  };
  std::vector<double> out;
  if (t <= s.times.front()) {
    out = value(0);
  } else if (t >= s.times.back()) {
    out = value(n - 1);
  } else {
    std::size_t k = 0;
    while (!(s.times[k] <= t && t < s.times[k + 1])) ++k;
    const double tk = s.times[k], tk1 = s.times[k + 1], td = tk1 - tk, u = (t - tk) / td;
    const auto a = value(k), b = value(k + 1);
    out.resize(w);
    if (s.interpolation == "STEP") {
      out = a;
    } else if (!cubic) {
      if (w == 4) {  // slerp, the shorter way
        double d = 0;
        for (std::size_t c = 0; c < 4; ++c) d += a[c] * b[c];
        const double sign = d < 0 ? -1 : 1;
        d = std::abs(d);
        if (d > 0.9999999) {
          for (std::size_t c = 0; c < 4; ++c) out[c] = a[c] + u * (sign * b[c] - a[c]);
        } else {
          const double ang = std::acos(d);
          const double sa = std::sin((1 - u) * ang) / std::sin(ang);
          const double sb = std::sin(u * ang) / std::sin(ang);
          for (std::size_t c = 0; c < 4; ++c) out[c] = sa * a[c] + sign * sb * b[c];
        }
      } else {
        for (std::size_t c = 0; c < w; ++c) out[c] = (1 - u) * a[c] + u * b[c];
      }
    } else {
      const double u2 = u * u, u3 = u2 * u;
      for (std::size_t c = 0; c < w; ++c) {
        const double bk = s.output[(3 * k + 2) * w + c];   // out-tangent of key k
        const double ak1 = s.output[(3 * k + 3) * w + c];  // in-tangent of key k+1
        out[c] = (2 * u3 - 3 * u2 + 1) * a[c] + td * (u3 - 2 * u2 + u) * bk +
                 (-2 * u3 + 3 * u2) * b[c] + td * (u3 - u2) * ak1;
      }
    }
  }
  return w == 4 ? normalized(out) : out;
}

inline Mat4 mul(const Mat4& a, const Mat4& b) {
  Mat4 m{};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) m[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
  return m;
}

inline Mat4 local_matrix(const Node& n, double t) {
  std::vector<double> tr(n.t.begin(), n.t.end()), q(n.r.begin(), n.r.end()),
      sc(n.s.begin(), n.s.end());
  if (n.anim[0]) tr = sample(*n.anim[0], t);
  if (n.anim[1]) q = sample(*n.anim[1], t);
  if (n.anim[2]) sc = sample(*n.anim[2], t);
  q = normalized(q);
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                          {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                          {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
  Mat4 m{};
  for (int c = 0; c < 3; ++c)
    for (int row = 0; row < 3; ++row) m[c * 4 + row] = r[row][c] * sc[static_cast<std::size_t>(c)];
  m[12] = tr[0];
  m[13] = tr[1];
  m[14] = tr[2];
  m[15] = 1;
  return m;
}

// World matrix of node i at time t (seconds): W = W_parent · T·R·S.
inline Mat4 world_matrix(const std::vector<Node>& nodes, int i, double t) {
  const Node& n = nodes[static_cast<std::size_t>(i)];
  const Mat4 local = local_matrix(n, t);
  return n.parent < 0 ? local : mul(world_matrix(nodes, n.parent, t), local);
}

// Rotation matrix (column-major 3×3, as reference::Mat3) of a sampled quaternion.
inline std::array<double, 9> quat_matrix(std::vector<double> q) {
  q = normalized(q);
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  return {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
          2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
          2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
}

// Axis-angle quaternion (x, y, z, w).
inline std::array<float, 4> quat(double ax, double ay, double az, double angle) {
  const double n = std::sqrt(ax * ax + ay * ay + az * az), s = std::sin(angle / 2) / n;
  return {static_cast<float>(ax * s), static_cast<float>(ay * s), static_cast<float>(az * s),
          static_cast<float>(std::cos(angle / 2))};
}

// The same as doubles (for node rotations).
inline std::array<double, 4> quat_d(double ax, double ay, double az, double angle) {
  const auto q = quat(ax, ay, az, angle);
  return {q[0], q[1], q[2], q[3]};
}

// The first issue of an import report with this code, or nullptr.
inline const gltf::Issue* find_issue(const gltf::ImportReport& r, const std::string& code) {
  for (const auto& i : r.issues)
    if (i.code == code) return &i;
  return nullptr;
}
// The pointer would dangle: keep the result in a variable first.
const gltf::Issue* find_issue(gltf::ImportReport&& r, const std::string& code) = delete;

// Every issue of a report as text, one a line (for failure messages).
inline std::string issues_text(const gltf::ImportReport& r) {
  std::string s;
  for (const auto& i : r.issues) s += gltf::to_text(i) + "\n";
  return s;
}

}  // namespace niff2::gltf_test
