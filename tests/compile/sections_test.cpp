// Step 6 of compile (compile/sections.cpp): every role of every slot is fed by exactly one
// section of its file, track track_begin + i feeds slot slot_begin + i, nodes sharing an
// AnimGroup share its records, and the rotation runs cover exactly the rotated slots.
#include <gtest/gtest.h>

#include <string>

#include "biped.hpp"
#include "compile/compile_steps.hpp"
#include "compile/roles.hpp"
#include "generate.hpp"
#include "model_builder.hpp"

namespace niff2::compiler {
namespace {

// The contract holds for every record form (kKeys: key classes beside cubic ones;
// kQuantisedKeys: quantised ones besides).
constexpr RecordForm kForms[] = {RecordForm::kCubic, RecordForm::kKeys, RecordForm::kQuantisedKeys};
void expect_section_contract(const Scene& scene, RecordForm form) {
  SCOPED_TRACE(form == RecordForm::kKeys            ? "key records"
               : form == RecordForm::kQuantisedKeys ? "quantised key records"
                                                    : "cubic records");
  Layout layout;
  ClipData data;
  SplitBudget budget;
  const SlotAssignment slots = assign_slots(scene, layout);
  build_sections(scene, slots, form, budget, layout, data);
  build_rotations(slots, layout);
  const std::uint32_t n = layout.slot_count;

  // Per class, the sections' track ranges tile [0, track_count) in order.
  std::array<std::uint32_t, kTrackClassCount> next_track{};
  // Per slot, how many sections cover it; per (slot, class, plane) which track.
  std::vector<int> covered(n, 0);
  for (const Section& sec : layout.sections) {
    const auto ci = static_cast<std::size_t>(sec.cls);
    EXPECT_EQ(sec.track_begin, next_track[ci]);
    next_track[ci] += sec.count;
    for (std::uint32_t i = 0; i < sec.count; ++i) {
      const std::uint32_t slot = sec.slot_begin + i;
      ASSERT_LT(slot, n);
      const NodeId v = slots.node_of_slot[slot];
      EXPECT_EQ(scene.node(v).ref.file, sec.file) << "slot " << slot;
      ++covered[slot];
      // A role of this slot writes this class to this plane.
      bool role_found = false;
      for (int r = 0; r < kRoleCount; ++r) {
        const Role role = static_cast<Role>(r);
        const TrackClass keys = key_class(role_class(role));
        const bool its_class =
            role_class(role) == sec.cls ||
            (form != RecordForm::kCubic && keys != role_class(role) && keys == sec.cls) ||
            (form == RecordForm::kQuantisedKeys && keys != role_class(role) &&
             quantised_class(keys) == sec.cls);
        role_found |= has_role(slots.spec[v], role) && its_class && role_plane(role) == sec.plane;
      }
      EXPECT_TRUE(role_found) << "slot " << slot << " in a section none of its roles asks for";
      // The track tiles time and its start table holds its records' lo.
      const TrackTable& table = data.tracks[ci];
      const TrackSpan& span = table.spans[sec.track_begin + i];
      ASSERT_GE(span.count, 1);
      ASSERT_EQ(span.step % class_stride(sec.cls), 0);
      // A record's bounds: its own first fields, or for a key class the group's key_bounds.
      const auto at = [&](std::int32_t r, int field) {
        if (class_keys(sec.cls))
          return table.key_bounds.at(static_cast<std::size_t>(span.times + r) * kKeyBoundFields +
                                     static_cast<std::size_t>(field));
        return table.records[static_cast<std::size_t>(span.first + r * span.step + field)];
      };
      EXPECT_EQ(at(0, kRecordLo), -kBigTime);
      EXPECT_EQ(at(span.count - 1, kRecordHi), kBigTime);
      for (std::int32_t r = 0; r < span.count; ++r) {
        EXPECT_EQ(table.start[static_cast<std::size_t>(span.times + r)], at(r, kRecordLo));
        if (r + 1 < span.count) {
          EXPECT_EQ(at(r, kRecordHi), at(r + 1, kRecordLo));
        }
        // A key record's w is 1 / (hi − k), 0 on the last record only.
        if (class_keys(sec.cls)) {
          const double w =
              r + 1 < span.count ? 1.0 / (double(at(r, kRecordHi)) - at(r, kRecordKey)) : 0;
          EXPECT_EQ(at(r, kKeyInvSpan), static_cast<float>(w)) << "record " << r;
        }
      }
    }
  }
  for (int c = 0; c < kTrackClassCount; ++c)
    EXPECT_EQ(next_track[static_cast<std::size_t>(c)],
              layout.track_count[static_cast<std::size_t>(c)]);
  for (std::uint32_t s = 0; s < n; ++s) {
    int roles = 0;
    for (int r = 0; r < kRoleCount; ++r)
      roles += has_role(slots.spec[slots.node_of_slot[s]], static_cast<Role>(r));
    EXPECT_EQ(covered[s], roles) << "slot " << s;
  }

  // Rotation runs: every rotated slot once, with its own kind and order.
  std::vector<int> rotated(n, 0);
  for (const RotationRun& run : layout.rotations)
    for (std::uint32_t s = run.slot_begin; s < run.slot_begin + run.count; ++s) {
      const LocalSpec& spec = slots.spec[slots.node_of_slot[s]];
      ++rotated[s];
      EXPECT_EQ(spec.rotation, run.kind) << "slot " << s;
      EXPECT_EQ(spec.euler_order, run.euler_order) << "slot " << s;
    }
  for (std::uint32_t s = 0; s < n; ++s)
    EXPECT_EQ(rotated[s], slots.spec[slots.node_of_slot[s]].rotation != RotationKind::kNone ? 1 : 0)
        << "slot " << s;
}

TEST(CompileSections, Biped) {
  const File biped = content::make_biped();
  for (RecordForm form : kForms) expect_section_contract(Scene(biped, "biped.niff"), form);
}

TEST(CompileSections, RandomFiles) {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const File file = content::make_random_file(seed);
    for (RecordForm form : kForms) expect_section_contract(Scene(file, "random.niff"), form);
  }
}

TEST(CompileSections, TwoFiles) {
  // The same rig twice: a section ends where its file does, though the next slot has the role.
  const File a = content::make_demo_file(7, 3), b = content::make_demo_file(7, 3);
  for (RecordForm form : kForms)
    expect_section_contract(Scene({{&a, "a.niff"}, {&b, "b.niff"}}), form);
  const File c = content::make_random_file(3);
  for (RecordForm form : kForms)
    expect_section_contract(Scene({{&a, "a.niff"}, {&c, "c.niff"}}), form);
}

TEST(CompileSections, NodesSharingAGroupShareItsRecords) {
  // One AnimGroup on two Objs: the same records for both (one track per group and role), a
  // different group its own.
  content::ModelBuilder b;
  const u32 shared = b.group().translation_key(0, {1, 2, 3}).translation_key(8, {3, 2, 1});
  const u32 own = b.group().translation_key(0, {1, 2, 3}).translation_key(8, {3, 2, 1});
  b.obj("a").anim(shared);
  b.obj("b").anim(shared);
  b.obj("c").anim(own);
  const File file = b.build();
  const Scene scene(file, "shared.niff");
  Layout layout;
  ClipData data;
  SplitBudget budget;
  const SlotAssignment slots = assign_slots(scene, layout);
  build_sections(scene, slots, RecordForm::kCubic, budget, layout, data);
  ASSERT_EQ(layout.sections.size(), 1u);
  const Section& sec = layout.sections[0];
  const TrackTable& table = data.tracks[static_cast<std::size_t>(TrackClass::kVec3)];
  auto span_of = [&](NodeId v) {
    return table.spans[sec.track_begin + slots.slot[v] - sec.slot_begin];
  };
  EXPECT_EQ(span_of(0), span_of(1));
  EXPECT_NE(span_of(0).first, span_of(2).first);
  // Two records a group, written once each; both tracks have keys at 0 and 8, so they are one
  // record group whose two starts they share.
  EXPECT_EQ(table.records.size(),
            4 * static_cast<std::size_t>(class_stride(TrackClass::kVec3)) + kRecordPadding);
  EXPECT_EQ(table.start.size(), 2u);
  EXPECT_EQ(span_of(0).times, span_of(2).times);
}

// Three nodes, each with HERMITE Translation and UniqueScale keys on different frames (two
// roles, two tracks a node); `linear_c` makes node c's Translation LINEAR between different
// values, which key records cannot hold (keys_representable).
File mixed_rig(bool linear_c) {
  content::ModelBuilder b;
  const u32 H = interp::kHermite;
  for (int n = 0; n < 3; ++n) {
    const float x = static_cast<float>(n);
    const u32 t_type = linear_c && n == 2 ? interp::kLinear : H;
    auto g = b.group();
    g.translation_key(0, {x, 1, 2}, t_type, {0.25f, 0, -0.125f})
        .translation_key(10, {x + 1, 2, 1}, t_type, {0, 0.5f, 0.25f})
        .translation_key(16, {x, 0, 2}, t_type, {-0.25f, 0, 0});
    g.unique_scale_key(0, {1, 1, 1}, H, {0.05f, 0, 0})
        .unique_scale_key(7, {1.5f, 1, 2}, H, {0, 0.1f, 0})
        .unique_scale_key(20, {1, 1, 1}, H, {0, 0, 0});
    b.obj("node " + std::to_string(n)).anim(g);
  }
  return b.build();
}

TEST(CompileSections, KeyRecordsAreChosenPerRole) {
  // Node c's LINEAR Translation keeps the whole Translation role (every node's track) cubic,
  // one class a role; the UniqueScale role, HERMITE on every node, becomes key records.
  const File file = mixed_rig(true);
  const Scene scene(file, "mixed.niff");
  Layout layout;
  ClipData data;
  SplitBudget budget;
  const SlotAssignment slots = assign_slots(scene, layout);
  build_sections(scene, slots, RecordForm::kKeys, budget, layout, data);
  ASSERT_EQ(layout.sections.size(), 2u);
  for (const Section& sec : layout.sections) {
    EXPECT_EQ(sec.count, 3u);
    if (sec.plane == kPlaneT) {
      EXPECT_EQ(sec.cls, TrackClass::kVec3) << "Translation";
    } else {
      EXPECT_EQ(sec.plane, kPlaneScale);
      EXPECT_EQ(sec.cls, TrackClass::kVec3Keys) << "UniqueScale";
    }
  }
  EXPECT_EQ(data.tracks[static_cast<std::size_t>(TrackClass::kVec3)].spans.size(), 3u);
  EXPECT_EQ(data.tracks[static_cast<std::size_t>(TrackClass::kVec3Keys)].spans.size(), 3u);

  // ClipStats::key_tracks counts the UniqueScale tracks only; with node c's Translation HERMITE
  // too every track is key records, and the default form has none.
  const CompileOptions keys{RecordForm::kKeys};
  const auto mixed = compile(scene, keys);
  EXPECT_EQ(mixed->stats().tracks, 6u);
  EXPECT_EQ(mixed->stats().key_tracks, 3u);
  const File all_hermite = mixed_rig(false);
  const Scene hermite_scene(all_hermite, "hermite.niff");
  EXPECT_EQ(compile(hermite_scene, keys)->stats().key_tracks, 6u);
  EXPECT_EQ(compile(hermite_scene)->stats().key_tracks, 0u);
  EXPECT_EQ(compile(scene)->stats().key_tracks, 0u);
}

}  // namespace
}  // namespace niff2::compiler
