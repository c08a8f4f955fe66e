// SEMANTICS.md §7: clip range per file and looped playback.
#include <gtest/gtest.h>

#include <cmath>

#include "model_builder.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"

namespace niff2 {
namespace {

using content::ModelBuilder;

TEST(EvaluateClip, RangeOverEveryKeyArray) {
  ModelBuilder b;
  b.group().translation_key(3, {0, 0, 0}).translation_key(7, {1, 0, 0});
  b.group().rotate_x_key(1, 0).rotate_x_key(12, 1);
  // A Joint's group and an array whose bit is clear count too.
  auto g = b.group().unique_scale_key(15, {1, 1, 1});
  g.raw().channels->use_animation_channel = 0;
  b.joint(1.f).anim(g);
  EXPECT_EQ(clip_range(b.build()), (ClipRange{1, 15}));
}

TEST(EvaluateClip, Niff1KeyRecordsAndFullGroups) {
  ModelBuilder key;
  key.group().niff1_key(2, {0, 0, 0}).niff1_key(20, {0, 0, 0});
  EXPECT_EQ(clip_range(key.build()), (ClipRange{2, 20}));
  ModelBuilder full;
  auto g = full.group();
  for (int i = 0; i < 5; ++i) g.niff1_full({0, 0, 0});
  EXPECT_EQ(clip_range(full.build()), (ClipRange{0, 4}));  // frames 0 … anim_num − 1
}

TEST(EvaluateClip, NoKeysGivesZeroZero) {
  ModelBuilder b;
  b.group().niff1_static({1, 2, 3});
  b.obj("x");
  EXPECT_EQ(clip_range(b.build()), (ClipRange{0, 0}));
}

TEST(EvaluateClip, WrapTime) {
  const ClipRange r{2, 12};
  EXPECT_DOUBLE_EQ(wrap_time(7.5, r), 7.5);
  EXPECT_DOUBLE_EQ(wrap_time(14, r), 4);   // 2 + (12 mod 10)
  EXPECT_DOUBLE_EQ(wrap_time(12, r), 2);   // the end maps to the start
  EXPECT_DOUBLE_EQ(wrap_time(0, r), 10);   // 2 + (−2 mod 10) = 2 + 8
  EXPECT_DOUBLE_EQ(wrap_time(-18, r), 2);  // −20 mod 10 = 0
  EXPECT_DOUBLE_EQ(wrap_time(33.25, r), 3.25);
  EXPECT_DOUBLE_EQ(wrap_time(9, ClipRange{5, 5}), 9);  // no period: unchanged
}

TEST(EvaluateClip, LoopedFramesWrapEachFileIntoItsOwnRange) {
  ModelBuilder a;
  a.obj("a").anim(a.group().translation_key(0, {0, 0, 0}).translation_key(10, {10, 0, 0}));
  ModelBuilder b;
  b.obj("b").anim(b.group().translation_key(0, {0, 0, 0}).translation_key(4, {4, 0, 0}));
  const File fa = a.build(), fb = b.build();
  const Scene s({{&fa, "a.niff"}, {&fb, "b.niff"}});
  const auto frames = reference::looped_frames(s, 13);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_DOUBLE_EQ(frames[0], 3);  // 13 mod 10
  EXPECT_DOUBLE_EQ(frames[1], 1);  // 13 mod 4
  const auto pose = reference::evaluate(s, frames);
  EXPECT_NEAR(pose[0].world[12], 3, 1e-9);
  EXPECT_NEAR(pose[1].world[12], 1, 1e-9);
}

}  // namespace
}  // namespace niff2
