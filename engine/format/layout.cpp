// The layout sizes (layout.hpp), from niff2-anim-format.md §2 to §10.

#include "format/layout.hpp"

#include <type_traits>
#include <variant>

namespace niff2::format {

std::size_t anim_record_layout_bytes(u32 anim_tag) {
  switch (anim_tag) {
    case tag::kAnimStatic:
    case tag::kAnimFull:
      return kAnimTransformRecordBytes;
    case tag::kAnimKey:
      return kAnimKeyRecordBytes;
    case tag::kAnimBillboardObj:
      return kAnimBillboardRecordBytes;
    default:
      return 0;
  }
}

std::size_t anim_record_body_end(const AnimRecord& record) {
  return std::visit(
      [](const auto& body) -> std::size_t {
        using T = std::decay_t<decltype(body)>;
        if constexpr (std::is_same_v<T, AnimTransform>) return kAnimTransformRecordBytes;
        if constexpr (std::is_same_v<T, AnimKeyBody>) return kAnimKeyRecordBytes;
        if constexpr (std::is_same_v<T, AnimBillboardBody>) return kAnimBillboardRecordBytes;
        if constexpr (std::is_same_v<T, AnimRawBody>)
          return kAnimRecordHeadBytes + body.bytes.size();
      },
      record.body);
}

std::size_t anim_record_bytes(const AnimRecord& record) {
  return anim_record_body_end(record) + record.tail.size();
}

std::size_t file_header_nintendo_block_bytes(const FileHeader& header) {
  return (header.niff2_list_num_byte ? kFileHeaderNiff2Bytes : 0) + header.neb_extra.size();
}

std::size_t file_header_bytes(const FileHeader& header) {
  return kFileHeaderBytes + file_header_nintendo_block_bytes(header) + header.ueb.size() +
         header.tail.size();
}

std::size_t scene_link_bytes(const SceneList& scene) {
  return 4 * (scene.obj_links.size() + scene.env_links.size() + scene.cam_links.size() +
              scene.light_links.size());
}

std::size_t scene_nintendo_block_bytes(const SceneList& scene) {
  std::size_t n = scene.neb_extra.size();
  if (scene.niff2) {
    const SceneNiff2& x = *scene.niff2;
    n += kSceneNiff2Bytes + 4 * x.chain_root_links.size() +
         8 * (x.external_objs.size() + x.external_envs.size() + x.external_cams.size() +
              x.external_lights.size());
  }
  return n;
}

std::size_t scene_list_bytes(const SceneList& scene) {
  return kSceneListHeaderBytes + scene_link_bytes(scene) + scene_nintendo_block_bytes(scene) +
         scene.ueb.size() + scene.tail.size();
}

std::size_t obj_nintendo_block_bytes(const Obj& obj) {
  std::size_t n = obj.neb_extra.size();
  if (obj.niff2)
    n += kObjNiff2Bytes + 4 * obj.niff2->chain_root_links.size() +
         12 * obj.niff2->external_lods.size() + 8 * obj.niff2->external_objs.size();
  return n;
}

std::size_t element_bytes(const Obj& obj) {
  return kObjBytes + 8 * obj.lods.size() + 4 * obj.child_links.size() +
         obj_nintendo_block_bytes(obj) + obj.ueb.size() + obj.tail.size();
}

std::size_t key_array_bytes(const ChannelBlock& channels) {
  std::size_t n = 0;
  for (int c = 0; c < kChannelCount; ++c)
    n += channels.key_count(static_cast<Channel>(c)) * channel_record_size(static_cast<Channel>(c));
  return n;
}

std::size_t anim_group_nintendo_block_bytes(const AnimGroup& group) {
  return (group.channels ? kChannelBlockBytes + key_array_bytes(*group.channels) : 0) +
         group.neb_extra.size();
}

std::size_t anim_group_records_bytes(const AnimGroup& group) {
  std::size_t n = 0;
  for (const AnimRecord& r : group.records) n += anim_record_bytes(r);
  return n;
}

std::size_t element_bytes(const AnimGroup& group) {
  return kAnimGroupHeaderBytes + anim_group_records_bytes(group) +
         anim_group_nintendo_block_bytes(group) + group.ueb.size() + group.tail.size();
}

std::size_t element_bytes(const Name& name) {
  return kNameHeaderBytes + name.text.size();
}

namespace {

template <class Node>
std::size_t ik_node_bytes(const Node& node, std::size_t fixed) {
  return fixed + 4 * node.obj_index.size() + 8 * node.external_objs.size() + node.neb.size() +
         node.ueb.size() + node.tail.size();
}

}  // namespace

std::size_t element_bytes(const ChainRoot& root) {
  return ik_node_bytes(root, kChainRootBytes);
}
std::size_t element_bytes(const Joint& joint) {
  return ik_node_bytes(joint, kJointBytes);
}
std::size_t element_bytes(const Effector& effector) {
  return ik_node_bytes(effector, kEffectorBytes);
}

std::size_t list_bytes(const List& list) {
  return std::visit(
      [](const auto& l) -> std::size_t {
        using T = std::decay_t<decltype(l)>;
        if constexpr (std::is_same_v<T, OpaqueList>) {
          return l.bytes.size();
        } else if constexpr (std::is_same_v<T, SceneList>) {
          return scene_list_bytes(l);
        } else {
          return element_list_bytes(l);
        }
      },
      list);
}

std::size_t file_bytes(const File& file) {
  std::size_t n = file_header_bytes(file.header);
  for (const List& list : file.lists) n += list_bytes(list);
  return n;
}

}  // namespace niff2::format
