// read → Scene → compile → the fast engine on every ISA against scalar and against
// reference::evaluate, on arbitrary bytes read as one file. The checks and what "in range"
// means are in fast_vs_reference_check.hpp; fuzz_scene_files_vs_reference.cpp runs them on
// several files.

#include <cstddef>
#include <cstdint>
#include <span>

#include "fast_vs_reference_check.hpp"
#include "readable_mutator.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ++niff2::fuzz::tally.inputs;
  auto file = niff2::read_file(std::span<const std::uint8_t>(data, size));
  if (!file) return 0;  // nothing to compare (readable_mutator.hpp makes such inputs rare)
  const niff2::fuzz::NamedFile named[] = {{std::move(*file), "fuzz.niff"}};
  const std::size_t sizes[] = {size};
  niff2::fuzz::check_fast_vs_reference("fuzz_fast_vs_reference", named, sizes);
  return 0;
}

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size,
                                               std::size_t max_size, unsigned int /*seed*/) {
  return niff2::fuzz::mutate_readable(data, size, max_size, [](std::span<const std::uint8_t> b) {
    return static_cast<bool>(niff2::read_file(b));
  });
}

// Called by replay_main.cpp after the last input.
extern "C" void niff2_fuzz_replay_summary() {
  niff2::fuzz::print_tally("fuzz_fast_vs_reference");
}
