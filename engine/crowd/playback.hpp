// Block evaluation: up to kBlockLanes instances whose clips share one Layout, evaluated together
// (docs/fast-engine.md). Used by Evaluator (one lane) and Crowd (16 lanes a block).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "compile/clip_data.hpp"
#include "crowd/crowd_kernels.hpp"
#include "crowd/special_block.hpp"
#include "kernels/kernels.hpp"
#include "simd/implementation.hpp"

namespace niff2::crowd {

// The most layers (clips blended, docs/blending.md) an instance plays at once.
inline constexpr std::uint32_t kMaxLayers = kernels::kMaxBlendLayers;

// One clip of a lane: where its tracks are read.
struct TrackJob {
  const ClipData* clip = nullptr;
  std::int32_t* cursors = nullptr;     // Layout::total_tracks() cursors, class by class
  const double* file_times = nullptr;  // the lane's sample time of each file (already wrapped)
};

// What a block needs besides the layout, per lane: its clip, or the clips it blends.
struct LaneJob {
  TrackJob layer[kMaxLayers];  // layer 0 (read through the block's segment cache, if any), ...
  std::uint32_t layers = 1;    // in use; 2 or more: blended
  // Per layer, its weight w and its mask (one weight a slot, Layout order), or nullptr (1).
  float weight[kMaxLayers] = {1, 0, 0, 0};
  const float* slot_mask[kMaxLayers] = {};
  // Per layer, its additive reference (additive_reference()), or nullptr: the layer blends.
  const float* additive_ref[kMaxLayers] = {};
  float* world = nullptr;  // node_count() matrices
  // Its clip's inverse rest matrices (crowd/palette.hpp): the block writes skinning palettes
  // W · W(rest)⁻¹ instead of world matrices. Every lane of a block has them, or none.
  const float* rest_inverse = nullptr;
};

// Slots from one block plane to the next: one more than the layout's padded slots, so that planes
// are an odd number of 64-byte lines apart. With a power of two (64 slots = 4 KiB) a plane's
// loads alias the previous planes' stores in the low 12 address bits and wait for them.
constexpr std::uint32_t plane_slots(std::uint32_t padded_slots) {
  return padded_slots + 1;
}

// Per-thread buffers of one block, sized for the largest layout they have served.
struct ScratchData {
  std::uint32_t padded_slots = 0;
  std::uint32_t nodes = 0;
  std::uint32_t chains = 0;
  std::uint32_t files = 0;
  kernels::FloatBuffer block_in;     // kInputPlanes × plane_slots(padded_slots) × kBlockLanes
  kernels::FloatBuffer rot;          // kRotationPlanes × plane_slots(padded_slots) × kBlockLanes
  kernels::FloatBuffer state;        // (padded_slots + 1) × kStateFloats × kBlockLanes
  kernels::FloatBuffer dummy_world;  // where padding lanes write
  // 3×4 matrices of every lane (kBlockLanes × staged_floats(nodes)), written out to the lanes'
  // spans with streaming stores after the block (WorldWrite: stream and kRowMajor3x4), or read by
  // the palette post-pass (LaneJob::rest_inverse).
  kernels::FloatBuffer staging;
  std::vector<double> chain_scratch;  // chains × detail::kChainDoubles × kBlockLanes
  std::vector<double> file_times;     // kMaxLayers × kBlockLanes × files (Crowd's times)
  kernels::FloatBuffer lane_times;    // files × kBlockLanes sample times (cached sections)
  // Blending (docs/blending.md): the inputs and rotations of layers 1.. (layer 0's are block_in
  // and rot) and the weight of every layer at every slot and lane (kernels::BlendArgs). Sized
  // on the first blended block.
  kernels::FloatBuffer layer_in;    // kMaxLayers - 1 times block_in
  kernels::FloatBuffer layer_rot;   // kMaxLayers - 1 times rot
  kernels::FloatBuffer weights;     // 2 × kMaxLayers planes of padded_slots × kBlockLanes (W, A)
  kernels::FloatBuffer references;  // kMaxLayers - 1 times kReferenceValues planes (additive)
  bool blend_buffers = false;       // the four above are sized (ensure(layout, true) was called)

  // Grows the buffers for a layout (allocates only when they are too small); `blending`: the
  // blend buffers too.
  void ensure(const Layout& layout, bool blending = false);
  bool fits(const Layout& layout, bool blending = false) const;
  std::size_t bytes() const;
};

// A CrowdScratch's buffers, which the public class keeps private: the crowd reaches them here.
struct ScratchAccess {
  static ScratchData& data(CrowdScratch& scratch) { return *scratch.data_; }
};

// An additive layer's reference (docs/blending.md rule 7): its clip's local values at the
// reference times, lane 0 of the planes a block evaluates there, kReferenceValues planes of
// Layout::slot_count floats: t (3), s (3), R (9, column-major).
inline constexpr int kReferenceValues = 15;
kernels::FloatBuffer additive_reference(const ClipData& clip, const double* file_times,
                                        const simd::Implementation& kernels);

// Sets a clip's cursors to each track's first record.
void reset_cursors(const ClipData& clip, std::int32_t* cursors);

// Floats of one block's segment cache (simd::Implementation::cached_section) for a layout: the
// bounds of every track (kBoundFields × kBlockLanes a track), then the values of every track
// (value_fields × kBlockLanes), class after class like the cursors in both parts.
// A zero-filled cache is valid: every lane's segments are then stale (lo = hi = 0).
std::size_t segment_cache_floats(const Layout& layout);

// Floats of one lane's staged 3×4 matrices (ScratchData::staging), whole 64-byte lines.
constexpr std::size_t staged_floats(std::uint32_t nodes) {
  return (static_cast<std::size_t>(nodes) * 12 + 15) / 16 * 16;
}

// How a block writes its world matrices.
struct WorldWrite {
  // Non-temporal stores (every lane's world pointer must then be 64-byte aligned for 4×4, 16-byte
  // for 3×4). 3×4 matrices (48 bytes, not a line each) are staged in the scratch and streamed out
  // lane by lane, so that each cache line is written whole.
  bool stream = false;
  WorldLayout layout = WorldLayout::kColumnMajor4x4;
  // Level of detail (docs/lod.md): one flag a node, 1 where the block writes its matrix (the
  // layout's active nodes; the others are left as they are), or nullptr: every node.
  const std::uint8_t* written = nullptr;
};

// Evaluates lanes [0, n) (1 <= n <= kBlockLanes) of one block. Every lane's clip has `layout`.
// Allocation-free when scratch.fits(layout).
// `cache`: the block's segment cache (segment_cache_floats, 64-byte aligned), kept from one call
// to the next for the same lanes: the tracks are then read from it instead of the records
// (bitwise the same values). nullptr: from the records, through the cursors.
void evaluate_block(const Layout& layout, const LaneJob* lanes, std::uint32_t n,
                    ScratchData& scratch, const simd::Implementation& kernels,
                    WorldWrite write = {}, float* cache = nullptr);

// The float a track is sampled at for time t: the largest float <= t (so the segment chosen is
// the one the double-precision rules choose for t, §1), with NaN and -inf to -1e30 and +inf to
// 1e30 (every key lies between).
float sample_time(double t);

}  // namespace niff2::crowd
