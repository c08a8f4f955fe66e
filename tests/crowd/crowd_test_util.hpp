// Shared helpers of the tests/crowd/ unit tests (crowd_test.cpp, evaluator_test.cpp,
// allocations_test.cpp, isa_equality_test.cpp): bitwise comparisons of world matrices and a crowd
// of four clips with partial blocks in every layout group, under both segment cache modes.
#pragma once

#include <cstring>
#include <memory>
#include <vector>

#include "crowd_rigs.hpp"
#include "generate.hpp"
#include "niff2/engine.hpp"
#include "niff2/scene.hpp"

namespace niff2::crowd_test {

inline bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Index of the first float whose bits differ, or -1.
inline long first_difference(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(float)) != 0) return static_cast<long>(i);
  return -1;
}

struct CrowdFixture {
  File plain = crowd_rigs::make_plain_rig(21, 12, 100);
  File constrained = crowd_rigs::make_constrained_rig(22, 12, 100);
  File demo = content::make_demo_file(9, 6);
  File plain2 = crowd_rigs::make_plain_rig(23, 12, 100);
  std::vector<std::shared_ptr<const CompiledClip>> clips;
  CrowdFixture() {
    clips.push_back(compile(Scene(plain, "plain.niff")));
    clips.push_back(compile(Scene(constrained, "constrained.niff")));
    clips.push_back(compile(Scene(demo, "demo.niff")));
    clips.push_back(compile(Scene(plain2, "plain2.niff")));
  }
  // Instances of every clip interleaved, with partial blocks in every layout group.
  void fill(Crowd& crowd) const {
    for (int i = 0; i < 75; ++i) {
      CrowdInstance in;
      in.clip = clips[static_cast<std::size_t>(i % 4)];
      in.start = -3.0 + 2.25 * i;
      in.speed = i % 7 == 0 ? -0.75 : 0.25 + 0.125 * (i % 5);
      in.loop = i % 3 == 0 ? LoopMode::kClamp : LoopMode::kLoop;
      crowd.add(in);
    }
  }
};

// Both ways a Crowd reads its tracks (CrowdOptions::segment_cache): the block's segment cache
// and the records through cursors.
inline CrowdOptions with_cache(CrowdOptions::SegmentCache cache) {
  CrowdOptions o;
  o.segment_cache = cache;
  return o;
}
inline constexpr CrowdOptions::SegmentCache kCacheModes[] = {CrowdOptions::SegmentCache::kOn,
                                                             CrowdOptions::SegmentCache::kOff};

}  // namespace niff2::crowd_test
