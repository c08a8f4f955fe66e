// The input form of fuzz_scene_files_vs_reference: up to kMaxFiles NIFF files joined by
// kFileSeparator. File i is named file_name(i): "scene.niff", then "lib0.niff", "lib1.niff", ...,
// the names testlib/generate.hpp's external targets ask for, so that they resolve across the
// files (SEMANTICS §4.3: by basename). gen_corpus.cpp --files writes such inputs.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace niff2::fuzz {

inline constexpr std::string_view kFileSeparator = "\n--niff2-next-file--\n";
inline constexpr std::size_t kMaxFiles = 4;

inline std::string file_name(std::size_t i) {
  return i == 0 ? "scene.niff" : "lib" + std::to_string(i - 1) + ".niff";
}

// The parts between separators; what follows the kMaxFiles-th separator belongs to the last.
inline std::vector<std::span<const std::uint8_t>> split_files(std::span<const std::uint8_t> in) {
  std::vector<std::span<const std::uint8_t>> parts;
  const auto sep_begin = reinterpret_cast<const std::uint8_t*>(kFileSeparator.data());
  const auto sep_end = sep_begin + kFileSeparator.size();
  auto start = in.begin();
  while (parts.size() + 1 < kMaxFiles) {
    const auto at = std::search(start, in.end(), sep_begin, sep_end);
    if (at == in.end()) break;
    parts.emplace_back(start, at);
    start = at + static_cast<std::ptrdiff_t>(kFileSeparator.size());
  }
  parts.emplace_back(start, in.end());
  return parts;
}

inline std::vector<std::uint8_t> join_files(const std::vector<std::vector<std::uint8_t>>& files) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (i > 0) out.insert(out.end(), kFileSeparator.begin(), kFileSeparator.end());
    out.insert(out.end(), files[i].begin(), files[i].end());
  }
  return out;
}

}  // namespace niff2::fuzz
