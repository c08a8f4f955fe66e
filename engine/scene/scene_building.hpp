// The phases of Scene::build (scene.cpp), in the order it runs them, and the helpers they share.
// Each phase reads what the earlier ones produced and appends its diagnostics in file order.
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "niff2/scene.hpp"

namespace niff2::scene {

inline std::size_t list_index(NodeList l) {
  return static_cast<std::size_t>(l);
}

template <class E>
const std::vector<E>& elements_or_empty(const ElementList<E>* list) {
  static const std::vector<E> kEmpty;
  return list ? list->elements : kEmpty;
}

// Constraint c's bit is set in the group's use_animation_channel.
inline bool has_bit(const AnimGroup& g, Constraint c) {
  return g.channels && (g.channels->use_animation_channel & constraint_bit(c)) != 0;
}

// The byte offset of node i of list l in its file.
std::size_t node_offset(const File& f, NodeList l, u32 i);

// Appends a diagnostic with the severity §8.17 gives its code.
void report(std::vector<Diagnostic>& diagnostics, std::string code, std::size_t file,
            std::size_t offset, std::string path, std::string message);

// ---- phase 1, file_graph.cpp: one file's nodes before numbering --------------------------------

struct LocalNode {
  NodeList list = NodeList::kObj;
  u32 index = 0;
  const AnimGroup* group = nullptr;
  u32 group_index = kNone;
  u32 parent = kNone;  // local id, kNone for the scene root
  IkMode ik = IkMode::kOrdinary;
  u32 chain = kNone;  // local chain index
};

struct LocalChain {
  u32 chain_root = kNone;  // local ids
  u32 joint0 = kNone, joint1 = kNone, effector = kNone;
  bool broken = false, one_joint = false;
  std::vector<u32> reached;
};

// One file's nodes (local ids: the lists in NodeList order), AnimGroups, chains (§6, §8.21),
// parents (§3, §8.9, §8.13) and whether a parent cycle keeps it from evaluation (§8.11).
struct FileGraph {
  std::array<u32, kNodeListCount> base{}, count{};
  std::vector<LocalNode> nodes;
  std::vector<LocalChain> chains;
  bool cycle = false;
  u32 local(NodeList l, u32 i) const { return base[list_index(l)] + i; }
};

FileGraph build_file_graph(const File& f, std::size_t file_index,
                           std::vector<Diagnostic>& diagnostics);

// ---- phase 3, targets.cpp: constraint targets (§4.3, §8.18, §8.19) and billboard links -------

// How one AnimGroup's constraint slots and billboard links resolve (the same for every node
// that uses the group).
struct SlotResolution {
  SlotState state = SlotState::kUnused;
  NodeRef target;
  bool external = false;
};
struct GroupInfo {
  std::array<SlotResolution, kConstraintCount> slots{};
  bool billboard = false;
  u32 lookat = kNone, upper = kNone;  // ObjList indices in range, else kNone
};

class TargetResolver {
 public:
  // loaded[f]: file f is evaluated, so external references may name its Objs.
  TargetResolver(const std::vector<SceneFile>& files, const std::vector<std::string>& basenames,
                 const std::vector<char>& loaded, std::vector<Diagnostic>& diagnostics)
      : files_(files), basenames_(basenames), loaded_(loaded), diagnostics_(diagnostics) {}

  GroupInfo resolve_group(std::size_t file_index, u32 group_index);

 private:
  SlotResolution resolve_slot(std::size_t file_index, const ChannelBlock& cb, int k,
                              const std::string& owner_path);
  std::optional<NodeRef> resolve_external(const std::string& file, const std::string& obj);
  void report(std::string code, std::size_t file, std::size_t offset, std::string path,
              std::string message) {
    scene::report(diagnostics_, std::move(code), file, offset, std::move(path), std::move(message));
  }

  const std::vector<SceneFile>& files_;
  const std::vector<std::string>& basenames_;
  const std::vector<char>& loaded_;
  std::vector<Diagnostic>& diagnostics_;
  std::map<std::size_t, std::unordered_map<std::string, u32>> obj_names_;
};

// ---- phase 5, dependencies.cpp: §5 edges, cycle breaking, Kahn's order; §8.10 -----------------

struct Schedule {
  std::vector<Dependency> edges;  // after cycle breaking
  std::vector<NodeId> order;
  std::vector<std::vector<NodeId>> levels;
};

// Breaks the cycles (deactivating slots and links of nodes, reporting constraint-cycle) and
// orders what is left.
Schedule schedule_nodes(std::vector<SceneNode>& nodes, const std::vector<IkChain>& chains,
                        const std::vector<SceneFile>& files,
                        const std::vector<std::string>& basenames,
                        std::vector<Diagnostic>& diagnostics);

// §8.10: one warning per top node (a child of the scene root) whose hierarchy mixes modes.
void report_mixed_scale_modes(const std::vector<SceneNode>& nodes, const std::vector<NodeId>& order,
                              const std::vector<SceneFile>& files,
                              std::vector<Diagnostic>& diagnostics);

}  // namespace niff2::scene
