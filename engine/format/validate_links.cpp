// The link checks of the format validator (validator.hpp): every index into another list, the
// constraint slots' targets, billboard targets, external references (S§8.13, S§8.19, S§8.6).

#include <utility>

#include "format/layout.hpp"
#include "format/link_offsets.hpp"
#include "format/validator.hpp"

namespace niff2::format {

// S§8.13: an index past its list is link-out-of-range; 0xffffffff is "no link" (§1).
void Validator::link(u32 value, std::size_t limit, std::string_view list, std::size_t offset,
                     const std::string& element_path, const std::string& field) {
  if (value == kNone || value < limit) return;
  error("link-out-of-range", offset, element_path + "/" + field,
        field + " " + decimal(value) + " is past the end of the " + std::string(list) + " (" +
            decimal(limit) + (limit == 1 ? " element)" : " elements)"));
}
void Validator::name_link(u32 value, std::size_t offset, const std::string& path,
                          const std::string& field) {
  link(value, name_count_, "NameList", offset, path, field);
}
void Validator::external_link(u32 value, std::size_t offset, const std::string& path,
                              const std::string& field) {
  link(value, external_name_count_, "ExternalNameList", offset, path, field);
}
// (file name index, name index) arrays stored one after the other, starting at `offset`.
void Validator::external_refs(const std::vector<ExternalRef>& refs, std::size_t offset,
                              const std::string& path, const std::string& prefix) {
  for (std::size_t k = 0; k < refs.size(); ++k) {
    external_link(refs[k].file_name_index, field_offset(offset, 4 * k), path,
                  indexed(prefix + "_file_name_index", k));
    external_link(refs[k].name_index, field_offset(offset, 4 * (refs.size() + k)), path,
                  indexed(prefix + "_name_index", k));
  }
}

// S§8.13: the SceneList's links, its NIFF 2.0 chain-root links and external references.
void Validator::check_scene_links(const SceneList& s, const std::string& path) {
  name_link(s.name_index, field_offset(s.offset, 0x10), path, "scene_name_index");
  for (std::size_t k = 0; k < s.obj_links.size(); ++k)
    link(s.obj_links[k], obj_count_, "ObjList", field_offset(s.offset, 44 + 4 * k), path,
         indexed("scene_obj_link", k));
  if (!s.niff2) return;
  const SceneNiff2& x = *s.niff2;
  std::size_t p = kSceneListHeaderBytes + scene_link_bytes(s) + kSceneNiff2Bytes;
  for (std::size_t k = 0; k < x.chain_root_links.size(); ++k)
    link(x.chain_root_links[k], chain_root_count_, "ChainRootList",
         field_offset(s.offset, link_offset::scene_chain_root_link(s, k)), path,
         indexed("scene_chain_root_link_index", k));
  p += 4 * x.chain_root_links.size();
  const std::pair<const std::vector<ExternalRef>*, const char*> groups[] = {
      {&x.external_objs, "external_obj"},
      {&x.external_envs, "external_env"},
      {&x.external_cams, "external_cam"},
      {&x.external_lights, "external_light"}};
  for (const auto& [refs, prefix] : groups) {
    external_refs(*refs, field_offset(s.offset, p), path, prefix);
    p += 8 * refs->size();
  }
}

// S§8.13: an Obj's links, its NIFF 2.0 chain-root links and external LODs and children.
void Validator::check_obj_links(const Obj& o, const std::string& path) {
  const std::size_t off = o.offset;
  name_link(o.name_index, field_offset(off, 0x0c), path, "obj_name_index");
  link(o.parent_link, obj_count_, "ObjList", field_offset(off, link_offset::kObjParent), path,
       "obj_parent_link");
  link(o.anim_link, anim_group_count_, "AnimList", field_offset(off, link_offset::kObjAnim), path,
       "obj_anim_link");
  const std::size_t lod_n = o.lods.size();
  for (std::size_t k = 0; k < lod_n; ++k)
    link(o.lods[k].link, obj_count_, "ObjList", field_offset(off, link_offset::obj_lod_link(o, k)),
         path, indexed("obj_lod_link", k));
  for (std::size_t k = 0; k < o.child_links.size(); ++k)
    link(o.child_links[k], obj_count_, "ObjList",
         field_offset(off, link_offset::obj_child_link(o, k)), path, indexed("obj_child_link", k));
  if (!o.niff2) return;
  const ObjNiff2& x = *o.niff2;
  std::size_t p = kObjBytes + 8 * lod_n + 4 * o.child_links.size() + kObjNiff2Bytes;
  for (std::size_t k = 0; k < x.chain_root_links.size(); ++k)
    link(x.chain_root_links[k], chain_root_count_, "ChainRootList",
         field_offset(off, link_offset::obj_chain_root_link(o, k)), path,
         indexed("obj_chain_root_link", k));
  p += 4 * x.chain_root_links.size();
  const std::size_t el = x.external_lods.size();
  for (std::size_t k = 0; k < el; ++k) {
    external_link(x.external_lods[k].ref.file_name_index, field_offset(off, p + 4 * el + 4 * k),
                  path, indexed("external_obj_lod_file_name_index", k));
    external_link(x.external_lods[k].ref.name_index, field_offset(off, p + 8 * el + 4 * k), path,
                  indexed("external_obj_lod_name_index", k));
  }
  p += 12 * el;
  external_refs(x.external_objs, field_offset(off, p), path, "external_obj");
}

// S§8.6: a BILLBOARD_OBJ record's look-at and upper Objs. 0xffffffff is out of range like any
// other index past the ObjList: §8.6 gives the field no "none" value, and the Scene evaluates it
// as out of range (degenerate primary, or no secondary).
void Validator::check_billboard_targets(const AnimBillboardBody& body, std::size_t record_offset,
                                        const std::string& path) {
  struct Target {
    u32 value;
    std::size_t at;
    const char* field;
  };
  const Target targets[] = {{body.lookat_obj, link_offset::kBillboardLookat, "lookat_obj_index"},
                            {body.upper_obj, link_offset::kBillboardUpper, "upper_obj_index"}};
  for (const auto& [value, at, field] : targets) {
    if (value >= obj_count_)
      error("constraint-target-out-of-range", field_offset(record_offset, at), path,
            std::string(field) + " " + decimal(value) + " is past the end of the ObjList (" +
                decimal(obj_count_) + " Objs)");
  }
}

// S§4.3, S§8.19: constraint bit against its slot.
void Validator::check_slot(const ChannelBlock& b, int k, const std::string& group_path) {
  const auto c = static_cast<Constraint>(k);
  const std::string cname(constraint_name(c));
  const std::string path = group_path + "/" + cname;
  const ConstraintTarget t = b.targets[static_cast<std::size_t>(k)];
  const ExternalRef e = b.external[static_cast<std::size_t>(k)];
  const auto slot = static_cast<std::size_t>(k);
  const std::size_t kind_at = field_offset(b.offset, link_offset::slot_kind(slot));
  const std::size_t index_at = field_offset(b.offset, link_offset::slot_index(slot));
  const std::size_t file_at = field_offset(b.offset, link_offset::slot_external_file(slot));
  const std::size_t name_at = field_offset(b.offset, link_offset::slot_external_name(slot));
  const bool bit = (b.use_animation_channel & constraint_bit(c)) != 0;
  if (!bit) {
    if (t.kind != kNone || t.index != kNone || e.file_name_index != kNone || e.name_index != kNone)
      warning("constraint-slot-unused", kind_at, path,
              "slot filled (kind " + hex_word(t.kind) + ", index " + hex_word(t.index) +
                  ", external " + hex_word(e.file_name_index) + "/" + hex_word(e.name_index) +
                  ") but the " + cname + " bit is clear; ignored");
    return;
  }
  if (t.kind == kNone && t.index == kNone) {  // external target
    if (e.file_name_index == kNone && e.name_index == kNone) {
      error("constraint-target-missing", kind_at, path,
            "the " + cname +
                " bit is set but kind, index and both external name indices are 0xffffffff");
    } else if (e.file_name_index == kNone || e.name_index == kNone) {
      error("constraint-target-missing", file_at, path,
            "external target with only its " +
                std::string(e.file_name_index == kNone ? "Obj name" : "file name") + " index set");
    } else {
      if (e.file_name_index >= external_name_count_)
        error("constraint-target-out-of-range", file_at, path,
              "external file name index " + decimal(e.file_name_index) +
                  " is past the end of the ExternalNameList (" + decimal(external_name_count_) +
                  " names)");
      if (e.name_index >= external_name_count_)
        error("constraint-target-out-of-range", name_at, path,
              "external Obj name index " + decimal(e.name_index) +
                  " is past the end of the ExternalNameList (" + decimal(external_name_count_) +
                  " names)");
    }
    return;
  }
  if (t.kind == kNone || t.index == kNone) {
    error("constraint-target-out-of-range", kind_at, path,
          "exactly one of kind " + hex_word(t.kind) + " and index " + hex_word(t.index) +
              " is 0xffffffff");
    return;
  }
  std::size_t limit = 0;
  const char* list = nullptr;
  switch (t.kind) {
    case tag::kObjList:
      limit = obj_count_, list = "ObjList";
      break;
    case tag::kChainRootList:
      limit = chain_root_count_, list = "ChainRootList";
      break;
    case tag::kJointList:
      limit = joint_count_, list = "JointList";
      break;
    case tag::kEffectorList:
      limit = effector_count_, list = "EffectorList";
      break;
    default:
      break;
  }
  if (!list) {
    error("constraint-target-out-of-range", kind_at, path,
          "target kind " + hex_word(t.kind) +
              " is not TAG_OBJ_LIST, TAG_CHAIN_ROOT_LIST, TAG_JOINT_LIST or TAG_EFFECTOR_LIST");
    return;
  }
  if (t.index >= limit)
    error("constraint-target-out-of-range", index_at, path,
          "target index " + decimal(t.index) + " is past the end of the " + list + " (" +
              decimal(limit) + (limit == 1 ? " element)" : " elements)"));
}

// The arrays every ChainRoot, Joint and Effector ends with: Objs hung on the node and their
// external counterparts, after the node's `fixed` bytes.
template <class Node>
void Validator::check_hung_objs(const Node& node, std::size_t fixed, const std::string& path) {
  for (std::size_t k = 0; k < node.obj_index.size(); ++k)
    link(node.obj_index[k], obj_count_, "ObjList",
         field_offset(node.offset, link_offset::hung_obj(node, k)), path, indexed("obj_index", k));
  external_refs(node.external_objs, field_offset(node.offset, fixed + 4 * node.obj_index.size()),
                path, "external_obj");
}

void Validator::check_links(const ChainRoot& r, const std::string& path) {
  name_link(r.name_index, field_offset(r.offset, 0x0c), path, "chain_root_name_index");
  link(r.anim_index, anim_group_count_, "AnimList",
       field_offset(r.offset, link_offset::kChainRootAnim), path, "anim_index");
  link(r.joint_index, joint_count_, "JointList",
       field_offset(r.offset, link_offset::kChainRootJoint), path, "joint_index");
  check_hung_objs(r, kChainRootBytes, path);
}

void Validator::check_links(const Joint& j, const std::string& path) {
  name_link(j.name_index, field_offset(j.offset, 0x0c), path, "joint_name_index");
  link(j.joint_index, joint_count_, "JointList", field_offset(j.offset, link_offset::kJointJoint),
       path, "joint_index");
  link(j.effector_index, effector_count_, "EffectorList",
       field_offset(j.offset, link_offset::kJointEffector), path, "effector_index");
  link(j.anim_index, anim_group_count_, "AnimList", field_offset(j.offset, link_offset::kJointAnim),
       path, "anim_index");
  check_hung_objs(j, kJointBytes, path);
}

void Validator::check_links(const Effector& e, const std::string& path) {
  name_link(e.name_index, field_offset(e.offset, 0x0c), path, "effector_name_index");
  link(e.anim_index, anim_group_count_, "AnimList",
       field_offset(e.offset, link_offset::kEffectorAnim), path, "anim_index");
  check_hung_objs(e, kEffectorBytes, path);
}

}  // namespace niff2::format
