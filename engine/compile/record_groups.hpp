// Step 6b of compile: one class's records, written track by track (RecordWriter), laid out in
// record groups (clip_data.hpp, TrackSpan): consecutive tracks whose records have the same
// bounds share one run of `start` and have their records interleaved in playback order.
//
// Invariant: every track's records are the floats RecordWriter wrote, in the same order; only
// their offsets change (a key record's bounds move to the group's key_bounds, which its tracks
// share). Tracks that shared records (one AnimGroup on several nodes) still do.
#pragma once

#include <vector>

#include "compile/clip_data.hpp"
#include "compile/record_writer.hpp"

namespace niff2::compiler {

// The table of class c from `records` (track after track) and each track's [first, last] in it.
TrackTable group_records(TrackClass c, const std::vector<float>& records,
                         const std::vector<TrackRange>& tracks);

}  // namespace niff2::compiler
