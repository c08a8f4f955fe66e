// The arguments of the crowd layer's kernels (docs/fast-engine.md): track sections with segment
// cursors (every lane, transposed into the block), the batched hierarchy step and the special
// nodes. Their bodies are in crowd_bodies.hpp and special_nodes.hpp, instantiated once per ISA in
// the table of engine/simd/ (simd/implementation.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include "compile/clip_data.hpp"

namespace niff2::crowd {

// The compiled clip's types (engine/compile, namespace niff2::compiler: Layout, tracks, records,
// kBlockLanes) are the words this folder is written in.
using namespace niff2::compiler;

// What a lane's last search in one section call found. The tracks of a record group share
// their records' bounds and the lane's time is the same for every track of a section, so the
// group's next stale track is at the same record index: `rel` (index · step) from its first
// record, found without reading a record. times = -1: nothing yet.
struct SearchMemo {
  std::int32_t times = -1;  // TrackSpan::times of the group
  std::int32_t rel = 0;     // the record found, as an offset from the track's first record (a key
                            // class: its index, seek_key)
};

// The segment record (as a float offset) of track `span` valid at time t (lo <= t < hi; t finite
// and within ±1e30), for a lane whose current segment, [lo, hi) at offset `at`, no longer holds
// t (a cursor's record, or a segment cache's entry; lo = hi = 0: nothing cached yet). The
// group's answer if another of its tracks found it (memo), else the next record when t passed
// hi (forward playback reads only that record's hi), else a search: forward playback costs O(1)
// amortised and a jump O(log keys) once per record group and lane. Baseline code, called by
// every ISA's section kernels.
std::int32_t seek_segment(const float* records, const float* start, const TrackSpan& span,
                          std::int32_t at, float lo, float hi, float t, SearchMemo& memo);

// The same for a key class, whose cursor is a record index and whose bounds are the group's
// (TrackTable::key_bounds): the index of the record valid at t, memo.rel an index too.
std::int32_t seek_key(const float* key_bounds, const float* start, const TrackSpan& span,
                      std::int32_t at, float lo, float hi, float t, SearchMemo& memo);

// One section (Section in clip_data.hpp) for every lane of a block: track by track, each lane's
// values, transposed into the block's input planes block[(q * padded_slots + slot) * 16 + l].
struct SectionLane {
  const float* records = nullptr;     // the class's record table of the lane's clip
  const float* start = nullptr;       // TrackTable::start of that table
  const float* key_bounds = nullptr;  // TrackTable::key_bounds (key classes)
  const float* quant = nullptr;       // TrackTable::quant at the section's first track (quantised)
  const TrackSpan* span = nullptr;    // per track (offset by the section's track_begin)
  std::int32_t* cursor = nullptr;     // per track, updated in place (key classes: record index)
  float t = 0;                        // the section's file time (finite, within ±1e30)
};

struct SectionArgs {
  std::uint32_t count = 0;  // tracks (one per slot)
  std::uint32_t lanes = 0;  // lanes in use (1..kBlockLanes); the rest repeat lane 0
  const SectionLane* lane = nullptr;
  float* block = nullptr;        // block input plane 0 at the section's first slot
  std::size_t plane_stride = 0;  // floats from one input plane to the next
  std::uint8_t plane = 0;        // Section::plane
  // cached_section only: the block's segment cache at the section's first track, in two parts,
  // so that the check of every track (bounds) and the evaluation (values) each read one
  // contiguous stream: bounds [track][kBoundFields][lane] (the lane's segment's lo, hi and its
  // record's offset as int32 bits), values [track][value_fields][lane] (its k and coefficients).
  // Lanes from `lanes` on are neither read for a refresh nor written (their values come out 0).
  float* bounds = nullptr;
  float* values = nullptr;
  const float* times = nullptr;  // kBlockLanes sample times (SectionLane::t of each lane)
};

inline constexpr int kBoundLo = 0, kBoundHi = 1, kBoundAt = 2, kBoundFields = 3;
inline constexpr int kValueKey = 0, kValueCoef = 1;  // value field f = record field kRecordKey + f
// A cached segment's k and coefficients: a cubic record's from kRecordKey on, or the cubic a key
// record builds (key classes).
constexpr int value_fields(TrackClass c) {
  return 1 + (class_cubic(c) ? 4 : 1) * class_components(c);
}

// A run of batched hierarchy steps (§3) over every lane of the block.
struct HierarchyArgs {
  const BatchedNode* nodes = nullptr;
  std::size_t count = 0;
  std::uint32_t plane_slots = 0;    // slots from one block plane to the next
  std::uint32_t constant_slot = 0;  // holds t = 0, scale = 1 and R = I in every lane
  const float* in = nullptr;        // input planes [q][slot][lane]
  const float* rot = nullptr;       // rotation planes [r][slot][lane]
  float* state = nullptr;           // [slot][kStateFloats][lane]
  float* const* world = nullptr;    // kBlockLanes pointers: each lane's first world matrix
  bool stream = false;              // non-temporal stores (every world pointer 64-byte aligned)
  bool rows = false;  // 3×4 row-major matrices (WorldLayout::kRowMajor3x4), else 4×4
  bool kappa = true;  // keep κ (Layout::needs_kappa)
};

// One special node (SpecialNode) for every lane of a block, in double precision
// (special_nodes.hpp).
struct SpecialArgs {
  const SpecialNode* node = nullptr;
  const Layout* layout = nullptr;
  std::uint32_t lanes = 0;  // lanes in use; the kernel may also compute up to a vector's width
  std::uint32_t plane_slots = 0;  // slots from one block plane to the next
  const float* in = nullptr;
  const float* rot = nullptr;
  float* state = nullptr;
  float* const* world = nullptr;                     // kBlockLanes pointers
  const ChainParams* const* chain_params = nullptr;  // kBlockLanes: each lane's clip's chains
  double* chain_scratch = nullptr;  // chains × detail::kChainDoubles × kBlockLanes
  bool rows = false;                // 3×4 row-major matrices, else 4×4 column-major
  bool kappa = true;                // keep κ (Layout::needs_kappa)
};

// Skinning palettes (EvaluatorOptions::palette_rest_frame) of one lane: P = W · B for each of
// `nodes` nodes, W the lane's 3×4 row-major matrices (the block's staging), B its clip's inverse
// rest matrices (crowd/palette.hpp: 3×4 row-major, 16 nodes at a time component by component),
// written as 4×4 column-major matrices (non-temporal stores when `stream`: `out` 64-byte aligned)
// or 3×4 row-major ones (ordinary stores; `out` may be `world` itself). Each entry is
//   P[r][c] = (W[r][0]·B[0][c] + W[r][1]·B[1][c]) + W[r][2]·B[2][c]   (+ W[r][3] for c = 3),
// B's fourth row being 0 0 0 1; P's fourth row is written as 0 0 0 1.
// Nodes of one group of the inverse rest matrices: component q of node n at
// rest_inverse[(n / 16 · 12 + q) · 16 + n % 16], so that a vector of any width that divides 16
// loads one component of its nodes in one load.
inline constexpr std::size_t kPaletteGroup = 16;
struct PaletteArgs {
  const float* world = nullptr;
  const float* rest_inverse = nullptr;
  float* out = nullptr;
  std::uint32_t nodes = 0;
  bool rows = false;    // 3×4 row-major out, else 4×4 column-major
  bool stream = false;  // 4×4 only
  // Level of detail: one flag a node, 1 where a palette is written (the others' `out` is left
  // as it is), or nullptr: every node.
  const std::uint8_t* written = nullptr;
};

}  // namespace niff2::crowd
