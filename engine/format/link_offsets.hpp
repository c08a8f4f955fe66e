// Where each link word sits inside its block (niff2-anim-format.md), as a byte offset from the
// block's start. validate_file and the Scene both report a bad link at its word, so the two name
// the same byte for the same error (fuzz_read_validate checks that they do).
#pragma once

#include <cstddef>

#include "format/layout.hpp"
#include "niff2/file.hpp"

namespace niff2::format::link_offset {

// Obj.
inline constexpr std::size_t kObjParent = 0x3c;
inline constexpr std::size_t kObjAnim = 0x48;
inline std::size_t obj_lod_link(const Obj& o, std::size_t k) {
  return kObjBytes + 4 * o.lods.size() + 4 * k;  // after the LOD distances
}
inline std::size_t obj_child_link(const Obj& o, std::size_t k) {
  return kObjBytes + 8 * o.lods.size() + 4 * k;
}
inline std::size_t obj_chain_root_link(const Obj& o, std::size_t k) {
  return kObjBytes + 8 * o.lods.size() + 4 * o.child_links.size() + kObjNiff2Bytes + 4 * k;
}

// SceneList.
inline std::size_t scene_chain_root_link(const SceneList& s, std::size_t k) {
  return kSceneListHeaderBytes + scene_link_bytes(s) + kSceneNiff2Bytes + 4 * k;
}

// ChainRoot, Joint, Effector; obj_index[k] follows each one's fixed part.
inline constexpr std::size_t kChainRootAnim = 0x1c;
inline constexpr std::size_t kChainRootJoint = 0x20;
inline constexpr std::size_t kJointJoint = 0x2c;
inline constexpr std::size_t kJointEffector = 0x30;
inline constexpr std::size_t kJointAnim = 0x34;
inline constexpr std::size_t kEffectorAnim = 0x1c;
inline std::size_t hung_obj(const ChainRoot&, std::size_t k) {
  return kChainRootBytes + 4 * k;
}
inline std::size_t hung_obj(const Joint&, std::size_t k) {
  return kJointBytes + 4 * k;
}
inline std::size_t hung_obj(const Effector&, std::size_t k) {
  return kEffectorBytes + 4 * k;
}

// A ChannelBlock's constraint slot k: the target's kind and index words, then the external
// target's file name and Obj name indices.
inline std::size_t slot_kind(std::size_t k) {
  return 0x24 + 8 * k;
}
inline std::size_t slot_index(std::size_t k) {
  return 0x28 + 8 * k;
}
inline std::size_t slot_external_file(std::size_t k) {
  return 0x5c + 8 * k;
}
inline std::size_t slot_external_name(std::size_t k) {
  return 0x60 + 8 * k;
}

// A TAG_ANIM_BILLBOARD_OBJ record, from the record's start.
inline constexpr std::size_t kBillboardLookat = 0x0c;
inline constexpr std::size_t kBillboardUpper = 0x10;

}  // namespace niff2::format::link_offset
