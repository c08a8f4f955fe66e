// CrowdOptions::world_stores, decided for one call's world span: whether Crowd::advance and
// advance_range write the matrices with streaming (non-temporal) stores. A function of its own so
// that the kAuto rule can be tested (tests/crowd/world_stores_test.cpp); crowd.cpp asks it on every
// call.
#pragma once

#include <cstddef>
#include <cstdint>

#include "niff2/engine.hpp"

namespace niff2::crowd {

// kAuto streams once the crowd's matrices exceed this: twice a core's L2 on the reference
// machine (engine.hpp).
inline constexpr std::size_t kAutoStreamingBytes = std::size_t{2} << 20;

// Never on the scalar path (it has no streaming stores) or on a span that is not 64-byte aligned.
inline bool streams_world(CrowdOptions::WorldStores mode, bool scalar_path, const float* world,
                          std::size_t world_floats) {
  if (scalar_path) return false;
  if ((reinterpret_cast<std::uintptr_t>(world) & 63u) != 0) return false;
  switch (mode) {
    case CrowdOptions::WorldStores::kCached:
      return false;
    case CrowdOptions::WorldStores::kStreaming:
      return true;
    case CrowdOptions::WorldStores::kAuto:
    default:
      return world_floats * sizeof(float) > kAutoStreamingBytes;
  }
}

}  // namespace niff2::crowd
