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

#include "crowd/playback.hpp"
#include "niff2/engine.hpp"

namespace niff2 {

namespace engine {

struct CrowdData {
  EngineOptions options;
  Kernels kernels;

  struct Instance {
    std::shared_ptr<const CompiledClip> clip;
    double time = 0;
    double speed = 1;
    LoopMode loop = LoopMode::kClamp;
    std::uint32_t group = 0;
    std::size_t cursor_at = 0;
    std::size_t world_at = 0;
  };
  std::vector<Instance> instances;
  std::vector<std::int32_t> cursors;
  std::size_t world_floats = 0;

  // Instances whose clips have equal layouts, by index (ascending).
  struct Group {
    std::shared_ptr<const Layout> layout;
    std::vector<std::uint32_t> members;
  };
  std::vector<Group> groups;
  // The blocks advance() runs: up to kBlockLanes instances of one group, grouped by clip so that
  // consecutive blocks read the same clip's records (they then stay in L2). Rebuilt by the
  // first advance() after an add().
  struct BlockRef {
    std::uint32_t group = 0;
    std::uint32_t begin = 0;  // into block_members
    std::uint32_t count = 0;
  };
  std::vector<BlockRef> blocks;
  std::vector<std::uint32_t> block_members;
  bool blocks_dirty = false;

  void rebuild_blocks() {
    blocks.clear();
    block_members.clear();
    for (std::uint32_t g = 0; g < groups.size(); ++g) {
      std::vector<std::uint32_t> m = groups[g].members;
      std::stable_sort(m.begin(), m.end(), [&](std::uint32_t a, std::uint32_t b) {
        return instances[a].clip.get() < instances[b].clip.get();
      });
      for (std::size_t i = 0; i < m.size(); i += kBlockLanes) {
        const auto n = static_cast<std::uint32_t>(std::min<std::size_t>(kBlockLanes, m.size() - i));
        blocks.push_back({g, static_cast<std::uint32_t>(block_members.size() + i), n});
      }
      block_members.insert(block_members.end(), m.begin(), m.end());
    }
    blocks_dirty = false;
  }

  tbb::enumerable_thread_specific<ScratchData> scratch;
  std::unique_ptr<tbb::task_arena> arena;

  // Advances and evaluates `n` members of group g starting at members[begin].
  // Streaming stores for this call's world span (EngineOptions::world_stores).
  bool stream(const float* world) const {
    if (kernels.crowd->isa == kernels::Isa::kScalar) return false;
    if ((reinterpret_cast<std::uintptr_t>(world) & 63u) != 0) return false;
    switch (options.world_stores) {
      case EngineOptions::WorldStores::kCached:
        return false;
      case EngineOptions::WorldStores::kStreaming:
        return true;
      case EngineOptions::WorldStores::kAuto:
      default:
        return world_floats * sizeof(float) > (2u << 20);
    }
  }

  void run_block(const Group& g, const std::uint32_t* members, std::uint32_t n, double dt,
                 float* world, ScratchData& s) {
    s.ensure(*g.layout);
    LaneJob jobs[kBlockLanes];
    for (std::uint32_t l = 0; l < n; ++l) {
      Instance& in = instances[members[l]];
      in.time += dt * in.speed;
      double* ft = s.file_times.data() + static_cast<std::size_t>(l) * s.files;
      for (std::uint32_t f = 0; f < g.layout->file_count; ++f)
        ft[f] = in.loop == LoopMode::kLoop ? wrap_time(in.time, in.clip->range(f)) : in.time;
      jobs[l].clip = &in.clip->data();
      jobs[l].cursors = cursors.data() + in.cursor_at;
      jobs[l].file_times = ft;
      jobs[l].world = world + in.world_at;
    }
    evaluate_block(*g.layout, jobs, n, s, kernels, stream(world));
  }
};

}  // namespace engine

CrowdScratch::CrowdScratch() : data_(std::make_unique<engine::ScratchData>()) {}
CrowdScratch::~CrowdScratch() = default;
CrowdScratch::CrowdScratch(CrowdScratch&&) noexcept = default;
CrowdScratch& CrowdScratch::operator=(CrowdScratch&&) noexcept = default;
std::size_t CrowdScratch::bytes() const {
  return data_->bytes();
}

Crowd::Crowd(EngineOptions options) : data_(std::make_unique<engine::CrowdData>()) {
  data_->kernels = engine::select_kernels(options.isa);
  if (options.max_threads > 0)
    data_->arena = std::make_unique<tbb::task_arena>(options.max_threads);
  data_->options = std::move(options);
}
Crowd::~Crowd() = default;
Crowd::Crowd(Crowd&&) noexcept = default;
Crowd& Crowd::operator=(Crowd&&) noexcept = default;

std::size_t Crowd::add(CrowdInstance instance) {
  if (!instance.clip) throw std::invalid_argument("Crowd::add: no clip");
  engine::CrowdData& d = *data_;
  const engine::ClipData& c = instance.clip->data();
  std::uint32_t group = 0;
  while (group < d.groups.size() && d.groups[group].layout != c.layout &&
         !(*d.groups[group].layout == *c.layout))
    ++group;
  if (group == d.groups.size()) d.groups.push_back({c.layout, {}});
  const auto index = static_cast<std::uint32_t>(d.instances.size());
  d.groups[group].members.push_back(index);
  d.blocks_dirty = true;

  engine::CrowdData::Instance in;
  in.time = instance.start;
  in.speed = instance.speed;
  in.loop = instance.loop;
  in.group = group;
  in.cursor_at = d.cursors.size();
  in.world_at = d.world_floats;
  d.cursors.resize(d.cursors.size() + c.layout->total_tracks());
  engine::reset_cursors(c, d.cursors.data() + in.cursor_at);
  d.world_floats += instance.clip->node_count() * 16;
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
  data_->instances.at(instance).time = time;
}
void Crowd::set_speed(std::size_t instance, double speed) {
  data_->instances.at(instance).speed = speed;
}

std::size_t Crowd::state_bytes() const {
  return data_->cursors.size() * sizeof(std::int32_t) +
         data_->instances.size() * sizeof(engine::CrowdData::Instance);
}

CrowdScratch Crowd::make_scratch() const {
  CrowdScratch s;
  for (const auto& g : data_->groups) s.data().ensure(*g.layout);
  return s;
}

void Crowd::advance_range(double dt, std::size_t begin, std::size_t end, std::span<float> world,
                          CrowdScratch& scratch) {
  engine::CrowdData& d = *data_;
  if (begin > end || end > d.instances.size())
    throw std::out_of_range("Crowd::advance_range: bad instance range");
  if (world.size() < d.world_floats)
    throw std::invalid_argument("Crowd::advance_range: world span too small");
  for (const auto& g : d.groups) {
    const auto lo = std::lower_bound(g.members.begin(), g.members.end(), begin);
    const auto hi = std::lower_bound(lo, g.members.end(), end);
    for (auto it = lo; it < hi; it += std::min<std::ptrdiff_t>(hi - it, engine::kBlockLanes)) {
      const auto n =
          static_cast<std::uint32_t>(std::min<std::ptrdiff_t>(hi - it, engine::kBlockLanes));
      d.run_block(g, &*it, n, dt, world.data(), scratch.data());
    }
  }
}

void Crowd::advance(double dt, std::span<float> world) {
  engine::CrowdData& d = *data_;
  if (world.size() < d.world_floats)
    throw std::invalid_argument("Crowd::advance: world span too small");
  if (d.blocks_dirty) d.rebuild_blocks();
  auto body = [&d, dt, &world](const tbb::blocked_range<std::size_t>& r) {
    engine::ScratchData& s = d.scratch.local();
    for (std::size_t b = r.begin(); b != r.end(); ++b) {
      const auto& blk = d.blocks[b];
      d.run_block(d.groups[blk.group], d.block_members.data() + blk.begin, blk.count, dt,
                  world.data(), s);
    }
  };
  const tbb::blocked_range<std::size_t> range(0, d.blocks.size(), 1);
  if (d.arena)
    d.arena->execute([&] { tbb::parallel_for(range, body); });
  else
    tbb::parallel_for(range, body);
}

}  // namespace niff2
