// Phase 5 of Scene::build: the dependency schedule (§5, §8.20) and the mixed-scale-modes
// warning (§8.10) (scene_building.hpp).
//
// Invariant: the schedule's edges form no cycle; each cycle found is broken by deactivating its
// removable edge with the smallest key (constraint slots before billboard links, then by owner in
// tie-break order, then by slot), reported once; every node comes after its parent and targets.
#include <algorithm>
#include <cstdint>
#include <span>
#include <string>

#include "reference/rules.hpp"
#include "scene/cycle_breaking.hpp"
#include "scene/graph.hpp"
#include "scene/scene_building.hpp"

namespace niff2::scene {

namespace {

// ---- §8.10 mixed-scale-modes ----------------------------------------------------------------

struct ScaleModes {
  bool unique = false, classical = false;
};

ScaleModes scale_modes(const SceneNode& n) {
  ScaleModes m;
  if (!n.group) return m;
  const AnimGroup& g = *n.group;
  const reference::LocalSources sources = reference::local_sources(&g);
  // A Joint's UniqueScale counts only with more than one key (§6).
  const bool counts_unique =
      sources.scale == reference::ScaleSource::kUnique &&
      (n.ref.list != NodeList::kJoint || g.channels->unique_scale.size() > 1);
  m.unique = counts_unique || has_bit(g, Constraint::kUniqueScale);
  m.classical = sources.scale == reference::ScaleSource::kClassical ||
                has_bit(g, Constraint::kClassicalScale);
  // Judged on the declared anim_type: records that do not fit it still count as classical.
  if (sources.path == reference::LocalPath::kNiff1 && !g.records.empty() &&
      (g.anim_type == static_cast<u32>(AnimType::kStatic) ||
       g.anim_type == static_cast<u32>(AnimType::kFull) ||
       g.anim_type == static_cast<u32>(AnimType::kKey)))
    m.classical = true;
  return m;
}

}  // namespace

Schedule schedule_nodes(std::vector<SceneNode>& nodes, const std::vector<IkChain>& chains,
                        const std::vector<SceneFile>& files,
                        const std::vector<std::string>& basenames,
                        std::vector<Diagnostic>& diagnostics) {
  Schedule schedule;
  // §5: edges, cycle breaking, Kahn's order.
  auto build_edges = [&]() {
    schedule.edges.clear();
    for (NodeId v = 0; v < nodes.size(); ++v) {
      const SceneNode& n = nodes[v];
      if (n.parent != kNoNode) schedule.edges.push_back({n.parent, v, EdgeKind::kHierarchy, v, -1});
      auto slot = [&](Constraint c) -> const ConstraintSlot& {
        return n.constraints[static_cast<std::size_t>(c)];
      };
      if (n.ik == IkMode::kOrdinary) {
        for (int k = 0; k < kConstraintCount; ++k)
          if (n.constraints[static_cast<std::size_t>(k)].active())
            schedule.edges.push_back({n.constraints[static_cast<std::size_t>(k)].target, v,
                                      EdgeKind::kConstraint, v, k});
        if (n.billboard.enabled) {
          if (n.billboard.lookat != kNoNode)
            schedule.edges.push_back({n.billboard.lookat, v, EdgeKind::kBillboardLookat, v, -1});
          if (n.billboard.upper != kNoNode)
            schedule.edges.push_back({n.billboard.upper, v, EdgeKind::kBillboardUpper, v, -1});
        }
      } else if (n.ik == IkMode::kEffector) {
        const ConstraintSlot& pos = slot(Constraint::kPosition);
        if (pos.active())
          schedule.edges.push_back({pos.target, chains[n.chain].joint0, EdgeKind::kGoal, v,
                                    static_cast<int>(Constraint::kPosition)});
      } else if (n.ik == IkMode::kJoint0) {
        // §8.22: UpVector when active, else PreferredAxis when active, else root-Z (no edge).
        for (Constraint c : {Constraint::kUpVector, Constraint::kPreferredAxis}) {
          if (!slot(c).active()) continue;
          schedule.edges.push_back({slot(c).target, v, EdgeKind::kPlane, v, static_cast<int>(c)});
          break;
        }
      }
    }
  };
  auto member_name = [&](NodeId id, std::size_t home) {
    const NodeRef& r = nodes[id].ref;
    return r.file == home ? to_string(r) : basenames[r.file] + ":" + to_string(r);
  };

  // Cycle breaking (scene/cycle_breaking.hpp). The keys order the removable edges: constraint
  // slots before billboard links, then by owner in tie-break order, then by slot (look-at before
  // upper).
  auto break_key = [](const Dependency& d) -> std::uint64_t {
    if (d.kind == EdgeKind::kHierarchy) return kUnbreakable;
    const bool billboard =
        d.kind == EdgeKind::kBillboardLookat || d.kind == EdgeKind::kBillboardUpper;
    const std::uint64_t slot = billboard ? (d.kind == EdgeKind::kBillboardLookat ? 0 : 1)
                                         : static_cast<std::uint64_t>(d.slot);
    return (billboard ? std::uint64_t{1} << 63 : 0) | std::uint64_t{d.owner} << 8 | slot;
  };
  auto removed_text = [&](const Dependency& d, std::size_t home) {
    std::string what;
    if (d.kind == EdgeKind::kBillboardLookat) {
      what = "billboard look-at link";
    } else if (d.kind == EdgeKind::kBillboardUpper) {
      what = "billboard upper link";
    } else {
      what = std::string(constraint_name(static_cast<Constraint>(d.slot)));
    }
    return member_name(d.owner, home) + " " + what;
  };
  CycleBreakEvents events;
  events.first_round = [&](std::span<const NodeId> members, std::size_t removed) {
    const SceneNode& first = nodes[members.front()];
    const std::size_t home = first.ref.file;
    std::string list;
    for (NodeId m : members) {
      if (!list.empty()) list += ",";
      list += member_name(m, home);
    }
    if (removed != kNoEdge) list += "; deactivated " + removed_text(schedule.edges[removed], home);
    const std::size_t offset = node_offset(*files[home].file, first.ref.list, first.ref.index);
    diagnostics.push_back(Diagnostic{Diagnostic::Severity::kError, "constraint-cycle", home, offset,
                                     element_path(first.ref), list});
  };
  events.remove = [&](std::size_t e) {
    const Dependency& d = schedule.edges[e];
    SceneNode& owner = nodes[d.owner];
    if (d.kind == EdgeKind::kBillboardLookat) {
      owner.billboard.lookat = kNoNode;
    } else if (d.kind == EdgeKind::kBillboardUpper) {
      owner.billboard.upper = kNoNode;
    } else {
      owner.constraints[static_cast<std::size_t>(d.slot)].state = SlotState::kCycleBroken;
    }
    // Joint0's plane edge passes from UpVector to an active PreferredAxis (§8.22): a new edge.
    return d.kind == EdgeKind::kPlane && d.slot == static_cast<int>(Constraint::kUpVector) &&
           owner.constraints[static_cast<std::size_t>(Constraint::kPreferredAxis)].active();
  };
  std::vector<BreakableEdge> breakable;
  for (;;) {
    build_edges();
    breakable.clear();
    for (const Dependency& d : schedule.edges) breakable.push_back({d.from, d.to, break_key(d)});
    const auto result = break_cycles(nodes.size(), breakable, events);
    events.first_round = nullptr;  // cycles left after a break are not reported again (§8.20)
    if (result != BreakResult::kRebuild) break;
  }
  build_edges();  // the edges of the slots left active
  std::vector<Edge> pairs;
  for (const Dependency& d : schedule.edges) pairs.emplace_back(d.from, d.to);
  TopologicalOrder topo;
  kahn_order(make_adjacency(nodes.size(), pairs), topo);
  schedule.order = std::move(topo.order);
  schedule.levels.assign(topo.level_count, {});
  for (NodeId v : schedule.order) schedule.levels[topo.level[v]].push_back(v);
  for (auto& level : schedule.levels) std::sort(level.begin(), level.end());
  return schedule;
}

void report_mixed_scale_modes(const std::vector<SceneNode>& nodes, const std::vector<NodeId>& order,
                              const std::vector<SceneFile>& files,
                              std::vector<Diagnostic>& diagnostics) {
  std::vector<NodeId> top(nodes.size(), kNoNode);
  std::vector<ScaleModes> modes(nodes.size());
  for (NodeId v : order) {
    const NodeId p = nodes[v].parent;
    top[v] = p == kNoNode ? v : top[p];
    const ScaleModes m = scale_modes(nodes[v]);
    modes[top[v]].unique = modes[top[v]].unique || m.unique;
    modes[top[v]].classical = modes[top[v]].classical || m.classical;
  }
  for (NodeId v = 0; v < nodes.size(); ++v) {
    if (nodes[v].parent != kNoNode || !modes[v].unique || !modes[v].classical) continue;
    const NodeRef& r = nodes[v].ref;
    const std::size_t offset = node_offset(*files[r.file].file, r.list, r.index);
    diagnostics.push_back(Diagnostic{
        Diagnostic::Severity::kWarning, "mixed-scale-modes", r.file, offset, element_path(r),
        "the hierarchy under " + to_string(r) + " mixes unique and classical scale"});
  }
}

}  // namespace niff2::scene
