// Key records (CompileOptions::records = RecordForm::kKeys, docs/data-layout.md "Key records")
// across the engine: which classes the test scenes hold, a role that qualifies only in some clips
// of a rig, every key class bitwise the same through the segment cache and from the records on
// every ISA, and segments near the conditioning limit within §7 of the reference. (The unit
// tests are in tests/compile and crowd_kernels_test.cpp; the differential and ISA tests run both
// forms.)

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "compile/clip_data.hpp"
#include "compile/compile_steps.hpp"
#include "compile/quantise.hpp"
#include "compile/world_error.hpp"
#include "crowd_rigs.hpp"
#include "crowd_test_util.hpp"
#include "engine_test_util.hpp"
#include "generate.hpp"
#include "model_builder.hpp"
#include "samples.hpp"

namespace niff2 {
namespace {

using compiler::ClipAccess;
using compiler::TrackClass;

void count(const Scene& scene, std::array<std::size_t, compiler::kTrackClassCount>& n) {
  for (RecordForm form : {RecordForm::kKeys, RecordForm::kQuantisedKeys}) {
    const auto clip = compile(scene, CompileOptions{form});
    const auto& d = ClipAccess::data(*clip);
    for (int c = 0; c < compiler::kTrackClassCount; ++c) n[c] += d.tracks[c].spans.size();
  }
}

// kQuantisedKeys plays exactly the scene its world-error check measured: the scene whose chosen
// tracks hold their keys as compile decodes them (quantise_keys' decoded floats, written into a
// LossyScene) gives, compiled with exact key records, bitwise the same matrices as the quantised
// clip, on every ISA, from the records and through the segment cache. So the kernels' decoding
// (crowd_bodies.hpp decode_keys) is the compiler's, and the §7 budget the check spent is what
// the engine adds.
std::vector<float> play(const std::shared_ptr<const CompiledClip>& clip, const std::string& isa,
                        CrowdOptions::SegmentCache cache, const std::vector<double>& frames) {
  CrowdOptions options{isa, 1};
  options.segment_cache = cache;
  Crowd crowd(options);
  for (int i = 0; i < 19; ++i)  // a block and a partial one, lanes at different times
    crowd.add({clip, frames[static_cast<std::size_t>(i) % frames.size()], 0.3 + 0.07 * i,
               i % 2 ? LoopMode::kLoop : LoopMode::kClamp});
  std::vector<float> world(crowd.world_floats()), all;
  for (int step = 0; step < 40; ++step) {
    crowd.advance(step % 9 == 8 ? 7.5 : 0.6, world);
    all.insert(all.end(), world.begin(), world.end());
  }
  return all;
}

void expect_plays_checked_scene(const Scene& scene, const std::string& what,
                                std::size_t& quantised) {
  using namespace compiler;
  Layout layout;
  const SlotAssignment slots = assign_slots(scene, layout);
  const auto classes = role_track_classes(slots, RecordForm::kQuantisedKeys);
  std::array<bool, kRoleCount> key_roles{};
  for (int r = 0; r < kRoleCount; ++r) key_roles[r] = class_keys(classes[r]);
  const std::set<TrackId> chosen = choose_quantised(scene, slots, key_roles);
  LossyScene lossy(scene);
  for (NodeId v = 0; v < scene.nodes().size(); ++v)
    for (int r = 0; r < kRoleCount; ++r) {
      const LocalSpec& spec = slots.spec[v];
      if (!has_role(spec, static_cast<Role>(r)) || !chosen.count(TrackId{spec.group, r})) continue;
      const QuantisedKeys q = quantise_keys(track_keys(spec, static_cast<Role>(r)).components);
      store_track_keys(q.decoded, lossy.spec(v), static_cast<Role>(r), lossy);
    }
  const auto clip = compile(scene, CompileOptions{RecordForm::kQuantisedKeys});
  const auto checked = compile(lossy.scene(), CompileOptions{RecordForm::kKeys});
  quantised += clip->stats().quantised_tracks;
  ASSERT_EQ(checked->stats().key_tracks, clip->stats().key_tracks) << what;
  const std::vector<double> frames = engine_test::probe_frames(scene);
  for (const std::string& isa : engine_test::isas())
    for (auto cache : {CrowdOptions::SegmentCache::kOff, CrowdOptions::SegmentCache::kOn}) {
      const long at = crowd_test::first_difference(play(checked, isa, cache, frames),
                                                   play(clip, isa, cache, frames));
      EXPECT_EQ(at, -1) << what << ", " << isa
                        << (cache == CrowdOptions::SegmentCache::kOn ? " with the cache" : "");
    }
}

TEST(EngineKeyRecords, QuantisedKeysPlayTheSceneTheCompilerChecked) {
  std::size_t quantised = 0;
  for (const auto& path : testlib::shared_files("samples")) {
    const auto file = engine_test::load_file(path);
    if (file) expect_plays_checked_scene(Scene(*file, path.string()), path.string(), quantised);
  }
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    const File f = content::make_random_file(seed);
    expect_plays_checked_scene(Scene(f, "r.niff"), "seed " + std::to_string(seed), quantised);
  }
  for (const File& f : {crowd_rigs::make_plain_rig(1), crowd_rigs::make_constrained_rig(3)})
    expect_plays_checked_scene(Scene(f, "rig.niff"), "rig", quantised);
  std::printf("%zu quantised tracks compared\n", quantised);
  EXPECT_GT(quantised, 100u);
}

TEST(EngineKeyRecords, ClassCoverage) {
  std::array<std::size_t, compiler::kTrackClassCount> samples{}, random{}, demo{}, rigs{};
  for (const auto& path : testlib::shared_files("samples")) {
    const auto file = engine_test::load_file(path);
    if (file) count(Scene(*file, path.string()), samples);
  }
  for (std::uint64_t seed = 0; seed < 120; ++seed) {
    const File f = content::make_random_file(seed);
    count(Scene(f, "r.niff"), random);
  }
  for (std::size_t objs : {1, 4, 17, 64}) {
    const File f = content::make_demo_file(objs, 7);
    count(Scene(f, "d.niff"), demo);
  }
  for (const File& f : {crowd_rigs::make_plain_rig(1), crowd_rigs::make_constrained_rig(3)})
    count(Scene(f, "rig.niff"), rigs);
  for (int c = 0; c < compiler::kTrackClassCount; ++c)
    std::printf("class %d: samples %zu random %zu demo %zu rigs %zu\n", c, samples[c], random[c],
                demo[c], rigs[c]);
  // The scenes the differential and ISA tests run with kKeys and kQuantisedKeys hold every key
  // class, exact and quantised.
  for (TrackClass c : {TrackClass::kScalarKeys, TrackClass::kVec3Keys, TrackClass::kVec6Keys,
                       TrackClass::kVec9Keys, TrackClass::kVec3QuantisedKeys,
                       TrackClass::kVec6QuantisedKeys, TrackClass::kVec9QuantisedKeys}) {
    const auto i = static_cast<std::size_t>(c);
    EXPECT_GT(samples[i] + random[i] + demo[i] + rigs[i], 0u) << "class " << i;
  }
}

// The same rig (two Objs, each a Translation on frames 0, 10, 20) with different keys: in
// `second` one key of the second Obj is LINEAR instead of HERMITE.
File two_obj_rig(bool second) {
  content::ModelBuilder b;
  for (int o = 0; o < 2; ++o) {
    auto g = b.group();
    for (u32 f : {0u, 10u, 20u}) {
      const u32 type = second && o == 1 && f == 10 ? interp::kLinear : interp::kHermite;
      g.translation_key(f, {float(f) * 0.1f + float(o), 1, 2}, type, {0.05f, 0, 0});
    }
    b.obj(o == 0 ? "o0" : "o1").anim(g);
  }
  return b.build();
}

// A role is key records in a clip only when all its tracks qualify, so two clips of one rig can
// differ in it (here b's LINEAR key keeps b's Translation tracks cubic): their layouts then differ
// (docs/data-layout.md "Key records"), a Crowd plays them in separate groups, and each instance
// still gets exactly what its clip gives alone.
TEST(EngineKeyRecords, ARoleThatQualifiesInOneClipOnly) {
  const File a = two_obj_rig(false), b = two_obj_rig(true);
  const Scene sa(a, "a.niff"), sb(b, "b.niff");
  for (RecordForm form : {RecordForm::kCubic, RecordForm::kKeys}) {
    SCOPED_TRACE(form == RecordForm::kKeys ? "kKeys" : "kCubic");
    const auto ca = compile(sa, CompileOptions{form}), cb = compile(sb, CompileOptions{form});
    EXPECT_EQ(*ClipAccess::data(*ca).layout == *ClipAccess::data(*cb).layout,
              form == RecordForm::kCubic);
    EXPECT_EQ(ca->stats().key_tracks, form == RecordForm::kKeys ? 2u : 0u);
    EXPECT_EQ(cb->stats().key_tracks, 0u);
    auto play = [&](const std::vector<std::shared_ptr<const CompiledClip>>& clips) {
      Crowd crowd(CrowdOptions{{}, 1});
      for (std::size_t i = 0; i < clips.size(); ++i) crowd.add({clips[i], 0.7 * double(i)});
      std::vector<float> world(crowd.world_floats()), all;
      for (int step = 0; step < 30; ++step) {
        crowd.advance(step == 0 ? 0.0 : 0.75, world);
        all.insert(all.end(), world.begin(), world.end());
      }
      return all;
    };
    // Instance 2i is clip a, 2i + 1 clip b; played alone, each instance keeps its own start.
    std::vector<std::shared_ptr<const CompiledClip>> mixed;
    for (int i = 0; i < 6; ++i) mixed.push_back(i % 2 ? cb : ca);
    const std::vector<float> both = play(mixed);
    const std::size_t per = 2 * 16;  // floats an instance a step
    for (std::size_t i = 0; i < mixed.size(); ++i) {
      Crowd alone(CrowdOptions{{}, 1});
      alone.add({mixed[i], 0.7 * double(i)});
      std::vector<float> world(alone.world_floats());
      for (int step = 0; step < 30; ++step) {
        alone.advance(step == 0 ? 0.0 : 0.75, world);
        const float* expected = world.data();
        const float* got =
            both.data() + static_cast<std::size_t>(step) * mixed.size() * per + i * per;
        EXPECT_TRUE(std::equal(expected, expected + per, got))
            << "instance " << i << " step " << step;
      }
    }
  }
}

// Every key class through the segment cache and from the records, every ISA: the same bits
// (random files hold kScalarKeys, kVec3Keys, kVec6Keys tracks; the isa_equality crowd test's
// rigs only kVec3Keys and kVec9Keys).
TEST(EngineKeyRecords, RandomFilesCacheOnOffSameBits) {
  std::size_t key_tracks = 0;
  for (std::uint64_t seed = 0; seed < 120; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const File file = content::make_random_file(seed);
    const Scene scene(file, "random.niff");
    const auto clip = compile(scene, CompileOptions{RecordForm::kKeys});
    key_tracks += clip->stats().key_tracks;
    const auto frames = engine_test::probe_frames(scene);
    auto run = [&](const std::string& isa, CrowdOptions::SegmentCache cache) {
      CrowdOptions options{isa, 1};
      options.segment_cache = cache;
      Crowd crowd(options);
      for (int i = 0; i < 19; ++i)
        crowd.add({clip, 0.0, 0.5 + 0.25 * (i % 5), i % 2 ? LoopMode::kLoop : LoopMode::kClamp});
      std::vector<float> world(crowd.world_floats()), all;
      for (double t : frames) {
        for (std::size_t k = 0; k < crowd.size(); ++k) crowd.seek(k, t);
        crowd.advance(0.0, world);
        all.insert(all.end(), world.begin(), world.end());
        crowd.advance(1.25, world);  // forward across keys
        all.insert(all.end(), world.begin(), world.end());
      }
      return all;
    };
    const std::vector<float> scalar = run("scalar", CrowdOptions::SegmentCache::kOff);
    for (const std::string& isa : engine_test::isas()) {
      for (const auto cache : {CrowdOptions::SegmentCache::kOn, CrowdOptions::SegmentCache::kOff})
        EXPECT_EQ(crowd_test::first_difference(scalar, run(isa, cache)), -1)
            << isa << (cache == CrowdOptions::SegmentCache::kOn ? " cache" : " records");
    }
  }
  EXPECT_GT(key_tracks, 100u);
}

// Segments accepted near keys_conditioned's limit (K up to 16.8 times the scale), long and short,
// large and small values, sampled densely: within §7 of the reference, on every ISA.
TEST(EngineKeyRecords, NearTheConditioningLimitWithinTolerance) {
  std::uint64_t state = 12345;
  auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1p-53;
  };
  double worst = 0;
  std::size_t accepted = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const u32 d = 1u + static_cast<u32>(uniform() * (trial % 3 == 0 ? 1u << 20 : 200));
    const u32 k0 = static_cast<u32>(uniform() * 1000);
    const double a = std::ldexp(1.0, static_cast<int>(uniform() * 40) - 10);
    const float p0 = static_cast<float>(a * (uniform() < 0.5 ? 1 : -1));
    const float p1 = static_cast<float>(p0 * (1 + 0.01 * uniform()));
    // Bulging away from 0 so that min |p| stays about |p0|: K = |p0| + |p1| + d(|v0| + |v1|).
    const double reach = (14.5 + 2 * uniform()) * std::fabs(p0) - std::fabs(p0) - std::fabs(p1);
    const double share = uniform();
    const float sgn = p0 > 0 ? 1.f : -1.f;
    const float v0 = static_cast<float>(sgn * share * reach / d);
    const float v1 = static_cast<float>(-sgn * (1 - share) * reach / d);
    content::ModelBuilder b;
    auto g = b.group();
    g.translation_key(k0, {p0, 0, 0}, interp::kHermite, {v0, 0, 0});
    g.translation_key(k0 + d, {p1, 0, 0}, interp::kHermite, {v1, 0, 0});
    b.obj("o").anim(g);
    const File file = b.build();
    const Scene scene(file, "near.niff");
    const auto clip = compile(scene, CompileOptions{RecordForm::kKeys});
    if (clip->stats().key_tracks == 0) continue;
    ++accepted;
    std::vector<double> frames;
    for (int i = 0; i <= 64; ++i) frames.push_back(k0 + std::floor(d * (i / 64.0) * 8) / 8);
    for (const std::string& isa : engine_test::isas()) {
      const auto w =
          engine_test::differential(scene, frames, isa, CompileOptions{RecordForm::kKeys});
      worst = std::max(worst, w.excess);
      EXPECT_LE(w.excess, 1.0) << "trial " << trial << " " << isa << ": " << w.where;
    }
  }
  std::printf("accepted %zu of 300, worst excess %.3f\n", accepted, worst);
  EXPECT_GT(accepted, 100u);
}

}  // namespace
}  // namespace niff2
