// Step 8 of compile: the clip's figures (compile_steps.hpp, niff2::ClipStats).
//
// Invariant: every figure is counted from the finished tables, so the stats describe the clip
// exactly as playback reads it.
#include <algorithm>

#include "compile/compile_steps.hpp"
#include "format/layout.hpp"

namespace niff2::compiler {

namespace {

// A group's key arrays and Anim records as the file holds them (format/layout.hpp), without the
// bytes a record carries past its layout.
std::size_t group_key_bytes(const AnimGroup& g) {
  std::size_t bytes = g.channels ? format::key_array_bytes(*g.channels) : 0;
  for (const AnimRecord& r : g.records) bytes += format::anim_record_body_end(r);
  return bytes;
}

}  // namespace

std::size_t scene_key_record_bytes(const Scene& scene) {
  std::vector<const AnimGroup*> groups;
  for (const SceneNode& n : scene.nodes())
    if (n.group) groups.push_back(n.group);
  std::sort(groups.begin(), groups.end());
  groups.erase(std::unique(groups.begin(), groups.end()), groups.end());
  std::size_t bytes = 0;
  for (const AnimGroup* g : groups) bytes += group_key_bytes(*g);
  return bytes;
}

ClipStats clip_stats(const Layout& layout, const ClipData& data, std::size_t key_record_bytes,
                     const SplitBudget& budget) {
  ClipStats stats;
  stats.nodes = layout.node_count;
  stats.batched_nodes = layout.batched.size();
  stats.special_nodes = layout.special.size();
  stats.key_record_bytes = key_record_bytes;
  stats.split_segments = budget.split;
  stats.unsplit_segments = budget.unsplit;
  stats.coarse_pieces = budget.coarse;
  for (int c = 0; c < kTrackClassCount; ++c) {
    const TrackTable& t = data.tracks[static_cast<std::size_t>(c)];
    stats.tracks += t.spans.size();
    if (class_keys(static_cast<TrackClass>(c))) stats.key_tracks += t.spans.size();
    if (class_quantised(static_cast<TrackClass>(c))) stats.quantised_tracks += t.spans.size();
    if (!t.records.empty())
      stats.segments += (t.records.size() - kRecordPadding) /
                        static_cast<std::size_t>(class_stride(static_cast<TrackClass>(c)));
    stats.segment_bytes +=
        (t.records.size() + t.start.size() + t.key_bounds.size() + t.quant.size()) * sizeof(float);
    stats.track_bytes += t.spans.size() * sizeof(TrackSpan);
  }
  stats.layout_bytes = layout.bytes() + data.chains.size() * sizeof(ChainParams) +
                       data.ranges.size() * sizeof(ClipRange);
  stats.instance_state_bytes = stats.tracks * sizeof(std::int32_t);
  return stats;
}

}  // namespace niff2::compiler
