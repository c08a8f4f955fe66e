// The format validator behind validate_file (include/niff2/validate.hpp). One Validator walks one
// File; its checks are cut by what they judge, one file each:
//
//   validate_structure.cpp   header and list framing, tags, this_*_index, size words against the
//                            layout sizes the writer writes (layout.hpp), slack, names
//   validate_animation.cpp   AnimGroups: NIFF 1.0 records, key arrays, channel bits, conflicts
//   validate_links.cpp       every index into another list, constraint slots, external names
//
// Each check names the rule it applies: niff2-anim-format.md (§ numbers) and SEMANTICS.md
// ("S§"). docs/validation.md lists every code.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "format/byte_io.hpp"
#include "niff2/diagnostic.hpp"
#include "niff2/file.hpp"

namespace niff2::format {

inline std::string decimal(std::uint64_t value) {
  return std::to_string(value);
}

class Validator {
 public:
  Validator(const File& file, std::size_t file_index);
  // Every diagnostic, sorted by offset (ties keep the order of the checks).
  std::vector<Diagnostic> run();

 private:
  // ---- findings (validator.cpp)
  void report(Diagnostic::Severity severity, std::string code, std::size_t offset, std::string path,
              std::string message);
  void error(std::string code, std::size_t offset, std::string path, std::string message);
  void warning(std::string code, std::size_t offset, std::string path, std::string message);

  // ---- structure (validate_structure.cpp)
  void check_header();
  void check_list_sequence();
  void check_lists();
  void check_list(const OpaqueList& list, bool first);
  void check_list(const SceneList& scene, bool first);
  template <class E>
  void check_list(const ElementList<E>& list, bool first);
  void check_list(const ExternalNameList& list, bool first);
  template <class E>
  void check_frame(const ElementList<E>& list, const std::string& path);
  void check(const Obj& obj, std::size_t i, const std::string& list_path);
  void check(const Name& name, std::size_t i, const std::string& list_path);
  void check_name(const Name& name, std::size_t i, const std::string& path, bool external);
  void check(const ChainRoot& root, std::size_t i, const std::string& list_path);
  void check(const Joint& joint, std::size_t i, const std::string& list_path);
  void check(const Effector& effector, std::size_t i, const std::string& list_path);
  template <class Node>
  void node_tail(const Node& node, const std::string& path);
  void element_head(u32 tag_word, u32 expected_tag, const char* tag_name, u32 index,
                    std::size_t position, const char* index_field, std::size_t offset,
                    const std::string& path);
  void size_word(u32 word, std::size_t bytes, const char* field, std::size_t offset,
                 const std::string& path);
  void slack(std::size_t bytes, std::size_t offset, const std::string& path,
             const std::string& where);
  void extension_block(const std::string& what, bool decoded, std::size_t minimum,
                       std::size_t extra, std::size_t size_word_offset, std::size_t extra_offset,
                       const std::string& path);

  // ---- animation (validate_animation.cpp)
  void check(const AnimGroup& group, std::size_t i, const std::string& list_path);
  void check_records(const AnimGroup& group, const std::string& path);
  template <std::size_t N>
  void check_keys(const std::vector<Key<N>>& keys, Channel c, std::size_t array_at,
                  const std::string& path);
  void check_channels(const ChannelBlock& channels, const std::string& path);
  void check_conflicts(u32 use, std::size_t offset, const std::string& path);
  // S§8.26: NaN and ±infinity in the floats the evaluator reads.
  template <std::size_t N>
  void finite(const std::array<Float32, N>& values, std::size_t offset, const std::string& path,
              const char* field);
  void check_values(const AnimTransform& transform, std::size_t offset, const std::string& path);
  void check_values(const Joint& joint, const std::string& path);

  // ---- links (validate_links.cpp)
  void link(u32 value, std::size_t limit, std::string_view list, std::size_t offset,
            const std::string& element_path, const std::string& field);
  void name_link(u32 value, std::size_t offset, const std::string& path, const std::string& field);
  void external_link(u32 value, std::size_t offset, const std::string& path,
                     const std::string& field);
  void external_refs(const std::vector<ExternalRef>& refs, std::size_t offset,
                     const std::string& path, const std::string& prefix);
  void check_scene_links(const SceneList& scene, const std::string& path);
  void check_obj_links(const Obj& obj, const std::string& path);
  void check_billboard_targets(const AnimBillboardBody& body, std::size_t record_offset,
                               const std::string& path);
  void check_slot(const ChannelBlock& channels, int slot, const std::string& group_path);
  template <class Node>
  void check_hung_objs(const Node& node, std::size_t fixed, const std::string& path);
  void check_links(const ChainRoot& root, const std::string& path);
  void check_links(const Joint& joint, const std::string& path);
  void check_links(const Effector& effector, const std::string& path);

  const File& file_;
  std::size_t file_index_;
  bool niff2_;
  std::size_t obj_count_, anim_group_count_, name_count_, chain_root_count_, joint_count_,
      effector_count_, external_name_count_;
  std::vector<Diagnostic> findings_;
};

}  // namespace niff2::format
