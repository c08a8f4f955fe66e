// Phase 1 of Scene::build: one file's graph (scene_building.hpp).
//
// Invariant: every node of the file gets its AnimGroup (or none), its chain role and its parent
// by the rules of §3, §6, §8.9, §8.13 and §8.21, each link that cannot be followed reported once;
// a file whose parents form a cycle is marked and not evaluated (§8.11).
#include <algorithm>
#include <string>

#include "format/link_offsets.hpp"
#include "scene/scene_building.hpp"

namespace niff2::scene {

namespace link_offset = format::link_offset;

namespace {

constexpr u32 kSceneRootClaim = 0xfffffffeu;  // a ChainRoot claimed by the SceneList

class FileGraphBuilder {
 public:
  explicit FileGraphBuilder(std::vector<Diagnostic>& diagnostics) : diagnostics_(diagnostics) {}

  FileGraph build(std::size_t fi, const File& f) {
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

 private:
  // A link word's offset (format/link_offsets.hpp, the word validate_file names); 0 for a model
  // built in code.
  static std::size_t at(std::size_t block, std::size_t word) {
    return block == 0 ? 0 : block + word;
  }
  void report(std::string code, std::size_t file, std::size_t offset, std::string path,
              std::string message) {
    scene::report(diagnostics_, std::move(code), file, offset, std::move(path), std::move(message));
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
      set(NodeList::kObj, i, objs[i].anim_link, at(objs[i].offset, link_offset::kObjAnim),
          "obj_anim_link");
    const auto& chain_roots = elements_or_empty(f.chain_roots());
    for (u32 i = 0; i < chain_roots.size(); ++i)
      set(NodeList::kChainRoot, i, chain_roots[i].anim_index,
          at(chain_roots[i].offset, link_offset::kChainRootAnim), "anim_index");
    const auto& joints = elements_or_empty(f.joints());
    for (u32 i = 0; i < joints.size(); ++i)
      set(NodeList::kJoint, i, joints[i].anim_index, at(joints[i].offset, link_offset::kJointAnim),
          "anim_index");
    const auto& effectors = elements_or_empty(f.effectors());
    for (u32 i = 0; i < effectors.size(); ++i)
      set(NodeList::kEffector, i, effectors[i].anim_index,
          at(effectors[i].offset, link_offset::kEffectorAnim), "anim_index");
  }

  // §6, §8.21: walk ChainRoot → Joint0 → Joint1 → Effector, ChainRoots in index order; a joint
  // or effector stays with the first chain that claims it.
  void build_chains(std::size_t fi, const File& f, FileGraph& g) {
    const auto& chain_roots = elements_or_empty(f.chain_roots());
    const auto& joints = elements_or_empty(f.joints());
    const u32 joint_count = g.count[list_index(NodeList::kJoint)];
    const u32 effector_count = g.count[list_index(NodeList::kEffector)];
    std::vector<char> joint_claimed(joint_count, 0), effector_claimed(effector_count, 0);

    for (u32 ci = 0; ci < chain_roots.size(); ++ci) {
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

      const u32 j0 = chain_roots[ci].joint_index;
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
        report("broken-chain", fi, chain_roots[ci].offset, element_path(ref),
               "the chain's links do not reach an Effector: " + why +
                   "; its joints take their parent's frame");
      } else if (ch.one_joint) {
        report("one-joint-chain", fi, chain_roots[ci].offset, element_path(ref),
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
    const u32 chain_root_count = g.count[list_index(NodeList::kChainRoot)];
    // Claims on each Obj, earlier rule first, and within a rule in claimant order.
    std::vector<std::vector<u32>> obj_claims(obj_count);
    std::vector<std::vector<u32>> chain_root_claims(chain_root_count);

    auto out_of_range = [&](const NodeRef& ref, std::size_t offset, const std::string& field,
                            const std::string& what, u32 value, u32 limit) {
      report("link-out-of-range", fi, offset, element_path(ref) + "/" + field,
             to_string(ref) + " links " + what + " " + std::to_string(value) + " of " +
                 std::to_string(limit) + "; ignored");
    };
    // Rule 1: the ChainRoot, Joint or Effector whose obj_index[] lists the Obj.
    auto hang = [&](NodeList l, u32 i, const auto& node) {
      for (std::size_t k = 0; k < node.obj_index.size(); ++k) {
        const u32 o = node.obj_index[k];
        if (o == kNone) continue;
        if (o >= obj_count) {
          out_of_range({fi, l, i}, at(node.offset, link_offset::hung_obj(node, k)),
                       "obj_index[" + std::to_string(k) + "]", "Obj", o, obj_count);
          continue;
        }
        obj_claims[o].push_back(g.local(l, i));
      }
    };
    const auto& chain_roots = elements_or_empty(f.chain_roots());
    for (u32 i = 0; i < chain_roots.size(); ++i) hang(NodeList::kChainRoot, i, chain_roots[i]);
    const auto& joints = elements_or_empty(f.joints());
    for (u32 i = 0; i < joints.size(); ++i) hang(NodeList::kJoint, i, joints[i]);
    const auto& effectors = elements_or_empty(f.effectors());
    for (u32 i = 0; i < effectors.size(); ++i) hang(NodeList::kEffector, i, effectors[i]);

    // Rule 2: the Obj whose obj_child_link[] or obj_lod_link[] lists it.
    for (u32 i = 0; i < objs.size(); ++i) {
      const Obj& o = objs[i];
      const NodeRef ref{fi, NodeList::kObj, i};
      for (std::size_t k = 0; k < o.child_links.size(); ++k) {
        const u32 c = o.child_links[k];
        if (c == kNone) continue;
        if (c >= obj_count) {
          out_of_range(ref, at(o.offset, link_offset::obj_child_link(o, k)),
                       "obj_child_link[" + std::to_string(k) + "]", "Obj", c, obj_count);
          continue;
        }
        obj_claims[c].push_back(g.local(NodeList::kObj, i));
      }
      for (std::size_t k = 0; k < o.lods.size(); ++k) {
        const u32 c = o.lods[k].link;
        if (c == kNone) continue;
        if (c >= obj_count) {
          out_of_range(ref, at(o.offset, link_offset::obj_lod_link(o, k)),
                       "obj_lod_link[" + std::to_string(k) + "]", "Obj", c, obj_count);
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
        out_of_range({fi, NodeList::kObj, i}, at(objs[i].offset, link_offset::kObjParent),
                     "obj_parent_link", "Obj", p, obj_count);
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
        if (c >= chain_root_count) {
          out_of_range({fi, NodeList::kObj, i},
                       at(objs[i].offset, link_offset::obj_chain_root_link(objs[i], k)),
                       "obj_chain_root_link[" + std::to_string(k) + "]", "ChainRoot", c,
                       chain_root_count);
          continue;
        }
        chain_root_claims[c].push_back(g.local(NodeList::kObj, i));
      }
    }
    if (const SceneList* scene = f.scene(); scene && scene->niff2) {
      const auto& links = scene->niff2->chain_root_links;
      for (std::size_t k = 0; k < links.size(); ++k) {
        const u32 c = links[k];
        if (c == kNone) continue;
        if (c >= chain_root_count) {
          report("link-out-of-range", fi,
                 at(scene->offset, link_offset::scene_chain_root_link(*scene, k)),
                 "SceneList/scene_chain_root_link_index[" + std::to_string(k) + "]",
                 "the SceneList links ChainRoot " + std::to_string(c) + " of " +
                     std::to_string(chain_root_count) + "; ignored");
          continue;
        }
        chain_root_claims[c].push_back(kSceneRootClaim);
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
    for (u32 i = 0; i < chain_root_count; ++i)
      settle(NodeList::kChainRoot, i, chain_root_claims[i], chain_roots[i].offset);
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

  std::vector<Diagnostic>& diagnostics_;
};

}  // namespace

FileGraph build_file_graph(const File& f, std::size_t file_index,
                           std::vector<Diagnostic>& diagnostics) {
  return FileGraphBuilder(diagnostics).build(file_index, f);
}

}  // namespace niff2::scene
