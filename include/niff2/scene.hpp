// The Scene: what one or more decoded Files mean (evaluation-rules.md §3–§6).
//
//   niff2::Scene scene({{&walk, "walk.niff"}, {&props, "props.niff"}});
//   for (const niff2::Diagnostic& d : scene.diagnostics()) report(d);
//   for (niff2::NodeId id : scene.order()) ... // parents and targets before their dependants
//
// A Scene holds, for every Obj, ChainRoot, Joint and Effector of every loaded file, its AnimGroup,
// its parent (§3), its constraint targets (§4.3, resolved across files by basename and Obj name),
// its billboard links (§8.6) and its place in an IK chain (§6, §8.21); and the dependency schedule
// of §5: the edges, the cycle breaks, Kahn's order and its parallel levels.
//
// Nodes are numbered (NodeId) in the tie-break order of §5: by file (load order), then list (Obj,
// ChainRoot, Joint, Effector), then index. A file with a hierarchy-cycle (§8.11) has no nodes.
// The Scene keeps pointers to the Files: they must outlive it. It holds no evaluation state.
#pragma once

#include <array>
#include <compare>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "niff2/diagnostic.hpp"
#include "niff2/file.hpp"

#include "niff2/export.hpp"  // NIFF2_API: exported from a shared niff2 (docs/packaging.md)

namespace niff2 {

// The four node lists, in tie-break order.
enum class NodeList : std::uint8_t { kObj = 0, kChainRoot = 1, kJoint = 2, kEffector = 3 };
inline constexpr int kNodeListCount = 4;
// "Obj", "ChainRoot", "Joint", "Effector"; TAG_OBJ_LIST, TAG_CHAIN_ROOT_LIST, ...
NIFF2_API std::string_view node_list_name(NodeList list);
NIFF2_API u32 node_list_tag(NodeList list);

// A node by where it lives. Compares in the tie-break order of §5.
struct NIFF2_API NodeRef {
  std::size_t file = 0;
  NodeList list = NodeList::kObj;
  u32 index = 0;
  friend auto operator<=>(const NodeRef&, const NodeRef&) = default;
};
NIFF2_API std::string to_string(const NodeRef& ref);     // "Obj[2]" (without the file)
NIFF2_API std::string element_path(const NodeRef& ref);  // "ObjList/Obj[2]"

using NodeId = std::uint32_t;  // position in Scene::nodes()
inline constexpr NodeId kNoNode = 0xffffffffu;

// What became of one constraint slot of a node (§4.3, §5, §8.16, §8.22).
enum class SlotState : std::uint8_t {
  kUnused,       // bit clear
  kActive,       // bit set, target resolved, in use
  kMissing,      // constraint-target-missing
  kOutOfRange,   // constraint-target-out-of-range
  kUnresolved,   // external-unresolved
  kCycleBroken,  // deactivated to break a constraint-cycle (§5)
  kIgnored,      // a Joint or Effector slot that is not an IK input (§8.22)
};

struct NIFF2_API ConstraintSlot {
  SlotState state = SlotState::kUnused;
  NodeId target = kNoNode;  // the resolved target (kept when kCycleBroken or kIgnored)
  bool external = false;    // named through ExternalNameList
  bool active() const { return state == SlotState::kActive; }
};

// How a node gets its frame.
enum class IkMode : std::uint8_t {
  kOrdinary,     // Obj or ChainRoot: channels and constraints (§3, §4)
  kJoint0,       // a chain's first joint: solved (§6)
  kJoint1,       // a chain's second joint: solved
  kEffector,     // a chain's effector: the tip (§6)
  kParentFrame,  // reached by a broken-chain: takes its parent's frame (§8.21)
  kRootFrame,    // in no chain: takes the scene root's frame (§8.21)
};

// A NIFF 1.0 BILLBOARD_OBJ group evaluated on the NIFF 1.0 path (§2.1, §8.6).
struct NIFF2_API BillboardLinks {
  bool enabled = false;
  NodeId lookat = kNoNode;  // kNoNode: out of range, or removed to break a cycle
  NodeId upper = kNoNode;
};

struct NIFF2_API SceneNode {
  NodeRef ref;
  std::string name;                  // from the NameList; empty when none
  const AnimGroup* group = nullptr;  // nullptr: no AnimGroup (identity local transform)
  NodeId parent = kNoNode;           // kNoNode: the scene root
  std::array<ConstraintSlot, kConstraintCount> constraints{};  // indexed by Constraint
  BillboardLinks billboard;
  IkMode ik = IkMode::kOrdinary;
  u32 chain = kNone;  // index into Scene::chains() for nodes of a chain (valid or broken)
};

// One ChainRoot and what its links reached (§6, §8.21).
struct NIFF2_API IkChain {
  NodeId chain_root = kNoNode;
  NodeId joint0 = kNoNode;
  NodeId joint1 = kNoNode;  // kNoNode in a one-joint chain
  NodeId effector = kNoNode;
  bool broken = false;          // broken-chain: every node in `reached` takes its parent's frame
  bool one_joint = false;       // one-joint-chain
  std::vector<NodeId> reached;  // the joints (and effector) this chain claimed, in link order
};

// A dependency A → B (A is evaluated before B), and what it comes from.
enum class EdgeKind : std::uint8_t {
  kHierarchy,        // parent → child
  kConstraint,       // constraint target → constrained node
  kGoal,             // the Effector's PositionConstraint target → Joint0 (§6)
  kPlane,            // Joint0's UpVector / PreferredAxis target → Joint0 (§6)
  kBillboardLookat,  // look-at Obj → billboard node
  kBillboardUpper,   // upper Obj → billboard node
};
struct NIFF2_API Dependency {
  NodeId from = kNoNode;
  NodeId to = kNoNode;
  EdgeKind kind = EdgeKind::kHierarchy;
  NodeId owner = kNoNode;  // the node whose slot or link this is (the Effector for kGoal)
  int slot = -1;           // the Constraint slot for kConstraint, kGoal, kPlane
};

// One input file: the decoded model and its name (a path; its basename names it for external
// references, §4.3).
struct NIFF2_API SceneFile {
  const File* file = nullptr;
  std::string name;
};

// The codes only the Scene reports (evaluation-rules.md §3–§6): its other diagnostics
// (link-out-of-range, the constraint-target codes it meets while resolving) repeat what
// validate_file reports for the same fields. `niff2 validate` takes these from the Scene.
NIFF2_API bool is_scene_only_code(std::string_view code);

class NIFF2_API Scene {
 public:
  // The Scene refers to the Files (they must outlive it), so a temporary File is refused.
  explicit Scene(std::vector<SceneFile> files);
  Scene(const File& file, std::string name);
  Scene(File&& file, std::string name) = delete;

  // Files, in load order.
  std::size_t file_count() const { return files_.size(); }
  const File& file(std::size_t i) const { return *files_[i].file; }
  const std::string& file_name(std::size_t i) const { return files_[i].name; }  // as given
  const std::string& file_basename(std::size_t i) const { return basenames_[i]; }
  // False for a file with a hierarchy-cycle: it has no nodes and is not loaded for externals.
  bool file_evaluated(std::size_t i) const { return evaluated_[i] != 0; }

  std::span<const SceneNode> nodes() const { return nodes_; }
  const SceneNode& node(NodeId id) const { return nodes_[id]; }
  // The node, or kNoNode when the file has no such node (out of range, or not evaluated).
  NodeId find(const NodeRef& ref) const;

  std::span<const IkChain> chains() const { return chains_; }

  // The final dependency edges (after cycle breaking), in the order they were built.
  std::span<const Dependency> dependencies() const { return edges_; }
  // Kahn's order with the §5 tie-break: every node, parents and targets first.
  std::span<const NodeId> order() const { return order_; }
  // Nodes grouped by depth (longest path from a node with no dependency); the nodes of one level
  // depend only on earlier levels. Each level is sorted by NodeId.
  const std::vector<std::vector<NodeId>>& levels() const { return levels_; }

  std::span<const Diagnostic> diagnostics() const { return diagnostics_; }
  bool has_errors() const;

 private:
  void build();

  std::vector<SceneFile> files_;
  std::vector<std::string> basenames_;
  std::vector<char> evaluated_;
  // first NodeId of each file's lists: node_base_[file][list]; counts in node_count_.
  std::vector<std::array<NodeId, kNodeListCount>> node_base_;
  std::vector<std::array<u32, kNodeListCount>> node_count_;
  std::vector<SceneNode> nodes_;
  std::vector<IkChain> chains_;
  std::vector<Dependency> edges_;
  std::vector<NodeId> order_;
  std::vector<std::vector<NodeId>> levels_;
  std::vector<Diagnostic> diagnostics_;
};

// A blend mask (CrowdLayer::mask, reference::BlendLayer::mask; docs/blending.md): one weight a
// node in nodes() order, `inside` at `root` and every node below it in the hierarchy (§3 parents),
// `outside` elsewhere. Throws std::out_of_range for a root that is not a node of the scene.
NIFF2_API std::vector<float> subtree_mask(const Scene& scene, NodeId root, float inside = 1.0f,
                                          float outside = 0.0f);

// Level of detail (docs/lod.md; the project's reading: NIFF gives no selection rule). The nodes
// of `scene` evaluated for a camera distance d, indexed by NodeId (Scene::nodes() order):
//  * an Obj with LOD links (obj_lod_link[], obj_lod_dist[]) has LOD child i active, i the first
//    index in array order with d < obj_lod_dist[i]; none when d >= every distance or d is NaN;
//  * a LOD child that is not active, with its hierarchy subtree (every node whose parent chain,
//    SceneNode::parent, reaches it), is inactive; obj_child_link[] children are not LOD-gated;
//  * an inactive node is active again when an active node needs it: the closure over the parent,
//    the active constraint targets (SlotState::kActive, IK goals and planes among them), the
//    billboard links and the whole IK chain (IkChain: root, joints, effector, reached) of every
//    active node.
// Everything is active in a scene without LOD links. External LODs are ignored (§3 rule 12).
NIFF2_API std::vector<bool> lod_active_nodes(const Scene& scene, double camera_distance);

// The distinct camera distances at which lod_active_nodes may change, ascending (every non-NaN
// obj_lod_dist[] of the evaluated files): the set is constant on each of
// d < b[0], b[0] <= d < b[1], ..., d >= b.back() (where NaN belongs too).
NIFF2_API std::vector<double> lod_distances(const Scene& scene);

}  // namespace niff2
