// glTF nodes → SourceNodes: rest pose (TRS or a decomposed matrix), the hierarchy, the chosen
// scene's roots, and what NIFF does not hold (meshes, cameras, skins, morph targets).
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

#include "import/gltf_curves.hpp"
#include "import/gltf_load_steps.hpp"

namespace niff2::gltf::detail {
namespace {

using Severity = Diagnostic::Severity;

// Quaternion (x, y, z, w) of an orthonormal column-major 3×3 matrix (Shepperd's method).
std::array<double, 4> quat_from_matrix(const double r[9]) {
  auto m = [r](int row, int col) { return r[col * 3 + row]; };
  const double tr = m(0, 0) + m(1, 1) + m(2, 2);
  std::array<double, 4> q;
  if (tr > 0) {
    const double s = 2 * std::sqrt(tr + 1);
    q = {(m(2, 1) - m(1, 2)) / s, (m(0, 2) - m(2, 0)) / s, (m(1, 0) - m(0, 1)) / s, s / 4};
  } else if (m(0, 0) > m(1, 1) && m(0, 0) > m(2, 2)) {
    const double s = 2 * std::sqrt(1 + m(0, 0) - m(1, 1) - m(2, 2));
    q = {s / 4, (m(0, 1) + m(1, 0)) / s, (m(0, 2) + m(2, 0)) / s, (m(2, 1) - m(1, 2)) / s};
  } else if (m(1, 1) > m(2, 2)) {
    const double s = 2 * std::sqrt(1 + m(1, 1) - m(0, 0) - m(2, 2));
    q = {(m(0, 1) + m(1, 0)) / s, s / 4, (m(1, 2) + m(2, 1)) / s, (m(0, 2) - m(2, 0)) / s};
  } else {
    const double s = 2 * std::sqrt(1 + m(2, 2) - m(0, 0) - m(1, 1));
    q = {(m(0, 2) + m(2, 0)) / s, (m(1, 2) + m(2, 1)) / s, s / 4, (m(1, 0) - m(0, 1)) / s};
  }
  return unit_quat(q).value_or(Quat{0, 0, 0, 1});
}

// A node's matrix as T·R·S (glTF §3.5.3: matrices of nodes must be decomposable); reports
// shear or a singular matrix.
void decompose_matrix(const std::vector<double>& mat, SourceNode& node, std::size_t index,
                      Reporter& report) {
  const std::string path = at("nodes", index);
  if (mat.size() != 16 || !all_finite(mat)) {
    report(Severity::kError, "bad-node", path, "matrix is not 16 finite numbers; identity used");
    return;
  }
  node.translation = {mat[12], mat[13], mat[14]};
  double r[9];
  for (int c = 0; c < 3; ++c) {
    const double len = std::sqrt(mat[c * 4] * mat[c * 4] + mat[c * 4 + 1] * mat[c * 4 + 1] +
                                 mat[c * 4 + 2] * mat[c * 4 + 2]);
    node.scale[static_cast<std::size_t>(c)] = len;
    for (int k = 0; k < 3; ++k) r[c * 3 + k] = len > 0 ? mat[c * 4 + k] / len : (c == k ? 1 : 0);
  }
  const double det = r[0] * (r[4] * r[8] - r[7] * r[5]) - r[3] * (r[1] * r[8] - r[7] * r[2]) +
                     r[6] * (r[1] * r[5] - r[4] * r[2]);
  if (node.scale[0] == 0 || node.scale[1] == 0 || node.scale[2] == 0) {
    report(Severity::kWarning, "matrix-decomposition", path,
           "matrix is singular; its rotation is taken as identity");
    node.rotation = {0, 0, 0, 1};
    return;
  }
  if (det < 0) {  // a mirror: put it in the X scale
    node.scale[0] = -node.scale[0];
    for (int k = 0; k < 3; ++k) r[k] = -r[k];
  }
  double shear = 0;  // largest |RᵀR − I| entry
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += r[a * 3 + k] * r[b * 3 + k];
      shear = std::max(shear, std::abs(d - (a == b ? 1.0 : 0.0)));
    }
  if (shear > 1e-5)
    report(Severity::kWarning, "matrix-decomposition", path,
           "matrix has shear (|RᵀR − I| up to " + std::to_string(shear) +
               "): T·R·S cannot hold it; the nearest rotation is used");
  node.rotation = quat_from_matrix(r);
}

}  // namespace

// ---- hierarchy ---------------------------------------------------------------------------

bool load_nodes(const tinygltf::Model& m, SourceModel& out, Reporter& report) {
  const std::size_t n = m.nodes.size();
  out.nodes.resize(n);
  bool ok = true;
  for (std::size_t i = 0; i < n; ++i) {
    const tinygltf::Node& g = m.nodes[i];
    SourceNode& node = out.nodes[i];
    node.name = g.name;
    const std::string path = at("nodes", i);
    if (!g.matrix.empty()) {
      decompose_matrix(g.matrix, node, i, report);
    } else {
      if (g.translation.size() == 3 && all_finite(g.translation))
        node.translation = {g.translation[0], g.translation[1], g.translation[2]};
      else if (!g.translation.empty())
        report(Severity::kError, "bad-node", path, "translation is not 3 finite numbers");
      if (g.rotation.size() == 4 && all_finite(g.rotation)) {
        const auto q = unit_quat({g.rotation[0], g.rotation[1], g.rotation[2], g.rotation[3]});
        if (q)
          node.rotation = *q;
        else
          report(Severity::kWarning, "zero-rotation", path,
                 "rotation is the quaternion (0, 0, 0, 0), not a rotation; the identity is used");
      } else if (!g.rotation.empty()) {
        report(Severity::kError, "bad-node", path, "rotation is not 4 finite numbers");
      }
      if (g.scale.size() == 3 && all_finite(g.scale))
        node.scale = {g.scale[0], g.scale[1], g.scale[2]};
      else if (!g.scale.empty())
        report(Severity::kError, "bad-node", path, "scale is not 3 finite numbers");
    }
    for (int c : g.children) {
      if (c < 0 || static_cast<std::size_t>(c) >= n) {
        report(Severity::kError, "bad-hierarchy", path,
               "child " + std::to_string(c) + " does not exist");
        ok = false;
        continue;
      }
      SourceNode& child = out.nodes[static_cast<std::size_t>(c)];
      if (child.parent >= 0) {
        report(Severity::kError, "bad-hierarchy", at("nodes", static_cast<std::size_t>(c)),
               "node is a child of nodes[" + std::to_string(child.parent) + "] and of nodes[" +
                   std::to_string(i) + "] (glTF nodes form a forest)");
        ok = false;
        continue;
      }
      child.parent = static_cast<int>(i);
      node.children.push_back(c);
    }
  }
  // Cycles: following parents from any node must reach a root within n steps.
  for (std::size_t i = 0; i < n && ok; ++i) {
    int p = out.nodes[i].parent;
    std::size_t steps = 0;
    while (p >= 0 && steps <= n) {
      p = out.nodes[static_cast<std::size_t>(p)].parent;
      ++steps;
    }
    if (p >= 0) {
      report(Severity::kError, "bad-hierarchy", at("nodes", i), "node is in a parent cycle");
      ok = false;
    }
  }
  return ok;
}

void load_scene(const tinygltf::Model& m, SourceModel& out, Reporter& report) {
  const std::size_t n = out.nodes.size();
  if (m.scenes.empty()) {
    for (std::size_t i = 0; i < n; ++i)
      if (out.nodes[i].parent < 0) out.scene_roots.push_back(static_cast<int>(i));
    if (n > 0)
      report(Severity::kInfo, "no-scene", "scenes",
             "the file has no scene; every root node is a scene root");
    return;
  }
  std::size_t s = 0;
  if (m.defaultScene >= 0 && static_cast<std::size_t>(m.defaultScene) < m.scenes.size())
    s = static_cast<std::size_t>(m.defaultScene);
  else if (m.defaultScene >= 0)
    report(Severity::kError, "bad-scene", "scene",
           "scene " + std::to_string(m.defaultScene) + " does not exist; scenes[0] used");
  const tinygltf::Scene& scene = m.scenes[s];
  out.scene_name = scene.name;
  std::set<int> seen;
  for (int r : scene.nodes) {
    if (r < 0 || static_cast<std::size_t>(r) >= n) {
      report(Severity::kError, "bad-scene", at("scenes", s),
             "root node " + std::to_string(r) + " does not exist");
    } else if (out.nodes[static_cast<std::size_t>(r)].parent >= 0) {
      report(Severity::kError, "bad-scene", at("scenes", s),
             "root node " + std::to_string(r) + " has a parent; it stays under its parent");
    } else if (seen.insert(r).second) {
      out.scene_roots.push_back(r);
    }
  }
  for (std::size_t k = 0; k < m.scenes.size(); ++k)
    if (k != s)
      report(Severity::kWarning, "unsupported-scene", at("scenes", k),
             "scene" + name_part(m.scenes[k].name) +
                 " is not imported: the SceneList lists the roots of scenes[" + std::to_string(s) +
                 "] only (all nodes are imported as Objs)");
  // Nodes the scene does not reach are still Objs (hanging on the scene root, unlisted).
  std::vector<char> reached(n, 0);
  std::vector<int> stack(out.scene_roots.begin(), out.scene_roots.end());
  while (!stack.empty()) {
    const auto i = static_cast<std::size_t>(stack.back());
    stack.pop_back();
    if (reached[i]) continue;
    reached[i] = 1;
    for (int c : out.nodes[i].children) stack.push_back(c);
  }
  std::string outside;
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!reached[i]) {
      if (count < 8) outside += (count ? ", " : "") + std::to_string(i);
      ++count;
    }
  if (count > 0)
    report(Severity::kInfo, "node-outside-scene", at("scenes", s),
           std::to_string(count) + " node(s) are not in the scene (" + outside +
               (count > 8 ? ", ..." : "") + "); imported as Objs not listed in the SceneList");
}

// ---- what NIFF does not hold -------------------------------------------------------------

void report_unsupported(const tinygltf::Model& m, Reporter& report) {
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const tinygltf::Node& g = m.nodes[i];
    const std::string path = at("nodes", i);
    if (g.mesh >= 0)
      report(Severity::kWarning, "unsupported-mesh", path,
             "mesh " + std::to_string(g.mesh) +
                 " is not imported (geometry is out of scope); the node is an Obj without a shape");
    if (g.camera >= 0)
      report(Severity::kWarning, "unsupported-camera", path,
             "camera " + std::to_string(g.camera) + " is not imported; the node is an Obj");
    if (g.skin >= 0)
      report(Severity::kWarning, "unsupported-skin", path,
             "skin " + std::to_string(g.skin) + " binding is not imported");
    if (!g.weights.empty())
      report(Severity::kWarning, "unsupported-morph-weights", path,
             std::to_string(g.weights.size()) + " default morph-target weights are not imported");
  }
  for (std::size_t i = 0; i < m.meshes.size(); ++i) {
    std::size_t targets = 0;
    for (const auto& p : m.meshes[i].primitives) targets = std::max(targets, p.targets.size());
    if (targets > 0)
      report(Severity::kWarning, "unsupported-morph-targets", at("meshes", i),
             "mesh" + name_part(m.meshes[i].name) + " has " + std::to_string(targets) +
                 " morph target(s); NIFF animation has no morph channels");
  }
  for (std::size_t i = 0; i < m.skins.size(); ++i)
    report(Severity::kWarning, "unsupported-skin", at("skins", i),
           "skin" + name_part(m.skins[i].name) + " (" + std::to_string(m.skins[i].joints.size()) +
               " joints) is not imported: its joints are ordinary Objs, the bind pose and the "
               "vertex skinning are lost");
  if (!m.cameras.empty())
    report(Severity::kWarning, "unsupported-camera", "cameras",
           std::to_string(m.cameras.size()) + " camera(s) are not imported");
  if (!m.materials.empty() || !m.textures.empty() || !m.images.empty())
    report(Severity::kWarning, "unsupported-material", "materials",
           std::to_string(m.materials.size()) + " material(s), " +
               std::to_string(m.textures.size()) + " texture(s) and " +
               std::to_string(m.images.size()) + " image(s) are not imported");
  for (const std::string& e : m.extensionsUsed) {
    const bool required = std::find(m.extensionsRequired.begin(), m.extensionsRequired.end(), e) !=
                          m.extensionsRequired.end();
    report(Severity::kWarning, "unsupported-extension", "extensionsUsed",
           e + (required ? " (required)" : "") + " is not interpreted");
  }
}

}  // namespace niff2::gltf::detail
