// How many bytes each part of a NIFF file occupies: the one statement of the layout sizes of
// niff2-anim-format.md. The writer writes its placement words (list, record and block sizes)
// from these, the reader judges a record's size against them, and the validator compares the
// descriptive words a file carries (element sizes, *_num_byte) with them.
#pragma once

#include <cstddef>

#include "niff2/file.hpp"

namespace niff2::format {

// §5: the NIFF 1.0 Anim records, each starting with the 12-byte head (tag, index, anim_size).
inline constexpr std::size_t kAnimRecordHeadBytes = 12;
inline constexpr std::size_t kAnimTransformRecordBytes = 52;  // TAG_ANIM_STATIC, TAG_ANIM_FULL
inline constexpr std::size_t kAnimKeyRecordBytes = 64;        // TAG_ANIM_KEY
inline constexpr std::size_t kAnimBillboardRecordBytes = 20;  // TAG_ANIM_BILLBOARD_OBJ

// The layout size of a record tag, head included; 0 for a tag without a layout.
std::size_t anim_record_layout_bytes(u32 anim_tag);
// A record's head and decoded body (its layout, or the head and the raw bytes of a body that
// has none), without the bytes after the layout.
std::size_t anim_record_body_end(const AnimRecord& record);
// The whole record: what its anim_size word says.
std::size_t anim_record_bytes(const AnimRecord& record);

// The fixed parts of the blocks, before their arrays.
inline constexpr std::size_t kFileHeaderBytes = 100;
inline constexpr std::size_t kFileHeaderNiff2Bytes = 36;  // nine *_list_num_byte words
inline constexpr std::size_t kListHeaderBytes = 24;       // + 4 per element size word
inline constexpr std::size_t kSceneListHeaderBytes = 44;
inline constexpr std::size_t kSceneNiff2Bytes = 20;  // five counts
inline constexpr std::size_t kObjBytes = 0x58;
inline constexpr std::size_t kObjNiff2Bytes = 28;  // four render words, three counts
inline constexpr std::size_t kAnimGroupHeaderBytes = 48;
inline constexpr std::size_t kChannelBlockBytes = 148;  // bits, 8 counts, 7 slots, 7 externals
inline constexpr std::size_t kNameHeaderBytes = 16;
inline constexpr std::size_t kChainRootBytes = 44;
inline constexpr std::size_t kJointBytes = 64;
inline constexpr std::size_t kEffectorBytes = 40;

std::size_t file_header_nintendo_block_bytes(const FileHeader& header);
std::size_t file_header_bytes(const FileHeader& header);

std::size_t scene_link_bytes(const SceneList& scene);
std::size_t scene_nintendo_block_bytes(const SceneList& scene);
std::size_t scene_list_bytes(const SceneList& scene);

std::size_t obj_nintendo_block_bytes(const Obj& obj);
std::size_t element_bytes(const Obj& obj);

std::size_t key_array_bytes(const ChannelBlock& channels);  // every key record of the block
std::size_t anim_group_nintendo_block_bytes(const AnimGroup& group);
std::size_t anim_group_records_bytes(const AnimGroup& group);
std::size_t element_bytes(const AnimGroup& group);

std::size_t element_bytes(const Name& name);
std::size_t element_bytes(const ChainRoot& root);
std::size_t element_bytes(const Joint& joint);
std::size_t element_bytes(const Effector& effector);

template <class E>
std::size_t element_list_bytes(const ElementList<E>& list) {
  std::size_t n = kListHeaderBytes + 4 * list.elements.size() + list.frame.trailer.size();
  for (const auto& e : list.elements) n += element_bytes(e);
  return n;
}

std::size_t list_bytes(const List& list);
std::size_t file_bytes(const File& file);

}  // namespace niff2::format
