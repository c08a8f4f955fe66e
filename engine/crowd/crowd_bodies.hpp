// The crowd kernels, written once for every ISA (crowd_kernels.hpp).
//
// Each kernel is a template on a lane policy L (ScalarLanes in simd/scalar/implementation.cpp,
// SimdLanes<Arch> in simd/lanes.hpp) supplying the float vector V and a few primitives (loads,
// stores, the component Horner, transposes, matrix output). The arithmetic is spelled out here
// once, in a fixed order, without fused multiply-add, so every instantiation rounds identically on
// every lane.
//
// ODR (docs/isa-dispatch.md): included by TUs built with different -m flags, so everything here
// is a template whose arguments name the lane policy; no non-template inline functions and no
// std:: templates instantiated on plain types (std::min<float>, std::lower_bound, ...).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "crowd/crowd_kernels.hpp"
#include "crowd/special_nodes.hpp"

namespace niff2::crowd::detail {

// ---- track sections ----------------------------------------------------------------------------

// Quantised key classes (clip_data.hpp): record r's keys as floats [p[M], v[M]] into out, on the
// track's grids g = [base[M], step[M], dstep[M]]: p = base + step · float(index), v = dstep ·
// float(d), the same float operations compile used for the values it checked.
template <class L, int M>
void decode_keys(const float* r, const float* g, float* out) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(r);
  for (int q = 0; q < M; ++q) {
    std::uint16_t lo = 0;
    std::int16_t d = 0;
    __builtin_memcpy(&lo, bytes + 2 * q, sizeof lo);
    __builtin_memcpy(&d, bytes + 2 * M + 2 * q, sizeof d);
    const std::uint32_t index = std::uint32_t{lo} | std::uint32_t{bytes[4 * M + q]} << 16;
    out[q] = g[q] + g[M + q] * static_cast<float>(static_cast<std::int32_t>(index));
    out[M + q] = g[2 * M + q] * static_cast<float>(d);
  }
}

// The keys of a key record's segment, k0 of record r and k1 of the track's next record (r + step;
// k0 again on the last record, w = 0), as float arrays [p[M], v[M]]: the records themselves, or a
// quantised class's decoded into `scratch` (2 · (2M + 16) floats, so that vector loads of v may
// run past M).
template <class L, TrackClass C>
void segment_keys(const float* r, float w, std::int32_t step, const float* grids, float* scratch,
                  const float*& k0, const float*& k1) {
  constexpr int M = class_components(C);
  const bool last = !(w > 0.0f);
  if constexpr (class_quantised(C)) {
    float* a = scratch;
    float* b = scratch + 2 * M + 16;
    decode_keys<L, M>(r, grids, a);
    if (!last) decode_keys<L, M>(r + step, grids, b);
    k0 = a;
    k1 = last ? a : b;
  } else {
    k0 = r;
    k1 = last ? r : r + step;
  }
}

// Key classes (clip_data.hpp): the cubic of a key record's segment, built from the record r
// ([p[M], v[M]]), its bounds' w and the track's next record r + step (r itself on the last
// record, whose w is 0) in the same float operations, in the same order, on every lane, ISA and
// path:
//   s = (p1 - p0) w,  c2 = ((3 s - 2 v0) - v1) w,  c3 = (((v0 + v1) - (s + s)) w) w,
//   c1 = v0 (0 on the last record, which holds its value from then on),  c0 = p0.
// key_values: the value at u of components i .. i + width (the lanes past M unspecified), from
// the keys k0 = [p0[M], v0[M]] and k1 = [p1[M], v1[M]] (k0 again on the last record).
template <class L, int M>
typename L::V key_values(const float* k0, const float* k1, float w, float u, int i) {
  using V = typename L::V;
  const bool last = !(w > 0.0f);
  const V ww(w), uu(u);
  const V p0 = L::load(k0 + i), v0 = L::load(k0 + M + i);
  const V p1 = L::load(k1 + i), v1 = L::load(k1 + M + i);
  const V s = (p1 - p0) * ww;
  const V c2 = ((V(3.0f) * s - V(2.0f) * v0) - v1) * ww;
  const V c3 = (((v0 + v1) - (s + s)) * ww) * ww;
  const V c1 = last ? V(0.0f) : v0;
  return p0 + uu * (c1 + uu * (c2 + uu * c3));
}

// The same cubic as floats, [k, c0[M], c1[M], c2[M], c3[M]]: what a cubic record holds from
// kRecordKey on (a segment cache's column). b: the record's bounds [lo, hi, k, w].
template <class L, int M>
void key_cubic(const float* k0, const float* k1, const float* b, float* out) {
  const float w = b[kKeyInvSpan];
  const bool last = !(w > 0.0f);
  out[0] = b[kRecordKey];
  for (int q = 0; q < M; ++q) {
    const float p0 = k0[q], v0 = k0[M + q];
    const float p1 = k1[q], v1 = k1[M + q];
    const float s = (p1 - p0) * w;
    out[1 + q] = p0;
    out[1 + M + q] = last ? 0.0f : v0;
    out[1 + 2 * M + q] = ((3.0f * s - 2.0f * v0) - v1) * w;
    out[1 + 3 * M + q] = (((v0 + v1) - (s + s)) * w) * w;
  }
}

// Where a lane's data of a track of class C is: its record at a cursor (a key class's cursor is
// the record index), a key record's bounds (its record group's, TrackTable::key_bounds), and a
// quantised class's grids of track j (nullptr otherwise: nothing reads them).
template <class L, TrackClass C>
struct LaneTrack {
  static const float* record(const SectionLane& ln, const TrackSpan& span, std::int32_t cursor) {
    if constexpr (class_keys(C))
      return ln.records + span.first + cursor * span.step;
    else
      return ln.records + cursor;
  }
  static const float* bounds(const SectionLane& ln, const TrackSpan& span, std::int32_t i) {
    return ln.key_bounds + static_cast<std::size_t>(span.times + i) * kKeyBoundFields;
  }
  static const float* grids(const SectionLane& ln, std::uint32_t j) {
    if constexpr (class_quantised(C))
      return ln.quant + std::size_t{j} * 3 * class_components(C);
    else
      return nullptr;
  }
};

// A scalar check of each lane's cursor record (lo <= t < hi) once per record group, a search only
// when it is stale; then, track by track, the record's m components as vectors, value =
// c0 + u(c1 + u(c2 + u c3)), into a row per lane; the 16 rows are then transposed into the block's
// planes.
template <class L, TrackClass C>
void section(const SectionArgs& a) {
  constexpr int M = class_components(C);
  constexpr bool kCubic = class_cubic(C);
  constexpr int kStride = class_stride(C);
  constexpr bool kKeys = class_keys(C);
  constexpr bool kQuantised = class_quantised(C);
  constexpr int kOut = C == TrackClass::kAxis ? 7 : M;  // + key i's axis (c0 of 0..2)
  constexpr std::size_t kRow = kInputPlanes + L::width;
  // A lane's m values fit one vector of a lane-block-wide ISA (AVX-512: 16 lanes, m <= 9).
  constexpr bool kInRegisters =
      L::width == kBlockLanes && M <= static_cast<int>(L::width) && C != TrackClass::kAxis;
  alignas(64) float rows[kInRegisters ? 1 : kBlockLanes][kRow];
  typename L::V regs[kInRegisters ? kBlockLanes : 1];
  alignas(64) float scratch[kQuantised ? 2 * (2 * M + 16) : 1] = {};  // decoded keys
  // Pass 1: every lane's record of every track found, its lines prefetched, lane by lane. The
  // first track of a record group checks its cursor (and searches when it is stale); the
  // group's other tracks take the same record index (SearchMemo) without reading a record. Lane
  // by lane, a group's records and the clip's track spans are each read forward through one
  // contiguous run, which the hardware prefetcher follows (track by track, 16 lanes' runs
  // interleaved, measured 9 % slower on random_access and 15 % on crowd_shared).
  // Lanes ahead, what a lane's pass will wait for: its clip's track spans and its first cursor's
  // record kSpansAhead lanes ahead, then, its spans arrived, what a search of its first group
  // reads (the start times, the record after the cursor's for seek_segment's forward check)
  // kSearchAhead lanes ahead. Each lane's clip is elsewhere in memory: without this every lane
  // waits for these misses one after another.
  constexpr std::uint32_t kSpansAhead = 4, kSearchAhead = 2;
  // Addresses as integers: a prefetch never faults, and the record after the cursor's or the
  // second line of start times may lie past their arrays.
  auto prefetch_at = [](const void* base, std::ptrdiff_t bytes) {
    __builtin_prefetch(reinterpret_cast<const void*>(reinterpret_cast<std::uintptr_t>(base) +
                                                     static_cast<std::uintptr_t>(bytes)));
  };
  using At = LaneTrack<L, C>;
  auto prefetch_spans = [&](std::uint32_t l) {
    const SectionLane& ln = a.lane[l];
    const auto from = reinterpret_cast<std::uintptr_t>(ln.span);
    const std::uintptr_t end = from + a.count * sizeof(TrackSpan);
    for (std::uintptr_t line = from / 64 * 64; line < end; line += 64)
      __builtin_prefetch(reinterpret_cast<const void*>(line));
    if constexpr (!kKeys) __builtin_prefetch(ln.records + ln.cursor[0]);
  };
  auto prefetch_search = [&](std::uint32_t l) {
    const SectionLane& ln = a.lane[l];
    const TrackSpan& first = ln.span[0];
    const float* start = ln.start + first.times;
    prefetch_at(start, 0);
    prefetch_at(start, 64);
    if constexpr (kKeys) {  // the bounds of the cursor's record and the next one, the record
      prefetch_at(At::bounds(ln, first, ln.cursor[0]), 0);
      prefetch_at(At::bounds(ln, first, ln.cursor[0]), 8 * sizeof(float) - 1);
      prefetch_at(At::record(ln, first, ln.cursor[0]), 0);
    } else {
      prefetch_at(ln.records + ln.cursor[0], static_cast<std::ptrdiff_t>(first.step + kRecordHi) *
                                                 static_cast<std::ptrdiff_t>(sizeof(float)));
    }
  };
  for (std::uint32_t l = 0; l < kSpansAhead && l < a.lanes; ++l) prefetch_spans(l);
  for (std::uint32_t l = 0; l < kSearchAhead && l < a.lanes; ++l) prefetch_search(l);
  for (std::uint32_t l = 0; l < a.lanes; ++l) {
    if (l + kSpansAhead < a.lanes) prefetch_spans(l + kSpansAhead);
    if (l + kSearchAhead < a.lanes) prefetch_search(l + kSearchAhead);
    const SectionLane& ln = a.lane[l];
    SearchMemo memo;
    std::uintptr_t fetched = 0;  // the lines before this address are asked for already
    for (std::uint32_t j = 0; j < a.count; ++j) {
      const TrackSpan& span = ln.span[j];
      std::int32_t off;  // the record's offset (a key class: its index)
      if (memo.times == span.times) {
        off = kKeys ? memo.rel : span.first + memo.rel;
      } else {
        const float t = ln.t;
        off = ln.cursor[j];
        const float* b = kKeys ? At::bounds(ln, span, off) : ln.records + off;
        if (t >= b[kRecordLo] && t < b[kRecordHi])
          memo = {span.times, kKeys ? off : off - span.first};
        else if constexpr (kKeys)  // crossed a key, or jumped
          off = seek_key(ln.key_bounds, ln.start, span, off, b[kRecordLo], b[kRecordHi], t, memo);
        else
          off = seek_segment(ln.records, ln.start, span, off, b[kRecordLo], b[kRecordHi], t, memo);
      }
      ln.cursor[j] = off;
      // The record's lines, each once: a group's records share lines with their neighbours.
      const float* record = At::record(ln, span, off);
      const auto from = reinterpret_cast<std::uintptr_t>(record);
      std::uintptr_t line = from / 64 * 64;
      line = line < fetched && fetched <= from + 64 ? fetched : line;
      for (; line < from + kStride * sizeof(float); line += 64)
        __builtin_prefetch(reinterpret_cast<const char*>(line));
      fetched = line;
      if constexpr (kKeys) {  // the next record's keys (a prefetch past the table never faults)
        for (int q = 0; q < kStride; q += 16) prefetch_at(record, (span.step + q) * 4);
        if constexpr (kQuantised) {  // and the track's grids
          prefetch_at(At::grids(ln, j), 0);
          prefetch_at(At::grids(ln, j), 3 * M * 4 - 1);
        }
      }
    }
  }
  // Pass 2: the values.
  for (std::uint32_t j = 0; j < a.count; ++j) {
    for (std::uint32_t l = 0; l < a.lanes; ++l) {
      const SectionLane& ln = a.lane[l];
      const TrackSpan& span = ln.span[j];
      const float* r = At::record(ln, span, ln.cursor[j]);
      const float* b = kKeys ? At::bounds(ln, span, ln.cursor[j]) : r;
      float u = ln.t - b[kRecordKey];
      u = u > 0.0f ? u : 0.0f;  // t before the first key: the first key's value
      if constexpr (kKeys) {
        const float w = b[kKeyInvSpan];
        const float *k0, *k1;
        segment_keys<L, C>(r, w, span.step, At::grids(ln, j), scratch, k0, k1);
        if constexpr (kInRegisters)
          regs[l] = key_values<L, M>(k0, k1, w, u, 0);
        else
          for (int i = 0; i < M; i += static_cast<int>(L::width))
            L::store_first(rows[l] + i, key_values<L, M>(k0, k1, w, u, i), M - i);
      } else if constexpr (kInRegisters) {
        regs[l] = L::template horner_vector<M, kCubic>(r + kRecordCoef, u);
      } else {
        L::template horner<M, kCubic>(r + kRecordCoef, u, rows[l]);
        if constexpr (C == TrackClass::kAxis) L::template copy<3>(r + kRecordCoef, rows[l] + 4);
      }
    }
    float* dst = a.block + static_cast<std::size_t>(a.plane) * a.plane_stride +
                 static_cast<std::size_t>(j) * kBlockLanes;
    if constexpr (kInRegisters) {
      // One vector a lane: transposed in registers (a store-then-reload of the rows would
      // wait for the masked stores to retire).
      for (std::uint32_t l = a.lanes; l < kBlockLanes; ++l) regs[l] = regs[0];
      L::transpose(regs);
      for (int q = 0; q < kOut; ++q)
        L::store(dst + static_cast<std::size_t>(q) * a.plane_stride, regs[q]);
    } else {
      for (std::uint32_t l = a.lanes; l < kBlockLanes; ++l)
        for (int q = 0; q < kOut; ++q) rows[l][q] = rows[0][q];
      L::template transpose_rows<kOut>(rows[0], kRow, dst, a.plane_stride);
    }
  }
}

// The same values as section(), from the block's segment cache: each lane's current segment of
// each track is kept as SoA rows [field][lane], so a step reads two contiguous streams (the
// bounds of every track, then the values; the hardware prefetcher follows both) and evaluates
// every component of 16 lanes with aligned vector loads, no per-lane record gather and no
// transpose. A lane goes to the records only when its time leaves the cached segment (a key
// crossed, a seek): then a search that starts from the cached segment (seek_segment), its
// values from the new record, and the record copied into the lane's column. The lane's cursor
// follows (for section(), which other calls may use for the same lanes). The Horner steps are
// section()'s, in the same order, so the values are bitwise the same.
template <class L, TrackClass C>
void cached_section(const SectionArgs& a) {
  using V = typename L::V;
  constexpr int M = class_components(C);
  constexpr bool kCubic = class_cubic(C);
  constexpr int kStride = class_stride(C);
  constexpr int kValues = value_fields(C);
  constexpr bool kKeys = class_keys(C);
  constexpr bool kQuantised = class_quantised(C);
  constexpr std::size_t kLanes = kBlockLanes;
  constexpr std::size_t kBoundFloats = static_cast<std::size_t>(kBoundFields) * kLanes;
  constexpr std::size_t kValueFloats = static_cast<std::size_t>(kValues) * kLanes;
  constexpr int kLinesPerRecord = (kStride * 4 + 63) / 64 + 1;
  // Pass 2 asks for the cache lines of the track this many ahead (one line a field: 16 lanes of
  // floats), so that the block's cache, read once a step from memory, arrives before it is used.
  constexpr std::uint32_t kPrefetchTracks = 4;
  float* const bounds = a.bounds;
  float* const values = a.values;
  const float* const times = a.times;
  const std::uint32_t lanes = a.lanes;
  auto stale = [&](const float* b, std::uint32_t l) {
    const float t = times[l];
    return !(t >= b[kBoundLo * kLanes + l] && t < b[kBoundHi * kLanes + l]);
  };
  // Every lane in use of a track still in its cached segment (the common case: one vector
  // compare per register of lanes).
  auto all_current = [&](const float* b) {
    bool current = true;
    for (std::size_t lane = 0; lane < kLanes; lane += L::width)
      current =
          current && L::all_within(L::load(times + lane), L::load(b + kBoundLo * kLanes + lane),
                                   L::load(b + kBoundHi * kLanes + lane), lane, lanes);
    return current;
  };
  auto at_of = [&](const float* b, std::uint32_t l) {
    std::int32_t at;
    __builtin_memcpy(&at, b + kBoundAt * kLanes + l, sizeof at);
    return at;
  };
  using At = LaneTrack<L, C>;
  alignas(64) float scratch[kQuantised ? 2 * (2 * M + 16) : 1] = {};  // decoded keys
  // Pass 1: the stale lanes' searches, their records' lines prefetched. Their values come from
  // the records in pass 3, after the cache lines have been read by pass 2: a copy here would
  // wait for the record, and its stores to cache lines not yet read would each miss, fill the
  // store buffer and stop the other lanes' misses from overlapping.
  bool any_stale = false;
  SearchMemo memo[kBlockLanes];
  for (std::uint32_t j = 0; j < a.count; ++j) {
    float* b = bounds + j * kBoundFloats;
    if (all_current(b)) continue;
    any_stale = true;
    for (std::uint32_t l = 0; l < lanes; ++l) {
      if (!stale(b, l)) continue;
      const SectionLane& ln = a.lane[l];
      const TrackSpan& span = ln.span[j];
      const float lo = b[kBoundLo * kLanes + l], hi = b[kBoundHi * kLanes + l];
      // Forward across a key (playback's common case): the next record, whose hi pass 3 checks
      // once the record is there (reading it here would wait for a cache miss per lane). A
      // cached segment a time has passed has a finite hi, so the track has a next record.
      const bool forward = lo < hi && times[l] >= hi;
      std::int32_t off;  // the record's offset (a key class: its index)
      if constexpr (kKeys)
        off = forward
                  ? at_of(b, l) + 1
                  : seek_key(ln.key_bounds, ln.start, span, at_of(b, l), lo, hi, times[l], memo[l]);
      else
        off = forward ? at_of(b, l) + span.step
                      : seek_segment(ln.records, ln.start, span, at_of(b, l), lo, hi, times[l],
                                     memo[l]);
      ln.cursor[j] = off;
      // The new offset now, lo and hi in pass 3 (they still mark the lane stale until then).
      __builtin_memcpy(b + kBoundAt * kLanes + l, &off, sizeof off);
      const auto p = reinterpret_cast<std::uintptr_t>(At::record(ln, span, off));
      for (int line = 0; line < kLinesPerRecord; ++line)
        __builtin_prefetch(reinterpret_cast<const void*>(p + 64 * line));
      if constexpr (kKeys) {  // the next record's keys, the bounds (past the table never faults)
        for (int q = 0; q < kStride; q += 16)
          __builtin_prefetch(
              reinterpret_cast<const void*>(p + static_cast<std::uintptr_t>(span.step + q) * 4));
        __builtin_prefetch(At::bounds(ln, span, off));
        if constexpr (kQuantised) {  // and the track's grids
          const auto g = reinterpret_cast<std::uintptr_t>(At::grids(ln, j));
          __builtin_prefetch(reinterpret_cast<const void*>(g));
          __builtin_prefetch(reinterpret_cast<const void*>(g + 3 * M * 4 - 1));
        }
      }
    }
  }
  auto plane = [&](std::uint32_t j, int q) {
    return a.block + static_cast<std::size_t>(a.plane + q) * a.plane_stride +
           static_cast<std::size_t>(j) * kLanes;
  };
  // Pass 2: every lane's values from the cache, straight into the block's input planes (the
  // stale lanes' are replaced in pass 3).
  for (std::uint32_t j = 0; j < a.count; ++j) {
    const float* c = values + j * kValueFloats;
    if (j + kPrefetchTracks < a.count)
      for (int f = 0; f < kValues; ++f)
        __builtin_prefetch(c + (kPrefetchTracks * kValues + f) * static_cast<int>(kLanes));
    for (std::size_t lane = 0; lane < kLanes; lane += L::width) {
      auto field = [&](int f) { return L::load(c + static_cast<std::size_t>(f) * kLanes + lane); };
      // t before the first key: the first key's value
      const V u = L::positive(L::load(times + lane) - field(kValueKey));
      for (int q = 0; q < M; ++q) {
        V v = field(kValueCoef + q);
        if constexpr (kCubic)
          v = v + u * (field(kValueCoef + M + q) +
                       u * (field(kValueCoef + 2 * M + q) + u * field(kValueCoef + 3 * M + q)));
        L::store(plane(j, q) + lane, v);
      }
      if constexpr (C == TrackClass::kAxis)  // key i's axis (c0 of 0..2)
        for (int q = 0; q < 3; ++q) L::store(plane(j, 4 + q) + lane, field(kValueCoef + q));
    }
  }
  // Pass 3: the stale lanes' values from their new records (the same operations on one lane),
  // and the records into the lanes' cache columns, whose lines pass 2 has just read.
  for (std::uint32_t j = 0; any_stale && j < a.count; ++j) {
    float* b = bounds + j * kBoundFloats;
    if (all_current(b)) continue;
    float* c = values + j * kValueFloats;
    for (std::uint32_t l = 0; l < lanes; ++l) {
      if (!stale(b, l)) continue;
      const SectionLane& ln = a.lane[l];
      const TrackSpan& span = ln.span[j];
      std::int32_t off = at_of(b, l);
      // The record and its bounds (a cubic record's are its own fields).
      const float* r = At::record(ln, span, off);
      const float* rb = kKeys ? At::bounds(ln, span, off) : r;
      if (!(times[l] < rb[kRecordHi])) {  // pass 1's next record, passed as well: search on
        if constexpr (kKeys)
          off = seek_key(ln.key_bounds, ln.start, span, off, rb[kRecordLo], rb[kRecordHi], times[l],
                         memo[l]);
        else
          off = seek_segment(ln.records, ln.start, span, off, rb[kRecordLo], rb[kRecordHi],
                             times[l], memo[l]);
        ln.cursor[j] = off;
        __builtin_memcpy(b + kBoundAt * kLanes + l, &off, sizeof off);
        r = At::record(ln, span, off);
        rb = kKeys ? At::bounds(ln, span, off) : r;
      }
      // The segment as the cache holds it: the record's own fields, or the cubic of its keys.
      float built[kKeys ? kValues : 1];
      const float* segment = r + kRecordKey;
      if constexpr (kKeys) {
        const float *k0, *k1;
        segment_keys<L, C>(r, rb[kKeyInvSpan], span.step, At::grids(ln, j), scratch, k0, k1);
        key_cubic<L, M>(k0, k1, rb, built);
        segment = built;
      }
      float u = times[l] - segment[kValueKey];
      u = u > 0.0f ? u : 0.0f;
      const float* k = segment + kValueCoef;
      for (int q = 0; q < M; ++q) {
        float v = k[q];
        if constexpr (kCubic) v = v + u * (k[M + q] + u * (k[2 * M + q] + u * k[3 * M + q]));
        plane(j, q)[l] = v;
      }
      if constexpr (C == TrackClass::kAxis)
        for (int q = 0; q < 3; ++q) plane(j, 4 + q)[l] = k[q];
      for (int f = 0; f < kValues; ++f) c[static_cast<std::size_t>(f) * kLanes + l] = segment[f];
      b[kBoundLo * kLanes + l] = rb[kRecordLo];
      b[kBoundHi * kLanes + l] = rb[kRecordHi];
    }
  }
}

// ---- hierarchy (SEMANTICS §3) ------------------------------------------------------------------

// Column by column, so that few vectors are live at once (the AVX-512 version otherwise spills).
// Every node computes the full formulas; absent inputs come from the constant slot:
//   p = L_p (σ_p ⊙ t) + p_p,  Q = Q_p R,  L = (L_p R) diag(c),  σ = σ_p ⊙ u,  κ = κ_p ⊙ c,
//   W = [L diag(σ) | p]. Each product sums its three terms left to right, like reference::Mat3.
template <class L>
void hierarchy(const HierarchyArgs& a) {
  using V = typename L::V;
  constexpr std::size_t W = L::width;
  constexpr std::size_t kLanes = kBlockLanes;
  const std::size_t plane = static_cast<std::size_t>(a.plane_slots) * kLanes;
  const V one(1.0f);
  const V zero(0.0f);
  // Locals, not loads through `a`: the float stores below could alias them as far as the
  // compiler knows.
  const bool keep_kappa = a.kappa, stream = a.stream, rows = a.rows;
  const std::size_t matrix_floats = rows ? 12 : 16;
  float* const state = a.state;
  const float* const in_planes = a.in;
  const float* const rot_planes = a.rot;
  float* world[kBlockLanes];
  for (std::size_t l = 0; l < kLanes; ++l) world[l] = a.world[l];
  const std::size_t cslot = a.constant_slot;
  for (std::size_t i = 0; i < a.count; ++i) {
    const BatchedNode b = a.nodes[i];
    const float* parent = state + static_cast<std::size_t>(b.parent_slot) * kStateFloats * kLanes;
    float* own = state + static_cast<std::size_t>(b.slot) * kStateFloats * kLanes;
    // An input the node does not have is read from the constant slot (t = 0, scale 1, R = I):
    // no branch on a node's flags, which change from node to node in exported rigs and would
    // mispredict.
    auto src = [&](std::uint8_t flag) { return (b.flags & flag) != 0 ? b.slot : cslot; };
    const float* t_in = in_planes + src(kHasTranslation) * kLanes;
    const float* u_in = in_planes + src(kHasUniqueScale) * kLanes;
    const float* c_in = in_planes + src(kHasClassicalScale) * kLanes;
    const float* r_in = rot_planes + src(kHasRotation) * kLanes;
    const bool parent_lq = (b.flags & kParentLinearIsQ) != 0;
    const bool own_lq = (b.flags & kLinearIsQ) != 0;
    const bool keep = (b.flags & kStateUnread) == 0;     // some node reads this one's state
    const int l_parent = parent_lq ? kStateQ : kStateL;  // where L_p is stored
    for (std::size_t lane = 0; lane < kLanes; lane += W) {
      auto pv = [&](int k) {
        return L::load(parent + static_cast<std::size_t>(k) * kLanes + lane);
      };
      auto plane_at = [&](const float* base, int q) {
        return L::load(base + static_cast<std::size_t>(q) * plane + lane);
      };
      auto put = [&](int k, const V& v) {
        L::store(own + static_cast<std::size_t>(k) * kLanes + lane, v);
      };
      V w[16];
      V sigma[3];
      for (int k = 0; k < 3; ++k) {
        sigma[k] = pv(kStateSigma + k) * plane_at(u_in, kPlaneScale + k);
        if (keep) put(kStateSigma + k, sigma[k]);
      }
      // p = W_p · t
      {
        V st[3];
        for (int k = 0; k < 3; ++k) st[k] = pv(kStateSigma + k) * plane_at(t_in, kPlaneT + k);
        for (int r = 0; r < 3; ++r)
          w[12 + r] = ((pv(l_parent + r) * st[0] + pv(l_parent + 3 + r) * st[1]) +
                       pv(l_parent + 6 + r) * st[2]) +
                      pv(kStateP + r);
      }
      if (keep)
        for (int r = 0; r < 3; ++r) put(kStateP + r, w[12 + r]);
      for (int c = 0; c < 3; ++c) {
        V rc[3];
        for (int k = 0; k < 3; ++k) rc[k] = plane_at(r_in, c * 3 + k);
        V q[3], base[3];
        for (int r = 0; r < 3; ++r)
          q[r] =
              (pv(kStateQ + r) * rc[0] + pv(kStateQ + 3 + r) * rc[1]) + pv(kStateQ + 6 + r) * rc[2];
        if (parent_lq) {
          for (int r = 0; r < 3; ++r) base[r] = q[r];
        } else {
          for (int r = 0; r < 3; ++r)
            base[r] = (pv(kStateL + r) * rc[0] + pv(kStateL + 3 + r) * rc[1]) +
                      pv(kStateL + 6 + r) * rc[2];
        }
        if (keep)
          for (int r = 0; r < 3; ++r) put(kStateQ + c * 3 + r, q[r]);
        const V cc = plane_at(c_in, kPlaneScale + c);
        V lc[3];
        for (int r = 0; r < 3; ++r) lc[r] = base[r] * cc;
        if (keep && keep_kappa) put(kStateKappa + c, pv(kStateKappa + c) * cc);
        if (keep && !own_lq)
          for (int r = 0; r < 3; ++r) put(kStateL + c * 3 + r, lc[r]);
        for (int r = 0; r < 3; ++r) w[c * 4 + r] = lc[r] * sigma[c];
        w[c * 4 + 3] = zero;
      }
      w[15] = one;
      if (rows)
        L::write_rows(w, world + lane, static_cast<std::size_t>(b.node) * matrix_floats);
      else
        L::write_matrices(w, world + lane, static_cast<std::size_t>(b.node) * matrix_floats,
                          stream);
    }
  }
  if (stream) L::store_fence();
}

}  // namespace niff2::crowd::detail
