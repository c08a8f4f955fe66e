// Phase 3 of Scene::build: constraint targets and billboard links (scene_building.hpp).
//
// Invariant: a constraint slot is kActive only with a target that exists (in its own file, or an
// Obj of a loaded file named through the ExternalNameList, §4.3, §8.19); every other set bit is
// reported once per AnimGroup with the state that makes the constraint inactive (§8.18).
#include <algorithm>
#include <cstdio>
#include <string>
#include <variant>

#include "format/link_offsets.hpp"
#include "niff2/diagnostic.hpp"
#include "reference/rules.hpp"
#include "scene/scene_building.hpp"

namespace niff2::scene {

namespace link_offset = format::link_offset;

namespace {

std::string group_path(u32 index) {
  return "AnimList/AnimGroup[" + std::to_string(index) + "]";
}

// The offset of a word inside a block read from bytes; 0 for a model built in code.
std::size_t field_offset(std::size_t block, std::size_t delta) {
  return block == 0 ? 0 : block + delta;
}

}  // namespace

// The Obj named `obj` in the first loaded file whose basename is `file`.
std::optional<NodeRef> TargetResolver::resolve_external(const std::string& file,
                                                        const std::string& obj) {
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

GroupInfo TargetResolver::resolve_group(std::size_t fi, u32 gi) {
  const File& f = *files_[fi].file;
  const AnimGroup& group = f.anims()->elements[gi];
  GroupInfo info;
  const std::string path = group_path(gi);
  if (group.channels) {
    const ChannelBlock& cb = *group.channels;
    for (int k = 0; k < kConstraintCount; ++k) {
      const auto c = static_cast<Constraint>(k);
      if ((cb.use_animation_channel & constraint_bit(c)) == 0) continue;
      info.slots[k] = resolve_slot(fi, cb, k, path);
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
  if (reference::local_sources(&group).path == reference::LocalPath::kBillboard) {
    const auto& body = std::get<AnimBillboardBody>(group.records[0].body);
    const u32 obj_count = static_cast<u32>(count(f.objs()));
    info.billboard = true;
    // At the index word, as validate_file reports it.
    auto link = [&](u32 index, std::size_t field, const char* what) -> u32 {
      if (index < obj_count) return index;
      report("constraint-target-out-of-range", fi, field_offset(group.records[0].offset, field),
             path + "/Anim[0]",
             std::string("billboard ") + what + " Obj " + std::to_string(index) + " of " +
                 std::to_string(obj_count));
      return kNone;
    };
    info.lookat = link(body.lookat_obj, link_offset::kBillboardLookat, "look-at");
    info.upper = link(body.upper_obj, link_offset::kBillboardUpper, "upper");
  }
  return info;
}

SlotResolution TargetResolver::resolve_slot(std::size_t fi, const ChannelBlock& cb, int k,
                                            const std::string& owner_path) {
  const File& f = *files_[fi].file;
  const auto c = static_cast<Constraint>(k);
  const std::string path = owner_path + "/" + std::string(constraint_name(c));
  // The words validate_file names for the same errors (validate_links.cpp check_slot).
  const auto slot = static_cast<std::size_t>(k);
  const std::size_t target_offset = field_offset(cb.offset, link_offset::slot_kind(slot));
  const std::size_t index_offset = field_offset(cb.offset, link_offset::slot_index(slot));
  const std::size_t external_offset =
      field_offset(cb.offset, link_offset::slot_external_file(slot));
  const std::size_t external_name_offset =
      field_offset(cb.offset, link_offset::slot_external_name(slot));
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
      return fail(SlotState::kOutOfRange, "constraint-target-out-of-range",
                  ext.file_name_index >= names.size() ? external_offset : external_name_offset,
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
    return fail(SlotState::kOutOfRange, "constraint-target-out-of-range", target_offset,
                "exactly one of kind " + hex_word(t.kind) + " and index " + hex_word(t.index) +
                    " is 0xffffffff");
  std::optional<NodeList> list;
  for (int l = 0; l < kNodeListCount; ++l)
    if (t.kind == node_list_tag(static_cast<NodeList>(l))) list = static_cast<NodeList>(l);
  if (!list)
    return fail(SlotState::kOutOfRange, "constraint-target-out-of-range", target_offset,
                "target kind " + hex_word(t.kind) + " is not a node list tag");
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
    return fail(SlotState::kOutOfRange, "constraint-target-out-of-range", index_offset,
                "target " + std::string(node_list_name(*list)) + " " + std::to_string(t.index) +
                    " of " + std::to_string(n));
  r.state = SlotState::kActive;
  r.target = NodeRef{fi, *list, t.index};
  return r;
}

}  // namespace niff2::scene
