// read → Scene → compile → the Crowd's layer, crossfade, weight, per-layer time, remove/add,
// level-of-detail, update-interval, palette and 3×4 calls, scripted by a hash of the input, on
// every ISA: bitwise the same on every ISA, as a model of the documented rules says, without
// LOD as with it, and against reference::evaluate_blend and the reference palettes where in
// range. The checks are in crowd_api_check.hpp.

#include <cstddef>
#include <cstdint>
#include <span>

#include "crowd_api_check.hpp"
#include "readable_mutator.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ++niff2::fuzz::crowd_api::api_tally.inputs;
  const std::span<const std::uint8_t> bytes(data, size);
  const auto file = niff2::read_file(bytes);
  if (!file) return 0;  // nothing to play (readable_mutator.hpp makes such inputs rare)
  niff2::fuzz::crowd_api::check_crowd_api("fuzz_crowd_api", *file, bytes);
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
  niff2::fuzz::crowd_api::print_api_tally("fuzz_crowd_api");
}
