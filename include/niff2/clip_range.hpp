// A file's clip range and looped time (docs/evaluation-rules.md §7), shared by the reference
// evaluator (reference.hpp) and the fast engine (engine.hpp), so that neither header needs the
// other.
#pragma once

#include "niff2/file.hpp"

#include "niff2/export.hpp"  // NIFF2_API: exported from a shared niff2 (docs/packaging.md)

namespace niff2 {

// §7: a file's clip range [start, end] in frames.
struct NIFF2_API ClipRange {
  double start = 0;
  double end = 0;
  friend bool operator==(const ClipRange&, const ClipRange&) = default;
};
// [min key, max key] over every key array of every AnimGroup (absent and Joint channels
// included), every NIFF 1.0 KEY record, and frames 0 … anim_num−1 of every FULL group;
// [0, 0] when there is none.
NIFF2_API ClipRange clip_range(const File& file);
// Looped playback: start + ((t − start) mod (end − start)) when end > start, else t.
NIFF2_API double wrap_time(double t, ClipRange range);

}  // namespace niff2
