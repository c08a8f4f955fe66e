// Step 5 of compile under RecordForm::kQuantisedKeys: which key-record tracks are stored
// quantised, and their quantised keys (clip_data.hpp, "Quantised key records").
//
// Invariant: a track is quantised only if the scene with its keys replaced by what the engine
// decodes (values on a 24-bit grid, differentials on a 16-bit one, each the track's own per
// component) stays within half of SEMANTICS §7's tolerance of the exact scene at every node, by
// the reference evaluator at error_sample_frames (world_error.hpp: the key frames and the
// thirds between, thinned beyond kQuantisationFrames), and its decoded keys keep
// the float cubic's rounding within the other half (keys_representable with share 1/2); and
// each segment's own bound of what its key errors move it (quantisation_within) stays within a
// quarter of each component's tolerance at every time, sampled or not. The
// choice is made in world space, as ACL makes it: an angle's error is judged by what it moves
// at the end of the chain, a translation's by the scales above it.
#pragma once

#include <array>
#include <cstdint>
#include <set>
#include <utility>
#include <vector>

#include "compile/compile_steps.hpp"
#include "compile/record_writer.hpp"
#include "compile/roles.hpp"

namespace niff2::compiler {

// A track's keys on its grids.
struct QuantisedKeys {
  std::vector<float> grids;          // [base[m], step[m], dstep[m]] (TrackTable::quant)
  std::vector<std::uint32_t> index;  // key i, component c at i · m + c: the value's grid index
  std::vector<std::int16_t> diff;    // the same for the differential
  std::vector<Component> decoded;    // the keys as the engine decodes them (types kept)
};

// Each component's grids from its keys: base = the least value, step = the range over
// 2^24 − 1, dstep = the largest |differential| over 2^15 − 1 (0 when there is nothing to
// span: every index then 0 and the decoded value exact); each key on the nearest grid point.
QuantisedKeys quantise_keys(const std::vector<Component>& components);

// Where the error budget is split: the quantisation may take this share of §7's tolerance at
// any node, the float cubic's rounding the rest.
inline constexpr double kQuantisationShare = 0.5;
// Frames at which the world error is measured (error_sample_frames' limit).
inline constexpr std::size_t kQuantisationFrames = 2048;

// A written track: its AnimGroup and role (sections.cpp writes one track per pair).
using TrackId = std::pair<const void*, int>;

// The tracks to quantise among those of the roles with key_roles[r] (whose tracks are all key
// records), per the invariant above: every candidate quantised at once, then, while some node
// is over its share, the candidates of that node and of every node it depends on (its
// ancestors, constraint and IK targets, the other nodes of its IK chain) put back exact, with
// every candidate sharing a key vector with them, and measured again. Scalar tracks and the
// absent Euler axes' constant tracks are never candidates.
std::set<TrackId> choose_quantised(const Scene& scene, const SlotAssignment& slots,
                                   const std::array<bool, kRoleCount>& key_roles);

}  // namespace niff2::compiler
