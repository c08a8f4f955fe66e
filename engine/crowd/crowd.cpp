// Crowd: many instances, blocks of kBlockLanes same-layout instances, TBB over blocks or the
// caller's own threads over an instance range (niff2/engine.hpp).
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "crowd/lod.hpp"
#include "crowd/palette.hpp"
#include "crowd/playback.hpp"
#include "crowd/world_stores.hpp"
#include "niff2/engine.hpp"

namespace niff2 {

namespace crowd {

// A layer's mask (one weight a node, Scene::nodes() order) as one weight a slot of the layout, or
// nullptr for no mask (weight 1 everywhere). Throws for a wrong size or a weight outside [0, 1].
std::shared_ptr<const std::vector<float>> slot_mask(const Layout& layout,
                                                    const std::vector<float>& mask,
                                                    const char* call) {
  if (mask.empty()) return nullptr;
  if (mask.size() != layout.node_count)
    throw std::invalid_argument(std::string(call) + ": a mask has one weight a node (" +
                                std::to_string(layout.node_count) + "), not " +
                                std::to_string(mask.size()));
  for (float m : mask)
    if (!(m >= 0.0f && m <= 1.0f))
      throw std::invalid_argument(std::string(call) + ": a mask weight is in [0, 1]");
  auto slots = std::make_shared<std::vector<float>>(layout.slot_count, 1.0f);
  for (const BatchedNode& b : layout.batched) (*slots)[b.slot] = mask[b.node];
  for (const SpecialNode& n : layout.special) (*slots)[n.slot] = mask[n.node];
  return slots;
}

// Additive layers' reference values (crowd/playback.hpp), one table per clip and reference
// times: the instances that add a clip from the same frame share it. A step reads the table of
// every lane, and 10,000 tables of their own would be tens of megabytes a step.
class AdditiveReferences {
 public:
  // Layer's table, or nullptr for a blended layer.
  std::shared_ptr<const kernels::FloatBuffer> of(const CrowdLayer& layer,
                                                 const simd::Implementation& kernels,
                                                 const char* call) {
    if (!layer.additive) return nullptr;
    if (!std::isfinite(layer.reference_frame))
      throw std::invalid_argument(std::string(call) + ": a reference_frame is finite");
    const ClipData& c = compiler::ClipAccess::data(*layer.clip);
    Key key{&c, std::vector<double>(c.ranges.size(), layer.reference_frame)};
    if (layer.loop == LoopMode::kLoop)
      for (std::size_t f = 0; f < key.times.size(); ++f)
        key.times[f] = wrap_time(key.times[f], c.ranges[f]);
    Entry& e = tables_[key];
    // A live table's clip is alive (the layer holding the table holds its clip): its address is
    // its own; the clip check covers an entry whose clip went and whose address came back.
    if (auto table = e.table.lock(); table && e.clip.lock() == layer.clip) return table;
    auto table = std::make_shared<const kernels::FloatBuffer>(
        additive_reference(c, key.times.data(), kernels));
    e = {layer.clip, table};
    if (tables_.size() >= 2 * swept_) sweep();
    return table;
  }
  std::size_t bytes() const {  // of the tables some layer holds
    std::size_t n = 0;
    for (const auto& [key, e] : tables_)
      if (auto table = e.table.lock()) n += table->size() * sizeof(float);
    return n;
  }

 private:
  struct Key {
    const ClipData* clip = nullptr;
    std::vector<double> times;
    auto operator<=>(const Key&) const = default;
  };
  struct Entry {
    std::weak_ptr<const CompiledClip> clip;
    std::weak_ptr<const kernels::FloatBuffer> table;
  };
  void sweep() {  // drops the tables no layer holds any more (amortised: at each doubling)
    std::erase_if(tables_, [](const auto& kv) { return kv.second.table.expired(); });
    swept_ = std::max<std::size_t>(16, tables_.size());
  }
  std::map<Key, Entry> tables_;
  std::size_t swept_ = 16;
};

struct CrowdData {
  CrowdOptions options;
  const simd::Implementation* kernels = nullptr;  // the ISA of CrowdOptions::isa

  // What a step reads of an instance is here or in the arrays below, not behind its clip: with
  // distinct clips, every pointer followed into a clip is a cache miss per instance per step.
  // An instance plays one layer, or blends up to kMaxLayers (docs/blending.md): layer 0 is
  // kept in the Instance, the others and the weights in a Blend of `blends`, which an instance
  // gets on its first blend and keeps (each layer's cursors and ranges serve its next clips).
  struct Layer {
    std::shared_ptr<const CompiledClip> clip;
    const ClipData* data = nullptr;  // &ClipAccess::data(*clip)
    double time = 0;
    double speed = 1;
    std::uint32_t cursor_at = 0, cursor_room = 0;  // its cursors in `cursors`
    std::uint32_t range_at = 0;                    // its clip's ranges in `ranges`
    std::uint16_t range_room = 0;                  // (files: at most 2^16, Section::file)
    LoopMode loop = LoopMode::kClamp;
  };
  struct Blend {
    std::array<Layer, kMaxLayers - 1> layers;              // layers 1..
    std::array<double, kMaxLayers> weight{1, 1, 1, 1};     // w of each layer
    std::array<double, kMaxLayers> fade_from{1, 1, 1, 1};  // w when the crossfade began
    std::array<std::shared_ptr<const std::vector<float>>, kMaxLayers> slot_mask;  // or nullptr
    // An additive layer's reference values (additive_reference), or nullptr: the layer blends.
    std::array<std::shared_ptr<const kernels::FloatBuffer>, kMaxLayers> additive;
    std::int32_t fade_to = -1;  // the layer a crossfade raises to 1 (the others fall), or -1
    double fade_duration = 0, fade_elapsed = 0;
  };
  struct Instance {
    Layer base;                // layer 0
    std::int32_t blend = -1;   // its Blend in `blends`, or -1 (one layer, weight 1)
    std::uint8_t layers = 1;   // in use
    bool jumped = false;       // seek() since the instance was last evaluated
    bool cache_stale = false;  // its layer 0 changed: its block's segment cache must be refilled
    std::uint32_t group = 0;
    std::uint32_t world_room = 0;  // floats of room at world_at
    std::size_t world_at = 0;      // its matrices' first float
    // The layer 0 it was given (Group::clips; a crossfade's end leaves it): an address only.
    const ClipData* counted = nullptr;
  };
  std::vector<Blend> blends;
  std::vector<std::uint32_t> removed;  // removed instances' indices, ascending (add() reuses them)
  // Instance i, or std::out_of_range when there is none or it was removed.
  Instance& live(std::size_t i, const char* call) {
    if (i >= instances.size() || instances[i].layers == 0)
      throw std::out_of_range(std::string(call) + ": no instance " + std::to_string(i) +
                              (i < instances.size() ? " (removed)" : ""));
    return instances[i];
  }
  const Instance& live(std::size_t i, const char* call) const {
    return const_cast<CrowdData*>(this)->live(i, call);
  }
  Layer& layer(Instance& in, std::uint32_t k) {
    return k == 0 ? in.base : blends[static_cast<std::size_t>(in.blend)].layers[k - 1];
  }
  Blend& blend_of(Instance& in) {  // allocates the instance's Blend on first use
    if (in.blend < 0) {
      in.blend = static_cast<std::int32_t>(blends.size());
      blends.emplace_back();
    }
    return blends[static_cast<std::size_t>(in.blend)];
  }
  // Swaps layers j and k of an instance with everything that is theirs (weights, masks).
  void swap_layers(Instance& in, std::uint32_t j, std::uint32_t k) {
    Blend& b = blend_of(in);
    std::swap(layer(in, j), layer(in, k));
    std::swap(b.weight[j], b.weight[k]);
    std::swap(b.fade_from[j], b.fade_from[k]);
    std::swap(b.slot_mask[j], b.slot_mask[k]);
    std::swap(b.additive[j], b.additive[k]);
    if (j == 0 || k == 0) in.cache_stale = true;
  }
  std::vector<Instance> instances;
  std::vector<std::int32_t> cursors;
  std::vector<ClipRange> ranges;
  std::size_t world_floats = 0;
  CrowdPalettes palettes;  // CrowdOptions::palette_rest_frame: each instance's W(rest)⁻¹
  AdditiveReferences references;

  // Instances whose clips have equal layouts, by index (ascending). Members 16b .. 16b + 15
  // are block b: they are evaluated together, and the block keeps their current segments in
  // its segment cache (segment_cache_floats(layout) floats a block, after one another), so a
  // step reads the tracks as one contiguous stream and goes to the clips' records only when a
  // lane crosses a key.
  struct Group {
    std::shared_ptr<const Layout> layout;
    std::vector<std::uint32_t> members;
    std::size_t cache_floats = 0;   // a block
    kernels::HugePageFloats cache;  // every block's, or empty when the records are read
    // The distinct clips the members were given as their layer 0 (Instance::counted), with how
    // many and the bytes of their records (kept here: a clip may be gone, its address a key).
    struct ClipUse {
      std::uint32_t members = 0;
      std::size_t bytes = 0;
    };
    std::unordered_map<const ClipData*, ClipUse> clips;
    std::size_t clip_bytes = 0;
    bool blended = false;  // some member plays more than one layer (scratch: the blend buffers)
    GroupLod lod;          // level of detail (docs/lod.md): its bands, whether it runs them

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
    lod_windows.clear();
    for (std::uint32_t g = 0; g < groups.size(); ++g) {
      if (groups[g].lod.on) {  // level of detail: windows of members, pooled at each step
        for (std::size_t at = 0; at < groups[g].members.size(); at += kLodWindow)
          lod_windows.push_back({g, static_cast<std::uint32_t>(at),
                                 static_cast<std::uint32_t>(std::min<std::size_t>(
                                     at + kLodWindow, groups[g].members.size()))});
        continue;
      }
      std::vector<std::uint32_t> m = groups[g].members;
      const bool cached = !groups[g].cache.empty();
      if (!cached)
        std::stable_sort(m.begin(), m.end(), [&](std::uint32_t a, std::uint32_t b) {
          return instances[a].base.data < instances[b].base.data;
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
  // `refill`: members moved between blocks (or changed clips), the whole cache is made stale.
  void update_cache(Group& g, bool refill = false) {
    if (!wants_cache(g)) {
      kernels::HugePageFloats().swap(g.cache);
      return;
    }
    if (refill) std::fill(g.cache.begin(), g.cache.end(), 0.0f);
    g.cache.resize(g.block_count() * g.cache_floats, 0.0f);
  }

  // One rig to the crowd: the same Layout, or an equal one (the same rig with other keys).
  static bool same_rig(const std::shared_ptr<const Layout>& a,
                       const std::shared_ptr<const Layout>& b) {
    return a == b || *a == *b;
  }
  // The group of instances with this layout (a new one if there is none).
  std::uint32_t group_of(const std::shared_ptr<const Layout>& layout) {
    std::uint32_t group = 0;
    while (group < groups.size() && !same_rig(groups[group].layout, layout)) ++group;
    if (group == groups.size()) {
      groups.emplace_back();
      groups.back().layout = layout;
      groups.back().cache_floats = segment_cache_floats(*layout);
    }
    return group;
  }
  // Instance i of g is given clip c as its layer 0 (add, set_layers), in place of the one before.
  static void count_clip(Group& g, Instance& in, const ClipData& c) {
    Group::ClipUse& use = g.clips[&c];
    if (use.members++ == 0) {
      use.bytes = c.stats.segment_bytes;
      g.clip_bytes += use.bytes;
    }
    in.counted = &c;
  }
  static void uncount_clip(Group& g, Instance& in) {
    const auto at = g.clips.find(in.counted);
    if (--at->second.members == 0) {
      g.clip_bytes -= at->second.bytes;
      g.clips.erase(at);
    }
    in.counted = nullptr;
  }

  // Points layer l at a new clip: its cursors reset (room reused when it fits), its ranges.
  void assign(Layer& l, const CrowdLayer& from) {
    const ClipData& c = ClipAccess::data(*from.clip);
    const std::size_t tracks = c.layout->total_tracks();
    if (l.cursor_room < tracks) {
      l.cursor_at = checked_u32(cursors.size());
      l.cursor_room = checked_u32(tracks);
      cursors.resize(cursors.size() + tracks);
    }
    reset_cursors(c, cursors.data() + l.cursor_at);
    if (c.ranges.size() > 0xffffu) throw std::length_error("Crowd: a clip of more than 2^16 files");
    if (l.range_room < c.ranges.size()) {
      l.range_at = checked_u32(ranges.size());
      l.range_room = static_cast<std::uint16_t>(c.ranges.size());
      ranges.resize(ranges.size() + c.ranges.size());
    }
    std::copy(c.ranges.begin(), c.ranges.end(),
              ranges.begin() + static_cast<std::ptrdiff_t>(l.range_at));
    l.clip = from.clip;
    l.data = &c;
    l.time = from.start;
    l.speed = from.speed;
    l.loop = from.loop;
  }
  static std::uint32_t checked_u32(std::size_t n) {
    if (n > 0xffffffffu) throw std::length_error("Crowd: more than 2^32 cursors or ranges");
    return static_cast<std::uint32_t>(n);
  }

  // Moves instance i to group `to` (members sorted, both groups' caches made stale); its clips
  // are counted by the caller.
  void move_to_group(std::uint32_t i, std::uint32_t to) {
    Group& from = groups[instances[i].group];
    from.members.erase(std::lower_bound(from.members.begin(), from.members.end(), i));
    update_cache(from, true);
    Group& g = groups[to];
    g.members.insert(std::lower_bound(g.members.begin(), g.members.end(), i), i);
    instances[i].group = to;
    update_cache(g, true);
    blocks_dirty = true;
  }

  // A crossfade's progress at the start of a step: the weights at elapsed / duration, and when
  // it is complete, the target layer alone as layer 0.
  void fade(std::uint32_t index, Instance& in, double dt) {
    Blend& b = blend_of(in);
    b.fade_elapsed += std::abs(dt);
    const double a = std::min(1.0, b.fade_elapsed / b.fade_duration);
    if (a >= 1.0) {
      const auto to = static_cast<std::uint32_t>(b.fade_to);
      if (to != 0) {
        swap_layers(in, 0, to);
        palettes.set(index, in.base.clip);  // prepared by crossfade()
      }
      b.weight[0] = b.fade_from[0] = 1;
      b.slot_mask[0] = nullptr;  // alone, the layer plays unblended
      in.layers = 1;
      b.fade_to = -1;
      return;
    }
    for (std::uint32_t k = 0; k < in.layers; ++k)
      b.weight[k] = static_cast<std::int32_t>(k) == b.fade_to
                        ? b.fade_from[k] + (1 - b.fade_from[k]) * a
                        : b.fade_from[k] * (1 - a);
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
  // `band`: the members' LOD band (docs/lod.md), whose reduced layout the block runs, or nullptr
  // (every node).
  // A blended lane reads its Blend, and each layer's ranges behind it: chains of misses (a
  // Blend is several lines, 10,000 of them megabytes) that the lane loop of run_block would wait
  // for one lane at a time. Asking for every lane's lines first lets them arrive together.
  void prefetch_blends(const std::uint32_t* members, std::uint32_t n) const {
    for (std::uint32_t l = 0; l < n; ++l) {
      const Instance& in = instances[members[l]];
      if (in.blend < 0) continue;
      const auto* b = reinterpret_cast<const char*>(&blends[static_cast<std::size_t>(in.blend)]);
      for (std::size_t at = 0; at < sizeof(Blend); at += 64) __builtin_prefetch(b + at);
    }
    for (std::uint32_t l = 0; l < n; ++l) {
      const Instance& in = instances[members[l]];
      for (std::uint32_t k = 1; k < in.layers; ++k)
        __builtin_prefetch(ranges.data() +
                           blends[static_cast<std::size_t>(in.blend)].layers[k - 1].range_at);
    }
  }

  void run_block(const Group& g, const std::uint32_t* members, std::uint32_t n, double dt,
                 float* world, ScratchData& s, float* cache,
                 const compiler::ReducedLayout* band = nullptr) {
    s.ensure(*g.layout, g.blended);
    if (g.blended) prefetch_blends(members, n);
    LaneJob jobs[kBlockLanes];
    std::uint32_t jumped = 0;
    bool stale = false;
    for (std::uint32_t l = 0; l < n; ++l) {
      Instance& in = instances[members[l]];
      jumped += in.jumped ? 1u : 0u;
      in.jumped = false;
      const Blend* blend = in.blend < 0 ? nullptr : &blends[static_cast<std::size_t>(in.blend)];
      if (blend != nullptr && blend->fade_to >= 0) fade(members[l], in, dt);
      stale = stale || in.cache_stale;
      LaneJob& job = jobs[l];
      job.layers = in.layers;
      for (std::uint32_t k = 0; k < in.layers; ++k) {
        Layer& layer_k = layer(in, k);
        layer_k.time += dt * layer_k.speed;
        double* ft =
            s.file_times.data() + (static_cast<std::size_t>(k) * kBlockLanes + l) * s.files;
        const ClipRange* range = ranges.data() + layer_k.range_at;
        for (std::uint32_t f = 0; f < g.layout->file_count; ++f)
          ft[f] =
              layer_k.loop == LoopMode::kLoop ? wrap_time(layer_k.time, range[f]) : layer_k.time;
        job.layer[k] = {layer_k.data, cursors.data() + layer_k.cursor_at, ft};
        job.weight[k] = blend != nullptr ? static_cast<float>(blend->weight[k]) : 1.0f;
        job.slot_mask[k] =
            blend != nullptr && blend->slot_mask[k] ? blend->slot_mask[k]->data() : nullptr;
        job.additive_ref[k] =
            blend != nullptr && blend->additive[k] ? blend->additive[k]->data() : nullptr;
      }
      job.world = world + in.world_at;
      job.rest_inverse = palettes.of(members[l]);
    }
    // A lane whose layer 0 changed clips: its cached segments are another clip's. Its block's
    // cache is refilled from the cursors (all lanes stale) when the block runs whole.
    if (stale && cache != nullptr) {
      std::fill_n(cache, g.cache_floats, 0.0f);
      for (std::uint32_t l = 0; l < n; ++l) instances[members[l]].cache_stale = false;
    }
    evaluate_block(
        band != nullptr ? *band->layout : *g.layout, jobs, n, s, *kernels,
        {stream(world), options.world_layout, band != nullptr ? band->written.data() : nullptr},
        2 * jumped > n ? nullptr : cache);
  }

  // ---- level of detail (docs/lod.md, crowd/lod.hpp) ----
  std::vector<InstanceLod> lods;  // per instance, once some instance has LOD (empty: none)
  IntervalPhases phases;
  struct LodWindow {
    std::uint32_t group = 0, begin = 0, end = 0;  // members [begin, end) of the group
  };
  std::vector<LodWindow> lod_windows;  // advance(): the windows of the groups with LOD

  InstanceLod& lod_of(std::size_t i) {  // allocates the table on first use
    if (lods.size() <= i) lods.resize(instances.size());
    return lods[i];
  }
  const InstanceLod* lod_if(std::size_t i) const { return i < lods.size() ? &lods[i] : nullptr; }
  // Instance i's band in its group after a distance, or its clip, changed; its group runs the
  // LOD path from now on (a band's reduced layout is built here, never in advance).
  void select_lod(std::size_t i) {
    InstanceLod& s = lod_of(i);
    Group& g = groups[instances[i].group];
    s.band = s.has_distance ? g.lod.select(*g.layout, s.distance) : -1;
    if (s.any() && !g.lod.on) {
      g.lod.on = true;
      blocks_dirty = true;
    }
  }
  // A skipped step (update interval): the times move on (and a crossfade), nothing is evaluated.
  void skip_step(std::uint32_t index, double dt) {
    Instance& in = instances[index];
    if (in.blend >= 0 && blends[static_cast<std::size_t>(in.blend)].fade_to >= 0)
      fade(index, in, dt);
    for (std::uint32_t k = 0; k < in.layers; ++k) {
      Layer& l = layer(in, k);
      l.time += dt * l.speed;
    }
  }
  // Members [lo, hi) of a group with LOD (hi - lo <= kLodWindow): a whole cache block whose
  // lanes are all due and in one band runs from its cache; the other due members are pooled by
  // band (then instance) and run in blocks of up to kBlockLanes, from the records; the members
  // not due this step only move their times.
  void run_lod_window(Group& g, std::size_t lo, std::size_t hi, double dt, float* world,
                      ScratchData& s) {
    std::uint64_t pool[kLodWindow];  // band + 1 above, the instance below
    std::uint32_t pooled = 0;
    auto key = [&](std::uint32_t i) -> std::uint64_t {
      const InstanceLod* l = lod_if(i);
      return l == nullptr ? 0 : static_cast<std::uint64_t>(l->band + 1);
    };
    for (std::size_t at = lo; at < hi;) {
      const std::size_t block_begin = at / kBlockLanes * kBlockLanes;
      const std::size_t stop = std::min({block_begin + kBlockLanes, g.members.size(), hi});
      const std::uint32_t* m = g.members.data() + at;
      const auto n = static_cast<std::uint32_t>(stop - at);
      bool uniform = !g.cache.empty() && at == block_begin &&
                     stop == std::min(block_begin + kBlockLanes, g.members.size());
      for (std::uint32_t l = 0; uniform && l < n; ++l) {
        const InstanceLod* x = lod_if(m[l]);
        uniform = (x == nullptr || x->due()) && key(m[l]) == key(m[0]);
      }
      if (uniform) {
        for (std::uint32_t l = 0; l < n; ++l)
          if (m[l] < lods.size()) lods[m[l]].tick();
        const InstanceLod* first = lod_if(m[0]);
        run_block(g, m, n, dt, world, s,
                  g.block_cache(static_cast<std::uint32_t>(block_begin / kBlockLanes)),
                  first == nullptr ? nullptr : g.lod.band(first->band));
      } else {
        for (std::uint32_t l = 0; l < n; ++l) {
          InstanceLod* x = m[l] < lods.size() ? &lods[m[l]] : nullptr;
          const bool due = x == nullptr || x->due();
          if (x != nullptr) x->tick();
          if (due)
            pool[pooled++] = key(m[l]) << 32 | m[l];
          else
            skip_step(m[l], dt);
        }
      }
      at = stop;
    }
    std::sort(pool, pool + pooled);
    for (std::uint32_t p = 0; p < pooled;) {
      const std::uint64_t k = pool[p] >> 32;
      std::uint32_t ids[kBlockLanes];
      std::uint32_t n = 0;
      while (p < pooled && n < kBlockLanes && pool[p] >> 32 == k)
        ids[n++] = static_cast<std::uint32_t>(pool[p++]);
      run_block(g, ids, n, dt, world, s, nullptr, g.lod.band(static_cast<std::int32_t>(k) - 1));
    }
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
  d.palettes.prepare(instance.clip, d.options.palette_rest_frame, *d.kernels, "Crowd::add");
  const std::size_t floats =
      instance.clip->node_count() * world_floats_per_node(d.options.world_layout);
  // A removed instance's index whose room fits the matrices (the lowest), else a new one.
  const auto reuse = std::find_if(d.removed.begin(), d.removed.end(), [&](std::uint32_t i) {
    return d.instances[i].world_room >= floats;
  });
  const bool reused = reuse != d.removed.end();
  const auto index = reused ? *reuse : crowd::CrowdData::checked_u32(d.instances.size());
  if (!reused) {
    crowd::CrowdData::Instance fresh;
    fresh.world_at = d.world_floats;
    fresh.world_room = crowd::CrowdData::checked_u32(floats);
    d.world_floats += floats;
    d.instances.push_back(std::move(fresh));
    d.palettes.add(instance.clip);
  } else {
    d.removed.erase(reuse);
    d.palettes.set(index, instance.clip);
  }
  crowd::CrowdData::Instance& in = d.instances[index];
  const std::uint32_t group = d.group_of(c.layout);
  crowd::CrowdData::Group& g = d.groups[group];
  g.members.insert(std::lower_bound(g.members.begin(), g.members.end(), index), index);
  crowd::CrowdData::count_clip(g, in, c);
  in.group = group;
  in.layers = 1;
  in.jumped = false;
  in.cache_stale = false;  // a new lane's cache is zero (stale), a reused index's refilled below
  if (in.blend >= 0) {     // a reused index's: layer 0 as add() gives it, weight 1, no mask
    crowd::CrowdData::Blend& b = d.blend_of(in);
    b.weight[0] = b.fade_from[0] = 1;
    b.slot_mask[0] = nullptr;
    b.additive[0] = nullptr;
  }
  d.assign(in.base, {instance.clip, instance.start, instance.speed, instance.loop, 1, {}});
  // A reused index joins the group's members in the middle: the lanes after it move.
  d.update_cache(g, reused);
  d.blocks_dirty = true;
  return index;
}

void Crowd::remove(std::size_t instance) {
  crowd::CrowdData& d = *data_;
  crowd::CrowdData::Instance& in = d.live(instance, "Crowd::remove");
  crowd::CrowdData::Group& g = d.groups[in.group];
  g.members.erase(
      std::lower_bound(g.members.begin(), g.members.end(), static_cast<std::uint32_t>(instance)));
  crowd::CrowdData::uncount_clip(g, in);
  d.update_cache(g, true);  // the members after it moved up a lane
  d.blocks_dirty = true;
  in.base.clip.reset();  // its clips are released; its rooms wait for the next add()
  if (in.blend >= 0) {
    crowd::CrowdData::Blend& b = d.blend_of(in);
    for (auto& l : b.layers) l.clip.reset();
    b.slot_mask = {};
    b.additive = {};
    b.fade_to = -1;
  }
  in.layers = 0;
  if (instance < d.lods.size()) d.lods[instance] = {};  // the next add() here starts without LOD
  const auto i = static_cast<std::uint32_t>(instance);
  d.removed.insert(std::lower_bound(d.removed.begin(), d.removed.end(), i), i);
}

bool Crowd::removed(std::size_t instance) const {
  return data_->instances.at(instance).layers == 0;
}

std::size_t Crowd::size() const {
  return data_->instances.size();
}
std::size_t Crowd::world_floats() const {
  return data_->world_floats;
}
std::size_t Crowd::world_offset(std::size_t instance) const {
  return data_->live(instance, "Crowd::world_offset").world_at;
}
std::size_t Crowd::node_count(std::size_t instance) const {
  return data_->live(instance, "Crowd::node_count").base.clip->node_count();
}

namespace {

crowd::CrowdData::Instance& checked_layer(crowd::CrowdData& d, std::size_t instance,
                                          std::size_t layer, const char* call) {
  crowd::CrowdData::Instance& in = d.live(instance, call);
  if (layer >= in.layers)
    throw std::out_of_range(std::string(call) + ": instance " + std::to_string(instance) +
                            " has no layer " + std::to_string(layer));
  return in;
}

void check_weight(double weight, const char* call) {
  if (!(weight >= 0) || !std::isfinite(weight))
    throw std::invalid_argument(std::string(call) + ": a weight is finite and >= 0");
}

bool same_rig(const compiler::ClipData& a, const compiler::ClipData& b) {
  return crowd::CrowdData::same_rig(a.layout, b.layout);
}

}  // namespace

double Crowd::time(std::size_t instance) const {
  return data_->live(instance, "Crowd::time").base.time;
}
double Crowd::time(std::size_t instance, std::size_t layer) const {
  crowd::CrowdData& d = *data_;
  crowd::CrowdData::Instance& in = checked_layer(d, instance, layer, "Crowd::time");
  return d.layer(in, static_cast<std::uint32_t>(layer)).time;
}
void Crowd::seek(std::size_t instance, double time) {
  seek(instance, 0, time);
}
void Crowd::seek(std::size_t instance, std::size_t layer, double time) {
  crowd::CrowdData& d = *data_;
  crowd::CrowdData::Instance& in = checked_layer(d, instance, layer, "Crowd::seek");
  d.layer(in, static_cast<std::uint32_t>(layer)).time = time;
  in.jumped = true;
}
void Crowd::set_speed(std::size_t instance, double speed) {
  set_speed(instance, 0, speed);
}
void Crowd::set_speed(std::size_t instance, std::size_t layer, double speed) {
  crowd::CrowdData& d = *data_;
  crowd::CrowdData::Instance& in = checked_layer(d, instance, layer, "Crowd::set_speed");
  d.layer(in, static_cast<std::uint32_t>(layer)).speed = speed;
}

std::size_t Crowd::layer_count(std::size_t instance) const {
  return data_->live(instance, "Crowd::layer_count").layers;
}
double Crowd::weight(std::size_t instance, std::size_t layer) const {
  crowd::CrowdData& d = *data_;
  const crowd::CrowdData::Instance& in = checked_layer(d, instance, layer, "Crowd::weight");
  return in.blend < 0 ? 1.0 : d.blends[static_cast<std::size_t>(in.blend)].weight[layer];
}
void Crowd::set_weight(std::size_t instance, std::size_t layer, double weight) {
  check_weight(weight, "Crowd::set_weight");
  crowd::CrowdData& d = *data_;
  crowd::CrowdData::Blend& b = d.blend_of(checked_layer(d, instance, layer, "Crowd::set_weight"));
  b.weight[layer] = b.fade_from[layer] = weight;
  b.fade_to = -1;  // a weight set by hand ends a crossfade
}

void Crowd::set_layers(std::size_t instance, std::span<const CrowdLayer> layers) {
  crowd::CrowdData& d = *data_;
  crowd::CrowdData::Instance& in = d.live(instance, "Crowd::set_layers");
  if (layers.empty() || layers.size() > kMaxCrowdLayers)
    throw std::invalid_argument("Crowd::set_layers: 1 to " + std::to_string(kMaxCrowdLayers) +
                                " layers");
  if (layers.front().additive)
    throw std::invalid_argument("Crowd::set_layers: layer 0 cannot be additive");
  std::vector<std::shared_ptr<const std::vector<float>>> masks;
  std::vector<std::shared_ptr<const kernels::FloatBuffer>> additive;
  for (std::size_t k = 0; k < layers.size(); ++k) {
    const CrowdLayer& l = layers[k];
    if (!l.clip)
      throw std::invalid_argument("Crowd::set_layers: layer " + std::to_string(k) + " has no clip");
    const compiler::ClipData& c = compiler::ClipAccess::data(*l.clip);
    if (!same_rig(c, compiler::ClipAccess::data(*layers.front().clip)))
      throw std::invalid_argument("Crowd::set_layers: layer " + std::to_string(k) +
                                  " plays another rig than layer 0 (their layouts differ)");
    check_weight(l.weight, "Crowd::set_layers");
    masks.push_back(crowd::slot_mask(*c.layout, l.mask, "Crowd::set_layers"));
  }
  for (const CrowdLayer& l : layers)  // after every check: a layer's reference costs a block
    additive.push_back(d.references.of(l, *d.kernels, "Crowd::set_layers"));
  d.palettes.prepare(layers.front().clip, d.options.palette_rest_frame, *d.kernels,
                     "Crowd::set_layers");
  const CompiledClip& first = *layers.front().clip;
  const std::size_t floats = first.node_count() * world_floats_per_node(d.options.world_layout);
  if (floats > in.world_room) {  // a larger rig: new room at the end of the world span
    in.world_at = d.world_floats;
    in.world_room = crowd::CrowdData::checked_u32(floats);
    d.world_floats += floats;
  }
  const compiler::ClipData& first_data = compiler::ClipAccess::data(first);
  const std::uint32_t group = d.group_of(first_data.layout);
  crowd::CrowdData::uncount_clip(d.groups[in.group], in);
  crowd::CrowdData::count_clip(d.groups[group], in, first_data);
  for (std::size_t k = 0; k < layers.size(); ++k) {
    const auto kk = static_cast<std::uint32_t>(k);
    if (k > 0) d.blend_of(in);
    d.assign(d.layer(in, kk), layers[k]);
  }
  // One layer's weight and mask are kept too (weight() and a later crossfade read them); an
  // instance without a Blend has weight 1 and no mask, so that is all it may skip.
  if (layers.size() > 1 || in.blend >= 0 || layers.front().weight != 1 || masks.front()) {
    crowd::CrowdData::Blend& b = d.blend_of(in);
    for (std::size_t k = 0; k < layers.size(); ++k) {
      b.weight[k] = b.fade_from[k] = layers[k].weight;
      b.slot_mask[k] = std::move(masks[k]);
      b.additive[k] = std::move(additive[k]);
    }
    b.fade_to = -1;
  }
  in.layers = static_cast<std::uint8_t>(layers.size());
  in.jumped = true;
  in.cache_stale = true;
  d.palettes.set(instance, layers.front().clip);
  d.groups[group].blended = d.groups[group].blended || layers.size() > 1;
  if (group != in.group)
    d.move_to_group(static_cast<std::uint32_t>(instance), group);
  else
    d.update_cache(d.groups[group]);
  d.blocks_dirty = true;
  if (const crowd::InstanceLod* lod = d.lod_if(instance); lod != nullptr && lod->any())
    d.select_lod(instance);  // the band in the new rig
}

void Crowd::crossfade(std::size_t instance, CrowdLayer to, double duration) {
  crowd::CrowdData& d = *data_;
  crowd::CrowdData::Instance& in = d.live(instance, "Crowd::crossfade");
  if (!to.clip) throw std::invalid_argument("Crowd::crossfade: no clip");
  if (to.additive)
    throw std::invalid_argument("Crowd::crossfade: the target (layer 0 at the end) is additive");
  if (!(duration > 0)) {  // at once: the new clip alone
    to.weight = 1;
    set_layers(instance, {&to, 1});
    return;
  }
  if (!same_rig(compiler::ClipAccess::data(*to.clip), *in.base.data))
    throw std::invalid_argument(
        "Crowd::crossfade: the clip plays another rig than the instance (their layouts differ)");
  auto mask = crowd::slot_mask(*in.base.data->layout, to.mask, "Crowd::crossfade");
  // The clip becomes layer 0 when the crossfade ends: its rest pose then serves the palettes.
  d.palettes.prepare(to.clip, d.options.palette_rest_frame, *d.kernels, "Crowd::crossfade");
  crowd::CrowdData::Blend& b = d.blend_of(in);
  if (in.layers == kMaxCrowdLayers) {  // full: the layer of least weight (the last on a tie) goes
    std::uint32_t least = 0;
    for (std::uint32_t k = 1; k < in.layers; ++k)
      if (b.weight[k] <= b.weight[least]) least = k;
    d.swap_layers(in, least, in.layers - 1u);
    if (least == 0) d.palettes.set(instance, in.base.clip);
    --in.layers;
  }
  for (std::uint32_t k = 0; k < in.layers; ++k) b.fade_from[k] = b.weight[k];
  const std::uint32_t k = in.layers;
  d.assign(d.layer(in, k), to);
  b.weight[k] = b.fade_from[k] = 0;
  b.slot_mask[k] = std::move(mask);
  b.additive[k] = nullptr;
  b.fade_to = static_cast<std::int32_t>(k);
  b.fade_duration = duration;
  b.fade_elapsed = 0;
  ++in.layers;
  if (b.additive[0]) {  // the drop above left an additive layer first: the target takes its place
    d.swap_layers(in, 0, k);
    b.fade_to = 0;
    d.palettes.set(instance, in.base.clip);
  }
  crowd::CrowdData::Group& g = d.groups[in.group];
  if (!g.blended) {
    g.blended = true;
    d.blocks_dirty = true;
  }
}

std::size_t Crowd::state_bytes() const {
  std::size_t cache = 0;
  for (const auto& g : data_->groups) cache += g.cache.size() * sizeof(float) + g.lod.bytes();
  return data_->cursors.size() * sizeof(std::int32_t) +
         data_->instances.size() * sizeof(crowd::CrowdData::Instance) +
         data_->blends.size() * sizeof(crowd::CrowdData::Blend) +
         data_->ranges.size() * sizeof(ClipRange) + cache + data_->palettes.bytes() +
         data_->references.bytes() + data_->lods.size() * sizeof(crowd::InstanceLod);
}

CrowdScratch Crowd::make_scratch() const {
  CrowdScratch s;
  for (const auto& g : data_->groups) crowd::ScratchAccess::data(s).ensure(*g.layout, g.blended);
  return s;
}

void Crowd::set_camera_distance(std::size_t instance, double distance) {
  crowd::CrowdData& d = *data_;
  (void)d.instances.at(instance);
  crowd::InstanceLod& lod = d.lod_of(instance);
  lod.distance = distance;
  lod.has_distance = true;
  d.select_lod(instance);
}
void Crowd::clear_camera_distance(std::size_t instance) {
  crowd::CrowdData& d = *data_;
  (void)d.instances.at(instance);
  if (d.lod_if(instance) == nullptr) return;
  crowd::InstanceLod& lod = d.lod_of(instance);
  lod.has_distance = false;
  lod.distance = std::numeric_limits<double>::quiet_NaN();
  d.select_lod(instance);
}
std::size_t Crowd::active_node_count(std::size_t instance) const {
  const crowd::CrowdData& d = *data_;
  const crowd::CrowdData::Instance& in = d.instances.at(instance);
  const crowd::InstanceLod* lod = d.lod_if(instance);
  const compiler::ReducedLayout* band =
      lod == nullptr ? nullptr : d.groups[in.group].lod.band(lod->band);
  return band != nullptr ? band->active_nodes : in.base.clip->node_count();
}
void Crowd::set_update_interval(std::size_t instance, std::uint32_t interval) {
  crowd::CrowdData& d = *data_;
  (void)d.instances.at(instance);
  if (interval == 0)
    throw std::invalid_argument("Crowd::set_update_interval: an interval is at least 1");
  crowd::InstanceLod& lod = d.lod_of(instance);
  lod.interval = interval;
  lod.countdown = d.phases.next(interval);
  d.select_lod(instance);
}
std::uint32_t Crowd::update_interval(std::size_t instance) const {
  (void)data_->instances.at(instance);
  const crowd::InstanceLod* lod = data_->lod_if(instance);
  return lod == nullptr ? 1 : lod->interval;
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
    if (g.lod.on) {  // level of detail: window by window
      while (at < hi) {
        const std::size_t stop = std::min(hi, (at / crowd::kLodWindow + 1) * crowd::kLodWindow);
        d.run_lod_window(g, at, stop, dt, world.data(), crowd::ScratchAccess::data(scratch));
        at = stop;
      }
      continue;
    }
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
      if (b >= d.blocks.size()) {  // a window of a group with level of detail
        const auto& w = d.lod_windows[b - d.blocks.size()];
        d.run_lod_window(d.groups[w.group], w.begin, w.end, dt, world.data(), s);
        continue;
      }
      const auto& blk = d.blocks[b];
      crowd::CrowdData::Group& g = d.groups[blk.group];
      d.run_block(g, d.block_members.data() + blk.begin, blk.count, dt, world.data(), s,
                  blk.cache_block < 0 ? nullptr
                                      : g.block_cache(static_cast<std::uint32_t>(blk.cache_block)));
    }
  };
  const tbb::blocked_range<std::size_t> range(0, d.blocks.size() + d.lod_windows.size(), 1);
  if (d.arena)
    d.arena->execute([&] { tbb::parallel_for(range, body); });
  else
    tbb::parallel_for(range, body);
}

}  // namespace niff2
