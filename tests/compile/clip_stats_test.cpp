// Step 8 of compile (compile/clip_stats.cpp): the clip's figures, counted by hand from the file's
// key records (format sizes of niff2-anim-format.md §6.5) and from the tables compile builds.
#include <gtest/gtest.h>

#include "biped.hpp"
#include "compile/clip_data.hpp"
#include "compile/compile_steps.hpp"
#include "model_builder.hpp"

namespace niff2::compiler {
namespace {

using content::ModelBuilder;

// Group 0: three LINEAR Translation keys (32 bytes each: key, type, 3 values, 3 differentials)
// and two RotateZ keys (16 bytes each): 3·32 + 2·16 = 128 bytes. Group 1 (one Translation key)
// is used by no node.
ModelBuilder shared_group_model() {
  ModelBuilder b;
  auto g = b.group();
  g.translation_key(0, {1, 2, 3}).translation_key(10, {2, 3, 4}).translation_key(20, {3, 4, 5});
  g.rotate_z_key(0, 0.25f).rotate_z_key(20, 0.5f);
  b.group().translation(1, 1, 1);
  b.obj("a").anim(g);
  return b;
}

TEST(CompileClipStats, KeyRecordBytesCountEachUsedGroupOnce) {
  ModelBuilder one = shared_group_model();
  const File alone = one.build();
  EXPECT_EQ(scene_key_record_bytes(Scene(alone, "alone.niff")), 128u);
  ModelBuilder two = shared_group_model();
  two.obj("b").anim(0);  // the same group again
  const File shared = two.build();
  EXPECT_EQ(scene_key_record_bytes(Scene(shared, "shared.niff")), 128u);
}

TEST(CompileClipStats, FiguresByHand) {
  // Two Objs share group 0, a third has no group, a fourth only an OrientationConstraint.
  ModelBuilder b = shared_group_model();
  b.obj("b").anim(0);
  b.obj("bare");
  b.obj("aimed").anim(b.group().constraint(Constraint::kOrientation, NodeList::kObj, 0));
  const File file = b.build();
  const auto clip = compile(Scene(file, "stats.niff"));
  const ClipStats& st = clip->stats();
  EXPECT_EQ(st.nodes, 4u);
  EXPECT_EQ(st.batched_nodes, 3u);
  EXPECT_EQ(st.special_nodes, 1u);  // the constrained one
  // Translation and RotateZ on different frames: two tracks a node for "a" and "b", both Vec3
  // (RotateZ alone is an Euler triple, its absent axes 0), written once for the group they
  // share: 3 + 2 records. The Vec3 table: 16 floats a record, 16 of padding, one start a record
  // (the two tracks' keys are on different frames: two record groups).
  EXPECT_EQ(st.tracks, 4u);
  EXPECT_EQ(st.segments, 5u);
  EXPECT_EQ(st.segment_bytes, (5u * 16 + 16 + 5) * sizeof(float));
  EXPECT_EQ(st.track_bytes, 4u * 4 * sizeof(std::int32_t));       // a TrackSpan each
  EXPECT_EQ(st.instance_state_bytes, 4u * sizeof(std::int32_t));  // a cursor a track
  EXPECT_EQ(st.key_record_bytes, 128u);
  EXPECT_EQ(st.split_segments, 0u);
  EXPECT_EQ(st.unsplit_segments, 0u);
  // The layout, no chain, one clip range.
  EXPECT_EQ(st.layout_bytes, ClipAccess::data(*clip).layout->bytes() + sizeof(ClipRange));
}

TEST(CompileClipStats, BipedFiguresAgreeWithItsTables) {
  const File biped = content::make_biped();
  const auto clip = compile(Scene(biped, "biped.niff"));
  const ClipData& data = ClipAccess::data(*clip);
  const ClipStats& st = clip->stats();
  EXPECT_EQ(st.nodes, 38u);  // content/biped.hpp: 30 Objs, 2 ChainRoots, 4 Joints, 2 Effectors
  EXPECT_EQ(st.batched_nodes + st.special_nodes, st.nodes);
  EXPECT_EQ(st.tracks, data.layout->total_tracks());
  std::size_t records = 0;
  for (int c = 0; c < kTrackClassCount; ++c)
    records += data.tracks[static_cast<std::size_t>(c)].records.empty()
                   ? 0
                   : (data.tracks[static_cast<std::size_t>(c)].records.size() - kRecordPadding) /
                         static_cast<std::size_t>(class_stride(static_cast<TrackClass>(c)));
  EXPECT_EQ(st.segments, records);
  EXPECT_EQ(st.layout_bytes, data.layout->bytes() + 2 * sizeof(ChainParams) + sizeof(ClipRange));
}

}  // namespace
}  // namespace niff2::compiler
