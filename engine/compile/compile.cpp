// Scene → CompiledClip (docs/fast-engine.md, docs/data-layout.md "Compiled clips"): the pipeline.
//
// Invariant: the clip evaluates what reference::evaluate evaluates, within SEMANTICS §7. Each
// node's local-transform inputs (local_spec) become tracks of segment records, one cubic per key
// segment in local time (record_writer, split where segment_conditioning asks), laid out so that
// each run of slots with the same inputs is fed by one section of consecutive tracks (slots,
// roles, sections); the hierarchy schedule and IK wiring follow the Scene's levels (schedule).
#include <memory>
#include <new>
#include <utility>

#include "compile/clip_data.hpp"
#include "compile/compile_steps.hpp"
#include "compile/lod_layout.hpp"
#include "niff2/engine.hpp"

namespace niff2 {

namespace compiler {

std::size_t Layout::bytes() const {
  return sizeof(Layout) + sections.size() * sizeof(Section) +
         rotations.size() * sizeof(RotationRun) + batched.size() * sizeof(BatchedNode) +
         special.size() * sizeof(SpecialNode) + chains.size() * sizeof(ChainLayout) +
         levels.size() * sizeof(Level) + slot_linear_is_q.size() +
         lod.bounds.size() * sizeof(double) + lod.active.size() + lod.full.size();
}

ClipData* ClipData::make(ClipArena* arena) {
  void* const room = arena != nullptr ? arena->take(sizeof(ClipData)) : nullptr;
  if (room == nullptr) return new ClipData();
  auto* const data = ::new (room) ClipData();
  data->home_.arena = arena;
  arena->ref();
  return data;
}

void ClipData::operator delete(ClipData* p, std::destroying_delete_t) noexcept {
  ClipArena* const home = p->home_.arena;
  p->~ClipData();
  if (home != nullptr)
    home->unref();  // the arena goes with its last reference (its arrays' are gone now)
  else
    ::operator delete(p);
}

namespace {

std::unique_ptr<ClipData> compile_clip(const Scene& scene, const CompileOptions& options) {
  auto data = std::make_unique<ClipData>();
  Layout layout;
  const std::size_t key_record_bytes = scene_key_record_bytes(scene);
  // Splitting may add one record per 32 bytes of key records (a key is 16 to 56), plus 256.
  SplitBudget budget;
  budget.extra_records = 256 + key_record_bytes / 32;

  const SlotAssignment slots = assign_slots(scene, layout);
  build_sections(scene, slots, options.records, budget, layout, *data);
  build_rotations(slots, layout);
  build_schedule(scene, slots, layout);
  build_chains(scene, slots, layout, *data);
  mark_unread_states(layout);
  layout.lod = lod_table(scene);
  for (std::size_t f = 0; f < scene.file_count(); ++f)
    data->ranges.push_back(clip_range(scene.file(f)));
  data->stats = clip_stats(layout, *data, key_record_bytes, budget);
  data->layout = std::make_shared<const Layout>(std::move(layout));
  return data;
}

}  // namespace
}  // namespace compiler

CompiledClip::CompiledClip(std::unique_ptr<compiler::ClipData> data) : data_(std::move(data)) {}
CompiledClip::~CompiledClip() = default;

std::size_t CompiledClip::node_count() const {
  return data_->layout->node_count;
}
std::size_t CompiledClip::file_count() const {
  return data_->layout->file_count;
}
ClipRange CompiledClip::range(std::size_t file) const {
  return data_->ranges.at(file);
}
const ClipStats& CompiledClip::stats() const {
  return data_->stats;
}

std::shared_ptr<const CompiledClip> compile(const Scene& scene, const CompileOptions& options) {
  return std::shared_ptr<const CompiledClip>(
      new CompiledClip(compiler::compile_clip(scene, options)));
}
std::shared_ptr<const CompiledClip> compile(const Scene& scene) {
  return compile(scene, CompileOptions{});
}

}  // namespace niff2
