// The scalar segment search every ISA's section kernels share. Baseline TU.
#include "crowd/crowd_kernels.hpp"

namespace niff2::crowd {

namespace {

// The record offset in [lo, hi] (stepping by stride) valid at t: the last whose start <= t, found
// in the per-record `start` array (record index = offset / stride). Callers guarantee that the
// record at lo starts at or before t (a track's first record starts at -kBigTime).
std::int32_t last_not_after(const float* start, std::int32_t stride, std::int32_t lo,
                            std::int32_t hi, float t) {
  // Branch-free (the comparisons of a jump are unpredictable): the answer stays in
  // [base, base + n), and start[lo] <= t holds for every caller.
  const float* base = start + lo / stride;
  std::int32_t n = (hi - lo) / stride + 1;
  while (n > 1) {
    const std::int32_t half = n / 2;
    base = base[half] <= t ? base + half : base;
    n -= half;
  }
  return static_cast<std::int32_t>(base - start) * stride;
}

}  // namespace

std::int32_t seek_segment(const float* records, const float* start, std::int32_t stride,
                          std::int32_t first, std::int32_t last, std::int32_t cur, float t) {
  if (cur < first || cur > last) cur = first;  // a cursor from another clip: start over
  const float* r = records + cur;
  if (t >= r[kRecordLo] && t < r[kRecordHi]) return cur;
  if (t >= r[kRecordHi]) {
    // Forward. The next record first (playback moves a frame or less a step), then a binary
    // search over the rest.
    const std::int32_t next = cur + stride;
    if (t < records[next + kRecordHi]) return next;
    return last_not_after(start, stride, next + stride, last, t);
  }
  // Backward: binary search over the records before the cursor.
  return last_not_after(start, stride, first, cur - stride, t);
}

std::int32_t refresh_segment(const float* start, const float* records, std::int32_t stride,
                             std::int32_t first, std::int32_t last, std::int32_t at, float lo,
                             float hi, float t) {
  if (!(lo < hi) || at < first || at > last)  // nothing cached yet
    return last_not_after(start, stride, first, last, t);
  if (t >= hi) {
    // The cached record is not the track's last (its hi is finite): the next one exists.
    const std::int32_t next = at + stride;
    if (t < records[next + kRecordHi]) return next;
    return last_not_after(start, stride, next + stride, last, t);
  }
  return last_not_after(start, stride, first, at - stride, t);
}

}  // namespace niff2::crowd
