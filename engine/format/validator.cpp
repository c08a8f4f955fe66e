// validate_file (include/niff2/validate.hpp): the Validator's walk and its findings. The checks
// themselves are in validate_structure.cpp, validate_animation.cpp and validate_links.cpp.

#include "format/validator.hpp"

#include <algorithm>
#include <utility>
#include <variant>

#include "niff2/validate.hpp"

namespace niff2 {
namespace format {

Validator::Validator(const File& file, std::size_t file_index)
    : file_(file),
      file_index_(file_index),
      niff2_(file.header.is_niff2()),
      obj_count_(count(file.objs())),
      anim_group_count_(count(file.anims())),
      name_count_(count(file.names())),
      chain_root_count_(count(file.chain_roots())),
      joint_count_(count(file.joints())),
      effector_count_(count(file.effectors())),
      external_name_count_(count(file.external_names())) {}

std::vector<Diagnostic> Validator::run() {
  check_header();
  check_list_sequence();
  check_lists();
  std::stable_sort(findings_.begin(), findings_.end(),
                   [](const Diagnostic& a, const Diagnostic& b) { return a.offset < b.offset; });
  return std::move(findings_);
}

void Validator::report(Diagnostic::Severity severity, std::string code, std::size_t offset,
                       std::string path, std::string message) {
  findings_.push_back(Diagnostic{severity, std::move(code), file_index_, offset, std::move(path),
                                 std::move(message)});
}

void Validator::error(std::string code, std::size_t offset, std::string path, std::string message) {
  report(Diagnostic::Severity::kError, std::move(code), offset, std::move(path),
         std::move(message));
}

void Validator::warning(std::string code, std::size_t offset, std::string path,
                        std::string message) {
  report(Diagnostic::Severity::kWarning, std::move(code), offset, std::move(path),
         std::move(message));
}

}  // namespace format

bool has_keys_beyond_float_precision(const File& file) {
  const AnimList* anims = file.anims();
  if (!anims) return false;
  auto beyond = [](const auto& keys) {
    for (const auto& k : keys)
      if (k.key > kLargestExactFloatFrame) return true;
    return false;
  };
  for (const AnimGroup& g : anims->elements) {
    for (const AnimRecord& r : g.records)
      if (const auto* k = std::get_if<AnimKeyBody>(&r.body); k && k->key > kLargestExactFloatFrame)
        return true;
    if (!g.channels) continue;
    const ChannelBlock& b = *g.channels;
    if (beyond(b.rotate_axis) || beyond(b.rotate_x) || beyond(b.rotate_y) || beyond(b.rotate_z) ||
        beyond(b.orientation_xy) || beyond(b.translation) || beyond(b.unique_scale) ||
        beyond(b.classical_scale))
      return true;
  }
  return false;
}

std::vector<Diagnostic> validate_file(const File& file, std::size_t file_index) {
  return format::Validator(file, file_index).run();
}

}  // namespace niff2
