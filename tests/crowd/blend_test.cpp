// Layer blending (docs/blending.md): the definition on hand-worked cases (reference), the Crowd's
// blended instances against reference::evaluate_blend on the samples, generated rigs and random
// files with random weights, masks and crossfades, bitwise equality across ISAs and cache modes,
// crossfade arithmetic, clip replacement and the errors of the calls.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "crowd_rigs.hpp"
#include "crowd_test_util.hpp"
#include "engine_test_util.hpp"
#include "generate.hpp"
#include "model_builder.hpp"
#include "niff2/engine.hpp"
#include "niff2/reference.hpp"

namespace niff2 {
namespace {

using content::ModelBuilder;
using crowd_test::same_bits;

constexpr double kPi = std::numbers::pi;

// ---- the definition, by hand --------------------------------------------------------------

// One Obj with a constant translation, rotation about Z and unique scale.
File one_node(float tx, float angle, float scale) {
  ModelBuilder b;
  auto g = b.group();
  g.translation(tx, 0, 0).rotate_z(angle).unique_scale(scale, scale, scale);
  b.obj("Node").anim(g);
  return b.build();
}

std::vector<reference::NodePose> blend_two(const Scene& a, double wa, const Scene& b, double wb,
                                           std::vector<float> mask_b = {}) {
  static const std::vector<double> kFrames = {0.0};
  const reference::BlendLayer layers[2] = {{&a, kFrames, wa, {}, {}},
                                           {&b, kFrames, wb, mask_b, {}}};
  return reference::evaluate_blend(layers);
}

// The rotation about Z by `angle`, column-major, against a pose's Q.
void expect_rotation_z(const reference::NodePose& pose, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  const double expected[9] = {c, s, 0, -s, c, 0, 0, 0, 1};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(pose.rotation[i], expected[i], 1e-12) << "entry " << i;
}

TEST(BlendDefinition, TwoLayersWeighedByHand) {
  const File fa = one_node(0, 0, 1), fb = one_node(4, static_cast<float>(kPi / 2), 3);
  const Scene a(fa, "a.niff"), b(fb, "b.niff");
  // Weights 3 : 1. t = (3·0 + 1·4) / 4 = 1; scale (3·1 + 1·3) / 4 = 1.5; the rotation is that of
  // 3·(1, 0, 0, 0) + (cos 45°, 0, 0, sin 45°): about Z by 2·atan(sin 45° / (3 + cos 45°)), 45°
  // being half of the file's float π/2.
  const auto pose = blend_two(a, 3, b, 1);
  ASSERT_EQ(pose.size(), 1u);
  EXPECT_NEAR(pose[0].position[0], 1.0, 1e-12);
  EXPECT_NEAR(pose[0].position[1], 0.0, 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(pose[0].unique_scale[i], 1.5, 1e-12);
  const double b_angle = static_cast<double>(static_cast<float>(kPi / 2));  // as the file has it
  const double blended = 2 * std::atan(std::sin(b_angle / 2) / (3 + std::cos(b_angle / 2)));
  expect_rotation_z(pose[0], blended);
  // The angle really is the quaternions', not the weighted mean of the angles (22.5°).
  EXPECT_GT(std::abs(blended - kPi / 8), 0.01);

  // A weight sum other than 1 means the same: weights are relative.
  const auto scaled = blend_two(a, 0.75, b, 0.25);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(scaled[0].world[i], pose[0].world[i], 1e-12);
}

TEST(BlendDefinition, ZeroWeightsMasksAndTheShortWay) {
  const File fa = one_node(2, 0.5f, 2), fb = one_node(-6, -1.0f, 4);
  const Scene a(fa, "a.niff"), b(fb, "b.niff");
  const auto alone_a = reference::evaluate(a, 0.0);
  const auto alone_b = reference::evaluate(b, 0.0);
  // A layer of weight 0, or masked out at the node, does not count.
  for (const auto& pose : {blend_two(a, 1, b, 0), blend_two(a, 1, b, 1, {0.0f})})
    for (int i = 0; i < 16; ++i) EXPECT_NEAR(pose[0].world[i], alone_a[0].world[i], 1e-12);
  // Layer 0 not counting: layer 1 alone.
  const auto only_b = blend_two(a, 0, b, 2);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(only_b[0].world[i], alone_b[0].world[i], 1e-12);
  // No layer counting: layer 0's own values.
  const auto none = blend_two(a, 0, b, 0);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(none[0].world[i], alone_a[0].world[i]);
  // A mask weight between: W_b = 1 · 0.5 against W_a = 1, so t = (2 − 3) / 1.5.
  const auto half = blend_two(a, 1, b, 1, {0.5f});
  EXPECT_NEAR(half[0].position[0], (2.0 - 3.0) / 1.5, 1e-12);

  // Rotations 0 and 2π − 0.2 about Z are 0.2 apart: their quaternions lie in opposite
  // hemispheres and the blend takes the short way, to −0.1, not π − 0.1.
  const File fc = one_node(0, 0, 1), fd = one_node(0, static_cast<float>(2 * kPi - 0.2), 1);
  const Scene c(fc, "c.niff"), d(fd, "d.niff");
  const double turned = static_cast<double>(static_cast<float>(2 * kPi - 0.2)) - 2 * kPi;
  expect_rotation_z(blend_two(c, 1, d, 1)[0], turned / 2);
}

TEST(BlendDefinition, OneLayerIsThePlainEvaluation) {
  const File file = crowd_rigs::make_constrained_rig(5, 8, 60);
  const Scene scene(file, "rig.niff");
  for (double t : {0.0, 13.25, 59.0}) {
    const std::vector<double> frames(scene.file_count(), t);
    const reference::BlendLayer layer{&scene, frames, 0.3, {}, {}};
    const auto blended = reference::evaluate_blend({&layer, 1});
    const auto plain = reference::evaluate(scene, t);
    ASSERT_EQ(blended.size(), plain.size());
    for (std::size_t n = 0; n < plain.size(); ++n) EXPECT_EQ(blended[n].world, plain[n].world);
  }
}

TEST(BlendDefinition, RejectsLayersOfDifferentRigs) {
  const File fa = one_node(0, 0, 1);
  const File fb = crowd_rigs::make_plain_rig(1, 4, 20);
  const Scene a(fa, "a.niff"), b(fb, "b.niff");
  const std::vector<double> frames = {0.0};
  const reference::BlendLayer layers[2] = {{&a, frames, 1, {}, {}}, {&b, frames, 1, {}, {}}};
  EXPECT_THROW(reference::evaluate_blend(layers), std::invalid_argument);
  const std::vector<float> bad_mask = {1, 1};
  const reference::BlendLayer masked[2] = {{&a, frames, 1, {}, {}}, {&a, frames, 1, bad_mask, {}}};
  EXPECT_THROW(reference::evaluate_blend(masked), std::invalid_argument);
  EXPECT_THROW(reference::evaluate_blend({}), std::invalid_argument);
}

TEST(BlendDefinition, SubtreeMasks) {
  // The benchmark skeleton (crowd_rigs.hpp): 0 hips, 1-3 spine, 4 neck, 5 head, 6-9 the left
  // clavicle, upper arm, forearm and hand, 10-24 its fingers, 25-43 the right arm, 44-51 the
  // legs, 52-63 face bones on the head.
  const File file = crowd_rigs::make_plain_rig(3, 4, 20);
  const Scene scene(file, "rig.niff");
  const auto count = [](const std::vector<float>& m, float v) {
    return std::count(m.begin(), m.end(), v);
  };
  const auto hand = subtree_mask(scene, 9);
  EXPECT_EQ(count(hand, 1.0f), 16);
  for (NodeId v = 0; v < 64; ++v) EXPECT_EQ(hand[v], v >= 9 && v <= 24 ? 1.0f : 0.0f) << v;
  const auto upper = subtree_mask(scene, 3, 0.75f, 0.25f);  // the top of the spine
  EXPECT_EQ(count(upper, 0.75f), 1 + 1 + 1 + 12 + 2 * 19);
  EXPECT_EQ(upper[44], 0.25f);
  EXPECT_EQ(count(subtree_mask(scene, 0), 1.0f), 64);
  EXPECT_THROW(subtree_mask(scene, 64), std::out_of_range);
}

// An additive clip: translation x from 1 to 5, rotation about Z from 0.2 to 0.2 + π/2 and
// unique scale from 2 to 3 over frames 0 to 10 (linear keys).
File additive_node() {
  ModelBuilder b;
  auto g = b.group();
  g.translation_key(0, {1, 0, 0}).translation_key(10, {5, 0, 0});
  g.rotate_z_key(0, 0.2f).rotate_z_key(10, static_cast<float>(0.2 + kPi / 2));
  g.unique_scale_key(0, {2, 2, 2}).unique_scale_key(10, {3, 3, 3});
  b.obj("Node").anim(g);
  return b.build();
}

TEST(BlendDefinition, AdditiveLayersAddTheirDifferenceFromTheReference) {
  const File fa = one_node(2, 0.5f, 2), fb = one_node(-6, -1.0f, 4), fd = additive_node();
  const Scene a(fa, "a.niff"), b(fb, "b.niff"), d(fd, "d.niff");
  const std::vector<double> zero = {0.0}, end = {10.0}, middle = {5.0};
  // The rotation the clip makes from frame 0 to 10, as its float keys have it.
  const double turn =
      static_cast<double>(static_cast<float>(0.2 + kPi / 2)) - static_cast<double>(0.2f);
  const auto add_d = [&](double w, std::span<const double> at, std::span<const double> ref,
                         std::vector<float> mask = {}) {
    const reference::BlendLayer layers[2] = {{&a, zero, 1, {}, {}}, {&d, at, w, mask, ref}};
    return reference::evaluate_blend(layers)[0];
  };
  // Weight 1, frame 10 over reference 0: t 2 + (5 − 1), scale 2 · 3/2, rotation 0.5 + turn.
  const auto full = add_d(1, end, zero);
  EXPECT_NEAR(full.position[0], 6.0, 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(full.unique_scale[i], 3.0, 1e-12);
  expect_rotation_z(full, static_cast<double>(0.5f) + turn);
  // Weight 1/2: half the translation, scale 2 · (1 + (3/2 − 1) / 2), and the normalised
  // (1 − w)·1 + w·d of the identity and the quarter turn bisects it: half the angle.
  const auto half = add_d(0.5, end, zero);
  EXPECT_NEAR(half.position[0], 4.0, 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(half.unique_scale[i], 2.5, 1e-12);
  expect_rotation_z(half, static_cast<double>(0.5f) + turn / 2);
  // At its reference frame the layer adds nothing; masked out or at weight 0 neither.
  const auto alone = reference::evaluate(a, 0.0)[0];
  for (const auto& pose : {add_d(1, middle, middle), add_d(0, end, zero), add_d(1, end, zero, {0})})
    for (int i = 0; i < 16; ++i) EXPECT_NEAR(pose.world[i], alone.world[i], 1e-12) << i;
  // The reference is any frame: frame 5 over reference 10 takes back half of the motion.
  const auto back = add_d(1, middle, end);
  EXPECT_NEAR(back.position[0], 2.0 - 2.0, 1e-6);  // linear keys: t(5) = 3 against t(10) = 5
  expect_rotation_z(back, static_cast<double>(0.5f) - turn / 2);

  // Over a blend: the difference goes onto the blended values (1 : 1 of a and b here), and
  // onto layer 0's own where no blended layer counts.
  const reference::BlendLayer three[3] = {
      {&a, zero, 1, {}, {}}, {&b, zero, 1, {}, {}}, {&d, end, 1, {}, zero}};
  const auto over = reference::evaluate_blend(three)[0];
  EXPECT_NEAR(over.position[0], (2.0 - 6.0) / 2 + 4.0, 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(over.unique_scale[i], (2.0 + 4.0) / 2 * 1.5, 1e-12);
  expect_rotation_z(over, (static_cast<double>(0.5f) + static_cast<double>(-1.0f)) / 2 + turn);
  const reference::BlendLayer unweighted[2] = {{&a, zero, 0, {}, {}}, {&d, end, 1, {}, zero}};
  EXPECT_NEAR(reference::evaluate_blend(unweighted)[0].position[0], 6.0, 1e-12);

  // Layer 0 cannot be additive; a reference needs a frame per file.
  const reference::BlendLayer first[2] = {{&d, end, 1, {}, zero}, {&a, zero, 1, {}, {}}};
  EXPECT_THROW(reference::evaluate_blend(first), std::invalid_argument);
  const std::vector<double> two = {0.0, 0.0};
  const reference::BlendLayer wrong[2] = {{&a, zero, 1, {}, {}}, {&d, end, 1, {}, two}};
  EXPECT_THROW(reference::evaluate_blend(wrong), std::invalid_argument);
}

TEST(CrowdAdditive, TheCrowdAddsTheDifferenceAsTheReferenceDoes) {
  const File fa = one_node(2, 0.5f, 2), fd = additive_node();
  const Scene a(fa, "a.niff"), d(fd, "d.niff");
  for (const std::string& isa : engine_test::isas()) {
    SCOPED_TRACE(isa);
    CrowdOptions o;
    o.isa = isa;
    Crowd crowd(o);
    const auto ca = compile(a), cd = compile(d);
    ASSERT_NO_THROW(crowd.add({ca, 0, 1, LoopMode::kClamp}));
    CrowdLayer base{ca, 0, 1, LoopMode::kClamp, 1, {}};
    CrowdLayer add{cd, 10, 0, LoopMode::kClamp, 0.5, {}};
    add.additive = true;
    add.reference_frame = 0;
    const CrowdLayer layers[2] = {base, add};
    crowd.set_layers(0, layers);
    std::vector<float> world(crowd.world_floats());
    crowd.advance(0, world);
    const std::vector<double> zero = {0.0}, end = {10.0};
    const reference::BlendLayer ref[2] = {{&a, zero, 1, {}, {}}, {&d, end, 0.5, {}, zero}};
    engine_test::Worst w;
    engine_test::compare(reference::evaluate_blend(ref), world, "additive", w);
    EXPECT_LE(w.excess, 1.0);
    EXPECT_NEAR(world[12], 4.0f, 1e-5f);  // the translation column
  }
}

// ---- the crowd against the reference ------------------------------------------------------

// The same file with every channel key's value and differential moved by a random amount (key
// frames and interpolations kept): the same rig with other keys.
File perturbed(const File& file, std::uint64_t seed) {
  File out = file;
  AnimList* anims = out.find<AnimList>();
  if (anims == nullptr) return out;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> delta(-0.2f, 0.2f);
  auto move = [&](auto& keys) {
    for (auto& k : keys) {
      for (auto& v : k.value) v = static_cast<float>(v) + delta(rng);
      for (auto& v : k.differential) v = static_cast<float>(v) + 0.1f * delta(rng);
    }
  };
  for (AnimGroup& g : anims->elements) {
    if (!g.channels) continue;
    ChannelBlock& c = *g.channels;
    move(c.rotate_axis);
    move(c.rotate_x);
    move(c.rotate_y);
    move(c.rotate_z);
    move(c.orientation_xy);
    move(c.translation);
    move(c.unique_scale);
    move(c.classical_scale);
  }
  return out;
}

// A rig's variants: layer k plays clips[k] (compiled from scenes[k], the same rig).
struct RigFamily {
  std::string name;
  std::vector<File> files;  // one file a scene (kept alive for the scenes)
  std::vector<std::unique_ptr<Scene>> scenes;
  std::vector<std::shared_ptr<const CompiledClip>> clips;
};

// The base file and up to three perturbed variants, each of which the engine plays within §7 on
// its own (an IK chain that a perturbation drives to the edge of its reach can part float from
// double there without any blend: such a variant is not a test of blending, and is left out).
RigFamily family(std::string name, const File& base, std::uint64_t seed, const CompileOptions& o) {
  RigFamily f;
  f.name = std::move(name);
  f.files.push_back(base);
  for (std::uint64_t k = 1; k <= 8 && f.files.size() < kMaxCrowdLayers; ++k) {
    File variant = perturbed(base, seed + k);
    const Scene scene(variant, "rig.niff");
    if (engine_test::differential(scene, engine_test::probe_frames(scene)).excess <= 0.5)
      f.files.push_back(std::move(variant));
  }
  for (const File& file : f.files) {
    f.scenes.push_back(std::make_unique<Scene>(file, "rig.niff"));
    f.clips.push_back(compile(*f.scenes.back(), o));
  }
  return f;
}

// The reference blend of instance i of the crowd, from its layers' times (moved by `shift`
// frames) and weights.
std::vector<reference::NodePose> reference_blend(const RigFamily& f, const Crowd& crowd,
                                                 std::size_t i,
                                                 const std::vector<std::size_t>& clip_of_layer,
                                                 const std::vector<LoopMode>& loops,
                                                 const std::vector<std::vector<float>>& masks,
                                                 const std::vector<std::optional<double>>& refs,
                                                 double shift = 0) {
  const std::size_t layers = crowd.layer_count(i);
  std::vector<std::vector<double>> frames(layers), reference_frames(layers);
  const auto frames_at = [&](std::size_t k, double t) {
    const Scene& scene = *f.scenes[clip_of_layer[k]];
    return loops[k] == LoopMode::kLoop ? reference::looped_frames(scene, t)
                                       : std::vector<double>(scene.file_count(), t);
  };
  std::vector<reference::BlendLayer> bl;
  for (std::size_t k = 0; k < layers; ++k) {
    frames[k] = frames_at(k, crowd.time(i, k) + shift);
    if (refs[k]) reference_frames[k] = frames_at(k, *refs[k]);
  }
  for (std::size_t k = 0; k < layers; ++k)
    bl.push_back({f.scenes[clip_of_layer[k]].get(), frames[k], crowd.weight(i, k), masks[k],
                  reference_frames[k]});
  return reference::evaluate_blend(bl);
}

// Instances of random layer counts (1 to 4), clips, weights (a few 0), masks (some nodes 0, 1 or
// between), speeds and loop modes, stepped and compared with the reference at every step.
// Whether the reference pose is well conditioned in time: moving every layer's time by 1e-5
// frames (about the rounding of a float frame near 100, which is what the engine samples at, §7)
// moves no entry by more than twice the tolerance (20 units a frame). A blended pose can take
// an IK chain to the edge of its reach, where no float evaluation meets §7 (random file 29:
// 300 units a frame, 100 times its speed elsewhere), though each clip alone is fine.
bool well_conditioned(const std::vector<reference::NodePose>& ref,
                      const std::vector<reference::NodePose>& shifted) {
  engine_test::Worst w;
  std::vector<float> as_float;
  for (const auto& pose : shifted)
    for (double v : pose.world) as_float.push_back(static_cast<float>(v));
  engine_test::compare(ref, as_float, "shifted", w);
  return w.excess <= 2;
}

// nullopt when the family's clips compiled to different layouts (the key forms choose track
// classes from the keys: to the engine, another rig). `ill_conditioned` counts the poses left
// out (well_conditioned).
std::optional<engine_test::Worst> crowd_against_reference(const RigFamily& f,
                                                          const CrowdOptions& options,
                                                          std::uint64_t seed, std::size_t& compared,
                                                          std::size_t& ill_conditioned,
                                                          int instances = 20, int steps = 4) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0, 1);
  Crowd crowd(options);
  const std::size_t nodes = f.clips[0]->node_count();
  struct Setup {
    std::vector<std::size_t> clip;
    std::vector<LoopMode> loop;
    std::vector<std::vector<float>> mask;
    std::vector<std::optional<double>> reference;  // an additive layer's reference frame
  };
  std::vector<Setup> setups;
  const ClipRange range = f.clips[0]->range(0);
  for (int i = 0; i < instances; ++i) {
    const std::size_t index = crowd.add({f.clips[0], 0, 1, LoopMode::kClamp});
    const std::size_t layers = 1 + static_cast<std::size_t>(rng() % kMaxCrowdLayers);
    Setup s;
    std::vector<CrowdLayer> ls;
    for (std::size_t k = 0; k < layers; ++k) {
      CrowdLayer l;
      s.clip.push_back(static_cast<std::size_t>(rng() % f.clips.size()));
      l.clip = f.clips[s.clip.back()];
      l.start = range.start - 2 + (range.end - range.start + 4) * uni(rng);
      l.speed = uni(rng) < 0.2 ? -0.5 : 0.25 + uni(rng);
      l.loop = uni(rng) < 0.5 ? LoopMode::kLoop : LoopMode::kClamp;
      l.weight = uni(rng) < 0.15 ? 0.0 : 0.1 + 2 * uni(rng);
      if (uni(rng) < 0.4) {
        l.mask.resize(nodes);
        for (float& m : l.mask) {
          const double r = uni(rng);
          m = r < 0.3 ? 0.0f : r < 0.6 ? 1.0f : static_cast<float>(uni(rng));
        }
      }
      if (k > 0 && uni(rng) < 0.3) {  // additive (rule 7), at a frame of the clip or beyond it
        l.additive = true;
        l.reference_frame = range.start - 2 + (range.end - range.start + 4) * uni(rng);
        l.weight = uni(rng) < 0.1 ? 0.0 : 1.5 * uni(rng);
      }
      s.loop.push_back(l.loop);
      s.mask.push_back(l.mask);
      s.reference.push_back(l.additive ? std::optional<double>(l.reference_frame) : std::nullopt);
      ls.push_back(std::move(l));
    }
    try {
      crowd.set_layers(index, ls);
    } catch (const std::invalid_argument&) {
      return std::nullopt;
    }
    setups.push_back(std::move(s));
  }
  std::vector<float> world(crowd.world_floats());
  engine_test::Worst worst;
  for (int step = 0; step < steps; ++step) {
    crowd.advance(step == 2 ? 23.5 : 1.75, world);
    for (std::size_t i = 0; i < crowd.size(); ++i) {
      const Setup& s = setups[i];
      const auto ref = reference_blend(f, crowd, i, s.clip, s.loop, s.mask, s.reference);
      ++compared;
      if (!well_conditioned(
              ref, reference_blend(f, crowd, i, s.clip, s.loop, s.mask, s.reference, 1e-5))) {
        ++ill_conditioned;
        continue;
      }
      const std::vector<float> mine(
          world.begin() + static_cast<std::ptrdiff_t>(crowd.world_offset(i)),
          world.begin() + static_cast<std::ptrdiff_t>(crowd.world_offset(i) + nodes * 16));
      engine_test::compare(ref, mine,
                           f.name + " step " + std::to_string(step) + " instance " +
                               std::to_string(i) + " (" + std::to_string(crowd.layer_count(i)) +
                               " layers)",
                           worst);
    }
  }
  return worst;
}

class CrowdBlend : public ::testing::TestWithParam<engine_test::Variant> {};

// kCubic compiles every variant of a rig to one layout; the key forms mostly do (counted).
// Poses compared and left out as ill-conditioned, of one test.
struct Counts {
  std::size_t played = 0, compared = 0, ill_conditioned = 0;
  ~Counts() {
    std::printf("[ blended  ] %zu families, %zu poses, %zu ill-conditioned left out\n", played,
                compared, ill_conditioned);
    EXPECT_LE(20 * ill_conditioned, compared) << "more than 5% of the poses ill-conditioned";
  }
};

void expect_blends(const std::optional<engine_test::Worst>& worst, RecordForm form,
                   std::size_t& played) {
  if (!worst) {
    EXPECT_NE(form, RecordForm::kCubic) << "the variants of a rig compiled to different layouts";
    return;
  }
  EXPECT_LE(worst->excess, 1.0) << worst->where;
  ++played;
}

TEST_P(CrowdBlend, BenchmarkRigsMatchTheReference) {
  Counts n;
  for (const auto cache : crowd_test::kCacheModes) {
    CrowdOptions o;
    o.isa = GetParam().isa;
    o.segment_cache = cache;
    const RigFamily plain =
        family("plain rig", crowd_rigs::make_plain_rig(31, 12, 90), 100, GetParam().options());
    expect_blends(crowd_against_reference(plain, o, 7, n.compared, n.ill_conditioned),
                  GetParam().form, n.played);
    const RigFamily ik = family("constrained rig", crowd_rigs::make_constrained_rig(32, 12, 90),
                                200, GetParam().options());
    expect_blends(crowd_against_reference(ik, o, 8, n.compared, n.ill_conditioned), GetParam().form,
                  n.played);
  }
}

TEST_P(CrowdBlend, SamplesMatchTheReference) {
  const auto paths = testlib::shared_files("samples");
  NIFF2_SAMPLES_OR_SKIP(paths);
  CrowdOptions o;
  o.isa = GetParam().isa;
  Counts n;
  std::size_t families = 0;
  for (const auto& path : paths) {
    SCOPED_TRACE(path.filename().string());
    const auto file = engine_test::load_file(path);
    ASSERT_TRUE(file.has_value());
    const RigFamily f = family(path.filename().string(), *file, 300, GetParam().options());
    if (f.clips[0]->node_count() == 0) continue;
    EXPECT_GE(f.clips.size(), 2u) << "no variant of the sample within §7 alone";
    ++families;
    expect_blends(crowd_against_reference(f, o, 9, n.compared, n.ill_conditioned, 6, 3),
                  GetParam().form, n.played);
  }
  EXPECT_GE(2 * n.played, families) << "too few samples blended";
}

TEST_P(CrowdBlend, RandomFilesMatchTheReference) {
  CrowdOptions o;
  o.isa = GetParam().isa;
  Counts n;
  std::size_t families = 0;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    const File file = content::make_random_file(seed);
    const RigFamily f =
        family("random " + std::to_string(seed), file, 1000 + 10 * seed, GetParam().options());
    if (f.clips[0]->node_count() == 0 || f.clips.size() < 2) continue;
    ++families;
    expect_blends(crowd_against_reference(f, o, seed, n.compared, n.ill_conditioned, 4, 3),
                  GetParam().form, n.played);
  }
  EXPECT_GE(families, 20u);
  EXPECT_GE(2 * n.played, families) << "too few random files blended";
}

INSTANTIATE_TEST_SUITE_P(Isa, CrowdBlend, ::testing::ValuesIn(engine_test::variants()),
                         engine_test::variant_name);

// ---- bitwise across ISAs and cache modes ---------------------------------------------------

std::vector<float> blended_worlds(const std::string& isa, CrowdOptions::SegmentCache cache,
                                  const std::vector<std::shared_ptr<const CompiledClip>>& clips) {
  CrowdOptions o;
  o.isa = isa;
  o.segment_cache = cache;
  Crowd crowd(o);
  std::vector<float> mask(clips[0]->node_count());
  for (std::size_t n = 0; n < mask.size(); ++n) mask[n] = static_cast<float>(n % 3) * 0.5f;
  for (int i = 0; i < 37; ++i) {
    const std::size_t index = crowd.add({clips[0], 0.5 * i, 1, LoopMode::kLoop});
    std::vector<CrowdLayer> ls;
    for (int k = 0; k <= i % 4; ++k) {
      ls.push_back({clips[static_cast<std::size_t>((i + k) % 4)], 3.0 * k + i, 1.0 + 0.25 * k,
                    LoopMode::kLoop, 0.5 + k, k == 1 ? mask : std::vector<float>{}});
      if (k == 2 || (k == 1 && i % 3 == 0)) {  // additive layers, some of them masked
        ls.back().additive = true;
        ls.back().reference_frame = 7.5 * k + 0.1 * i;
        ls.back().weight = 0.25 * k;
      }
    }
    crowd.set_layers(index, ls);
    if (i % 5 == 0) crowd.crossfade(index, {clips[3], 1.0, 1, LoopMode::kLoop, 1, {}}, 6);
  }
  std::vector<float> world(crowd.world_floats()), all;
  for (int step = 0; step < 6; ++step) {
    crowd.advance(step == 3 ? 40.25 : 1.5, world);
    all.insert(all.end(), world.begin(), world.end());
  }
  return all;
}

TEST(CrowdBlendIsa, BitwiseIdenticalOnEveryIsaAndCacheMode) {
  for (RecordForm form : engine_test::kRecordForms) {
    SCOPED_TRACE(engine_test::form_suffix(form));
    const File base = crowd_rigs::make_constrained_rig(41, 10, 80);
    std::vector<std::shared_ptr<const CompiledClip>> clips;
    for (std::uint64_t k = 0; k < 4; ++k) {
      const File file = k == 0 ? base : crowd_rigs::make_constrained_rig(41 + k, 10, 80);
      clips.push_back(compile(Scene(file, "rig.niff"), CompileOptions{form}));
    }
    const auto expected = blended_worlds("scalar", CrowdOptions::SegmentCache::kOff, clips);
    for (const std::string& isa : engine_test::isas())
      for (const auto cache : crowd_test::kCacheModes) {
        const auto got = blended_worlds(isa, cache, clips);
        EXPECT_TRUE(same_bits(got, expected))
            << isa << (cache == CrowdOptions::SegmentCache::kOn ? " cache" : " records")
            << ": first difference at " << crowd_test::first_difference(got, expected);
      }
  }
}

// The fuzz finding of 2026-12-25 (session 16, fuzz_crowd_api at seed 1 past 3,900 runs): an
// additive layer whose reference unique scale is NaN (a key with a NaN value, a validation error,
// SEMANTICS §8.26). Its ratio s ⊘ s° is NaN on every ISA as in scalar, so the node's scale
// column is NaN everywhere; it was finite on AVX2 and AVX-512, whose xsimd `!=` is ordered (false
// for NaN) where SSE2's and scalar's is not, so the kernel took s° for 0 (the ratio 1).
TEST(CrowdBlendIsa, ANanReferenceScaleIsNanOnEveryIsa) {
  const File fa = one_node(2, 0.5f, 2);
  ModelBuilder b;
  auto g = b.group();
  g.translation_key(0, {1, 0, 0}).translation_key(10, {5, 0, 0});
  g.rotate_z_key(0, 0.2f).rotate_z_key(10, 0.7f);  // additive_node()'s channels: one rig
  g.unique_scale_key(0, {std::numeric_limits<float>::quiet_NaN(), 2, 2})
      .unique_scale_key(10, {3, 3, 3});
  b.obj("Node").anim(g);
  const File fd = b.build();
  const auto ca = compile(Scene(fa, "a.niff")), cd = compile(Scene(fd, "d.niff"));
  std::vector<float> expected;
  for (const std::string& isa : engine_test::isas()) {
    SCOPED_TRACE(isa);
    CrowdOptions o;
    o.isa = isa;
    Crowd crowd(o);
    crowd.add({ca, 0, 1, LoopMode::kClamp});
    CrowdLayer add{cd, 5, 0, LoopMode::kClamp, 0.5, {}};
    add.additive = true;
    add.reference_frame = 0;
    const CrowdLayer layers[2] = {{ca, 0, 1, LoopMode::kClamp, 1, {}}, add};
    crowd.set_layers(0, layers);
    std::vector<float> world(crowd.world_floats());
    crowd.advance(0, world);
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(std::isnan(world[k])) << k;  // the x column
    EXPECT_TRUE(std::isfinite(world[5]) && std::isfinite(world[12]));    // the rest is not
    if (expected.empty()) expected = world;
    EXPECT_TRUE(same_bits(world, expected))
        << "first difference at " << crowd_test::first_difference(world, expected);
  }
}

// ---- crossfades, replacement, errors -------------------------------------------------------

struct TwoClips {
  File fa = crowd_rigs::make_plain_rig(51, 8, 60);
  File fb = crowd_rigs::make_plain_rig(52, 8, 60);
  Scene a{fa, "a.niff"};
  Scene b{fb, "b.niff"};
  std::shared_ptr<const CompiledClip> ca = compile(a);
  std::shared_ptr<const CompiledClip> cb = compile(b);
};

TEST(CrowdCrossfade, WeightsMoveLinearlyThenTheNewClipPlaysAlone) {
  const TwoClips c;
  Crowd crowd;
  const std::size_t i = crowd.add({c.ca, 10, 1, LoopMode::kClamp});
  crowd.crossfade(i, {c.cb, 20, 2, LoopMode::kClamp, 1, {}}, 10);
  ASSERT_EQ(crowd.layer_count(i), 2u);
  EXPECT_EQ(crowd.weight(i, 1), 0.0);
  std::vector<float> world(crowd.world_floats());
  crowd.advance(2.5, world);  // a quarter of the way: weights 0.75, 0.25
  EXPECT_DOUBLE_EQ(crowd.weight(i, 0), 0.75);
  EXPECT_DOUBLE_EQ(crowd.weight(i, 1), 0.25);
  EXPECT_DOUBLE_EQ(crowd.time(i, 0), 12.5);
  EXPECT_DOUBLE_EQ(crowd.time(i, 1), 25.0);
  // The matrices are the reference blend at those (hand-derived) weights and times.
  const std::vector<double> fa = {12.5}, fb = {25.0};
  const reference::BlendLayer layers[2] = {{&c.a, fa, 0.75, {}, {}}, {&c.b, fb, 0.25, {}, {}}};
  engine_test::Worst worst;
  engine_test::compare(reference::evaluate_blend(layers), world, "a quarter through", worst);
  EXPECT_LE(worst.excess, 1.0) << worst.where;

  crowd.advance(5, world);  // three quarters
  EXPECT_DOUBLE_EQ(crowd.weight(i, 0), 0.25);
  crowd.advance(2.5, world);  // done: the new clip alone, unblended
  EXPECT_EQ(crowd.layer_count(i), 1u);
  EXPECT_DOUBLE_EQ(crowd.weight(i, 0), 1.0);
  EXPECT_DOUBLE_EQ(crowd.time(i), 40.0);
  Crowd alone;
  alone.add({c.cb, 40, 2, LoopMode::kClamp});
  std::vector<float> expected(alone.world_floats());
  alone.advance(0, expected);
  EXPECT_TRUE(same_bits(world, expected));
  // And it goes on playing the new clip.
  crowd.advance(1, world);
  alone.advance(1, expected);
  EXPECT_TRUE(same_bits(world, expected));
}

TEST(CrowdCrossfade, ACrossfadeDuringAnotherStartsFromTheWeightsOfTheMoment) {
  const TwoClips c;
  Crowd crowd;
  const std::size_t i = crowd.add({c.ca, 0, 1, LoopMode::kLoop});
  crowd.crossfade(i, {c.cb, 0, 1, LoopMode::kLoop, 1, {}}, 4);
  std::vector<float> world(crowd.world_floats());
  crowd.advance(1, world);  // 0.75 / 0.25
  crowd.crossfade(i, {c.ca, 5, 1, LoopMode::kLoop, 1, {}}, 2);
  ASSERT_EQ(crowd.layer_count(i), 3u);
  crowd.advance(1, world);  // half way: 0.375, 0.125, 0.5
  EXPECT_DOUBLE_EQ(crowd.weight(i, 0), 0.375);
  EXPECT_DOUBLE_EQ(crowd.weight(i, 1), 0.125);
  EXPECT_DOUBLE_EQ(crowd.weight(i, 2), 0.5);
  // Full: the layer of least weight goes first.
  crowd.crossfade(i, {c.cb, 9, 1, LoopMode::kLoop, 1, {}}, 2);
  ASSERT_EQ(crowd.layer_count(i), 4u);
  crowd.crossfade(i, {c.ca, 1, 1, LoopMode::kLoop, 1, {}}, 2);
  ASSERT_EQ(crowd.layer_count(i), 4u);
  EXPECT_DOUBLE_EQ(crowd.time(i, 0), 2.0);  // the first layer (weight 0.375) stays
  crowd.advance(3, world);
  EXPECT_EQ(crowd.layer_count(i), 1u);
  EXPECT_DOUBLE_EQ(crowd.time(i), 4.0);  // the last crossfade's clip, started at 1
}

TEST(CrowdCrossfade, AFullInstanceKeepsAnAdditiveLayerOffLayerZero) {
  const TwoClips c;
  Crowd crowd;
  const std::size_t i = crowd.add({c.ca, 0, 1, LoopMode::kLoop});
  CrowdLayer add{c.cb, 3, 1, LoopMode::kLoop, 0.5, {}};
  add.additive = true;
  const CrowdLayer layers[4] = {{c.ca, 0, 1, LoopMode::kLoop, 0.25, {}}, add, add, add};
  crowd.set_layers(i, layers);
  // Layer 0 weighs least and goes; the last layer, additive, would take its place: the target
  // takes it instead, and the additive layer the target's.
  crowd.crossfade(i, {c.cb, 7, 1, LoopMode::kLoop, 1, {}}, 4);
  ASSERT_EQ(crowd.layer_count(i), 4u);
  EXPECT_DOUBLE_EQ(crowd.time(i, 0), 7.0);
  EXPECT_DOUBLE_EQ(crowd.weight(i, 0), 0.0);
  EXPECT_DOUBLE_EQ(crowd.time(i, 3), 3.0);
  std::vector<float> world(crowd.world_floats());
  crowd.advance(1, world);
  EXPECT_DOUBLE_EQ(crowd.weight(i, 0), 0.25);  // the target rises
  EXPECT_DOUBLE_EQ(crowd.weight(i, 3), 0.375);
  crowd.advance(3, world);
  EXPECT_EQ(crowd.layer_count(i), 1u);
  EXPECT_DOUBLE_EQ(crowd.time(i), 11.0);
}

// set_layers with one layer keeps its weight and mask (weight() reads it, a later crossfade
// starts from it) whether or not the instance blended before. It used to keep them only on an
// instance that already had blend state: a fresh one read weight 1, and its crossfade faded from
// 1 and without the mask (fuzz_crowd_api, corpus/crowd_api/regress_single_layer_mask.niff).
TEST(CrowdLayers, OneLayersWeightAndMaskDoNotDependOnTheInstancesPast) {
  const TwoClips c;
  Crowd crowd;
  const std::size_t fresh = crowd.add({c.ca, 5, 1, LoopMode::kClamp});
  const std::size_t blended = crowd.add({c.ca, 5, 1, LoopMode::kClamp});
  const CrowdLayer two[2] = {{c.ca, 5, 1, LoopMode::kClamp, 1, {}},
                             {c.cb, 5, 1, LoopMode::kClamp, 1, {}}};
  crowd.set_layers(blended, two);
  std::vector<float> mask(c.ca->node_count());
  for (std::size_t n = 0; n < mask.size(); ++n) mask[n] = n % 2 ? 1.0f : 0.25f;
  const CrowdLayer one{c.ca, 10, 1, LoopMode::kClamp, 0.5, mask};
  const CrowdLayer to{c.cb, 20, 1, LoopMode::kClamp, 1, {}};
  for (const std::size_t i : {fresh, blended}) {
    crowd.set_layers(i, {&one, 1});
    EXPECT_EQ(crowd.weight(i, 0), 0.5) << "instance " << i;
    crowd.crossfade(i, to, 4);
  }
  std::vector<float> world(crowd.world_floats());
  crowd.advance(1, world);  // a quarter of the way: 0.5 · 0.75 and 0.25
  const std::size_t n = c.ca->node_count() * 16;
  std::vector<std::vector<float>> got;
  for (const std::size_t i : {fresh, blended}) {
    EXPECT_DOUBLE_EQ(crowd.weight(i, 0), 0.375) << "instance " << i;
    EXPECT_DOUBLE_EQ(crowd.weight(i, 1), 0.25) << "instance " << i;
    const auto at = world.begin() + static_cast<std::ptrdiff_t>(crowd.world_offset(i));
    got.emplace_back(at, at + static_cast<std::ptrdiff_t>(n));
  }
  EXPECT_TRUE(same_bits(got[0], got[1]));
  const std::vector<double> fa = {11}, fb = {21};
  const reference::BlendLayer layers[2] = {{&c.a, fa, 0.375, mask}, {&c.b, fb, 0.25, {}}};
  engine_test::Worst worst;
  engine_test::compare(reference::evaluate_blend(layers), got[0], "fresh instance", worst);
  EXPECT_LE(worst.excess, 1.0) << worst.where;
}

TEST(CrowdLayers, ReplacingTheClipPlaysTheNewOneFromItsStart) {
  const TwoClips c;
  const File big = crowd_rigs::make_constrained_rig(53, 8, 60);
  const auto cbig = compile(Scene(big, "big.niff"));
  for (const auto cache : crowd_test::kCacheModes) {
    Crowd crowd(crowd_test::with_cache(cache));
    for (int i = 0; i < 20; ++i) crowd.add({c.ca, 1.0 * i, 1, LoopMode::kLoop});
    std::vector<float> world(crowd.world_floats());
    crowd.advance(1, world);
    // Instance 3 plays clip b of the same rig, instance 7 another rig.
    const CrowdLayer to_b{c.cb, 30, 1, LoopMode::kLoop, 1, {}};
    const CrowdLayer to_big{cbig, 12, 1, LoopMode::kLoop, 1, {}};
    crowd.set_layers(3, {&to_b, 1});
    crowd.set_layers(7, {&to_big, 1});
    world.resize(crowd.world_floats());
    for (int step = 0; step < 3; ++step) crowd.advance(0.75, world);
    Crowd expected_crowd;
    for (int i = 0; i < 20; ++i)
      expected_crowd.add(i == 3   ? CrowdInstance{c.cb, 30, 1, LoopMode::kLoop}
                         : i == 7 ? CrowdInstance{cbig, 12, 1, LoopMode::kLoop}
                                  : CrowdInstance{c.ca, 1.0 * i + 1, 1, LoopMode::kLoop});
    std::vector<float> expected(expected_crowd.world_floats());
    for (int step = 0; step < 3; ++step) expected_crowd.advance(0.75, expected);
    for (std::size_t i = 0; i < crowd.size(); ++i) {
      const std::size_t n = crowd.node_count(i) * 16;
      ASSERT_EQ(n, expected_crowd.node_count(i) * 16);
      const std::vector<float> got(
          world.begin() + static_cast<std::ptrdiff_t>(crowd.world_offset(i)),
          world.begin() + static_cast<std::ptrdiff_t>(crowd.world_offset(i) + n));
      const std::vector<float> want(
          expected.begin() + static_cast<std::ptrdiff_t>(expected_crowd.world_offset(i)),
          expected.begin() + static_cast<std::ptrdiff_t>(expected_crowd.world_offset(i) + n));
      EXPECT_TRUE(same_bits(got, want)) << "instance " << i;
    }
  }
}

TEST(CrowdLayers, BadCallsThrow) {
  const TwoClips c;
  const File other = crowd_rigs::make_constrained_rig(54, 8, 60);
  const auto cother = compile(Scene(other, "other.niff"));
  Crowd crowd;
  const std::size_t i = crowd.add({c.ca, 0, 1, LoopMode::kLoop});
  const CrowdLayer a{c.ca, 0, 1, LoopMode::kLoop, 1, {}};
  const CrowdLayer foreign{cother, 0, 1, LoopMode::kLoop, 1, {}};
  const CrowdLayer mixed[2] = {a, foreign};
  EXPECT_THROW(crowd.set_layers(i, mixed), std::invalid_argument);
  EXPECT_THROW(crowd.crossfade(i, foreign, 3), std::invalid_argument);
  EXPECT_THROW(crowd.set_layers(i, {}), std::invalid_argument);
  const CrowdLayer five[5] = {a, a, a, a, a};
  EXPECT_THROW(crowd.set_layers(i, five), std::invalid_argument);
  CrowdLayer bad = a;
  bad.weight = -1;
  EXPECT_THROW(crowd.set_layers(i, {&bad, 1}), std::invalid_argument);
  bad.weight = std::nan("");
  EXPECT_THROW(crowd.set_layers(i, {&bad, 1}), std::invalid_argument);
  bad = a;
  bad.mask = {1, 0};
  EXPECT_THROW(crowd.set_layers(i, {&bad, 1}), std::invalid_argument);
  bad.mask.assign(c.ca->node_count(), 1.5f);
  EXPECT_THROW(crowd.set_layers(i, {&bad, 1}), std::invalid_argument);
  EXPECT_THROW(crowd.set_weight(i, 1, 1), std::out_of_range);
  EXPECT_THROW(crowd.set_weight(i, 0, INFINITY), std::invalid_argument);
  EXPECT_THROW(crowd.time(i, 2), std::out_of_range);
  // Additive: not layer 0, not a crossfade's target, a finite reference frame.
  CrowdLayer additive = a;
  additive.additive = true;
  EXPECT_THROW(crowd.set_layers(i, {&additive, 1}), std::invalid_argument);
  EXPECT_THROW(crowd.crossfade(i, additive, 3), std::invalid_argument);
  additive.reference_frame = std::nan("");
  const CrowdLayer nan_reference[2] = {a, additive};
  EXPECT_THROW(crowd.set_layers(i, nan_reference), std::invalid_argument);
  // Nothing of the instance changed.
  EXPECT_EQ(crowd.layer_count(i), 1u);
  EXPECT_EQ(crowd.weight(i, 0), 1.0);
}

}  // namespace
}  // namespace niff2

namespace niff2 {
namespace {

// Instance lifecycle (issue 15 §4): remove an instance, add another into its index.
TEST(CrowdLifecycle, RemovedInstancesStopAndTheirIndexIsReused) {
  const File fa = crowd_rigs::make_plain_rig(61, 8, 60);
  const File fb = crowd_rigs::make_plain_rig(62, 8, 60);
  const File fsmall = content::make_demo_file(9, 6);  // another rig, fewer nodes
  const auto ca = compile(Scene(fa, "a.niff"));
  const auto cb = compile(Scene(fb, "b.niff"));
  const auto csmall = compile(Scene(fsmall, "small.niff"));
  for (const auto cache : crowd_test::kCacheModes) {
    SCOPED_TRACE(cache == CrowdOptions::SegmentCache::kOn ? "segment cache" : "records");
    Crowd crowd(crowd_test::with_cache(cache)), expected(crowd_test::with_cache(cache));
    for (int i = 0; i < 40; ++i) {
      const CrowdInstance in{i % 2 ? ca : cb, 1.5 * i, 1, LoopMode::kLoop};
      crowd.add(in);
      expected.add(in);
    }
    std::vector<float> world(crowd.world_floats()), want(expected.world_floats());
    crowd.advance(1, world);
    expected.advance(1, want);
    crowd.set_camera_distance(7, 1e9);  // LOD state that must not outlive the instance
    crowd.set_update_interval(20, 3);
    crowd.remove(7);
    crowd.remove(20);
    EXPECT_TRUE(crowd.removed(7));
    EXPECT_FALSE(crowd.removed(8));
    EXPECT_THROW(crowd.time(7), std::out_of_range);
    EXPECT_THROW(crowd.remove(7), std::out_of_range);
    // A sentinel in the removed instances' room stays: they are no longer written.
    const std::size_t at7 = expected.world_offset(7), n = expected.node_count(7) * 16;
    std::fill_n(world.begin() + static_cast<std::ptrdiff_t>(at7), n, -7.0f);
    for (int step = 0; step < 3; ++step) {
      crowd.advance(0.75, world);
      expected.advance(0.75, want);
    }
    EXPECT_EQ(world[at7], -7.0f);
    EXPECT_EQ(world[at7 + n - 1], -7.0f);
    // The others play on, bit for bit as if nothing had happened.
    for (std::size_t i = 0; i < crowd.size(); ++i) {
      if (crowd.removed(i)) continue;
      const auto at = static_cast<std::ptrdiff_t>(crowd.world_offset(i));
      const auto len = static_cast<std::ptrdiff_t>(crowd.node_count(i) * 16);
      EXPECT_TRUE(std::equal(world.begin() + at, world.begin() + at + len, want.begin() + at))
          << "instance " << i;
    }
    // add() reuses the lowest removed index whose room fits (the demo file has fewer nodes than
    // the rig): 7, its matrices where 7's went, then 20; then a new index.
    EXPECT_EQ(crowd.add({csmall, 3, 1, LoopMode::kLoop}), 7u);
    EXPECT_EQ(crowd.world_offset(7), at7);
    EXPECT_EQ(crowd.active_node_count(7), crowd.node_count(7));  // no distance: every node
    EXPECT_EQ(crowd.add({cb, 4, 1, LoopMode::kLoop}), 20u);
    EXPECT_EQ(crowd.update_interval(20), 1u);
    EXPECT_EQ(crowd.add({cb, 5, 1, LoopMode::kLoop}), 40u);
    EXPECT_EQ(crowd.size(), 41u);
    world.resize(crowd.world_floats());
    for (int step = 0; step < 3; ++step) crowd.advance(0.5, world);
    // The reused index plays its new clip as a fresh crowd would.
    Crowd fresh(crowd_test::with_cache(cache));
    fresh.add({csmall, 3, 1, LoopMode::kLoop});
    std::vector<float> fw(fresh.world_floats());
    for (int step = 0; step < 3; ++step) fresh.advance(0.5, fw);
    EXPECT_TRUE(std::equal(fw.begin(), fw.end(),
                           world.begin() + static_cast<std::ptrdiff_t>(crowd.world_offset(7))));
  }
}

}  // namespace
}  // namespace niff2
