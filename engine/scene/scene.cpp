// Building a Scene from Files, as a pipeline of phases (scene_building.hpp): each file's graph
// (nodes, parents §3, §8.9, §8.13; IK chains §6, §8.21), the numbering of the evaluated files'
// nodes, constraint targets and billboard links (§4.3, §8.6, §8.18, §8.19), the nodes, and the
// schedule (§5, §8.20) with the scene-level diagnostics.
//
// Invariant: node ids number the evaluated files' nodes in load order, each file's lists in
// NodeList order (the §5 tie-break order); diagnostics are ordered by file, stably.
#include "niff2/scene.hpp"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <variant>
#include <vector>

#include "scene/scene_building.hpp"

namespace niff2 {

std::string_view node_list_name(NodeList list) {
  static constexpr std::string_view kNames[kNodeListCount] = {"Obj", "ChainRoot", "Joint",
                                                              "Effector"};
  return kNames[static_cast<int>(list)];
}

u32 node_list_tag(NodeList list) {
  static constexpr u32 kTags[kNodeListCount] = {tag::kObjList, tag::kChainRootList, tag::kJointList,
                                                tag::kEffectorList};
  return kTags[static_cast<int>(list)];
}

std::string to_string(const NodeRef& ref) {
  return std::string(node_list_name(ref.list)) + "[" + std::to_string(ref.index) + "]";
}

std::string element_path(const NodeRef& ref) {
  return std::string(node_list_name(ref.list)) + "List/" + to_string(ref);
}

namespace scene {

namespace {

// §8.17: these codes are warnings, every other one an error.
Diagnostic::Severity severity_of(std::string_view code) {
  for (std::string_view w : {"constraint-slot-unused", "parent-conflict", "mixed-scale-modes",
                             "one-joint-chain", "external-unresolved"})
    if (code == w) return Diagnostic::Severity::kWarning;
  return Diagnostic::Severity::kError;
}

}  // namespace

std::size_t node_offset(const File& f, NodeList l, u32 i) {
  switch (l) {
    case NodeList::kObj:
      return f.objs()->elements[i].offset;
    case NodeList::kChainRoot:
      return f.chain_roots()->elements[i].offset;
    case NodeList::kJoint:
      return f.joints()->elements[i].offset;
    case NodeList::kEffector:
      return f.effectors()->elements[i].offset;
  }
  return 0;
}

void report(std::vector<Diagnostic>& diagnostics, std::string code, std::size_t file,
            std::size_t offset, std::string path, std::string message) {
  const auto severity = severity_of(code);
  diagnostics.push_back(
      Diagnostic{severity, std::move(code), file, offset, std::move(path), std::move(message)});
}

}  // namespace scene

namespace {

using namespace scene;

std::string basename_of(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// Phase 2: where each evaluated file's lists start among the node ids.
struct NodeNumbering {
  std::vector<std::array<NodeId, kNodeListCount>> node_base;  // [file][list]
  std::vector<std::array<u32, kNodeListCount>> node_count;    // 0 for a file not evaluated
  std::vector<NodeId> file_base;
  NodeId total = 0;

  NodeId find(const std::vector<char>& evaluated, const NodeRef& ref) const {
    if (ref.file >= evaluated.size() || !evaluated[ref.file]) return kNoNode;
    const std::size_t l = list_index(ref.list);
    if (ref.index >= node_count[ref.file][l]) return kNoNode;
    return node_base[ref.file][l] + ref.index;
  }
};

NodeNumbering number_nodes(const std::vector<FileGraph>& graphs,
                           const std::vector<char>& evaluated) {
  const std::size_t file_count = graphs.size();
  NodeNumbering numbering;
  numbering.node_base.assign(file_count, {});
  numbering.node_count.assign(file_count, {});
  numbering.file_base.assign(file_count, 0);
  for (std::size_t fi = 0; fi < file_count; ++fi) {
    numbering.file_base[fi] = numbering.total;
    for (std::size_t l = 0; l < kNodeListCount; ++l) {
      numbering.node_base[fi][l] = numbering.total + graphs[fi].base[l];
      numbering.node_count[fi][l] = evaluated[fi] ? graphs[fi].count[l] : 0;
    }
    if (evaluated[fi]) numbering.total += static_cast<NodeId>(graphs[fi].nodes.size());
  }
  return numbering;
}

// Phase 3: every AnimGroup of every file, evaluated or not (their diagnostics are static).
std::vector<std::vector<GroupInfo>> resolve_groups(const std::vector<SceneFile>& files,
                                                   const std::vector<std::string>& basenames,
                                                   const std::vector<char>& evaluated,
                                                   std::vector<Diagnostic>& diagnostics) {
  TargetResolver resolver(files, basenames, evaluated, diagnostics);
  std::vector<std::vector<GroupInfo>> groups(files.size());
  for (std::size_t fi = 0; fi < files.size(); ++fi) {
    const u32 n = static_cast<u32>(count(files[fi].file->anims()));
    groups[fi].reserve(n);
    for (u32 gi = 0; gi < n; ++gi) groups[fi].push_back(resolver.resolve_group(fi, gi));
  }
  return groups;
}

// Phase 4: the Scene's nodes and chains from the file graphs and group resolutions; the slots
// of Joints and Effectors that are not IK inputs are ignored (§8.22).
void place_nodes(const std::vector<SceneFile>& files, const std::vector<FileGraph>& graphs,
                 const std::vector<char>& evaluated, const NodeNumbering& numbering,
                 const std::vector<std::vector<GroupInfo>>& groups, std::vector<SceneNode>& nodes,
                 std::vector<IkChain>& chains) {
  const std::size_t file_count = files.size();
  nodes.resize(numbering.total);
  for (std::size_t fi = 0; fi < file_count; ++fi) {
    if (!evaluated[fi]) continue;
    const File& f = *files[fi].file;
    const FileGraph& g = graphs[fi];
    const auto& name_list = elements_or_empty(f.names());
    const u32 chain_base = static_cast<u32>(chains.size());
    auto global = [&](u32 local) {
      return local == kNone ? kNoNode : numbering.file_base[fi] + local;
    };
    for (const LocalChain& lc : g.chains) {
      IkChain ch;
      ch.chain_root = global(lc.chain_root);
      ch.joint0 = global(lc.joint0);
      ch.joint1 = global(lc.joint1);
      ch.effector = global(lc.effector);
      ch.broken = lc.broken;
      ch.one_joint = lc.one_joint;
      for (u32 r : lc.reached) ch.reached.push_back(global(r));
      chains.push_back(std::move(ch));
    }
    for (u32 local = 0; local < g.nodes.size(); ++local) {
      const LocalNode& ln = g.nodes[local];
      SceneNode& n = nodes[numbering.file_base[fi] + local];
      n.ref = NodeRef{fi, ln.list, ln.index};
      u32 name_index = kNone;
      switch (ln.list) {
        case NodeList::kObj:
          name_index = f.objs()->elements[ln.index].name_index;
          break;
        case NodeList::kChainRoot:
          name_index = f.chain_roots()->elements[ln.index].name_index;
          break;
        case NodeList::kJoint:
          name_index = f.joints()->elements[ln.index].name_index;
          break;
        case NodeList::kEffector:
          name_index = f.effectors()->elements[ln.index].name_index;
          break;
      }
      if (name_index < name_list.size()) n.name = name_list[name_index].str();
      n.group = ln.group;
      n.parent = global(ln.parent);
      n.ik = ln.ik;
      n.chain = ln.chain == kNone ? kNone : chain_base + ln.chain;
      if (!ln.group) continue;
      const GroupInfo& info = groups[fi][ln.group_index];
      for (int k = 0; k < kConstraintCount; ++k) {
        const SlotResolution& r = info.slots[static_cast<std::size_t>(k)];
        ConstraintSlot& slot = n.constraints[static_cast<std::size_t>(k)];
        slot.state = r.state;
        slot.external = r.external;
        if (r.state == SlotState::kActive) slot.target = numbering.find(evaluated, r.target);
        // §8.22: Joint and Effector slots are ignored except the IK inputs.
        const auto c = static_cast<Constraint>(k);
        const bool ik_input = (ln.ik == IkMode::kJoint0 &&
                               (c == Constraint::kUpVector || c == Constraint::kPreferredAxis)) ||
                              (ln.ik == IkMode::kEffector && c == Constraint::kPosition);
        if (ln.ik != IkMode::kOrdinary && !ik_input && slot.state != SlotState::kUnused)
          slot.state = SlotState::kIgnored;
      }
      if (ln.ik == IkMode::kOrdinary && info.billboard) {
        n.billboard.enabled = true;
        if (info.lookat != kNone)
          n.billboard.lookat = numbering.find(evaluated, {fi, NodeList::kObj, info.lookat});
        if (info.upper != kNone)
          n.billboard.upper = numbering.find(evaluated, {fi, NodeList::kObj, info.upper});
      }
    }
  }
}

}  // namespace

// ---- Scene ------------------------------------------------------------------------------------

Scene::Scene(std::vector<SceneFile> files) : files_(std::move(files)) {
  build();
}

Scene::Scene(const File& file, std::string name) : files_{SceneFile{&file, std::move(name)}} {
  build();
}

NodeId Scene::find(const NodeRef& ref) const {
  if (ref.file >= files_.size() || !evaluated_[ref.file]) return kNoNode;
  const std::size_t l = list_index(ref.list);
  if (ref.index >= node_count_[ref.file][l]) return kNoNode;
  return node_base_[ref.file][l] + ref.index;
}

bool Scene::has_errors() const {
  return std::any_of(diagnostics_.begin(), diagnostics_.end(), [](const Diagnostic& d) {
    return d.severity == Diagnostic::Severity::kError;
  });
}

void Scene::build() {
  for (const SceneFile& sf : files_) basenames_.push_back(basename_of(sf.name));

  std::vector<FileGraph> graphs;
  graphs.reserve(files_.size());
  for (std::size_t fi = 0; fi < files_.size(); ++fi)
    graphs.push_back(build_file_graph(*files_[fi].file, fi, diagnostics_));
  evaluated_.resize(files_.size());
  for (std::size_t fi = 0; fi < files_.size(); ++fi) evaluated_[fi] = graphs[fi].cycle ? 0 : 1;

  NodeNumbering numbering = number_nodes(graphs, evaluated_);
  const std::vector<std::vector<GroupInfo>> groups =
      resolve_groups(files_, basenames_, evaluated_, diagnostics_);
  place_nodes(files_, graphs, evaluated_, numbering, groups, nodes_, chains_);
  node_base_ = std::move(numbering.node_base);
  node_count_ = std::move(numbering.node_count);

  Schedule schedule = schedule_nodes(nodes_, chains_, files_, basenames_, diagnostics_);
  edges_ = std::move(schedule.edges);
  order_ = std::move(schedule.order);
  levels_ = std::move(schedule.levels);
  report_mixed_scale_modes(nodes_, order_, files_, diagnostics_);

  std::stable_sort(diagnostics_.begin(), diagnostics_.end(),
                   [](const Diagnostic& a, const Diagnostic& b) { return a.file < b.file; });
}

bool is_scene_only_code(std::string_view code) {
  for (std::string_view c :
       {"hierarchy-cycle", "constraint-cycle", "external-unresolved", "parent-conflict",
        "mixed-scale-modes", "one-joint-chain", "broken-chain", "rotation-constraint-conflict"})
    if (code == c) return true;
  return false;
}

std::vector<float> subtree_mask(const Scene& scene, NodeId root, float inside, float outside) {
  const std::span<const SceneNode> nodes = scene.nodes();
  if (root >= nodes.size()) throw std::out_of_range("subtree_mask: no such node");
  // In schedule order every parent comes before its children: one pass marks the subtree.
  std::vector<char> below(nodes.size(), 0);
  below[root] = 1;
  for (NodeId v : scene.order())
    if (nodes[v].parent != kNoNode && below[nodes[v].parent]) below[v] = 1;
  std::vector<float> mask(nodes.size(), outside);
  for (std::size_t v = 0; v < nodes.size(); ++v)
    if (below[v]) mask[v] = inside;
  return mask;
}

}  // namespace niff2
