// The bundled character (content/biped.hpp, data/biped.niff): the file is the generator's
// output, it validates clean, evaluates finite with both engines, loops, and walks: IK reaches
// the foot goals, knees bend forward, the feet touch the ground alternately and slide back while
// planted, the head looks at its target.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "biped.hpp"
#include "niff2/engine.hpp"
#include "niff2/io.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"
#include "niff2/validate.hpp"
#include "samples.hpp"

namespace niff2 {
namespace {

using V3 = std::array<double, 3>;
constexpr double kCycle = content::kBipedCycleFrames;

std::filesystem::path bundled_path() {
  return std::filesystem::path(NIFF2_BIPED_NIFF);  // tests/CMakeLists.txt: the checkout's data/
}

V3 sub(const V3& a, const V3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
double dot(const V3& a, const V3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
double norm(const V3& a) {
  return std::sqrt(dot(a, a));
}

class Biped : public ::testing::Test {
 protected:
  Biped() : file_(content::make_biped()), scene_(file_, "biped.niff") {}

  NodeId node(const std::string& name) const {
    for (std::size_t i = 0; i < scene_.nodes().size(); ++i)
      if (scene_.nodes()[i].name == name) return static_cast<NodeId>(i);
    ADD_FAILURE() << "no node " << name;
    return 0;
  }
  static V3 pos(const std::vector<reference::NodePose>& pose, NodeId n) { return pose[n].position; }
  static V3 axis(const std::vector<reference::NodePose>& pose, NodeId n, int column) {
    const auto c = static_cast<std::size_t>(column) * 3;
    return {pose[n].rotation[c], pose[n].rotation[c + 1], pose[n].rotation[c + 2]};
  }
  // The lower of a foot's heel and toe: 0 when it stands on the ground plane.
  double foot_low(const std::vector<reference::NodePose>& pose, const std::string& side) const {
    return std::min(pos(pose, node(side + "Heel"))[1], pos(pose, node(side + "Toe"))[1]);
  }

  File file_;
  Scene scene_;
};

TEST_F(Biped, WrittenBytesEqualTheBundledFile) {
  const auto on_disk = read_bytes(bundled_path());
  ASSERT_TRUE(on_disk.ok()) << bundled_path() << " is missing (niff2 make-biped writes it)";
  const std::vector<std::uint8_t> bytes = write_file(file_);
  EXPECT_LT(bytes.size(), 100u * 1024u);
  ASSERT_EQ(bytes.size(), on_disk->size()) << "regenerate with: niff2 make-biped data/biped.niff";
  EXPECT_TRUE(bytes == *on_disk) << "regenerate with: niff2 make-biped data/biped.niff";
}

TEST_F(Biped, ValidatesWithoutDiagnosticsAndRoundTrips) {
  const std::vector<std::uint8_t> bytes = write_file(file_);
  auto read = read_file(bytes);
  ASSERT_TRUE(read.ok()) << read.error().message;
  for (const Diagnostic& d : validate_file(*read, 0)) ADD_FAILURE() << to_text(d, "biped.niff");
  const Scene scene(*read, "biped.niff");
  for (const Diagnostic& d : scene.diagnostics()) ADD_FAILURE() << to_text(d, "biped.niff");
  EXPECT_EQ(write_file(*read), bytes);
}

TEST_F(Biped, HasTheRigAndEveryChannelKindAsked) {
  const std::size_t nodes = scene_.nodes().size();
  EXPECT_GE(nodes, 34u);
  EXPECT_LE(nodes, 46u);
  ASSERT_EQ(scene_.chains().size(), 2u);
  for (const IkChain& c : scene_.chains()) {
    EXPECT_FALSE(c.broken);
    EXPECT_FALSE(c.one_joint);
    EXPECT_NE(c.joint1, kNoNode);
    EXPECT_NE(c.effector, kNoNode);
  }
  std::set<u32> interpolations;
  std::set<int> channels;
  auto note = [&](const auto& keys, Channel c) {
    if (!keys.empty()) channels.insert(static_cast<int>(c));
    for (const auto& k : keys) interpolations.insert(k.interpolation);
  };
  for (const AnimGroup& g : file_.anims()->elements) {
    ASSERT_TRUE(g.channels.has_value());
    const ChannelBlock& b = *g.channels;
    note(b.rotate_x, Channel::kRotateX);
    note(b.rotate_y, Channel::kRotateY);
    note(b.rotate_z, Channel::kRotateZ);
    note(b.orientation_xy, Channel::kOrientationXY);
    note(b.translation, Channel::kTranslation);
    note(b.unique_scale, Channel::kUniqueScale);
  }
  EXPECT_EQ(interpolations,
            (std::set<u32>{interp::kConst, interp::kFull, interp::kLinear, interp::kHermite}));
  EXPECT_EQ(channels.size(), 6u);

  // The head's look-at pair, the feet's orientation constraints, the left goal constraint and
  // the right goal from the effector's own translation, the right knee's pole.
  const SceneNode& head = scene_.node(node("Head"));
  EXPECT_TRUE(head.constraints[static_cast<int>(Constraint::kDirection)].active());
  EXPECT_EQ(head.constraints[static_cast<int>(Constraint::kDirection)].target, node("LookTarget"));
  EXPECT_TRUE(head.constraints[static_cast<int>(Constraint::kUpVector)].active());
  for (std::string side : {"L_", "R_"}) {
    const SceneNode& foot = scene_.node(node(side + "Foot"));
    EXPECT_EQ(foot.parent, node(side + "Ankle"));
    EXPECT_TRUE(foot.constraints[static_cast<int>(Constraint::kOrientation)].active());
    EXPECT_EQ(foot.constraints[static_cast<int>(Constraint::kOrientation)].target,
              node(side + "FootTarget"));
    EXPECT_EQ(scene_.node(node(side + "Toe")).parent, node(side + "Foot"));
  }
  const SceneNode& l_ankle = scene_.node(node("L_Ankle"));
  EXPECT_EQ(l_ankle.ik, IkMode::kEffector);
  EXPECT_TRUE(l_ankle.constraints[static_cast<int>(Constraint::kPosition)].active());
  const SceneNode& r_ankle = scene_.node(node("R_Ankle"));
  EXPECT_FALSE(r_ankle.constraints[static_cast<int>(Constraint::kPosition)].active());
  ASSERT_NE(r_ankle.group, nullptr);
  EXPECT_GT(r_ankle.group->channels->translation.size(), 2u);
  EXPECT_TRUE(
      scene_.node(node("R_Thigh")).constraints[static_cast<int>(Constraint::kUpVector)].active());
}

TEST_F(Biped, EveryChannelLoops) {
  EXPECT_EQ(clip_range(file_), (ClipRange{0, kCycle}));
  auto check = [](const auto& keys, const std::string& what) {
    if (keys.size() <= 1) return;
    EXPECT_EQ(keys.front().key, 0u) << what;
    EXPECT_EQ(keys.back().key, content::kBipedCycleFrames) << what;
    EXPECT_EQ(keys.front().value, keys.back().value) << what;
    EXPECT_EQ(keys.front().differential, keys.back().differential) << what;
    EXPECT_EQ(keys.front().interpolation, keys.back().interpolation) << what;
  };
  std::size_t looping = 0;
  for (const AnimGroup& g : file_.anims()->elements) {
    const ChannelBlock& b = *g.channels;
    const std::string n = std::to_string(g.index);
    check(b.rotate_x, n + " RotateX");
    check(b.rotate_y, n + " RotateY");
    check(b.rotate_z, n + " RotateZ");
    check(b.orientation_xy, n + " OrientationXY");
    check(b.translation, n + " Translation");
    check(b.unique_scale, n + " UniqueScale");
    looping += b.translation.size() > 1 ? 1 : 0;
  }
  EXPECT_GE(looping, 4u);
  const auto a = reference::evaluate(scene_, 0.0);
  const auto b = reference::evaluate(scene_, kCycle);
  for (std::size_t n = 0; n < a.size(); ++n)
    for (std::size_t k = 0; k < 16; ++k) EXPECT_NEAR(a[n].world[k], b[n].world[k], 1e-9);
}

TEST_F(Biped, EvaluatesFiniteWithTheReferenceAndTheFastEngine) {
  const auto clip = compile(scene_);
  ASSERT_EQ(clip->node_count(), scene_.nodes().size());
  Evaluator ev(clip);
  std::vector<float> world(ev.world_floats());
  double worst = 0;
  int frames = 0;
  for (double t = -3.0; t < 3 * kCycle; t += 0.37, ++frames) {
    const auto pose = reference::evaluate(scene_, reference::looped_frames(scene_, t));
    ev.evaluate_looped(t, world);
    for (std::size_t n = 0; n < pose.size(); ++n)
      for (std::size_t k = 0; k < 16; ++k) {
        const double r = pose[n].world[k];
        ASSERT_TRUE(std::isfinite(r)) << "reference, frame " << t << " node " << n;
        ASSERT_TRUE(std::isfinite(world[n * 16 + k])) << "fast, frame " << t << " node " << n;
        worst = std::max(worst, std::abs(world[n * 16 + k] - r) / std::max(1.0, std::abs(r)));
      }
  }
  EXPECT_GT(frames, 250);
  EXPECT_LE(worst, 1e-4);  // SEMANTICS.md §7

  // A crowd of them, looped, many steps: finite throughout.
  Crowd crowd;
  for (int i = 0; i < 40; ++i) crowd.add({clip, i * 0.8, 0.8 + 0.01 * i, LoopMode::kLoop});
  std::vector<float> worlds(crowd.world_floats());
  for (int step = 0; step < 200; ++step) {
    crowd.advance(0.5, worlds);
    for (float v : worlds) ASSERT_TRUE(std::isfinite(v)) << "crowd step " << step;
  }
}

TEST_F(Biped, IkReachesTheFootGoalsAndKneesBendForward) {
  for (double t = 0; t < kCycle; t += 0.25) {
    const auto pose = reference::evaluate(scene_, t);
    for (std::string side : {"L_", "R_"}) {
      SCOPED_TRACE(side + " at frame " + std::to_string(t));
      const V3 ankle = pos(pose, node(side + "Ankle"));
      EXPECT_LT(norm(sub(ankle, pos(pose, node(side + "FootTarget")))), 1e-6);
      const V3 hip = pos(pose, node(side + "Thigh"));
      const V3 knee = pos(pose, node(side + "Shin"));
      EXPECT_NEAR(norm(sub(knee, hip)), 0.46, 1e-6);
      EXPECT_NEAR(norm(sub(ankle, knee)), 0.45, 1e-6);
      // The knee is in front of (+Z) the hip–ankle line, and in the leg's sagittal plane.
      const double mid_z = (hip[2] + ankle[2]) / 2;
      EXPECT_GT(knee[2] - mid_z, 0.02);
      EXPECT_LT(std::abs(knee[0] - (hip[0] + ankle[0]) / 2), 0.03);
      // The foot takes its target's orientation.
      for (int c = 0; c < 3; ++c) {
        const V3 a = axis(pose, node(side + "Foot"), c);
        const V3 b = axis(pose, node(side + "FootTarget"), c);
        EXPECT_GT(dot(a, b), 1 - 1e-9);
      }
    }
  }
}

TEST_F(Biped, FeetTouchTheGroundAlternately) {
  const int samples = 256;
  const double planted = 0.01;  // a foot whose heel or toe is lower than this stands
  std::vector<int> support;     // 1 left only, 2 right only, 3 both, 0 none
  double lowest = 1, left_high = 0, right_high = 0;
  int left_down = 0, right_down = 0, flat = 0;
  std::vector<reference::NodePose> prev;
  for (int i = 0; i < samples; ++i) {
    const double t = kCycle * i / samples;
    const auto pose = reference::evaluate(scene_, t);
    const double l = foot_low(pose, "L_"), r = foot_low(pose, "R_");
    lowest = std::min({lowest, l, r});
    left_high = std::max(left_high, l);
    right_high = std::max(right_high, r);
    const bool ld = l < planted, rd = r < planted;
    left_down += ld;
    right_down += rd;
    support.push_back((ld ? 1 : 0) | (rd ? 2 : 0));
    // A flat planted foot slides back (−Z) under the body: a treadmill walk.
    if (!prev.empty())
      for (std::string side : {"L_", "R_"}) {
        const NodeId heel = node(side + "Heel"), toe = node(side + "Toe");
        if (std::abs(pos(pose, heel)[1]) < 1e-6 && std::abs(pos(pose, toe)[1]) < 1e-6 &&
            std::abs(pos(prev, heel)[1]) < 1e-6) {
          ++flat;
          EXPECT_LT(pos(pose, heel)[2], pos(prev, heel)[2]) << side << " frame " << t;
          EXPECT_NEAR(pos(pose, heel)[0], side == "L_" ? 0.11 : -0.11, 1e-6);
        }
      }
    prev = pose;
  }
  EXPECT_GT(flat, samples / 2) << "too few flat-foot samples";  // each foot ~40 % flat
  EXPECT_GT(lowest, -0.002) << "a foot goes through the ground";
  EXPECT_GT(left_high, 0.08) << "the left foot never lifts";
  EXPECT_GT(right_high, 0.08) << "the right foot never lifts";
  for (int down : {left_down, right_down}) {  // each foot stands 50–75 % of the cycle
    EXPECT_GT(down, samples / 2);
    EXPECT_LT(down, samples * 3 / 4);
  }
  EXPECT_EQ(std::count(support.begin(), support.end(), 0), 0) << "both feet in the air: a run";
  // Single-support phases, in cycle order (double support dropped): L, R, L, R, ... exactly
  // one of each per cycle.
  std::vector<int> singles;
  for (int s : support)
    if ((s == 1 || s == 2) && (singles.empty() || singles.back() != s)) singles.push_back(s);
  if (singles.size() > 1 && singles.front() == singles.back()) singles.pop_back();  // cyclic
  EXPECT_EQ(singles.size(), 2u);
  EXPECT_EQ(std::count(singles.begin(), singles.end(), 1), 1);
  EXPECT_EQ(std::count(singles.begin(), singles.end(), 2), 1);
}

TEST_F(Biped, HeadLooksAtItsTargetAndStaysUpright) {
  for (double t = 0; t < kCycle; t += 1.0) {
    const auto pose = reference::evaluate(scene_, t);
    const NodeId head = node("Head");
    V3 to_target = sub(pos(pose, node("LookTarget")), pos(pose, head));
    const double d = norm(to_target);
    for (double& c : to_target) c /= d;
    EXPECT_GT(dot(axis(pose, head, 0), to_target), 1 - 1e-9) << "frame " << t;
    EXPECT_GT(axis(pose, head, 1)[1], 0.98) << "frame " << t;             // Y up
    EXPECT_GT(pos(pose, node("Nose"))[2], pos(pose, head)[2] + 0.09);     // faces +Z
    EXPECT_GT(pos(pose, node("HeadTop"))[1], pos(pose, head)[1] + 0.15);  // head on top
  }
}

}  // namespace
}  // namespace niff2
