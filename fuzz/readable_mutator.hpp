// A custom mutator for the differential targets (fuzz_fast_vs_reference,
// fuzz_scene_files_vs_reference): libFuzzer's own mutation, tried again (up to kAttempts times,
// from the same input) while the result has nothing the reader accepts. Bytes the reader
// rejects have nothing to compare, and fuzz_read covers the reader's error paths; without this,
// most mutations of a NIFF file break a size or count word and the campaign spends its runs,
// and its corpus, on the reader. (clang 14's libFuzzer keeps inputs that return -1, so
// rejecting them in LLVMFuzzerTestOneInput is not enough.) After kAttempts the last mutation is
// kept, so that the mutator never stalls.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

// libFuzzer's default mutation; weak, so that the replay executables (which never mutate) link.
extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size)
    __attribute__((weak));

namespace niff2::fuzz {

inline constexpr int kAttempts = 8;

// `readable(bytes)`: whether the bytes hold something the target can compare.
template <class Readable>
std::size_t mutate_readable(std::uint8_t* data, std::size_t size, std::size_t max_size,
                            Readable&& readable) {
  const std::vector<std::uint8_t> original(data, data + size);
  std::size_t out = size;
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    if (attempt > 0) std::memcpy(data, original.data(), original.size());
    out = LLVMFuzzerMutate(data, original.size(), max_size);
    if (readable(std::span<const std::uint8_t>(data, out))) break;
  }
  return out;
}

}  // namespace niff2::fuzz
