// What the importer takes from a glTF file, as plain data (no tinygltf types past this point):
// nodes with their rest TRS, the hierarchy, the chosen scene's roots and the TRS channels of one
// animation with their key data decoded from the accessors. gltf_load.cpp fills it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "niff2/gltf_import.hpp"

namespace niff2::gltf::detail {

enum class Path { kTranslation = 0, kRotation = 1, kScale = 2 };
enum class Interp { kStep, kLinear, kCubic };

struct SourceNode {
  std::string name;  // as in the glTF (may be empty or hold any UTF-8)
  int parent = -1;
  std::vector<int> children;
  std::array<double, 3> translation{0, 0, 0};
  std::array<double, 4> rotation{0, 0, 0, 1};  // quaternion x, y, z, w (normalised)
  std::array<double, 3> scale{1, 1, 1};
};

// A sampler's keys. width 3 (vec3) or 4 (quaternion x, y, z, w). Times in seconds, tangents
// (CUBICSPLINE only) per second, as in the file; values[k * width + c].
struct SourceCurve {
  Interp interp = Interp::kLinear;
  int width = 3;
  std::vector<double> times;
  std::vector<double> values;
  std::vector<double> in_tangents, out_tangents;
  std::size_t count() const { return times.size(); }
};

struct SourceChannel {
  std::size_t gltf_channel = 0;  // index in animations[a].channels
  int node = 0;
  Path path = Path::kTranslation;
  SourceCurve curve;
};

struct SourceModel {
  std::vector<SourceNode> nodes;
  std::vector<int> scene_roots;
  std::string scene_name;
  std::optional<std::size_t> animation;
  std::string animation_name;
  std::vector<SourceChannel> channels;  // usable TRS channels of the chosen animation
  bool ok = false;                      // false: nothing usable (parse failure, bad hierarchy)
};

// An importer finding: a Diagnostic whose path is a glTF JSON path (no file, no byte offset).
inline Issue make_issue(Issue::Severity severity, std::string code, std::string path,
                        std::string message) {
  return {.severity = severity,
          .code = std::move(code),
          .path = std::move(path),
          .message = std::move(message)};
}

// Parse the glTF (or GLB) bytes and decode what the importer needs; every problem and every
// unsupported part goes to `issues`. External buffers are looked up in *base_dir; without a
// base_dir (import_memory) no file is opened and an external URI is a gltf-parse error.
SourceModel load_source(std::span<const std::uint8_t> bytes,
                        const std::optional<std::filesystem::path>& base_dir,
                        const ImportOptions& options, std::vector<Issue>& issues);

}  // namespace niff2::gltf::detail
