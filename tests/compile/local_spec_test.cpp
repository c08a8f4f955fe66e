// Step 1 of compile (compile/local_spec.hpp): a node's LocalSpec names the channels SEMANTICS §2
// and §2.1 feed its local transform (presence, precedence, the NIFF 1.0 path), narrowed by §6 for
// IK nodes, and merges channels into one track only when their keys fall on the same frames.
#include <gtest/gtest.h>

#include <string>

#include "compile/local_spec.hpp"
#include "generate.hpp"
#include "kernels/kernels.hpp"
#include "model_builder.hpp"
#include "reference/rules.hpp"

namespace niff2::compiler {
namespace {

using content::ModelBuilder;

// The spec of a node of kind `ik` whose AnimGroup is group 0 of `file`.
LocalSpec spec_of(const File& file, IkMode ik = IkMode::kOrdinary) {
  SceneNode node;
  node.group = &file.anims()->elements[0];
  node.ik = ik;
  return node_spec(node);
}

TEST(CompileLocalSpec, PrecedenceOfSection2) {
  // Every rotation and both scales at once (a channel-conflict file): RotateAxis wins over
  // OrientationXY over RotateX/Y/Z, UniqueScale over ClassicalScale.
  ModelBuilder b;
  b.group()
      .translation(1, 2, 3)
      .rotate_axis({0, 0, 1}, 0.5f)
      .orientation_xy({1, 0, 0}, {0, 1, 0})
      .rotate_x(0.25f)
      .unique_scale(2, 2, 2)
      .classical_scale(3, 3, 3);
  const File file = b.build();
  const ChannelBlock& cb = *file.anims()->elements[0].channels;
  const LocalSpec s = spec_of(file);
  EXPECT_EQ(s.source, Source::kChannels);
  EXPECT_EQ(s.rotation, RotationKind::kAxis);
  EXPECT_EQ(s.rotate_axis, &cb.rotate_axis);
  EXPECT_EQ(s.orientation_xy, nullptr);
  EXPECT_EQ(s.angle[0], nullptr);
  EXPECT_EQ(s.translation, &cb.translation);
  EXPECT_EQ(s.unique_scale, &cb.unique_scale);
  EXPECT_EQ(s.classical_scale, nullptr);
  EXPECT_EQ(s.flags, kHasTranslation | kHasRotation | kHasUniqueScale);
}

TEST(CompileLocalSpec, AbsentChannelsTakeTheirDefaults) {
  // §2: a bit without keys, or keys without their bit, is absent; §1: so are keys that do not
  // strictly increase. Only RotateZ is left.
  ModelBuilder b;
  auto g = b.group();
  g.translation(1, 2, 3).rotate_z(0.5f);
  g.unique_scale_key(10, {1, 1, 1}).unique_scale_key(5, {2, 2, 2});  // not increasing
  g.use_bits(channel_bit(Channel::kRotateZ) | channel_bit(Channel::kUniqueScale) |
             channel_bit(Channel::kClassicalScale));  // translation's bit clear, no classical keys
  const File file = b.build();
  const LocalSpec s = spec_of(file);
  EXPECT_EQ(s.flags, kHasRotation);
  EXPECT_EQ(s.rotation, RotationKind::kEuler);
  EXPECT_EQ(s.angle[0], nullptr);
  EXPECT_EQ(s.angle[1], nullptr);
  EXPECT_NE(s.angle[2], nullptr);
  EXPECT_EQ(s.translation, nullptr);
  EXPECT_EQ(s.unique_scale, nullptr);
  EXPECT_EQ(s.classical_scale, nullptr);
}

TEST(CompileLocalSpec, NoInputIsNoSpec) {
  ModelBuilder b;
  b.group().use_bits(channel_bit(Channel::kTranslation));  // a bit without keys, no records
  const File file = b.build();
  EXPECT_EQ(spec_of(file).source, Source::kNone);
  EXPECT_EQ(node_spec(SceneNode{}).source, Source::kNone);  // no AnimGroup: identity
}

// Merge: which channels share one track, for keys on the frames given.
Merge merge_of(std::vector<u32> angle_x, std::vector<u32> angle_z, std::vector<u32> translation,
               std::vector<u32> scale) {
  ModelBuilder b;
  auto g = b.group();
  for (u32 k : angle_x) g.rotate_x_key(k, 0.1f);
  for (u32 k : angle_z) g.rotate_z_key(k, 0.2f);
  for (u32 k : translation) g.translation_key(k, {1, 2, 3});
  for (u32 k : scale) g.classical_scale_key(k, {1, 2, 3});
  return spec_of(b.build()).merge;
}

TEST(CompileLocalSpec, ChannelsOnTheSameFramesShareATrack) {
  EXPECT_EQ(merge_of({0, 10}, {0, 10}, {}, {}), Merge::kEuler);  // RotateY absent: angle 0
  EXPECT_EQ(merge_of({0, 10}, {0, 5}, {}, {}), Merge::kNone);
  EXPECT_EQ(merge_of({0, 10}, {0, 10}, {0, 10}, {}), Merge::kTranslationEuler);
  EXPECT_EQ(merge_of({0, 10}, {}, {0, 10}, {0, 10}), Merge::kTranslationEulerScale);
  EXPECT_NE(merge_of({0, 10}, {}, {0, 10}, {0, 20}), Merge::kTranslationEulerScale);
  EXPECT_EQ(merge_of({0, 10}, {}, {0, 11}, {0, 10}), Merge::kEuler);
  EXPECT_EQ(merge_of({}, {}, {0, 10}, {0, 10}), Merge::kNone);  // no Euler angles: no merge
}

TEST(CompileLocalSpec, JointKeepsOnlyAKeyedUniqueScale) {
  // §6: Joint channels are ignored but for s_k, the UniqueScale when it has more than one key.
  for (int keys : {1, 2}) {
    SCOPED_TRACE(std::to_string(keys) + " UniqueScale keys");
    ModelBuilder b;
    auto g = b.group();
    g.translation(1, 2, 3).rotate_z(0.5f);
    for (int k = 0; k < keys; ++k) g.unique_scale_key(static_cast<u32>(10 * k), {2, 1, 1});
    const File file = b.build();
    for (IkMode mode : {IkMode::kJoint0, IkMode::kJoint1}) {
      const LocalSpec s = spec_of(file, mode);
      EXPECT_EQ(s.flags, keys > 1 ? kHasUniqueScale : 0);
      EXPECT_EQ(s.translation, nullptr);
      EXPECT_EQ(s.rotation, RotationKind::kNone);
    }
  }
  ModelBuilder b;
  b.group().classical_scale_key(0, {2, 1, 1}).classical_scale_key(10, {3, 1, 1});
  EXPECT_EQ(spec_of(b.build(), IkMode::kJoint0).source, Source::kNone);
}

TEST(CompileLocalSpec, EffectorKeepsGoalAndRotationButNoScale) {
  ModelBuilder b;
  auto g = b.group();
  for (u32 k : {0u, 10u}) {
    g.translation_key(k, {1, 2, 3}).rotate_y_key(k, 0.5f).unique_scale_key(k, {2, 2, 2});
  }
  const File file = b.build();
  EXPECT_EQ(spec_of(file).merge, Merge::kTranslationEulerScale);  // as an ordinary node
  const LocalSpec s = spec_of(file, IkMode::kEffector);
  EXPECT_EQ(s.flags, kHasTranslation | kHasRotation);
  EXPECT_EQ(s.unique_scale, nullptr);
  EXPECT_EQ(s.merge, Merge::kTranslationEuler);  // merged again without the scale
}

TEST(CompileLocalSpec, FramesAndBillboardsHaveNoLocalInputs) {
  ModelBuilder b;
  b.group().translation(1, 2, 3);
  const File file = b.build();
  for (IkMode mode : {IkMode::kParentFrame, IkMode::kRootFrame})
    EXPECT_EQ(spec_of(file, mode).source, Source::kNone);
  SceneNode billboard;
  billboard.group = &file.anims()->elements[0];
  billboard.billboard.enabled = true;  // its rotation is the aim frame, its special step
  EXPECT_EQ(node_spec(billboard).source, Source::kNone);
}

TEST(CompileLocalSpec, Niff1Path) {
  // §2.1: t, Euler angles by rot_order and a classical scale; STATIC and FULL hold, KEY
  // interpolates; an invalid order evaluates as XYZ (§2).
  ModelBuilder b;
  b.group().niff1_static({1, 2, 3}).rot_order(rot_order::kZXY);
  b.group().niff1_full({1, 2, 3}).niff1_full({4, 5, 6});
  b.group().niff1_key(0, {1, 2, 3}).niff1_key(10, {4, 5, 6}).rot_order(0x00010101);
  b.group().niff1_key(10, {1, 2, 3}).niff1_key(10, {4, 5, 6});  // keys not increasing (§8.1)
  const File file = b.build();
  const Source want[] = {Source::kNiff1Hold, Source::kNiff1Hold, Source::kNiff1Key, Source::kNone};
  const auto order = [](kernels::EulerOrder o) { return static_cast<std::uint8_t>(o); };
  const std::uint8_t want_order[] = {order(kernels::EulerOrder::kZXY),
                                     order(kernels::EulerOrder::kXYZ),
                                     order(kernels::EulerOrder::kXYZ), 0};
  for (std::size_t i = 0; i < 4; ++i) {
    SceneNode node;
    node.group = &file.anims()->elements[i];
    const LocalSpec s = node_spec(node);
    EXPECT_EQ(s.source, want[i]) << "group " << i;
    if (s.source == Source::kNone) continue;
    EXPECT_EQ(s.flags, kHasTranslation | kHasRotation | kHasClassicalScale);
    EXPECT_EQ(s.rotation, RotationKind::kEuler);
    EXPECT_EQ(s.euler_order, want_order[i]) << "group " << i;
  }
}

// On random files: an ordinary node's spec reads exactly the channels the reference sampler
// uses (reference::sample_local's channel_used), from the group's own key arrays.
TEST(CompileLocalSpec, ReadsWhatTheReferenceSamples) {
  int channel_nodes = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const File file = content::make_random_file(seed);
    for (const AnimGroup& g : file.anims()->elements) {
      SceneNode node;
      node.group = &g;
      const LocalSpec s = node_spec(node);
      const reference::LocalTransform local = reference::sample_local(&g, 0);
      if (local.path != reference::LocalPath::kChannels) {
        EXPECT_NE(s.source, Source::kChannels);
        continue;
      }
      ++channel_nodes;
      const ChannelBlock& cb = *g.channels;
      auto used = [&](Channel c) { return local.channel_used[static_cast<std::size_t>(c)]; };
      SCOPED_TRACE("seed " + std::to_string(seed) + " group " + std::to_string(g.index));
      EXPECT_EQ(s.translation, used(Channel::kTranslation) ? &cb.translation : nullptr);
      EXPECT_EQ(s.unique_scale, used(Channel::kUniqueScale) ? &cb.unique_scale : nullptr);
      EXPECT_EQ(s.classical_scale, used(Channel::kClassicalScale) ? &cb.classical_scale : nullptr);
      EXPECT_EQ(s.rotate_axis, used(Channel::kRotateAxis) ? &cb.rotate_axis : nullptr);
      EXPECT_EQ(s.orientation_xy, used(Channel::kOrientationXY) ? &cb.orientation_xy : nullptr);
      EXPECT_EQ(s.angle[0], used(Channel::kRotateX) ? &cb.rotate_x : nullptr);
      EXPECT_EQ(s.angle[1], used(Channel::kRotateY) ? &cb.rotate_y : nullptr);
      EXPECT_EQ(s.angle[2], used(Channel::kRotateZ) ? &cb.rotate_z : nullptr);
    }
  }
  EXPECT_GT(channel_nodes, 40);
}

}  // namespace
}  // namespace niff2::compiler
