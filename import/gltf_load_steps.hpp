// The steps of load_source (gltf_load.cpp), one file each: accessors (gltf_accessors.cpp), nodes,
// hierarchy, scene and what NIFF does not hold (gltf_nodes.cpp), the animation
// (gltf_animation.cpp). These TUs and tinygltf_impl.cpp are the only ones that see tinygltf types.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "import/gltf_source.hpp"
#include "import/tinygltf_config.hpp"

namespace niff2::gltf::detail {

// Where the steps put their findings.
class Reporter {
 public:
  explicit Reporter(std::vector<Issue>& issues) : issues_(issues) {}
  void operator()(Diagnostic::Severity s, std::string code, std::string path, std::string message) {
    issues_.push_back(make_issue(s, std::move(code), std::move(path), std::move(message)));
  }

 private:
  std::vector<Issue>& issues_;
};

// "nodes[3]": element i of a glTF array, as a JSON path.
inline std::string at(std::string_view array, std::size_t i) {
  return std::string(array) + "[" + std::to_string(i) + "]";
}

// ` "name"` for a message, or nothing for an unnamed element.
inline std::string name_part(const std::string& name) {
  return name.empty() ? "" : " \"" + name + "\"";
}

inline bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double d) { return std::isfinite(d); });
}

// ---- accessors (gltf_accessors.cpp) -------------------------------------------------------

// n ≤ 4 little-endian bytes as an unsigned number.
std::uint32_t le_bytes(const unsigned char* p, std::size_t n);

// Accessor `index` as count × components doubles (row per element). `allowed` lists the
// accepted component types; integer types must be normalised.
std::optional<std::vector<double>> read_accessor(const tinygltf::Model& m, int index, int want_type,
                                                 std::initializer_list<int> allowed,
                                                 std::string& err);

// ---- nodes (gltf_nodes.cpp) -----------------------------------------------------------------

// Every node's rest pose and links; false when the hierarchy is unusable (a cycle, a bad link).
bool load_nodes(const tinygltf::Model& m, SourceModel& out, Reporter& report);
// The chosen scene's roots: the file's default scene, else scenes[0]; with no scene, every
// node without a parent.
void load_scene(const tinygltf::Model& m, SourceModel& out, Reporter& report);
// Meshes, cameras, skins, morph targets and extensions: reported, never dropped silently.
void report_unsupported(const tinygltf::Model& m, Reporter& report);

// ---- animation (gltf_animation.cpp) -------------------------------------------------------

// False when the options ask for an animation the file does not have (a usage error).
bool load_animation(const tinygltf::Model& m, const ImportOptions& options, SourceModel& out,
                    Reporter& report);

}  // namespace niff2::gltf::detail
