// Scenes of several files (scene_files.hpp: up to four NIFF files joined by a separator, named
// so that external references resolve across them; SEMANTICS §4.3), each file with its own clip
// range and so its own loop: read each → one Scene → compile → the fast engine on every ISA
// against scalar and against reference::evaluate, plain, looped (each file wraps into its own
// range) and with a different frame per file. The checks are those of fuzz_fast_vs_reference
// (fast_vs_reference_check.hpp). A part the reader rejects is left out; the others keep their
// names.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fast_vs_reference_check.hpp"
#include "readable_mutator.hpp"
#include "scene_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ++niff2::fuzz::tally.inputs;
  const auto parts = niff2::fuzz::split_files(std::span<const std::uint8_t>(data, size));
  std::vector<niff2::fuzz::NamedFile> files;
  std::vector<std::size_t> sizes;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    auto file = niff2::read_file(parts[i]);
    if (!file) continue;
    files.push_back({std::move(*file), niff2::fuzz::file_name(i)});
    sizes.push_back(parts[i].size());
  }
  if (files.empty()) return 0;  // nothing to compare (readable_mutator.hpp makes this rare)
  niff2::fuzz::check_fast_vs_reference("fuzz_scene_files_vs_reference", files, sizes);
  return 0;
}

// A mutation is kept when at least one of its files reads.
extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size,
                                               std::size_t max_size, unsigned int /*seed*/) {
  return niff2::fuzz::mutate_readable(data, size, max_size, [](std::span<const std::uint8_t> b) {
    for (const auto part : niff2::fuzz::split_files(b))
      if (niff2::read_file(part)) return true;
    return false;
  });
}

// Called by replay_main.cpp after the last input.
extern "C" void niff2_fuzz_replay_summary() {
  niff2::fuzz::print_tally("fuzz_scene_files_vs_reference");
}
