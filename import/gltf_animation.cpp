// One glTF animation → SourceChannels: each channel's sampler decoded from its accessors and
// checked (times increasing, values finite), channels the importer cannot use reported.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "import/gltf_load_steps.hpp"

namespace niff2::gltf::detail {
namespace {

using Severity = Diagnostic::Severity;

std::optional<Path> path_of(const std::string& s) {
  if (s == "translation") return Path::kTranslation;
  if (s == "rotation") return Path::kRotation;
  if (s == "scale") return Path::kScale;
  return std::nullopt;
}

std::optional<SourceCurve> load_sampler(const tinygltf::Model& m,
                                        const tinygltf::AnimationSampler& s, Path path,
                                        std::string& err) {
  SourceCurve c;
  if (s.interpolation == "LINEAR") {
    c.interp = Interp::kLinear;
  } else if (s.interpolation == "STEP") {
    c.interp = Interp::kStep;
  } else if (s.interpolation == "CUBICSPLINE") {
    c.interp = Interp::kCubic;
  } else {
    err = "interpolation \"" + s.interpolation + "\" is not LINEAR, STEP or CUBICSPLINE";
    return std::nullopt;
  }
  auto times =
      read_accessor(m, s.input, TINYGLTF_TYPE_SCALAR, {TINYGLTF_COMPONENT_TYPE_FLOAT}, err);
  if (!times) {
    err = "input: " + err;
    return std::nullopt;
  }
  for (std::size_t k = 0; k < times->size(); ++k) {
    const double t = (*times)[k];
    if (!std::isfinite(t) || t < 0) {
      err = "input time " + std::to_string(k) + " is " + std::to_string(t) +
            " (times must be finite and not negative)";
      return std::nullopt;
    }
    if (k > 0 && !(t > (*times)[k - 1])) {
      err = "input times do not strictly increase at key " + std::to_string(k);
      return std::nullopt;
    }
  }
  const bool rotation = path == Path::kRotation;
  c.width = rotation ? 4 : 3;
  std::initializer_list<int> float_only = {TINYGLTF_COMPONENT_TYPE_FLOAT};
  std::initializer_list<int> rotation_types = {
      TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
      TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};
  auto values = read_accessor(m, s.output, rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3,
                              rotation ? rotation_types : float_only, err);
  if (!values) {
    err = "output: " + err;
    return std::nullopt;
  }
  if (!all_finite(*values)) {
    err = "output holds a value that is not finite";
    return std::nullopt;
  }
  const std::size_t n = times->size(), w = static_cast<std::size_t>(c.width);
  const std::size_t per_key = c.interp == Interp::kCubic ? 3 : 1;
  if (values->size() != n * w * per_key) {
    err = "output has " + std::to_string(values->size() / w) + " elements for " +
          std::to_string(n) + " keys (expected " + std::to_string(n * per_key) + ")";
    return std::nullopt;
  }
  // A rotation key of length 0 is no rotation: glTF's normalisation of it is undefined.
  if (rotation)
    for (std::size_t k = 0; k < n; ++k) {
      const double* q = &(*values)[(k * per_key + (per_key == 3 ? 1 : 0)) * w];
      if (q[0] == 0 && q[1] == 0 && q[2] == 0 && q[3] == 0) {
        err = "output key " + std::to_string(k) + " is the quaternion (0, 0, 0, 0), not a rotation";
        return std::nullopt;
      }
    }
  c.times = std::move(*times);
  if (per_key == 1) {
    c.values = std::move(*values);
  } else {  // [in-tangent, value, out-tangent] per key
    c.values.resize(n * w);
    c.in_tangents.resize(n * w);
    c.out_tangents.resize(n * w);
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t j = 0; j < w; ++j) {
        c.in_tangents[k * w + j] = (*values)[(3 * k) * w + j];
        c.values[k * w + j] = (*values)[(3 * k + 1) * w + j];
        c.out_tangents[k * w + j] = (*values)[(3 * k + 2) * w + j];
      }
  }
  return c;
}

}  // namespace

// False when the options ask for an animation the file does not have (a usage error).
bool load_animation(const tinygltf::Model& m, const ImportOptions& options, SourceModel& out,
                    Reporter& report) {
  if (m.animations.empty()) {
    report(Severity::kInfo, "no-animation", "animations",
           "the file has no animation; the rest pose is imported as single CONST keys");
    return true;
  }
  if (options.animation >= m.animations.size()) {
    report(Severity::kError, "bad-option", "animations",
           "animation " + std::to_string(options.animation) + " was asked for; the file has " +
               std::to_string(m.animations.size()) + " (0.." +
               std::to_string(m.animations.size() - 1) + ")");
    return false;
  }
  const std::size_t a = options.animation;
  for (std::size_t k = 0; k < m.animations.size(); ++k)
    if (k != a)
      report(Severity::kWarning, "unsupported-animation", at("animations", k),
             "animation" + name_part(m.animations[k].name) +
                 " is not imported: a NIFF file holds one timeline (choose it with --animation " +
                 std::to_string(k) + ")");
  const tinygltf::Animation& anim = m.animations[a];
  out.animation = a;
  out.animation_name = anim.name;
  const std::string apath = at("animations", a);
  std::set<std::pair<int, int>> targets;
  for (std::size_t ci = 0; ci < anim.channels.size(); ++ci) {
    const tinygltf::AnimationChannel& ch = anim.channels[ci];
    const std::string path = apath + "." + at("channels", ci);
    if (ch.target_node < 0) {
      report(Severity::kWarning, "unsupported-animation-pointer", path,
             "channel has no target node (an extension target such as KHR_animation_pointer); "
             "not imported");
      continue;
    }
    if (static_cast<std::size_t>(ch.target_node) >= out.nodes.size()) {
      report(Severity::kError, "bad-channel", path,
             "target node " + std::to_string(ch.target_node) + " does not exist; not imported");
      continue;
    }
    const std::string node_text =
        "nodes[" + std::to_string(ch.target_node) + "]" +
        name_part(out.nodes[static_cast<std::size_t>(ch.target_node)].name);
    if (ch.target_path == "weights") {
      std::size_t keys = 0;
      if (ch.sampler >= 0 && static_cast<std::size_t>(ch.sampler) < anim.samplers.size()) {
        const int input = anim.samplers[static_cast<std::size_t>(ch.sampler)].input;
        if (input >= 0 && static_cast<std::size_t>(input) < m.accessors.size())
          keys = m.accessors[static_cast<std::size_t>(input)].count;
      }
      report(Severity::kWarning, "unsupported-morph-weights", path,
             "morph-target weights of " + node_text + " (" + std::to_string(keys) +
                 " keys) are not imported: NIFF animation has no morph channels");
      continue;
    }
    const auto p = path_of(ch.target_path);
    if (!p) {
      report(
          Severity::kError, "bad-channel", path,
          "target path \"" + ch.target_path + "\" is not translation, rotation, scale or weights");
      continue;
    }
    if (ch.sampler < 0 || static_cast<std::size_t>(ch.sampler) >= anim.samplers.size()) {
      report(Severity::kError, "bad-channel", path,
             "sampler " + std::to_string(ch.sampler) + " does not exist; not imported");
      continue;
    }
    if (!targets.insert({ch.target_node, static_cast<int>(*p)}).second) {
      report(Severity::kError, "duplicate-channel", path,
             "a second channel animates " + ch.target_path + " of " + node_text +
                 "; the first one is used");
      continue;
    }
    if (!m.nodes[static_cast<std::size_t>(ch.target_node)].matrix.empty())
      report(Severity::kWarning, "animated-matrix-node", path,
             node_text +
                 " has a matrix and is animated (glTF forbids it); the matrix is "
                 "decomposed to T·R·S and the animated " +
                 ch.target_path + " replaces its part");
    std::string err;
    auto curve = load_sampler(m, anim.samplers[static_cast<std::size_t>(ch.sampler)], *p, err);
    if (!curve) {
      report(Severity::kError, "bad-sampler",
             apath + "." + at("samplers", static_cast<std::size_t>(ch.sampler)),
             err + "; " + ch.target_path + " of " + node_text + " keeps its rest value");
      continue;
    }
    out.channels.push_back({ci, ch.target_node, *p, std::move(*curve)});
  }
  return true;
}

}  // namespace niff2::gltf::detail
