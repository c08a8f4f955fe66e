// Step 4 of compile (compile/roles.hpp): the roles of a slot write each input plane its spec needs
// exactly once (clip_data.hpp, InputPlane), each component is judged by what its plane holds
// (segment_conditioning.hpp, Measure), and a merged track's components are in plane order.
#include <gtest/gtest.h>

#include <array>
#include <set>
#include <string>

#include "compile/roles.hpp"
#include "generate.hpp"
#include "model_builder.hpp"

namespace niff2::compiler {
namespace {

// The planes a spec needs, from its inputs alone (clip_data.hpp, InputPlane).
std::array<int, kInputPlanes> needed_planes(const LocalSpec& s) {
  std::array<int, kInputPlanes> need{};
  auto fill = [&](int from, int count) {
    for (int p = from; p < from + count; ++p) need[static_cast<std::size_t>(p)] = 1;
  };
  if (s.source == Source::kNone) return need;
  if (s.flags & kHasTranslation) fill(kPlaneT, 3);
  if (s.flags & (kHasUniqueScale | kHasClassicalScale)) fill(kPlaneScale, 3);
  if (s.rotation == RotationKind::kEuler) fill(kPlaneEuler, 3);
  if (s.rotation == RotationKind::kAxis) fill(kPlaneAux, 7);  // axis, angle, key i's axis
  if (s.rotation == RotationKind::kOxy) fill(kPlaneAux, 6);   // X, Y
  return need;
}

// How the value of a plane is judged: angles as angles, the vectors §2 normalises as
// directions, everything else as values.
Measure plane_measure(int plane, RotationKind rotation) {
  if (plane >= kPlaneEuler && plane < kPlaneScale) return Measure::kAngle;
  if (plane < kPlaneAux) return Measure::kValue;
  if (rotation == RotationKind::kAxis && plane == kPlaneAux + 3) return Measure::kAngle;
  return Measure::kDirection;
}

// Every plane written exactly once by the roles the spec has, each component judged right.
void expect_roles_cover(const LocalSpec& s) {
  std::array<int, kInputPlanes> written{};
  for (int r = 0; r < kRoleCount; ++r) {
    const Role role = static_cast<Role>(r);
    if (!has_role(s, role)) continue;
    const int components = class_components(role_class(role));
    const std::vector<Measure> measures = role_measures(role);
    EXPECT_TRUE(measures.empty() || measures.size() == static_cast<std::size_t>(components))
        << "role " << r;
    for (int j = 0; j < components; ++j) {
      const int plane = role_plane(role) + j;
      ++written[static_cast<std::size_t>(plane)];
      const Measure m = measures.empty() ? Measure::kValue : measures[static_cast<std::size_t>(j)];
      if (class_cubic(role_class(role))) {  // hold records are constant: never split
        EXPECT_EQ(m, plane_measure(plane, s.rotation)) << "role " << r << " component " << j;
      }
    }
    if (role_class(role) == TrackClass::kAxis)  // key i's axis, beside the interpolated one
      for (int j = 4; j < 7; ++j) ++written[static_cast<std::size_t>(kPlaneAux + j)];
  }
  EXPECT_EQ(written, needed_planes(s));
}

TEST(CompileRoles, EveryNeededPlaneWrittenOnceOnRandomFiles) {
  std::set<std::pair<int, int>> seen;  // (source, merge)
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    const File file = content::make_random_file(seed);
    for (const AnimGroup& g : file.anims()->elements) {
      for (IkMode mode : {IkMode::kOrdinary, IkMode::kJoint0, IkMode::kEffector}) {
        SceneNode node;
        node.group = &g;
        node.ik = mode;
        const LocalSpec s = node_spec(node);
        SCOPED_TRACE("seed " + std::to_string(seed) + " group " + std::to_string(g.index));
        expect_roles_cover(s);
        seen.insert({static_cast<int>(s.source), static_cast<int>(s.merge)});
      }
    }
  }
  EXPECT_GE(seen.size(), 6u);  // not vacuous: several sources and merges met
}

TEST(CompileRoles, EveryMergeAndRotationByHand) {
  content::ModelBuilder b;
  b.group().translation_key(0, {1, 2, 3}).rotate_x_key(0, 1).unique_scale_key(0, {2, 2, 2});
  b.group().translation_key(0, {1, 2, 3}).rotate_y_key(0, 1).classical_scale_key(0, {2, 2, 2});
  b.group().translation_key(0, {1, 2, 3}).rotate_z_key(0, 1).classical_scale_key(5, {2, 2, 2});
  b.group().translation(1, 2, 3).rotate_y(1);
  b.group().translation_key(5, {1, 2, 3}).rotate_x_key(0, 1).rotate_z_key(0, 1);
  b.group().rotate_x_key(0, 1).rotate_z_key(3, 1).unique_scale(1, 2, 3);
  b.group().translation(1, 2, 3).rotate_axis({0, 0, 1}, 1);
  b.group().unique_scale(1, 2, 3).orientation_xy({1, 0, 0}, {0, 1, 0});
  b.group().niff1_key(0, {1, 2, 3}).niff1_key(4, {1, 2, 3});
  b.group().niff1_full({1, 2, 3});
  const File file = b.build();
  std::set<int> merges;
  for (const AnimGroup& g : file.anims()->elements) {
    SceneNode node;
    node.group = &g;
    const LocalSpec s = node_spec(node);
    SCOPED_TRACE("group " + std::to_string(g.index));
    EXPECT_NE(s.source, Source::kNone);
    expect_roles_cover(s);
    merges.insert(static_cast<int>(s.merge));
  }
  EXPECT_EQ(merges.size(), 4u);  // all four Merge kinds were covered
}

TEST(CompileRoles, MergedTrackComponentsAreInPlaneOrder) {
  // T, RotateX, RotateZ and UniqueScale on frames 0 and 10: one 9-component track whose record i
  // starts (u = 0) at key i's (t, x, 0, z, u), RotateY absent so angle 0.
  content::ModelBuilder b;
  auto g = b.group();
  g.translation_key(0, {1, 2, 3}).translation_key(10, {4, 5, 6});
  g.rotate_x_key(0, 0.25f).rotate_x_key(10, 0.5f);
  g.rotate_z_key(0, -0.25f).rotate_z_key(10, -0.5f);
  g.unique_scale_key(0, {2, 3, 4}).unique_scale_key(10, {5, 6, 7});
  const File file = b.build();
  SceneNode node;
  node.group = &file.anims()->elements[0];
  const LocalSpec s = node_spec(node);
  ASSERT_TRUE(has_role(s, kRoleTranslationEulerUniqueScale));
  SplitBudget budget;
  std::vector<float> records;
  RecordWriter writer(role_class(kRoleTranslationEulerUniqueScale), records, budget);
  const TrackRange range = write_track(s, kRoleTranslationEulerUniqueScale, writer);
  const std::size_t stride = static_cast<std::size_t>(class_stride(TrackClass::kVec9));
  ASSERT_EQ(range, (TrackRange{0, static_cast<std::int32_t>(stride)}));
  const float want[2][9] = {{1, 2, 3, 0.25f, 0, -0.25f, 2, 3, 4},
                            {4, 5, 6, 0.5f, 0, -0.5f, 5, 6, 7}};
  for (std::size_t i = 0; i < 2; ++i)
    for (std::size_t c = 0; c < 9; ++c)
      EXPECT_EQ(records[i * stride + kRecordCoef + c], want[i][c]) << "key " << i << " comp " << c;
}

}  // namespace
}  // namespace niff2::compiler
