// Level of detail (niff2/scene.hpp lod_active_nodes, docs/lod.md): which nodes a camera distance
// keeps. The project's reading; NIFF has no normative selection rule.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "niff2/scene.hpp"

namespace niff2 {

namespace {

const std::vector<Obj>& objs_of(const Scene& scene, std::size_t file) {
  static const std::vector<Obj> kNone;
  const ObjList* list = scene.file(file).objs();
  return list != nullptr ? list->elements : kNone;
}

}  // namespace

std::vector<double> lod_distances(const Scene& scene) {
  std::vector<double> out;
  for (std::size_t f = 0; f < scene.file_count(); ++f) {
    if (!scene.file_evaluated(f)) continue;
    for (const Obj& o : objs_of(scene, f))
      for (const ObjLod& lod : o.lods) {
        const double d = static_cast<double>(static_cast<float>(lod.distance));
        if (!std::isnan(d)) out.push_back(d);
      }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<bool> lod_active_nodes(const Scene& scene, double camera_distance) {
  const std::size_t n = scene.nodes().size();
  // 1. The LOD children that are not active: the roots of the gated subtrees.
  std::vector<bool> gated_root(n, false);
  for (std::size_t f = 0; f < scene.file_count(); ++f) {
    if (!scene.file_evaluated(f)) continue;
    const std::vector<Obj>& objs = objs_of(scene, f);
    for (const Obj& o : objs) {
      std::size_t chosen = o.lods.size();  // none
      for (std::size_t i = 0; i < o.lods.size(); ++i)
        if (camera_distance < static_cast<double>(static_cast<float>(o.lods[i].distance))) {
          chosen = i;
          break;
        }
      for (std::size_t i = 0; i < o.lods.size(); ++i) {
        if (i == chosen) continue;
        const NodeId c = scene.find({f, NodeList::kObj, o.lods[i].link});
        if (c != kNoNode) gated_root[c] = true;
      }
    }
  }
  // 2. Gated: a gated root or a node whose parent chain reaches one (parents may come later in
  // NodeId order: ChainRoots hang on Objs, Objs on Joints), memoised. The hierarchy has no cycle
  // (a file with one has no nodes).
  constexpr char kUnknown = 0, kGated = 1, kFree = 2;
  std::vector<char> state(n, kUnknown);
  std::vector<NodeId> path;
  for (NodeId v = 0; v < n; ++v) {
    NodeId u = v;
    while (u != kNoNode && state[u] == kUnknown && !gated_root[u]) {
      path.push_back(u);
      u = scene.node(u).parent;
    }
    const char s = u == kNoNode ? kFree : gated_root[u] ? kGated : state[u];
    if (u != kNoNode && gated_root[u]) state[u] = kGated;
    for (NodeId p : path) state[p] = s;
    path.clear();
  }
  // A Joint or Effector follows its chain: gated with the ChainRoot it belongs to.
  for (NodeId v = 0; v < n; ++v) {
    const SceneNode& node = scene.node(v);
    if (node.chain == kNone) continue;
    const NodeId root = scene.chains()[node.chain].chain_root;
    if (root != kNoNode && state[root] == kGated) state[v] = kGated;
  }
  // 3. The closure of the free nodes over what an active node needs.
  std::vector<bool> active(n, false);
  std::vector<NodeId> stack;
  auto keep = [&](NodeId v) {
    if (v != kNoNode && v < n && !active[v]) {
      active[v] = true;
      stack.push_back(v);
    }
  };
  for (NodeId v = 0; v < n; ++v)
    if (state[v] != kGated) keep(v);
  while (!stack.empty()) {
    const NodeId v = stack.back();
    stack.pop_back();
    const SceneNode& node = scene.node(v);
    keep(node.parent);
    for (const ConstraintSlot& slot : node.constraints)
      if (slot.active()) keep(slot.target);
    if (node.billboard.enabled) {
      keep(node.billboard.lookat);
      keep(node.billboard.upper);
    }
    if (node.chain != kNone) {
      const IkChain& chain = scene.chains()[node.chain];
      keep(chain.chain_root);
      keep(chain.joint0);
      keep(chain.joint1);
      keep(chain.effector);
      for (NodeId r : chain.reached) keep(r);
    }
  }
  return active;
}

}  // namespace niff2
