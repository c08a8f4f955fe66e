// The animation checks of validate_file (engine/format/validate_animation.cpp), one test per
// diagnostic code. Each takes the base model of format_test_util.hpp, breaks one thing, writes it
// and reads it back (so elements carry real offsets), and checks the exact (severity, code,
// offset, path). Offsets were worked out by hand from the base model's layout
// (niff2-anim-format.md §2–§10).

#include <gtest/gtest.h>

#include <limits>
#include <utility>
#include <variant>
#include <vector>

#include "format_test_util.hpp"
#include "niff2/io.hpp"
#include "niff2/validate.hpp"

namespace niff2 {
namespace {

using format_test::angle_key;
using format_test::base_model;
using format_test::channels;
using format_test::D;
using format_test::diags;
using format_test::E;
using format_test::group;
using format_test::reread;
using format_test::W;

// ---- AnimGroup header ---------------------------------------------------------------------------

TEST(FormatValidateAnimation, AnimGroupHeaderSizeIsAWarning) {
  File f = base_model();
  group(f, 0).header_size = 196;
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{W, "anim-group-header-size", 0x200, "AnimList/AnimGroup[0]"}}));
}

TEST(FormatValidateAnimation, BadRotationOrder) {
  File f = base_model();
  group(f, 0).rot_order = 0x00010204;
  group(f, 1).rot_order = rot_order::kZXY;  // a valid order: no diagnostic
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "bad-rotation-order", 0x21c, "AnimList/AnimGroup[0]"}}));
}

// ---- keys and records -------------------------------------------------------------------------

TEST(FormatValidateAnimation, KeysNotIncreasingInAChannel) {
  File f = base_model();
  channels(f, 0).rotate_x[0].key = 20;
  const File r = reread(f);
  EXPECT_EQ(
      diags(r),
      (std::vector<D>{{E, "keys-not-increasing", 0x2d0, "AnimList/AnimGroup[0]/RotateX[1]"}}));
  EXPECT_EQ(validate_file(r)[0].message, "key 10 follows key 20");
}

TEST(FormatValidateAnimation, KeysNotIncreasingInNiffOneKeyRecords) {
  File f = base_model();
  std::get<AnimKeyBody>(group(f, 1).records[1].body).key = 0;  // record 0 says next_key 10
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{W, "next-key-mismatch", 0x33c, "AnimList/AnimGroup[1]/Anim[0]"},
                            {E, "keys-not-increasing", 0x378, "AnimList/AnimGroup[1]/Anim[1]"}}));
}

TEST(FormatValidateAnimation, BadInterpolation) {
  File f = base_model();
  channels(f, 0).rotate_x[1].interpolation = 4;  // the last key is checked too
  std::get<AnimKeyBody>(group(f, 1).records[0].body).interpolation = 3;  // NIFF1: not in 0,1,2,4,6
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "bad-interpolation", 0x2cc, "AnimList/AnimGroup[0]/RotateX[1]"},
                            {E, "bad-interpolation", 0x340, "AnimList/AnimGroup[1]/Anim[0]"}}));
}

TEST(FormatValidateAnimation, BadAnimRecordWhenTheTagDoesNotMatchTheType) {
  File f = base_model();
  group(f, 1).anim_type = static_cast<u32>(AnimType::kStatic);
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "bad-anim-record", 0x32c, "AnimList/AnimGroup[1]/Anim[0]"},
                            {E, "bad-anim-record", 0x36c, "AnimList/AnimGroup[1]/Anim[1]"}}));
}

TEST(FormatValidateAnimation, BadAnimRecordWithAnUnknownTag) {
  File f = base_model();
  group(f, 1).records[0].tag = tag::kAnimFrame;  // no layout; read back as raw bytes
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "bad-anim-record", 0x32c, "AnimList/AnimGroup[1]/Anim[0]"}}));
}

TEST(FormatValidateAnimation, BadAnimRecordThatIsTooShort) {
  File f = base_model();
  AnimRecord r;
  r.tag = tag::kAnimStatic;
  r.body = AnimRawBody{Bytes(8, 0)};  // 20 bytes instead of 52
  group(f, 1).anim_type = static_cast<u32>(AnimType::kStatic);
  group(f, 1).records = {r};
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "bad-anim-record", 0x32c, "AnimList/AnimGroup[1]/Anim[0]"}}));
}

// ---- channel bits ------------------------------------------------------------------------------

TEST(FormatValidateAnimation, ChannelCountMismatch) {
  File f = base_model();
  channels(f, 0).use_animation_channel = 0x24;  // RotateY set with no keys, RotateX clear
  EXPECT_EQ(
      diags(reread(f)),
      (std::vector<D>{{E, "channel-count-mismatch", 0x230, "AnimList/AnimGroup[0]/RotateX"},
                      {E, "channel-count-mismatch", 0x234, "AnimList/AnimGroup[0]/RotateY"}}));
}

TEST(FormatValidateAnimation, ChannelConflictUpVectorWithRotateX) {
  File f = base_model();
  ChannelBlock& c = channels(f, 0);
  c.use_animation_channel |= constraint_bit(Constraint::kUpVector);
  c.targets[2] = {tag::kObjList, 1};
  const File r = reread(f);
  EXPECT_EQ(diags(r), (std::vector<D>{{E, "channel-conflict", 0x228, "AnimList/AnimGroup[0]"}}));
  EXPECT_EQ(validate_file(r)[0].message,
            "use_animation_channel 0x00000422: UpVectorConstraint excludes RotateX");
}

TEST(FormatValidateAnimation, ChannelConflictIsReportedOncePerGroup) {
  File f = base_model();
  ChannelBlock& c = channels(f, 0);
  AngleKey z = angle_key(interp::kConst, 0, 0.f);
  c.rotate_z = {z};
  Vec3Key s;
  c.unique_scale = {s};
  c.classical_scale = {s};
  RotateAxisKey ra;
  c.rotate_axis = {ra};
  c.use_animation_channel = 0xeb | constraint_bit(Constraint::kPosition);
  c.targets[4] = {tag::kObjList, 1};
  finalize_sizes(f);
  const File r = reread(f);
  EXPECT_EQ(diags(r), (std::vector<D>{{E, "channel-conflict", 0x228, "AnimList/AnimGroup[0]"}}));
  EXPECT_EQ(validate_file(r)[0].message,
            "use_animation_channel 0x000010eb: more than one rotation representation "
            "(RotateAxis, RotateX/Y/Z); UniqueScale with ClassicalScale; PositionConstraint "
            "excludes Translation");
}

TEST(FormatValidateAnimation, AllowedCombinationsAreNotConflicts) {
  // §6.2: each rotation constraint leaves one Euler channel usable; aim pairs are no conflict.
  const std::pair<Constraint, Channel> allowed[] = {
      {Constraint::kUpVector, Channel::kRotateY},
      {Constraint::kOrientation, Channel::kRotateX},
      {Constraint::kDirection, Channel::kRotateZ},
      {Constraint::kPreferredAxis, Channel::kRotateZ},
  };
  for (const auto& [constraint, channel] : allowed) {
    File f = base_model();
    ChannelBlock& c = channels(f, 0);
    c.rotate_x.clear();
    c.rotate_y.clear();
    c.rotate_z.clear();
    const AngleKey k = angle_key(interp::kConst, 0, 0.f);
    if (channel == Channel::kRotateX) c.rotate_x = {k};
    if (channel == Channel::kRotateY) c.rotate_y = {k};
    if (channel == Channel::kRotateZ) c.rotate_z = {k};
    c.use_animation_channel =
        channel_bit(channel) | channel_bit(Channel::kTranslation) | constraint_bit(constraint);
    c.targets[static_cast<std::size_t>(constraint)] = {tag::kObjList, 1};
    finalize_sizes(f);
    EXPECT_EQ(diags(reread(f)), std::vector<D>{}) << constraint_name(constraint);
  }
  File f = base_model();  // Direction + UpVector: an aim pair
  ChannelBlock& c = channels(f, 0);
  c.rotate_x.clear();
  c.use_animation_channel = channel_bit(Channel::kTranslation) |
                            constraint_bit(Constraint::kDirection) |
                            constraint_bit(Constraint::kUpVector);
  c.targets[1] = {tag::kObjList, 1};
  c.targets[2] = {tag::kObjList, 0};
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), std::vector<D>{});
}

// ---- values the evaluator cannot use (S§8.26) and key frames past float precision -------------

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(FormatValidateAnimation, NonFiniteKeyValueAndDifferential) {
  File f = base_model();
  channels(f, 0).rotate_x[1].value[0] = Float32(kNaN);            // RotateX[1] at 0x2cc, value +8
  channels(f, 0).translation[0].differential[2] = Float32(kInf);  // Translation[0] 0x2dc, +8+12+8
  const File r = reread(f);
  ASSERT_EQ(diags(r), (std::vector<D>{
                          {E, "non-finite-value", 0x2d4, "AnimList/AnimGroup[0]/RotateX[1]"},
                          {E, "non-finite-value", 0x2f8, "AnimList/AnimGroup[0]/Translation[0]"}}));
  EXPECT_EQ(validate_file(r)[0].message, "value[0] is NaN; the evaluator needs a finite number");
  EXPECT_EQ(validate_file(r)[1].message,
            "differential[2] is +inf; the evaluator needs a finite number");
}

TEST(FormatValidateAnimation, NonFiniteNiffOneRecordTransform) {
  File f = base_model();
  // Anim[0] at 0x32c: head 12, key, next_key, interpolation, then the transform at +24:
  // translate +0, rotate +12, expand_flag +24, scale +28.
  std::get<AnimKeyBody>(group(f, 1).records[0].body).transform.scale[1] = Float32(-kInf);
  std::get<AnimKeyBody>(group(f, 1).records[1].body).transform.rotate[0] = Float32(kNaN);
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "non-finite-value", 0x364, "AnimList/AnimGroup[1]/Anim[0]"},
                            {E, "non-finite-value", 0x390, "AnimList/AnimGroup[1]/Anim[1]"}}));
}

TEST(FormatValidateAnimation, NonFiniteJointLengthAndResplaneAxis) {
  File f = base_model();
  Joint joint;  // JointList at 0x4a8: header 24 + 4, Joint[0] at 0x4c4
  joint.length = Float32(kNaN);
  joint.resplane_axis[2] = Float32(kInf);
  f.find<JointList>()->elements = {joint};
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "non-finite-value", 0x4d8, "JointList/Joint[0]"},
                            {E, "non-finite-value", 0x4e4, "JointList/Joint[0]"}}));
}

TEST(FormatValidateAnimation, KeyBeyondFloatPrecisionIsAWarningOncePerArray) {
  File f = base_model();
  channels(f, 0).rotate_x[0].key = kLargestExactFloatFrame;  // 2^24 itself is exact: fine
  channels(f, 0).rotate_x[1].key = kLargestExactFloatFrame + 1;
  const File clean_edge = reread(f);
  EXPECT_EQ(diags(clean_edge), (std::vector<D>{{W, "key-beyond-float-precision", 0x2d0,
                                                "AnimList/AnimGroup[0]/RotateX[1]"}}));
  EXPECT_TRUE(has_keys_beyond_float_precision(clean_edge));

  File g = base_model();
  auto& records = group(g, 1).records;
  std::get<AnimKeyBody>(records[0].body).next_key = 4294967295u;
  std::get<AnimKeyBody>(records[1].body).key = 4294967295u;  // Anim[1] at 0x36c, key at +12
  EXPECT_EQ(
      diags(reread(g)),
      (std::vector<D>{{W, "key-beyond-float-precision", 0x378, "AnimList/AnimGroup[1]/Anim[1]"}}));
  EXPECT_TRUE(has_keys_beyond_float_precision(g));
  EXPECT_FALSE(has_keys_beyond_float_precision(base_model()));
}

}  // namespace
}  // namespace niff2
