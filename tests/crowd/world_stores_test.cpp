// engine/crowd/world_stores.hpp: CrowdOptions::world_stores as crowd.cpp decides it for each call.
#include <gtest/gtest.h>

#include <cstddef>

#include "crowd/world_stores.hpp"
#include "niff2/engine.hpp"

namespace niff2 {
namespace {

// EngineOptions::world_stores as crowd.cpp decides it for each call (crowd/world_stores.hpp):
// kAuto streams only over 2 MiB of matrices, on a 64-byte aligned span, off the scalar path.
TEST(CrowdWorldStores, AutoStoresStreamOnlyOverTwoMiBOnAnAlignedSimdSpan) {
  using Stores = EngineOptions::WorldStores;
  alignas(64) static float span[64];
  const std::size_t over = crowd::kAutoStreamingBytes / sizeof(float) + 1;
  const std::size_t at = crowd::kAutoStreamingBytes / sizeof(float);
  EXPECT_TRUE(crowd::streams_world(Stores::kAuto, false, span, over));
  EXPECT_FALSE(crowd::streams_world(Stores::kAuto, false, span, at));
  EXPECT_FALSE(crowd::streams_world(Stores::kAuto, false, span + 1, over)) << "unaligned";
  EXPECT_FALSE(crowd::streams_world(Stores::kAuto, true, span, over)) << "scalar path";
  EXPECT_FALSE(crowd::streams_world(Stores::kCached, false, span, over));
  EXPECT_TRUE(crowd::streams_world(Stores::kStreaming, false, span, 16));
  EXPECT_FALSE(crowd::streams_world(Stores::kStreaming, false, span + 4, 16)) << "unaligned";
  EXPECT_FALSE(crowd::streams_world(Stores::kStreaming, true, span, 16)) << "scalar path";
}

}  // namespace
}  // namespace niff2
