// Level of detail in the Crowd (Crowd::set_camera_distance, set_update_interval; docs/lod.md):
// an instance's state, a group's bands (reduced layouts built once, when a member first selects
// them) and the phases of update intervals.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <unordered_map>
#include <vector>

#include "compile/clip_data.hpp"
#include "compile/lod_layout.hpp"

namespace niff2::crowd {

// The most members a LOD window sorts on the stack (a multiple of kBlockLanes): a group with
// level of detail runs window by window, each window's due members pooled by band into blocks.
inline constexpr std::uint32_t kLodWindow = 256;
static_assert(kLodWindow % compiler::kBlockLanes == 0);

// An instance's level-of-detail state (the default: every node, every step).
struct InstanceLod {
  double distance = std::numeric_limits<double>::quiet_NaN();
  bool has_distance = false;
  std::int32_t band = -1;       // its group's band (GroupLod::bands), -1: every node
  std::uint32_t interval = 1;   // evaluated one step in `interval`
  std::uint32_t countdown = 0;  // steps until it is evaluated (0: the next step)
  bool any() const { return has_distance || interval > 1; }
  // This step: evaluated or skipped (and the countdown moves on).
  bool due() const { return countdown == 0; }
  void tick() { countdown = countdown == 0 ? interval - 1 : countdown - 1; }
};

// The bands of one group's layout that its members selected.
struct GroupLod {
  bool on = false;  // some member has a distance or an interval: the group runs the LOD path
  // By band (Layout::lod), built on first selection; null for a band not selected yet or one
  // that keeps every node (which runs the group's own layout).
  std::vector<std::unique_ptr<const compiler::ReducedLayout>> bands;

  // The band for a camera distance, its reduced layout built if it is new (allocates then);
  // -1 where the band keeps every node (or the layout has no LOD links).
  std::int32_t select(const compiler::Layout& layout, double distance);
  const compiler::ReducedLayout* band(std::int32_t b) const {
    return b < 0 ? nullptr : bands[static_cast<std::size_t>(b)].get();
  }
  std::size_t bytes() const;
};

// Update intervals' phases: the n-th instance given interval k starts at phase
// (n / kBlockLanes) mod k, so that whole blocks of consecutive instances skip together (their
// segment cache stays in use) and each step evaluates about 1/k of them.
class IntervalPhases {
 public:
  std::uint32_t next(std::uint32_t interval) {
    const std::uint64_t n = given_[interval]++;
    return static_cast<std::uint32_t>((n / compiler::kBlockLanes) % interval);
  }

 private:
  std::unordered_map<std::uint32_t, std::uint64_t> given_;
};

}  // namespace niff2::crowd
