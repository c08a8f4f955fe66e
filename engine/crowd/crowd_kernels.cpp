// The scalar segment search every ISA's section kernels share. Baseline TU.
#include "crowd/crowd_kernels.hpp"

namespace niff2::crowd {

namespace {

// The index of the last of a track's `count` records whose start is <= t. start[0] <= t holds
// for every caller: a track's first record starts at -kBigTime.
std::int32_t last_not_after(const float* start, std::int32_t count, float t) {
  // Branch-free (the comparisons of a jump are unpredictable): the answer stays in
  // [base, base + n).
  const float* base = start;
  std::int32_t n = count;
  while (n > 1) {
    const std::int32_t half = n / 2;
    base = base[half] <= t ? base + half : base;
    n -= half;
  }
  return static_cast<std::int32_t>(base - start);
}

// Whether `at` is one of the track's records (cursors and cached offsets always are, being this
// clip's; the check keeps a broken one from reading outside the table).
bool on_track(const TrackSpan& span, std::int32_t at) {
  return at >= span.first && at <= span.first + (span.count - 1) * span.step;
}

// The record `at`, valid at the lane's time, kept as the lane's answer for the track's group: the
// group's other tracks take the same record index, i.e. the same distance from their first
// record (the members of a group share step).
std::int32_t remember(const TrackSpan& span, std::int32_t at, SearchMemo& memo) {
  memo = {span.times, at - span.first};
  return at;
}

}  // namespace

std::int32_t seek_segment(const float* records, const float* start, const TrackSpan& span,
                          std::int32_t at, float lo, float hi, float t, SearchMemo& memo) {
  // Another track of the group found the record already: nothing to read.
  if (memo.times == span.times) return span.first + memo.rel;
  // Forward: the next record first (playback moves a frame or less a step). A segment a time has
  // passed has a finite hi, so the track has a next record.
  if (lo < hi && t >= hi && on_track(span, at) && t < records[at + span.step + kRecordHi])
    return remember(span, at + span.step, memo);
  return remember(span, span.first + last_not_after(start + span.times, span.count, t) * span.step,
                  memo);
}

std::int32_t seek_key(const float* key_bounds, const float* start, const TrackSpan& span,
                      std::int32_t at, float lo, float hi, float t, SearchMemo& memo) {
  if (memo.times == span.times) return memo.rel;
  std::int32_t i = at + 1;
  if (!(lo < hi && t >= hi && at >= 0 && i < span.count &&
        t < key_bounds[static_cast<std::size_t>(span.times + i) * kKeyBoundFields + kRecordHi]))
    i = last_not_after(start + span.times, span.count, t);
  memo = {span.times, i};
  return i;
}

}  // namespace niff2::crowd
