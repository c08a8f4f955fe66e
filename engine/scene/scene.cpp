// Building a Scene from Files: nodes, parents (§3, §8.9, §8.13), IK chains (§6, §8.21),
// constraint targets (§4.3, §8.18, §8.19), billboard links (§8.6), the schedule (§5, §8.20) and
// the scene-level diagnostics. Written to be read side by side with SEMANTICS.md.
#include "niff2/scene.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <span>
#include <unordered_map>
#include <utility>
#include <variant>

#include "scene/cycle_breaking.hpp"
#include "scene/graph.hpp"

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

namespace {

constexpr u32 kSceneRootClaim = 0xfffffffeu;  // a ChainRoot claimed by the SceneList

std::size_t list_index(NodeList l) {
  return static_cast<std::size_t>(l);
}

std::string basename_of(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// §8.17: these codes are warnings, every other one an error.
Diagnostic::Severity severity_of(std::string_view code) {
  for (std::string_view w : {"constraint-slot-unused", "parent-conflict", "mixed-scale-modes",
                             "one-joint-chain", "external-unresolved"})
    if (code == w) return Diagnostic::Severity::kWarning;
  return Diagnostic::Severity::kError;
}

std::string hex(u32 word) {
  return hex_word(word);
}

std::string group_path(u32 index) {
  return "AnimList/AnimGroup[" + std::to_string(index) + "]";
}

template <class E>
const std::vector<E>& elements_or_empty(const ElementList<E>* list) {
  static const std::vector<E> kEmpty;
  return list ? list->elements : kEmpty;
}

// A channel is present (§2, §8.1): its bit is set, it has keys, and they strictly increase.
template <std::size_t N>
bool channel_present(const ChannelBlock& cb, Channel c, const std::vector<Key<N>>& keys) {
  if ((cb.use_animation_channel & channel_bit(c)) == 0 || keys.empty()) return false;
  for (std::size_t i = 1; i < keys.size(); ++i)
    if (!(keys[i - 1].key < keys[i].key)) return false;
  return true;
}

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

bool on_niff1_path(const AnimGroup& g) {
  return !g.channels || (g.channels->use_animation_channel & 0xffu) == 0;
}

bool has_bit(const AnimGroup& g, Constraint c) {
  return g.channels && (g.channels->use_animation_channel & constraint_bit(c)) != 0;
}

// ---- one file's nodes before numbering ------------------------------------------------------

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

class Builder {
 public:
  Builder(const std::vector<SceneFile>& files, const std::vector<std::string>& basenames,
          std::vector<Diagnostic>& diagnostics)
      : files_(files), basenames_(basenames), diags_(diagnostics) {}

  void report(std::string code, std::size_t file, std::size_t offset, std::string path,
              std::string message) {
    const auto severity = severity_of(code);
    diags_.push_back(
        Diagnostic{severity, std::move(code), file, offset, std::move(path), std::move(message)});
  }

  // ---- per file: nodes, AnimGroups, chains, parents, hierarchy cycles ------------------------
  struct FileGraph {
    std::array<u32, kNodeListCount> base{}, count{};
    std::vector<LocalNode> nodes;
    std::vector<LocalChain> chains;
    bool cycle = false;
    u32 local(NodeList l, u32 i) const { return base[list_index(l)] + i; }
  };

  FileGraph build_file(std::size_t fi) {
    const File& f = *files_[fi].file;
    FileGraph g;
    g.count = {static_cast<u32>(count(f.objs())), static_cast<u32>(count(f.chain_roots())),
               static_cast<u32>(count(f.joints())), static_cast<u32>(count(f.effectors()))};
    u32 total = 0;
    for (std::size_t l = 0; l < kNodeListCount; ++l) {
      g.base[l] = total;
      total += g.count[l];
    }
    g.nodes.resize(total);
    for (std::size_t l = 0; l < kNodeListCount; ++l)
      for (u32 i = 0; i < g.count[l]; ++i) {
        LocalNode& n = g.nodes[g.base[l] + i];
        n.list = static_cast<NodeList>(l);
        n.index = i;
      }
    assign_groups(fi, f, g);
    build_chains(fi, f, g);
    assign_parents(fi, f, g);
    find_hierarchy_cycles(fi, f, g);
    return g;
  }

  void assign_groups(std::size_t fi, const File& f, FileGraph& g) {
    const auto& anims = elements_or_empty(f.anims());
    auto set = [&](NodeList l, u32 i, u32 anim, std::size_t offset, const char* field) {
      if (anim == kNone) return;
      const NodeRef ref{fi, l, i};
      if (anim >= anims.size()) {
        report("link-out-of-range", fi, offset, element_path(ref) + "/" + field,
               to_string(ref) + " links AnimGroup " + std::to_string(anim) + " of " +
                   std::to_string(anims.size()) + "; treated as no AnimGroup");
        return;
      }
      LocalNode& n = g.nodes[g.local(l, i)];
      n.group = &anims[anim];
      n.group_index = anim;
    };
    const auto& objs = elements_or_empty(f.objs());
    for (u32 i = 0; i < objs.size(); ++i)
      set(NodeList::kObj, i, objs[i].anim_link, objs[i].offset, "obj_anim_link");
    const auto& crs = elements_or_empty(f.chain_roots());
    for (u32 i = 0; i < crs.size(); ++i)
      set(NodeList::kChainRoot, i, crs[i].anim_index, crs[i].offset, "anim_index");
    const auto& joints = elements_or_empty(f.joints());
    for (u32 i = 0; i < joints.size(); ++i)
      set(NodeList::kJoint, i, joints[i].anim_index, joints[i].offset, "anim_index");
    const auto& effs = elements_or_empty(f.effectors());
    for (u32 i = 0; i < effs.size(); ++i)
      set(NodeList::kEffector, i, effs[i].anim_index, effs[i].offset, "anim_index");
  }

  // §6, §8.21: walk ChainRoot → Joint0 → Joint1 → Effector, ChainRoots in index order; a joint
  // or effector stays with the first chain that claims it.
  void build_chains(std::size_t fi, const File& f, FileGraph& g) {
    const auto& crs = elements_or_empty(f.chain_roots());
    const auto& joints = elements_or_empty(f.joints());
    const u32 joint_count = g.count[list_index(NodeList::kJoint)];
    const u32 effector_count = g.count[list_index(NodeList::kEffector)];
    std::vector<char> joint_claimed(joint_count, 0), effector_claimed(effector_count, 0);

    for (u32 ci = 0; ci < crs.size(); ++ci) {
      LocalChain ch;
      ch.chain_root = g.local(NodeList::kChainRoot, ci);
      std::vector<u32> joint_path;  // joint indices reached, in order
      u32 effector = kNone;
      std::string why;
      auto joint_free = [&](u32 j) { return j < joint_count && !joint_claimed[j]; };
      auto effector_free = [&](u32 e) { return e < effector_count && !effector_claimed[e]; };
      auto describe_joint = [&](u32 j) -> std::string {
        if (j >= joint_count)
          return "Joint " + std::to_string(j) + " is out of range (" + std::to_string(joint_count) +
                 " joints)";
        return "Joint[" + std::to_string(j) + "] is already in another chain";
      };
      auto describe_effector = [&](u32 e) -> std::string {
        if (e >= effector_count)
          return "Effector " + std::to_string(e) + " is out of range (" +
                 std::to_string(effector_count) + " effectors)";
        return "Effector[" + std::to_string(e) + "] is already in another chain";
      };

      const u32 j0 = crs[ci].joint_index;
      if (j0 == kNone) {
        why = "joint_index is 0xffffffff";
      } else if (!joint_free(j0)) {
        why = describe_joint(j0);
      } else {
        joint_path.push_back(j0);
        joint_claimed[j0] = 1;
        const Joint& J0 = joints[j0];
        if (J0.joint_index != kNone) {  // followed; Joint0's effector_index is ignored
          const u32 j1 = J0.joint_index;
          if (!joint_free(j1)) {
            why = describe_joint(j1);
          } else {
            joint_path.push_back(j1);
            joint_claimed[j1] = 1;
            const Joint& J1 = joints[j1];
            if (J1.joint_index != kNone) {  // a third joint before an Effector
              const u32 j2 = J1.joint_index;
              why = "Joint[" + std::to_string(j1) + "] links a third joint";
              if (joint_free(j2)) {
                joint_path.push_back(j2);
                joint_claimed[j2] = 1;
                const u32 e = joints[j2].effector_index;
                if (e != kNone && effector_free(e)) effector = e;
              }
            } else if (J1.effector_index == kNone) {
              why = "Joint[" + std::to_string(j1) + "] links no Effector";
            } else if (!effector_free(J1.effector_index)) {
              why = describe_effector(J1.effector_index);
            } else {
              effector = J1.effector_index;
            }
          }
        } else if (J0.effector_index == kNone) {
          why = "Joint[" + std::to_string(j0) + "] links neither a joint nor an Effector";
        } else if (!effector_free(J0.effector_index)) {
          why = describe_effector(J0.effector_index);
        } else {
          effector = J0.effector_index;
          ch.one_joint = true;
        }
      }
      if (effector != kNone) effector_claimed[effector] = 1;
      ch.broken = !why.empty();
      for (u32 j : joint_path) ch.reached.push_back(g.local(NodeList::kJoint, j));
      if (effector != kNone) ch.reached.push_back(g.local(NodeList::kEffector, effector));

      const u32 chain_index = static_cast<u32>(g.chains.size());
      u32 previous = ch.chain_root;
      for (std::size_t k = 0; k < ch.reached.size(); ++k) {
        LocalNode& n = g.nodes[ch.reached[k]];
        n.parent = previous;  // the chain link: ChainRoot → Joint0 → Joint1 → Effector
        n.chain = chain_index;
        previous = ch.reached[k];
        if (ch.broken) {
          n.ik = IkMode::kParentFrame;
        } else if (n.list == NodeList::kEffector) {
          n.ik = IkMode::kEffector;
        } else {
          n.ik = k == 0 ? IkMode::kJoint0 : IkMode::kJoint1;
        }
      }
      if (!ch.broken) {
        ch.joint0 = ch.reached[0];
        ch.joint1 = ch.one_joint ? kNone : ch.reached[1];
        ch.effector = ch.reached.back();
      }
      const NodeRef ref{fi, NodeList::kChainRoot, ci};
      if (ch.broken) {
        report("broken-chain", fi, crs[ci].offset, element_path(ref),
               "the chain's links do not reach an Effector: " + why +
                   "; its joints take their parent's frame");
      } else if (ch.one_joint) {
        report("one-joint-chain", fi, crs[ci].offset, element_path(ref),
               "Joint[" + std::to_string(j0) +
                   "] links straight to the Effector; Joint1 has length 0");
      }
      g.chains.push_back(std::move(ch));
    }
    // §8.21: a Joint or Effector in no chain takes the scene root's frame.
    for (LocalNode& n : g.nodes)
      if ((n.list == NodeList::kJoint || n.list == NodeList::kEffector) && n.chain == kNone)
        n.ik = IkMode::kRootFrame;
  }

  // §3, §8.9, §8.13.
  void assign_parents(std::size_t fi, const File& f, FileGraph& g) {
    const auto& objs = elements_or_empty(f.objs());
    const u32 obj_count = g.count[list_index(NodeList::kObj)];
    const u32 cr_count = g.count[list_index(NodeList::kChainRoot)];
    // Claims on each Obj, earlier rule first, and within a rule in claimant order.
    std::vector<std::vector<u32>> obj_claims(obj_count);
    std::vector<std::vector<u32>> cr_claims(cr_count);

    auto out_of_range = [&](const NodeRef& ref, std::size_t offset, const std::string& field,
                            const std::string& what, u32 value, u32 limit) {
      report("link-out-of-range", fi, offset, element_path(ref) + "/" + field,
             to_string(ref) + " links " + what + " " + std::to_string(value) + " of " +
                 std::to_string(limit) + "; ignored");
    };
    // Rule 1: the ChainRoot, Joint or Effector whose obj_index[] lists the Obj.
    auto hang = [&](NodeList l, u32 i, const std::vector<u32>& obj_index, std::size_t offset) {
      for (std::size_t k = 0; k < obj_index.size(); ++k) {
        const u32 o = obj_index[k];
        if (o == kNone) continue;
        if (o >= obj_count) {
          out_of_range({fi, l, i}, offset, "obj_index[" + std::to_string(k) + "]", "Obj", o,
                       obj_count);
          continue;
        }
        obj_claims[o].push_back(g.local(l, i));
      }
    };
    const auto& crs = elements_or_empty(f.chain_roots());
    for (u32 i = 0; i < crs.size(); ++i)
      hang(NodeList::kChainRoot, i, crs[i].obj_index, crs[i].offset);
    const auto& joints = elements_or_empty(f.joints());
    for (u32 i = 0; i < joints.size(); ++i)
      hang(NodeList::kJoint, i, joints[i].obj_index, joints[i].offset);
    const auto& effs = elements_or_empty(f.effectors());
    for (u32 i = 0; i < effs.size(); ++i)
      hang(NodeList::kEffector, i, effs[i].obj_index, effs[i].offset);

    // Rule 2: the Obj whose obj_child_link[] or obj_lod_link[] lists it.
    for (u32 i = 0; i < objs.size(); ++i) {
      const Obj& o = objs[i];
      const NodeRef ref{fi, NodeList::kObj, i};
      for (std::size_t k = 0; k < o.child_links.size(); ++k) {
        const u32 c = o.child_links[k];
        if (c == kNone) continue;
        if (c >= obj_count) {
          out_of_range(ref, o.offset, "obj_child_link[" + std::to_string(k) + "]", "Obj", c,
                       obj_count);
          continue;
        }
        obj_claims[c].push_back(g.local(NodeList::kObj, i));
      }
      for (std::size_t k = 0; k < o.lods.size(); ++k) {
        const u32 c = o.lods[k].link;
        if (c == kNone) continue;
        if (c >= obj_count) {
          out_of_range(ref, o.offset, "obj_lod_link[" + std::to_string(k) + "]", "Obj", c,
                       obj_count);
          continue;
        }
        obj_claims[c].push_back(g.local(NodeList::kObj, i));
      }
    }
    // Rule 3: obj_parent_link.
    for (u32 i = 0; i < objs.size(); ++i) {
      const u32 p = objs[i].parent_link;
      if (p == kNone) continue;
      if (p >= obj_count) {
        out_of_range({fi, NodeList::kObj, i}, objs[i].offset, "obj_parent_link", "Obj", p,
                     obj_count);
        continue;
      }
      obj_claims[i].push_back(g.local(NodeList::kObj, p));
    }
    // ChainRoot parents (§8.9): Obj claims in Obj index order, then the SceneList's.
    for (u32 i = 0; i < objs.size(); ++i) {
      if (!objs[i].niff2) continue;
      const auto& links = objs[i].niff2->chain_root_links;
      for (std::size_t k = 0; k < links.size(); ++k) {
        const u32 c = links[k];
        if (c == kNone) continue;
        if (c >= cr_count) {
          out_of_range({fi, NodeList::kObj, i}, objs[i].offset,
                       "obj_chain_root_link[" + std::to_string(k) + "]", "ChainRoot", c, cr_count);
          continue;
        }
        cr_claims[c].push_back(g.local(NodeList::kObj, i));
      }
    }
    if (const SceneList* scene = f.scene(); scene && scene->niff2) {
      const auto& links = scene->niff2->chain_root_links;
      for (std::size_t k = 0; k < links.size(); ++k) {
        const u32 c = links[k];
        if (c == kNone) continue;
        if (c >= cr_count) {
          report("link-out-of-range", fi, scene->offset,
                 "SceneList/scene_chain_root_link_index[" + std::to_string(k) + "]",
                 "the SceneList links ChainRoot " + std::to_string(c) + " of " +
                     std::to_string(cr_count) + "; ignored");
          continue;
        }
        cr_claims[c].push_back(kSceneRootClaim);
      }
    }

    auto claimant_name = [&](u32 claim) -> std::string {
      if (claim == kSceneRootClaim) return "the SceneList";
      const LocalNode& n = g.nodes[claim];
      return to_string({fi, n.list, n.index});
    };
    auto settle = [&](NodeList l, u32 i, const std::vector<u32>& claims, std::size_t offset) {
      if (claims.empty()) return;  // rule 4: the scene root
      const u32 winner = claims.front();
      g.nodes[g.local(l, i)].parent = winner == kSceneRootClaim ? kNone : winner;
      std::vector<u32> others;
      for (u32 c : claims)
        if (c != winner && std::find(others.begin(), others.end(), c) == others.end())
          others.push_back(c);
      if (others.empty()) return;
      std::string message = "parent claimed by " + claimant_name(winner) + " (kept)";
      for (u32 c : others) message += " and by " + claimant_name(c);
      const NodeRef ref{fi, l, i};
      report("parent-conflict", fi, offset, element_path(ref), message);
    };
    for (u32 i = 0; i < obj_count; ++i) settle(NodeList::kObj, i, obj_claims[i], objs[i].offset);
    for (u32 i = 0; i < cr_count; ++i) settle(NodeList::kChainRoot, i, cr_claims[i], crs[i].offset);
  }

  // §3: a parent cycle is hierarchy-cycle, and the file is not evaluated (§8.11).
  void find_hierarchy_cycles(std::size_t fi, const File& f, FileGraph& g) {
    const std::size_t n = g.nodes.size();
    std::vector<char> state(n, 0);  // 0 new, 1 on the current walk, 2 done
    std::vector<u32> walk;
    for (u32 s = 0; s < n; ++s) {
      if (state[s] != 0) continue;
      walk.clear();
      u32 v = s;
      while (v != kNone && state[v] == 0) {
        state[v] = 1;
        walk.push_back(v);
        v = g.nodes[v].parent;
      }
      if (v != kNone && state[v] == 1) {
        std::vector<u32> members(std::find(walk.begin(), walk.end(), v), walk.end());
        std::sort(members.begin(), members.end());
        std::string list;
        for (u32 m : members) {
          if (!list.empty()) list += ",";
          list += to_string({fi, g.nodes[m].list, g.nodes[m].index});
        }
        const LocalNode& first = g.nodes[members.front()];
        const NodeRef ref{fi, first.list, first.index};
        report("hierarchy-cycle", fi, node_offset(f, first.list, first.index), element_path(ref),
               "parent cycle through " + list + "; the file is not evaluated");
        g.cycle = true;
      }
      for (u32 w : walk) state[w] = 2;
    }
  }

  // ---- constraint targets (§4.3, §8.18, §8.19) ------------------------------------------------

  // The Obj named `obj` in the first loaded file whose basename is `file`.
  std::optional<NodeRef> resolve_external(const std::string& file, const std::string& obj) {
    for (std::size_t fi = 0; fi < files_.size(); ++fi) {
      if (!loaded_[fi] || basenames_[fi] != file) continue;
      auto it = obj_names_.find(fi);
      if (it == obj_names_.end()) {
        std::unordered_map<std::string, u32> names;
        const File& f = *files_[fi].file;
        const auto& objs = elements_or_empty(f.objs());
        const auto& name_list = elements_or_empty(f.names());
        for (u32 i = 0; i < objs.size(); ++i) {
          const u32 ni = objs[i].name_index;
          if (ni < name_list.size()) names.emplace(name_list[ni].str(), i);  // first by index
        }
        it = obj_names_.emplace(fi, std::move(names)).first;
      }
      const auto found = it->second.find(obj);
      if (found == it->second.end()) return std::nullopt;
      return NodeRef{fi, NodeList::kObj, found->second};
    }
    return std::nullopt;
  }

  GroupInfo resolve_group(std::size_t fi, const File& f, u32 gi) {
    const AnimGroup& group = f.anims()->elements[gi];
    GroupInfo info;
    const std::string path = group_path(gi);
    if (group.channels) {
      const ChannelBlock& cb = *group.channels;
      for (int k = 0; k < kConstraintCount; ++k) {
        const auto c = static_cast<Constraint>(k);
        if ((cb.use_animation_channel & constraint_bit(c)) == 0) continue;
        info.slots[k] = resolve_slot(fi, f, cb, k, path);
      }
      // §4.2, §8.16: judged on the bits alone.
      const bool orientation = has_bit(group, Constraint::kOrientation);
      const int aims = int{has_bit(group, Constraint::kDirection)} +
                       int{has_bit(group, Constraint::kUpVector)} +
                       int{has_bit(group, Constraint::kPreferredAxis)};
      if (orientation && aims > 0) {
        report("rotation-constraint-conflict", fi, field_offset(cb.offset, 0), path,
               "OrientationConstraint together with an aim constraint; Orientation wins");
      } else if (aims == 3) {
        report("rotation-constraint-conflict", fi, field_offset(cb.offset, 0), path,
               "Direction, UpVector and PreferredAxis constraints together; PreferredAxis is "
               "ignored");
      }
    }
    // §2.1, §8.6: a BILLBOARD_OBJ group on the NIFF 1.0 path.
    if (on_niff1_path(group) && group.anim_type == static_cast<u32>(AnimType::kBillboardObj) &&
        !group.records.empty()) {
      bool all_match = true;
      for (const AnimRecord& r : group.records)
        if (r.tag != tag::kAnimBillboardObj || !std::holds_alternative<AnimBillboardBody>(r.body))
          all_match = false;
      if (all_match) {
        const auto& body = std::get<AnimBillboardBody>(group.records[0].body);
        const u32 obj_count = static_cast<u32>(count(f.objs()));
        info.billboard = true;
        auto link = [&](u32 index, const char* what) -> u32 {
          if (index < obj_count) return index;
          report("constraint-target-out-of-range", fi, group.records[0].offset, path + "/Anim[0]",
                 std::string("billboard ") + what + " Obj " + std::to_string(index) + " of " +
                     std::to_string(obj_count));
          return kNone;
        };
        info.lookat = link(body.lookat_obj, "look-at");
        info.upper = link(body.upper_obj, "upper");
      }
    }
    return info;
  }

  SlotResolution resolve_slot(std::size_t fi, const File& f, const ChannelBlock& cb, int k,
                              const std::string& group_path_) {
    const auto c = static_cast<Constraint>(k);
    const std::string path = group_path_ + "/" + std::string(constraint_name(c));
    const std::size_t target_offset = field_offset(cb.offset, 0x24 + 8 * std::size_t(k));
    const std::size_t external_offset = field_offset(cb.offset, 0x5c + 8 * std::size_t(k));
    const ConstraintTarget t = cb.targets[static_cast<std::size_t>(k)];
    const ExternalRef ext = cb.external[static_cast<std::size_t>(k)];
    SlotResolution r;
    auto fail = [&](SlotState state, const char* code, std::size_t offset, std::string message) {
      report(code, fi, offset, path, std::move(message) + "; the constraint is inactive");
      r.state = state;
      return r;
    };

    if (t.kind == kNone && t.index == kNone) {  // external (§4.3, §8.19)
      r.external = true;
      if (ext.file_name_index == kNone && ext.name_index == kNone)
        return fail(SlotState::kMissing, "constraint-target-missing", target_offset,
                    "bit set but no target (kind, index and external names all 0xffffffff)");
      if (ext.file_name_index == kNone || ext.name_index == kNone)
        return fail(SlotState::kMissing, "constraint-target-missing", external_offset,
                    "external target with only one of its two name indices set");
      const auto& names = elements_or_empty(f.external_names());
      if (ext.file_name_index >= names.size() || ext.name_index >= names.size())
        return fail(SlotState::kOutOfRange, "constraint-target-out-of-range", external_offset,
                    "external name index " +
                        std::to_string(std::max(ext.file_name_index, ext.name_index)) +
                        " past the ExternalNameList (" + std::to_string(names.size()) + " names)");
      const std::string file = names[ext.file_name_index].str();
      const std::string obj = names[ext.name_index].str();
      const auto target = resolve_external(file, obj);
      if (!target)
        return fail(SlotState::kUnresolved, "external-unresolved", external_offset,
                    "no Obj \"" + obj + "\" in a loaded file \"" + file + "\"");
      r.state = SlotState::kActive;
      r.target = *target;
      return r;
    }
    if (t.kind == kNone || t.index == kNone)
      return fail(
          SlotState::kOutOfRange, "constraint-target-out-of-range", target_offset,
          "exactly one of kind " + hex(t.kind) + " and index " + hex(t.index) + " is 0xffffffff");
    std::optional<NodeList> list;
    for (int l = 0; l < kNodeListCount; ++l)
      if (t.kind == node_list_tag(static_cast<NodeList>(l))) list = static_cast<NodeList>(l);
    if (!list)
      return fail(SlotState::kOutOfRange, "constraint-target-out-of-range", target_offset,
                  "target kind " + hex(t.kind) + " is not a node list tag");
    std::size_t n = 0;
    switch (*list) {
      case NodeList::kObj:
        n = count(f.objs());
        break;
      case NodeList::kChainRoot:
        n = count(f.chain_roots());
        break;
      case NodeList::kJoint:
        n = count(f.joints());
        break;
      case NodeList::kEffector:
        n = count(f.effectors());
        break;
    }
    if (t.index >= n)
      return fail(SlotState::kOutOfRange, "constraint-target-out-of-range", target_offset,
                  "target " + std::string(node_list_name(*list)) + " " + std::to_string(t.index) +
                      " of " + std::to_string(n));
    r.state = SlotState::kActive;
    r.target = NodeRef{fi, *list, t.index};
    return r;
  }

  std::vector<char> loaded_;

 private:
  const std::vector<SceneFile>& files_;
  const std::vector<std::string>& basenames_;
  std::vector<Diagnostic>& diags_;
  std::map<std::size_t, std::unordered_map<std::string, u32>> obj_names_;
};

// ---- §8.10 mixed-scale-modes ----------------------------------------------------------------

struct ScaleModes {
  bool unique = false, classical = false;
};

ScaleModes scale_modes(const SceneNode& n) {
  ScaleModes m;
  if (!n.group) return m;
  const AnimGroup& g = *n.group;
  bool unique_channel = false;
  if (g.channels) {
    const ChannelBlock& cb = *g.channels;
    unique_channel = channel_present(cb, Channel::kUniqueScale, cb.unique_scale);
    const bool counts_unique =
        unique_channel && (n.ref.list != NodeList::kJoint || cb.unique_scale.size() > 1);
    m.unique = counts_unique || has_bit(g, Constraint::kUniqueScale);
    m.classical =
        (channel_present(cb, Channel::kClassicalScale, cb.classical_scale) && !unique_channel) ||
        has_bit(g, Constraint::kClassicalScale);
  }
  if (on_niff1_path(g) && !g.records.empty() &&
      (g.anim_type == static_cast<u32>(AnimType::kStatic) ||
       g.anim_type == static_cast<u32>(AnimType::kFull) ||
       g.anim_type == static_cast<u32>(AnimType::kKey)))
    m.classical = true;
  return m;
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
  const std::size_t file_count = files_.size();
  for (const SceneFile& sf : files_) basenames_.push_back(basename_of(sf.name));
  Builder builder(files_, basenames_, diagnostics_);

  // Per file: nodes, groups, chains, parents, hierarchy cycles.
  std::vector<Builder::FileGraph> graphs;
  graphs.reserve(file_count);
  for (std::size_t fi = 0; fi < file_count; ++fi) graphs.push_back(builder.build_file(fi));
  evaluated_.resize(file_count);
  for (std::size_t fi = 0; fi < file_count; ++fi) evaluated_[fi] = graphs[fi].cycle ? 0 : 1;
  builder.loaded_ = evaluated_;

  // Number the nodes of the evaluated files in tie-break order.
  node_base_.assign(file_count, {});
  node_count_.assign(file_count, {});
  std::vector<NodeId> file_base(file_count, 0);
  NodeId total = 0;
  for (std::size_t fi = 0; fi < file_count; ++fi) {
    file_base[fi] = total;
    for (std::size_t l = 0; l < kNodeListCount; ++l) {
      node_base_[fi][l] = total + graphs[fi].base[l];
      node_count_[fi][l] = evaluated_[fi] ? graphs[fi].count[l] : 0;
    }
    if (evaluated_[fi]) total += static_cast<NodeId>(graphs[fi].nodes.size());
  }
  nodes_.resize(total);

  // Group resolutions for every AnimGroup of every file (their diagnostics are static).
  std::vector<std::vector<GroupInfo>> groups(file_count);
  for (std::size_t fi = 0; fi < file_count; ++fi) {
    const File& f = *files_[fi].file;
    const u32 n = static_cast<u32>(count(f.anims()));
    groups[fi].reserve(n);
    for (u32 gi = 0; gi < n; ++gi) groups[fi].push_back(builder.resolve_group(fi, f, gi));
  }

  // Nodes and chains.
  for (std::size_t fi = 0; fi < file_count; ++fi) {
    if (!evaluated_[fi]) continue;
    const File& f = *files_[fi].file;
    const Builder::FileGraph& g = graphs[fi];
    const auto& name_list = elements_or_empty(f.names());
    const u32 chain_base = static_cast<u32>(chains_.size());
    auto global = [&](u32 local) { return local == kNone ? kNoNode : file_base[fi] + local; };
    for (const LocalChain& lc : g.chains) {
      IkChain ch;
      ch.chain_root = global(lc.chain_root);
      ch.joint0 = global(lc.joint0);
      ch.joint1 = global(lc.joint1);
      ch.effector = global(lc.effector);
      ch.broken = lc.broken;
      ch.one_joint = lc.one_joint;
      for (u32 r : lc.reached) ch.reached.push_back(global(r));
      chains_.push_back(std::move(ch));
    }
    for (u32 local = 0; local < g.nodes.size(); ++local) {
      const LocalNode& ln = g.nodes[local];
      SceneNode& n = nodes_[file_base[fi] + local];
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
        if (r.state == SlotState::kActive) slot.target = find(r.target);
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
        if (info.lookat != kNone) n.billboard.lookat = find({fi, NodeList::kObj, info.lookat});
        if (info.upper != kNone) n.billboard.upper = find({fi, NodeList::kObj, info.upper});
      }
    }
  }

  // §5: edges, cycle breaking, Kahn's order.
  auto build_edges = [&]() {
    edges_.clear();
    for (NodeId v = 0; v < nodes_.size(); ++v) {
      const SceneNode& n = nodes_[v];
      if (n.parent != kNoNode) edges_.push_back({n.parent, v, EdgeKind::kHierarchy, v, -1});
      auto slot = [&](Constraint c) -> const ConstraintSlot& {
        return n.constraints[static_cast<std::size_t>(c)];
      };
      if (n.ik == IkMode::kOrdinary) {
        for (int k = 0; k < kConstraintCount; ++k)
          if (n.constraints[static_cast<std::size_t>(k)].active())
            edges_.push_back({n.constraints[static_cast<std::size_t>(k)].target, v,
                              EdgeKind::kConstraint, v, k});
        if (n.billboard.enabled) {
          if (n.billboard.lookat != kNoNode)
            edges_.push_back({n.billboard.lookat, v, EdgeKind::kBillboardLookat, v, -1});
          if (n.billboard.upper != kNoNode)
            edges_.push_back({n.billboard.upper, v, EdgeKind::kBillboardUpper, v, -1});
        }
      } else if (n.ik == IkMode::kEffector) {
        const ConstraintSlot& pos = slot(Constraint::kPosition);
        if (pos.active())
          edges_.push_back({pos.target, chains_[n.chain].joint0, EdgeKind::kGoal, v,
                            static_cast<int>(Constraint::kPosition)});
      } else if (n.ik == IkMode::kJoint0) {
        // §8.22: UpVector when active, else PreferredAxis when active, else root-Z (no edge).
        for (Constraint c : {Constraint::kUpVector, Constraint::kPreferredAxis}) {
          if (!slot(c).active()) continue;
          edges_.push_back({slot(c).target, v, EdgeKind::kPlane, v, static_cast<int>(c)});
          break;
        }
      }
    }
  };
  auto member_name = [&](NodeId id, std::size_t home) {
    const NodeRef& r = nodes_[id].ref;
    return r.file == home ? to_string(r) : basenames_[r.file] + ":" + to_string(r);
  };

  // Cycle breaking (scene/cycle_breaking.hpp). The keys order the removable edges: constraint
  // slots before billboard links, then by owner in tie-break order, then by slot (look-at before
  // upper).
  auto break_key = [](const Dependency& d) -> std::uint64_t {
    if (d.kind == EdgeKind::kHierarchy) return scene_detail::kUnbreakable;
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
  scene_detail::CycleBreakEvents events;
  events.first_round = [&](std::span<const NodeId> members, std::size_t removed) {
    const SceneNode& first = nodes_[members.front()];
    const std::size_t home = first.ref.file;
    std::string list;
    for (NodeId m : members) {
      if (!list.empty()) list += ",";
      list += member_name(m, home);
    }
    if (removed != scene_detail::kNoEdge)
      list += "; deactivated " + removed_text(edges_[removed], home);
    const std::size_t offset = node_offset(*files_[home].file, first.ref.list, first.ref.index);
    diagnostics_.push_back(Diagnostic{Diagnostic::Severity::kError, "constraint-cycle", home,
                                      offset, element_path(first.ref), list});
  };
  events.remove = [&](std::size_t e) {
    const Dependency& d = edges_[e];
    SceneNode& owner = nodes_[d.owner];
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
  std::vector<scene_detail::BreakableEdge> breakable;
  for (;;) {
    build_edges();
    breakable.clear();
    for (const Dependency& d : edges_) breakable.push_back({d.from, d.to, break_key(d)});
    const auto result = scene_detail::break_cycles(nodes_.size(), breakable, events);
    events.first_round = nullptr;  // cycles left after a break are not reported again (§8.20)
    if (result != scene_detail::BreakResult::kRebuild) break;
  }
  build_edges();  // the edges of the slots left active
  std::vector<scene_detail::Edge> pairs;
  {
    pairs.clear();
    for (const Dependency& d : edges_) pairs.emplace_back(d.from, d.to);
    const auto graph = scene_detail::make_adjacency(nodes_.size(), pairs);
    scene_detail::TopologicalOrder topo;
    scene_detail::kahn_order(graph, topo);
    order_ = std::move(topo.order);
    levels_.assign(topo.level_count, {});
    for (NodeId v : order_) levels_[topo.level[v]].push_back(v);
    for (auto& level : levels_) std::sort(level.begin(), level.end());
  }

  // §8.10: one warning per top node (a child of the scene root) whose hierarchy mixes modes.
  {
    std::vector<NodeId> top(nodes_.size(), kNoNode);
    std::vector<ScaleModes> modes(nodes_.size());
    for (NodeId v : order_) {
      const NodeId p = nodes_[v].parent;
      top[v] = p == kNoNode ? v : top[p];
      const ScaleModes m = scale_modes(nodes_[v]);
      modes[top[v]].unique = modes[top[v]].unique || m.unique;
      modes[top[v]].classical = modes[top[v]].classical || m.classical;
    }
    for (NodeId v = 0; v < nodes_.size(); ++v) {
      if (nodes_[v].parent != kNoNode || !modes[v].unique || !modes[v].classical) continue;
      const NodeRef& r = nodes_[v].ref;
      const std::size_t offset = node_offset(*files_[r.file].file, r.list, r.index);
      diagnostics_.push_back(Diagnostic{
          Diagnostic::Severity::kWarning, "mixed-scale-modes", r.file, offset, element_path(r),
          "the hierarchy under " + to_string(r) + " mixes unique and classical scale"});
    }
  }

  std::stable_sort(diagnostics_.begin(), diagnostics_.end(),
                   [](const Diagnostic& a, const Diagnostic& b) { return a.file < b.file; });
}

}  // namespace niff2
