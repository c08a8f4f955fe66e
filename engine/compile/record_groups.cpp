// Step 6b of compile: record groups (record_groups.hpp).
#include "compile/record_groups.hpp"

#include <cstddef>
#include <map>

namespace niff2::compiler {

namespace {

// Whether two tracks' records have the same bounds and start keys, record by record.
bool same_bounds(const std::vector<float>& records, std::size_t stride, const TrackRange& a,
                 const TrackRange& b) {
  if (a.second - a.first != b.second - b.first) return false;
  const auto n = static_cast<std::size_t>(a.second - a.first) / stride + 1;
  for (std::size_t i = 0; i < n; ++i)
    for (int f : {kRecordLo, kRecordHi, kRecordKey})
      if (records[static_cast<std::size_t>(a.first) + i * stride + static_cast<std::size_t>(f)] !=
          records[static_cast<std::size_t>(b.first) + i * stride + static_cast<std::size_t>(f)])
        return false;
  return true;
}

}  // namespace

TrackTable group_records(TrackClass c, const std::vector<float>& records,
                         const std::vector<TrackRange>& tracks) {
  const auto stride = static_cast<std::size_t>(written_stride(c));
  // A key record's bounds go to the group's key_bounds, the rest to the table.
  const std::size_t moved = class_keys(c) ? kKeyBoundFields : 0;
  const auto table_stride = static_cast<std::size_t>(class_stride(c));
  TrackTable table;
  table.spans.resize(tracks.size());
  if (records.empty()) return table;
  // Each written track once, in the order the tracks first name it (the order playback reads
  // them), then runs of them with equal bounds.
  std::vector<TrackRange> written;
  std::map<std::int32_t, std::size_t> written_at;  // first offset → index into `written`
  for (const TrackRange& t : tracks)
    if (written_at.try_emplace(t.first, written.size()).second) written.push_back(t);
  std::vector<TrackSpan> span_of(written.size());
  // Sized once: the records' memory is bump-allocated (kernels/huge_pages.hpp).
  RecordFloats& out = table.records;
  out.reserve(records.size() / stride * table_stride + kRecordPadding);
  for (std::size_t g = 0; g < written.size();) {
    std::size_t end = g + 1;
    while (end < written.size() && same_bounds(records, stride, written[g], written[end])) ++end;
    const auto width = end - g;
    const auto count = static_cast<std::size_t>(written[g].second - written[g].first) / stride + 1;
    const auto base = static_cast<std::int32_t>(out.size());
    const auto times = static_cast<std::int32_t>(table.start.size());
    for (std::size_t i = 0; i < count; ++i) {
      for (std::size_t m = g; m < end; ++m) {
        const auto* r = records.data() + static_cast<std::size_t>(written[m].first) + i * stride;
        out.insert(out.end(), r + moved, r + stride);
      }
      const auto* first = records.data() + static_cast<std::size_t>(written[g].first) + i * stride;
      table.start.push_back(first[kRecordLo]);
      table.key_bounds.insert(table.key_bounds.end(), first, first + moved);
    }
    for (std::size_t m = g; m < end; ++m)
      span_of[m] = {base + static_cast<std::int32_t>((m - g) * table_stride),
                    static_cast<std::int32_t>(width * table_stride), times,
                    static_cast<std::int32_t>(count)};
    g = end;
  }
  out.resize(out.size() + kRecordPadding, 0.0f);
  for (std::size_t j = 0; j < tracks.size(); ++j)
    table.spans[j] = span_of[written_at.at(tracks[j].first)];
  return table;
}

}  // namespace niff2::compiler
