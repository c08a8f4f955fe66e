// Step 6 of compile: tracks in sections, and rotation runs (compile_steps.hpp).
//
// Invariant: track track_begin + i of a section feeds slot slot_begin + i, every slot of a
// section has the section's role and file, and one track is written per (AnimGroup, role): the
// nodes that share a group share its records. The tables are then laid out in record groups
// (record_groups.hpp).
#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <utility>

#include "compile/compile_steps.hpp"
#include "compile/quantise.hpp"
#include "compile/record_groups.hpp"
#include "compile/roles.hpp"

namespace niff2::compiler {

namespace {

// The record tables being written, and the tracks already in them.
class TrackWriter {
 public:
  explicit TrackWriter(SplitBudget& budget) : budget_(budget) {}

  // The track of role r, of class track_class (role_class(r) or its key class), for a node with
  // spec s: [first, last] record offsets.
  TrackRange track_for(const LocalSpec& s, Role r, TrackClass track_class) {
    const int ci = static_cast<int>(track_class);
    RecordWriter w(track_class, records_[ci], budget_, role_measures(r));
    if (r >= kRoleRotateX && r <= kRoleRotateZ && s.angle[r - kRoleRotateX] == nullptr) {
      // An absent axis beside present ones: one constant 0 track a class, shared by the clip.
      if (zero_angle_[ci].first < 0) {
        std::vector<Component> zero;
        append_zero(1, zero);
        zero_angle_[ci] = class_keys(track_class) ? w.add_keys({0}, zero) : w.add({0}, zero);
      }
      return zero_angle_[ci];
    }
    const auto key = std::make_pair(static_cast<const void*>(s.group), static_cast<int>(r));
    if (auto it = written_.find(key); it != written_.end()) return it->second;
    TrackRange range;
    if (class_quantised(track_class)) {
      const TrackKeys t = track_keys(s, r);
      const QuantisedKeys q = quantise_keys(t.components);
      range = w.add_quantised_keys(t.frames, q.index, q.diff);
      grids_[ci].emplace(range.first, q.grids);
    } else {
      range = write_track(s, r, w);
    }
    written_.emplace(key, range);
    return range;
  }

  const std::vector<float>& records(int track_class) const { return records_[track_class]; }
  // A quantised track's grids, by its written first record.
  const std::vector<float>& grids(int track_class, std::int32_t first) const {
    return grids_[track_class].at(first);
  }

 private:
  SplitBudget& budget_;
  std::array<std::vector<float>, kTrackClassCount> records_;
  std::array<std::map<std::int32_t, std::vector<float>>, kTrackClassCount> grids_;
  std::map<std::pair<const void*, int>, TrackRange> written_;
  std::array<TrackRange, kTrackClassCount> zero_angle_ = make_unwritten();
  static std::array<TrackRange, kTrackClassCount> make_unwritten() {
    std::array<TrackRange, kTrackClassCount> a;
    a.fill({-1, -1});
    return a;
  }
};

}  // namespace

std::array<TrackClass, kRoleCount> role_track_classes(const SlotAssignment& slots,
                                                      RecordForm form) {
  const bool keys = form == RecordForm::kKeys || form == RecordForm::kQuantisedKeys;
  std::array<TrackClass, kRoleCount> classes{};
  for (int r = 0; r < kRoleCount; ++r) {
    const Role role = static_cast<Role>(r);
    const TrackClass cubic = role_class(role);
    classes[r] = keys ? key_class(cubic) : cubic;
    for (const LocalSpec& spec : slots.spec)
      if (classes[r] != cubic && has_role(spec, role) && !keys_representable_track(spec, role))
        classes[r] = cubic;
  }
  return classes;
}

void build_sections(const Scene& scene, const SlotAssignment& slots, RecordForm form,
                    SplitBudget& budget, Layout& layout, ClipData& data) {
  TrackWriter writer(budget);
  std::array<std::vector<TrackRange>, kTrackClassCount> ranges;
  auto node_at = [&](std::uint32_t s) { return slots.node_of_slot[s]; };
  const std::array<TrackClass, kRoleCount> role_classes = role_track_classes(slots, form);
  std::array<bool, kRoleCount> key_roles{};
  for (int r = 0; r < kRoleCount; ++r) key_roles[r] = class_keys(role_classes[r]);
  const std::set<TrackId> quantised = form == RecordForm::kQuantisedKeys
                                          ? choose_quantised(scene, slots, key_roles)
                                          : std::set<TrackId>{};
  // The class of slot s's track of a role: the role's, or its quantised class.
  auto track_class_at = [&](std::uint32_t s, int r) {
    const LocalSpec& spec = slots.spec[node_at(s)];
    const bool q = key_roles[r] && quantised.count(TrackId{spec.group, r}) != 0 &&
                   !(r >= kRoleRotateX && r <= kRoleRotateZ && !spec.angle[r - kRoleRotateX]);
    return q ? quantised_class(role_classes[r]) : role_classes[r];
  };
  for (int r = 0; r < kRoleCount; ++r) {
    const Role role = static_cast<Role>(r);
    std::uint32_t s = 0;
    while (s < layout.slot_count) {
      const NodeId v = node_at(s);
      if (!has_role(slots.spec[v], role)) {
        ++s;
        continue;
      }
      Section section;
      section.cls = track_class_at(s, r);
      const int ci = static_cast<int>(section.cls);
      section.file = static_cast<std::uint16_t>(scene.node(v).ref.file);
      section.track_begin = static_cast<std::uint32_t>(ranges[ci].size());
      section.slot_begin = s;
      section.plane = role_plane(role);
      while (s < layout.slot_count && has_role(slots.spec[node_at(s)], role) &&
             scene.node(node_at(s)).ref.file == section.file &&
             track_class_at(s, r) == section.cls) {
        ranges[ci].push_back(writer.track_for(slots.spec[node_at(s)], role, section.cls));
        ++s;
      }
      section.count = static_cast<std::uint32_t>(s - section.slot_begin);
      layout.sections.push_back(section);
    }
  }
  for (int ci = 0; ci < kTrackClassCount; ++ci) {
    const auto c = static_cast<TrackClass>(ci);
    layout.track_count[ci] = static_cast<std::uint32_t>(ranges[ci].size());
    data.tracks[ci] = group_records(c, writer.records(ci), ranges[ci]);
    if (class_quantised(c))  // each track's grids, in track order like the spans
      for (const TrackRange& range : ranges[ci]) {
        const std::vector<float>& g = writer.grids(ci, range.first);
        data.tracks[ci].quant.insert(data.tracks[ci].quant.end(), g.begin(), g.end());
      }
  }
}

void build_rotations(const SlotAssignment& slots, Layout& layout) {
  std::uint32_t s = 0;
  while (s < layout.slot_count) {
    const LocalSpec& a = slots.spec[slots.node_of_slot[s]];
    if (a.rotation == RotationKind::kNone) {
      ++s;
      continue;
    }
    RotationRun run;
    run.kind = a.rotation;
    run.euler_order = a.euler_order;
    run.slot_begin = s;
    while (s < layout.slot_count && slots.spec[slots.node_of_slot[s]].rotation == a.rotation &&
           slots.spec[slots.node_of_slot[s]].euler_order == a.euler_order)
      ++s;
    run.count = s - run.slot_begin;
    layout.rotations.push_back(run);
  }
}

}  // namespace niff2::compiler
