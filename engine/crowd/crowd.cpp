// Crowd: many instances, blocks of kBlockLanes same-layout instances, TBB over blocks or the
// caller's own threads over an instance range (niff2/engine.hpp).
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "crowd/palette.hpp"
#include "crowd/playback.hpp"
#include "crowd/world_stores.hpp"
#include "niff2/engine.hpp"

namespace niff2 {

namespace crowd {

struct CrowdData {
  CrowdOptions options;
  const simd::Implementation* kernels = nullptr;  // the ISA of CrowdOptions::isa

  // What a step reads of an instance is here or in the arrays below, not behind its clip: with
  // distinct clips, every pointer followed into a clip is a cache miss per instance per step.
  struct Instance {
    std::shared_ptr<const CompiledClip> clip;
    const ClipData* data = nullptr;  // &ClipAccess::data(*clip)
    double time = 0;
    double speed = 1;
    LoopMode loop = LoopMode::kClamp;
    std::uint32_t group = 0;
    bool jumped = false;  // seek() since the instance was last evaluated
    std::size_t cursor_at = 0;
    std::size_t range_at = 0;  // its clip's ranges (one per file) in `ranges`
    std::size_t world_at = 0;
  };
  std::vector<Instance> instances;
  std::vector<std::int32_t> cursors;
  std::vector<ClipRange> ranges;
  std::size_t world_floats = 0;
  CrowdPalettes palettes;  // CrowdOptions::palette_rest_frame: each instance's W(rest)⁻¹

  // Instances whose clips have equal layouts, by index (ascending). Members 16b .. 16b + 15
  // are block b: they are evaluated together, and the block keeps their current segments in
  // its segment cache (segment_cache_floats(layout) floats a block, after one another), so a
  // step reads the tracks as one contiguous stream and goes to the clips' records only when a
  // lane crosses a key.
  struct Group {
    std::shared_ptr<const Layout> layout;
    std::vector<std::uint32_t> members;
    std::size_t cache_floats = 0;        // a block
    kernels::HugePageFloats cache;       // every block's, or empty when the records are read
    std::vector<const ClipData*> clips;  // distinct, and the bytes of their records
    std::size_t clip_bytes = 0;

    std::uint32_t block_count() const {
      return static_cast<std::uint32_t>((members.size() + kBlockLanes - 1) / kBlockLanes);
    }
    float* block_cache(std::uint32_t block) {
      return cache.data() + static_cast<std::size_t>(block) * cache_floats;
    }
  };
  std::vector<Group> groups;
  // The blocks advance() runs, rebuilt by the first advance() after an add(): a group with a
  // cache runs its own blocks (members 16b .. 16b + 15); a group without runs up to kBlockLanes
  // members grouped by clip, so that consecutive blocks read the same clip's records (they then
  // stay in L2).
  struct BlockRef {
    std::uint32_t group = 0;
    std::uint32_t begin = 0;  // into block_members
    std::uint32_t count = 0;
    std::int32_t cache_block = -1;  // the block of the group's cache, or -1
  };
  std::vector<BlockRef> blocks;
  std::vector<std::uint32_t> block_members;
  bool blocks_dirty = false;

  void rebuild_blocks() {
    blocks.clear();
    block_members.clear();
    for (std::uint32_t g = 0; g < groups.size(); ++g) {
      std::vector<std::uint32_t> m = groups[g].members;
      const bool cached = !groups[g].cache.empty();
      if (!cached)
        std::stable_sort(m.begin(), m.end(), [&](std::uint32_t a, std::uint32_t b) {
          return instances[a].clip.get() < instances[b].clip.get();
        });
      for (std::size_t i = 0; i < m.size(); i += kBlockLanes) {
        const auto n = static_cast<std::uint32_t>(std::min<std::size_t>(kBlockLanes, m.size() - i));
        blocks.push_back({g, static_cast<std::uint32_t>(block_members.size() + i), n,
                          cached ? static_cast<std::int32_t>(i / kBlockLanes) : -1});
      }
      block_members.insert(block_members.end(), m.begin(), m.end());
    }
    blocks_dirty = false;
  }

  // CrowdOptions::segment_cache for group g: the cache when it is the smaller of the two things
  // a step may read, the members' cached segments or their clips' records, or when the layout
  // has quantised key records (decoding two keys a track a step costs more than reading the
  // cache: crowd_shared_quantised, docs/performance.md).
  bool wants_cache(const Group& g) const {
    switch (options.segment_cache) {
      case CrowdOptions::SegmentCache::kOn:
        return true;
      case CrowdOptions::SegmentCache::kOff:
        return false;
      case CrowdOptions::SegmentCache::kAuto:
      default:
        return has_quantised_tracks(*g.layout) ||
               g.clip_bytes > g.members.size() * (g.cache_floats / kBlockLanes) * sizeof(float);
    }
  }
  static bool has_quantised_tracks(const Layout& layout) {
    for (int c = 0; c < kTrackClassCount; ++c)
      if (class_quantised(static_cast<TrackClass>(c)) && layout.track_count[c] > 0) return true;
    return false;
  }
  // Sizes (or drops) g's cache after an add(). A new cache is zero-filled: every lane stale.
  void update_cache(Group& g) {
    if (!wants_cache(g)) {
      kernels::HugePageFloats().swap(g.cache);
      return;
    }
    g.cache.resize(g.block_count() * g.cache_floats, 0.0f);
  }

  tbb::enumerable_thread_specific<ScratchData> scratch;
  std::unique_ptr<tbb::task_arena> arena;

  // Advances and evaluates `n` members of group g starting at members[begin].
  // Streaming stores for this call's world span (CrowdOptions::world_stores).
  bool stream(const float* world) const {
    return streams_world(options.world_stores, kernels->isa == simd::Isa::kScalar, world,
                         world_floats);
  }

  // `cache`: the members' block's segment cache when they are that whole block, else nullptr
  // (the tracks are then read from the records; the cache is left alone and catches up when its
  // lanes next run as a block).
  // A block most of whose lanes jumped (seek()) reads the records this step: its cached segments
  // are stale anyway, and reading and rewriting the cache besides the records would double the
  // memory traffic of a step of seeks. The cache is left alone (each lane's entry is still a
  // segment with its own values) and refreshed from there when the block next runs from it.
  void run_block(const Group& g, const std::uint32_t* members, std::uint32_t n, double dt,
                 float* world, ScratchData& s, float* cache) {
    s.ensure(*g.layout);
    LaneJob jobs[kBlockLanes];
    std::uint32_t jumped = 0;
    for (std::uint32_t l = 0; l < n; ++l) {
      Instance& in = instances[members[l]];
      jumped += in.jumped ? 1u : 0u;
      in.jumped = false;
      in.time += dt * in.speed;
      double* ft = s.file_times.data() + static_cast<std::size_t>(l) * s.files;
      const ClipRange* range = ranges.data() + in.range_at;
      for (std::uint32_t f = 0; f < g.layout->file_count; ++f)
        ft[f] = in.loop == LoopMode::kLoop ? wrap_time(in.time, range[f]) : in.time;
      jobs[l].clip = in.data;
      jobs[l].cursors = cursors.data() + in.cursor_at;
      jobs[l].file_times = ft;
      jobs[l].world = world + in.world_at;
      jobs[l].rest_inverse = palettes.of(members[l]);
    }
    evaluate_block(*g.layout, jobs, n, s, *kernels, {stream(world), options.world_layout},
                   2 * jumped > n ? nullptr : cache);
  }
};

}  // namespace crowd

CrowdScratch::CrowdScratch() : data_(std::make_unique<crowd::ScratchData>()) {}
CrowdScratch::~CrowdScratch() = default;
CrowdScratch::CrowdScratch(CrowdScratch&&) noexcept = default;
CrowdScratch& CrowdScratch::operator=(CrowdScratch&&) noexcept = default;
std::size_t CrowdScratch::bytes() const {
  return data_->bytes();
}

Crowd::Crowd(CrowdOptions options) : data_(std::make_unique<crowd::CrowdData>()) {
  data_->kernels = &simd::select_implementation(options.isa);
  if (options.max_threads > 0)
    data_->arena = std::make_unique<tbb::task_arena>(options.max_threads);
  data_->options = std::move(options);
}
Crowd::~Crowd() = default;
Crowd::Crowd(Crowd&&) noexcept = default;
Crowd& Crowd::operator=(Crowd&&) noexcept = default;

std::size_t Crowd::add(CrowdInstance instance) {
  if (!instance.clip) throw std::invalid_argument("Crowd::add: no clip");
  crowd::CrowdData& d = *data_;
  const compiler::ClipData& c = compiler::ClipAccess::data(*instance.clip);
  d.palettes.add(c, d.options.palette_rest_frame, *d.kernels);  // may throw: before any change
  std::uint32_t group = 0;
  while (group < d.groups.size() && d.groups[group].layout != c.layout &&
         !(*d.groups[group].layout == *c.layout))
    ++group;
  if (group == d.groups.size()) {
    d.groups.emplace_back();
    d.groups.back().layout = c.layout;
    d.groups.back().cache_floats = crowd::segment_cache_floats(*c.layout);
  }
  crowd::CrowdData::Group& g = d.groups[group];
  const auto index = static_cast<std::uint32_t>(d.instances.size());
  g.members.push_back(index);
  if (std::find(g.clips.begin(), g.clips.end(), &c) == g.clips.end()) {
    g.clips.push_back(&c);
    g.clip_bytes += c.stats.segment_bytes;
  }
  d.update_cache(g);
  d.blocks_dirty = true;

  crowd::CrowdData::Instance in;
  in.time = instance.start;
  in.speed = instance.speed;
  in.loop = instance.loop;
  in.group = group;
  in.data = &c;
  in.range_at = d.ranges.size();
  d.ranges.insert(d.ranges.end(), c.ranges.begin(), c.ranges.end());
  in.cursor_at = d.cursors.size();
  in.world_at = d.world_floats;
  d.cursors.resize(d.cursors.size() + c.layout->total_tracks());
  crowd::reset_cursors(c, d.cursors.data() + in.cursor_at);
  d.world_floats += instance.clip->node_count() * world_floats_per_node(d.options.world_layout);
  in.clip = std::move(instance.clip);
  d.instances.push_back(std::move(in));
  return index;
}

std::size_t Crowd::size() const {
  return data_->instances.size();
}
std::size_t Crowd::world_floats() const {
  return data_->world_floats;
}
std::size_t Crowd::world_offset(std::size_t instance) const {
  return data_->instances.at(instance).world_at;
}
std::size_t Crowd::node_count(std::size_t instance) const {
  return data_->instances.at(instance).clip->node_count();
}
double Crowd::time(std::size_t instance) const {
  return data_->instances.at(instance).time;
}
void Crowd::seek(std::size_t instance, double time) {
  crowd::CrowdData::Instance& in = data_->instances.at(instance);
  in.time = time;
  in.jumped = true;
}
void Crowd::set_speed(std::size_t instance, double speed) {
  data_->instances.at(instance).speed = speed;
}

std::size_t Crowd::state_bytes() const {
  std::size_t cache = 0;
  for (const auto& g : data_->groups) cache += g.cache.size() * sizeof(float);
  return data_->cursors.size() * sizeof(std::int32_t) +
         data_->instances.size() * sizeof(crowd::CrowdData::Instance) +
         data_->ranges.size() * sizeof(ClipRange) + cache + data_->palettes.bytes();
}

CrowdScratch Crowd::make_scratch() const {
  CrowdScratch s;
  for (const auto& g : data_->groups) crowd::ScratchAccess::data(s).ensure(*g.layout);
  return s;
}

void Crowd::advance_range(double dt, std::size_t begin, std::size_t end, std::span<float> world,
                          CrowdScratch& scratch) {
  crowd::CrowdData& d = *data_;
  if (begin > end || end > d.instances.size())
    throw std::out_of_range("Crowd::advance_range: bad instance range");
  if (world.size() < d.world_floats)
    throw std::invalid_argument("Crowd::advance_range: world span too small");
  for (auto& g : d.groups) {
    // The members in range, cut at block boundaries: a whole block runs from its cache (without
    // a cache, the cut changes nothing).
    auto at = static_cast<std::size_t>(std::lower_bound(g.members.begin(), g.members.end(), begin) -
                                       g.members.begin());
    const auto hi = static_cast<std::size_t>(
        std::lower_bound(g.members.begin() + static_cast<std::ptrdiff_t>(at), g.members.end(),
                         end) -
        g.members.begin());
    while (at < hi) {
      const auto b = static_cast<std::uint32_t>(at / compiler::kBlockLanes);
      const std::size_t block_begin = static_cast<std::size_t>(b) * compiler::kBlockLanes;
      const std::size_t block_end = std::min(block_begin + compiler::kBlockLanes, g.members.size());
      const std::size_t stop = std::min(block_end, hi);
      const bool whole = at == block_begin && stop == block_end;
      d.run_block(g, g.members.data() + at, static_cast<std::uint32_t>(stop - at), dt, world.data(),
                  crowd::ScratchAccess::data(scratch),
                  whole && !g.cache.empty() ? g.block_cache(b) : nullptr);
      at = stop;
    }
  }
}

void Crowd::advance(double dt, std::span<float> world) {
  crowd::CrowdData& d = *data_;
  if (world.size() < d.world_floats)
    throw std::invalid_argument("Crowd::advance: world span too small");
  if (d.blocks_dirty) d.rebuild_blocks();
  auto body = [&d, dt, &world](const tbb::blocked_range<std::size_t>& r) {
    crowd::ScratchData& s = d.scratch.local();
    for (std::size_t b = r.begin(); b != r.end(); ++b) {
      const auto& blk = d.blocks[b];
      crowd::CrowdData::Group& g = d.groups[blk.group];
      d.run_block(g, d.block_members.data() + blk.begin, blk.count, dt, world.data(), s,
                  blk.cache_block < 0 ? nullptr
                                      : g.block_cache(static_cast<std::uint32_t>(blk.cache_block)));
    }
  };
  const tbb::blocked_range<std::size_t> range(0, d.blocks.size(), 1);
  if (d.arena)
    d.arena->execute([&] { tbb::parallel_for(range, body); });
  else
    tbb::parallel_for(range, body);
}

}  // namespace niff2
