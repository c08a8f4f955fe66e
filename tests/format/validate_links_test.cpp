// The link checks of validate_file (engine/format/validate_links.cpp), one test per
// diagnostic code. Each takes the base model of format_test_util.hpp, breaks one thing, writes it
// and reads it back (so elements carry real offsets), and checks the exact (severity, code,
// offset, path). Offsets were worked out by hand from the base model's layout
// (niff2-anim-format.md §2–§10).

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "format_test_util.hpp"
#include "niff2/io.hpp"
#include "niff2/scene.hpp"
#include "niff2/validate.hpp"

namespace niff2 {
namespace {

using format_test::base_model;
using format_test::channels;
using format_test::D;
using format_test::diags;
using format_test::E;
using format_test::group;
using format_test::obj;
using format_test::reread;
using format_test::W;

// ---- links ------------------------------------------------------------------------------------

TEST(FormatValidateLinks, LinkOutOfRangeOnObjs) {
  File f = base_model();
  obj(f, 0).child_links[0] = 7;
  obj(f, 1).parent_link = 2;
  obj(f, 1).anim_link = 2;
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{{E, "link-out-of-range", 0x144, "ObjList/Obj[0]/obj_child_link[0]"},
                            {E, "link-out-of-range", 0x1a0, "ObjList/Obj[1]/obj_parent_link"},
                            {E, "link-out-of-range", 0x1ac, "ObjList/Obj[1]/obj_anim_link"}}));
}

TEST(FormatValidateLinks, LinkOutOfRangeOnSceneAndNames) {
  File f = base_model();
  f.find<SceneList>()->obj_links[0] = 3;
  group(f, 0).name_index = 9;
  obj(f, 1).name_index = kNone;  // no name: fine
  EXPECT_EQ(
      diags(reread(f)),
      (std::vector<D>{{E, "link-out-of-range", 0xb4, "SceneList/scene_obj_link[0]"},
                      {E, "link-out-of-range", 0x208, "AnimList/AnimGroup[0]/anim_name_index"}}));
}

TEST(FormatValidateLinks, LinkOutOfRangeOnIkNodes) {
  File f = base_model();
  ChainRoot root;        // at 0x490 + 28 = 0x4ac, 44 bytes
  root.joint_index = 0;  // no JointList elements
  root.obj_index = {1, 5};
  f.find<ChainRootList>()->elements = {root};
  finalize_sizes(f);
  EXPECT_EQ(
      diags(reread(f)),
      (std::vector<D>{{E, "link-out-of-range", 0x4cc, "ChainRootList/ChainRoot[0]/joint_index"},
                      {E, "link-out-of-range", 0x4dc, "ChainRootList/ChainRoot[0]/obj_index[1]"}}));
}

// ---- billboard links ----------------------------------------------------------------------------

TEST(FormatValidateLinks, BillboardLinkOutOfRange) {
  File f = base_model();
  AnimRecord r;
  r.tag = tag::kAnimBillboardObj;
  r.body = AnimBillboardBody{5, 1};  // look-at Obj 5 of 2
  group(f, 1).anim_type = static_cast<u32>(AnimType::kBillboardObj);
  group(f, 1).records = {r};
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "constraint-target-out-of-range", 0x338,
                                               "AnimList/AnimGroup[1]/Anim[0]"}}));
}

// S§8.6 gives the look-at and upper fields no "none" value: 0xffffffff is out of range like any
// index past the ObjList (the Scene evaluates it so, and reports it).
TEST(FormatValidateLinks, BillboardLinkOfAllOnesIsOutOfRange) {
  File f = base_model();
  AnimRecord r;
  r.tag = tag::kAnimBillboardObj;
  r.body = AnimBillboardBody{kNone, kNone};
  group(f, 1).anim_type = static_cast<u32>(AnimType::kBillboardObj);
  group(f, 1).records = {r};
  finalize_sizes(f);
  EXPECT_EQ(diags(reread(f)),
            (std::vector<D>{
                {E, "constraint-target-out-of-range", 0x338, "AnimList/AnimGroup[1]/Anim[0]"},
                {E, "constraint-target-out-of-range", 0x33c, "AnimList/AnimGroup[1]/Anim[0]"}}));
}

// ---- constraint slots (group 1's block is at 0x3ac; slot 4 kind 0x3f0, index 0x3f4,
//      external file 0x428, external name 0x42c) -------------------------------------------------

TEST(FormatValidateLinks, ConstraintSlotUnusedIsAWarning) {
  File f = base_model();
  channels(f, 1).targets[4] = {tag::kObjList, 0};
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{W, "constraint-slot-unused", 0x3f0,
                                               "AnimList/AnimGroup[1]/PositionConstraint"}}));
}

TEST(FormatValidateLinks, ConstraintTargetMissing) {
  File f = base_model();
  channels(f, 1).use_animation_channel = constraint_bit(Constraint::kPosition);
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "constraint-target-missing", 0x3f0,
                                               "AnimList/AnimGroup[1]/PositionConstraint"}}));
  channels(f, 1).external[4].file_name_index = 0;  // only one of the two external names
  EXPECT_EQ(diags(reread(f)), (std::vector<D>{{E, "constraint-target-missing", 0x428,
                                               "AnimList/AnimGroup[1]/PositionConstraint"}}));
}

TEST(FormatValidateLinks, ConstraintTargetOutOfRange) {
  const std::string path = "AnimList/AnimGroup[1]/PositionConstraint";
  auto with = [](ConstraintTarget t, ExternalRef e) {
    File f = base_model();
    channels(f, 1).use_animation_channel = constraint_bit(Constraint::kPosition);
    channels(f, 1).targets[4] = t;
    channels(f, 1).external[4] = e;
    return diags(reread(f));
  };
  EXPECT_EQ(with({tag::kObjList, 2}, {}),
            (std::vector<D>{{E, "constraint-target-out-of-range", 0x3f4, path}}));
  EXPECT_EQ(with({tag::kJointList, 0}, {}),
            (std::vector<D>{{E, "constraint-target-out-of-range", 0x3f4, path}}));
  EXPECT_EQ(with({0x00030000, 0}, {}),
            (std::vector<D>{{E, "constraint-target-out-of-range", 0x3f0, path}}));
  EXPECT_EQ(with({tag::kObjList, kNone}, {}),
            (std::vector<D>{{E, "constraint-target-out-of-range", 0x3f0, path}}));
  EXPECT_EQ(with({}, {0, 1}),  // the ExternalNameList is empty
            (std::vector<D>{{E, "constraint-target-out-of-range", 0x428, path},
                            {E, "constraint-target-out-of-range", 0x42c, path}}));
  EXPECT_EQ(with({tag::kObjList, 1}, {}), std::vector<D>{});  // in range
}

// ---- the Scene names the same words ------------------------------------------------------------

// `niff2 validate` shows validate_file's diagnostics and only the Scene-only codes of the Scene's
// (is_scene_only_code): the Scene's other diagnostics must be validate_file's, at the same word
// (format/link_offsets.hpp). Each broken model above, through a Scene.
TEST(FormatValidateLinks, SceneReportsItsLinkErrorsAtTheValidatorsWords) {
  auto scene_diags = [](const File& f) {
    std::vector<D> out;
    const Scene scene(f, "f.niff");
    for (const Diagnostic& d : scene.diagnostics())
      if (!is_scene_only_code(d.code)) out.push_back({d.severity, d.code, d.offset, d.path});
    std::sort(out.begin(), out.end());
    return out;
  };
  std::vector<File> broken;
  {
    File f = base_model();
    obj(f, 0).child_links[0] = 7;
    obj(f, 1).parent_link = 2;
    obj(f, 1).anim_link = 2;
    broken.push_back(reread(f));
  }
  {
    File f = base_model();
    ChainRoot root;
    root.anim_index = 9;
    root.obj_index = {1, 5};
    f.find<ChainRootList>()->elements = {root};
    finalize_sizes(f);
    broken.push_back(reread(f));
  }
  for (u32 lookat : {5u, kNone}) {
    File f = base_model();
    AnimRecord r;
    r.tag = tag::kAnimBillboardObj;
    r.body = AnimBillboardBody{lookat, 7};
    group(f, 1).anim_type = static_cast<u32>(AnimType::kBillboardObj);
    group(f, 1).records = {r};
    finalize_sizes(f);
    broken.push_back(reread(f));
  }
  for (auto [t, e] : {std::pair<ConstraintTarget, ExternalRef>{{tag::kObjList, 2}, {}},
                      {{0x00030000, 0}, {}},
                      {{tag::kObjList, kNone}, {}},
                      {{}, {0, 1}},
                      {{}, {kNone, 0}}}) {
    File f = base_model();
    channels(f, 1).use_animation_channel = constraint_bit(Constraint::kPosition);
    channels(f, 1).targets[4] = t;
    channels(f, 1).external[4] = e;
    broken.push_back(reread(f));
  }
  for (std::size_t i = 0; i < broken.size(); ++i) {
    SCOPED_TRACE("model " + std::to_string(i));
    const std::vector<D> scene = scene_diags(broken[i]);
    const std::vector<D> validator = diags(broken[i]);
    EXPECT_FALSE(scene.empty());
    for (const D& d : scene)
      EXPECT_NE(std::find(validator.begin(), validator.end(), d), validator.end())
          << d << " is not among validate_file's";
  }
}

}  // namespace
}  // namespace niff2
