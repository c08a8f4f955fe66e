// Skinning palettes (EvaluatorOptions::palette_rest_frame, CrowdOptions::palette_rest_frame,
// engine/crowd/palette.cpp and palette_bodies.hpp): every matrix written is W(t) · W(rest)⁻¹.
//  * Against the reference: W_ref(t) · inverse(W_ref(rest)), both from reference::evaluate and the
//    inverse by Gauss–Jordan elimination in double (written here, not the engine's adjugate), to
//    SEMANTICS §7's 1e-4·max(1, |value|), on generated files, the benchmark rigs and the samples,
//    clamped and looped, in both layouts; at t = rest the palette is the identity.
//  * Bitwise identical on every ISA (Evaluator, and Crowd with cached and streaming stores, the
//    segment cache on and off, both layouts); 3×4 is the first three rows of 4×4, bit for bit; the
//    Crowd writes what an Evaluator of the instance's own clip writes.
//  * A rest matrix with no inverse (a zero scale at the rest frame) or a non-finite rest frame
//    throws std::invalid_argument naming the node, and Crowd::add then adds nothing.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "crowd_rigs.hpp"
#include "crowd_test_util.hpp"
#include "engine_test_util.hpp"
#include "generate.hpp"
#include "model_builder.hpp"
#include "tolerance.hpp"

namespace niff2 {
namespace {

using crowd_test::first_difference;
using Mat4 = std::array<double, 16>;  // column-major: m[col * 4 + row]

// The inverse of m by Gauss–Jordan elimination with partial pivoting, or nothing when a pivot is
// 0 (singular).
std::optional<Mat4> inverse(const Mat4& m) {
  double a[4][8];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      a[r][c] = m[static_cast<std::size_t>(c * 4 + r)];
      a[r][4 + c] = r == c ? 1.0 : 0.0;
    }
  for (int c = 0; c < 4; ++c) {
    int pivot = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::abs(a[r][c]) > std::abs(a[pivot][c])) pivot = r;
    if (a[pivot][c] == 0.0) return std::nullopt;
    for (int k = 0; k < 8; ++k) std::swap(a[c][k], a[pivot][k]);
    const double p = a[c][c];
    for (int k = 0; k < 8; ++k) a[c][k] /= p;
    for (int r = 0; r < 4; ++r) {
      if (r == c) continue;
      const double f = a[r][c];
      for (int k = 0; k < 8; ++k) a[r][k] -= f * a[c][k];
    }
  }
  Mat4 out{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[static_cast<std::size_t>(c * 4 + r)] = a[r][4 + c];
  return out;
}

Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 out{};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) {
      double s = 0;
      for (int k = 0; k < 4; ++k)
        s += a[static_cast<std::size_t>(k * 4 + r)] * b[static_cast<std::size_t>(c * 4 + k)];
      out[static_cast<std::size_t>(c * 4 + r)] = s;
    }
  return out;
}

// |det| / (|c0| |c1| |c2|) of W's 3×3 part: 1 for orthogonal columns, 0 for singular ones.
double conditioning(const Mat4& w) {
  const auto at = [&](int r, int c) { return w[static_cast<std::size_t>(c * 4 + r)]; };
  const double det = at(0, 0) * (at(1, 1) * at(2, 2) - at(1, 2) * at(2, 1)) -
                     at(0, 1) * (at(1, 0) * at(2, 2) - at(1, 2) * at(2, 0)) +
                     at(0, 2) * (at(1, 0) * at(2, 1) - at(1, 1) * at(2, 0));
  double columns = 1;
  for (int c = 0; c < 3; ++c)
    columns *= std::sqrt(at(0, c) * at(0, c) + at(1, c) * at(1, c) + at(2, c) * at(2, c));
  return columns > 0 ? std::abs(det) / columns : 0.0;
}

// The reference palettes at one evaluation: W_ref(t) · inverse(W_ref(rest)).
std::vector<Mat4> reference_palettes(const std::vector<reference::NodePose>& now,
                                     const std::vector<Mat4>& rest_inverse) {
  std::vector<Mat4> out(now.size());
  for (std::size_t n = 0; n < now.size(); ++n) out[n] = multiply(now[n].world, rest_inverse[n]);
  return out;
}

// Fast 4×4 or 3×4 palettes against the reference's.
void compare(const std::vector<Mat4>& ref, const std::vector<float>& fast, WorldLayout layout,
             const std::string& what, engine_test::Worst& worst) {
  const bool rows = layout == WorldLayout::kRowMajor3x4;
  for (std::size_t n = 0; n < ref.size(); ++n)
    for (int r = 0; r < (rows ? 3 : 4); ++r)
      for (int c = 0; c < 4; ++c) {
        const double want = ref[n][static_cast<std::size_t>(c * 4 + r)];
        const double got = rows ? fast[n * 12 + static_cast<std::size_t>(r * 4 + c)]
                                : fast[n * 16 + static_cast<std::size_t>(c * 4 + r)];
        const double e = testlib::tolerance_excess(got, want);
        if (e > worst.excess)
          worst = {e, what + " node " + std::to_string(n) + " row " + std::to_string(r) + " col " +
                          std::to_string(c) + ": fast " + std::to_string(got) + " reference " +
                          std::to_string(want)};
      }
}

// The rest frames a scene is checked at: its first file's start and a point inside its range.
std::vector<double> rest_frames(const Scene& scene) {
  const ClipRange r = clip_range(scene.file(0));
  return {r.start, r.start + 0.37 * (r.end - r.start)};
}

struct Counts {
  int checked = 0;  // (scene, rest frame) pairs compared
  int skipped = 0;  // ... left out: the reference's W(rest) is ill conditioned
};

// The fast palettes of `scene` at every probe frame (clamped and looped) in both layouts, against
// the reference. A rest pose whose reference W(rest) has a node conditioned worse than 1e-3 is
// skipped (counted); one conditioned better must be accepted by the engine.
void expect_palettes_match(const Scene& scene, const std::string& isa, const std::string& what,
                           Counts& counts, const std::vector<double>& extra_frames = {}) {
  const auto clip = compile(scene);
  std::vector<double> frames = engine_test::probe_frames(scene);
  frames.insert(frames.end(), extra_frames.begin(), extra_frames.end());
  for (double rest : rest_frames(scene)) {
    const std::vector<reference::NodePose> rest_pose = reference::evaluate(scene, rest);
    std::vector<Mat4> rest_inverse;
    bool well_conditioned = true;
    for (const auto& pose : rest_pose) {
      const auto inv = inverse(pose.world);
      well_conditioned = well_conditioned && inv.has_value() && conditioning(pose.world) > 1e-3;
      rest_inverse.push_back(inv.value_or(Mat4{}));
    }
    if (!well_conditioned) {
      ++counts.skipped;
      continue;
    }
    ++counts.checked;
    for (const WorldLayout layout : {WorldLayout::kColumnMajor4x4, WorldLayout::kRowMajor3x4}) {
      EvaluatorOptions options{isa, layout};
      options.palette_rest_frame = rest;
      Evaluator ev(clip, options);
      std::vector<float> out(ev.world_floats());
      engine_test::Worst worst;
      const std::string tag = what + " rest " + std::to_string(rest) +
                              (layout == WorldLayout::kRowMajor3x4 ? " 3x4" : " 4x4");
      for (double t : frames) {
        ev.evaluate(t, out);
        compare(reference_palettes(reference::evaluate(scene, t), rest_inverse), out, layout,
                tag + " frame " + std::to_string(t), worst);
        ev.evaluate_looped(t, out);
        compare(reference_palettes(reference::evaluate(scene, reference::looped_frames(scene, t)),
                                   rest_inverse),
                out, layout, tag + " looped frame " + std::to_string(t), worst);
      }
      EXPECT_LE(worst.excess, 1.0) << worst.where;
      // At the rest frame itself: the identity.
      ev.evaluate(rest, out);
      const std::vector<Mat4> identity(rest_pose.size(),
                                       Mat4{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
      engine_test::Worst at_rest;
      compare(identity, out, layout, tag + " at the rest frame", at_rest);
      EXPECT_LE(at_rest.excess, 1.0) << at_rest.where;
    }
  }
}

class EnginePaletteDifferential : public ::testing::TestWithParam<std::string> {};

TEST_P(EnginePaletteDifferential, GeneratedFilesMatchReference) {
  Counts counts;
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    const File file = content::make_random_file(seed);
    expect_palettes_match(Scene(file, "random.niff"), GetParam(), "seed " + std::to_string(seed),
                          counts);
  }
  const File demo = content::make_demo_file(17, 7);
  expect_palettes_match(Scene(demo, "demo.niff"), GetParam(), "demo", counts);
  const File plain = crowd_rigs::make_plain_rig(4, 9, 60);
  expect_palettes_match(Scene(plain, "plain.niff"), GetParam(), "plain rig", counts);
  const File rig = crowd_rigs::make_constrained_rig(9, 9, 60);
  expect_palettes_match(Scene(rig, "rig.niff"), GetParam(), "constrained rig", counts);
  RecordProperty("checked", counts.checked);
  RecordProperty("skipped", counts.skipped);
  // Most rest poses are usable: the comparison is not a formality.
  EXPECT_GE(counts.checked, 3 * (counts.skipped + 1)) << counts.skipped << " skipped";
  EXPECT_GE(counts.checked, 60);
}

TEST_P(EnginePaletteDifferential, SamplesMatchReference) {
  const auto files = testlib::shared_files("samples");
  NIFF2_SAMPLES_OR_SKIP(files);
  Counts counts;
  for (const auto& path : files) {
    const auto file = engine_test::load_file(path);
    ASSERT_TRUE(file.has_value());
    const Scene scene(*file, path.string());
    std::vector<double> frames;
    for (double t = 0; t <= clip_range(*file).end; t += 3.7) frames.push_back(t);
    expect_palettes_match(scene, GetParam(), path.filename().string(), counts, frames);
  }
  RecordProperty("checked", counts.checked);
  EXPECT_EQ(counts.skipped, 0);
  EXPECT_EQ(counts.checked, static_cast<int>(2 * files.size()));
}

INSTANTIATE_TEST_SUITE_P(Isa, EnginePaletteDifferential, ::testing::ValuesIn(engine_test::isas()),
                         [](const auto& p) { return p.param; });

// ---- every ISA the same bits
// ---------------------------------------------------------------------

std::vector<float> evaluate_all(const std::shared_ptr<const CompiledClip>& clip,
                                const std::string& isa, WorldLayout layout, double rest,
                                const std::vector<double>& frames) {
  EvaluatorOptions options{isa, layout};
  options.palette_rest_frame = rest;
  return engine_test::evaluate_all(clip, options, frames);
}

void expect_isas_identical(const Scene& scene, const std::string& what) {
  const auto clip = compile(scene);
  const auto frames = engine_test::probe_frames(scene);
  for (double rest : rest_frames(scene)) {
    for (const WorldLayout layout : {WorldLayout::kColumnMajor4x4, WorldLayout::kRowMajor3x4}) {
      std::vector<float> scalar;
      try {
        scalar = evaluate_all(clip, "scalar", layout, rest, frames);
      } catch (const std::invalid_argument&) {
        // No inverse on scalar: none on any ISA either (W(rest) is the same bits).
        for (const std::string& isa : engine_test::isas())
          EXPECT_THROW(evaluate_all(clip, isa, layout, rest, frames), std::invalid_argument)
              << what << " " << isa;
        continue;
      }
      for (const std::string& isa : engine_test::isas()) {
        if (isa == "scalar") continue;
        const std::vector<float> other = evaluate_all(clip, isa, layout, rest, frames);
        EXPECT_EQ(first_difference(scalar, other), -1)
            << what << " rest " << rest << ": " << isa << " differs from scalar";
      }
    }
  }
}

TEST(EnginePaletteIsa, GeneratedFilesAndSamplesBitwiseIdenticalAcrossIsas) {
  if (engine_test::isas().size() < 2) GTEST_SKIP() << "this CPU runs only the scalar ISA";
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    const File file = content::make_random_file(seed);
    expect_isas_identical(Scene(file, "random.niff"), "seed " + std::to_string(seed));
  }
  const File rig = crowd_rigs::make_constrained_rig(9, 9, 60);
  expect_isas_identical(Scene(rig, "rig.niff"), "constrained rig");
  for (const auto& path : testlib::shared_files("samples")) {
    const auto file = engine_test::load_file(path);
    ASSERT_TRUE(file.has_value());
    expect_isas_identical(Scene(*file, path.string()), path.filename().string());
  }
}

// A 64-byte aligned float buffer (streaming stores need it), NaN-filled.
class Aligned {
 public:
  explicit Aligned(std::size_t n)
      : n_(n), p_(static_cast<float*>(std::aligned_alloc(64, (n * 4 + 63) / 64 * 64))) {
    std::memset(p_.get(), 0xff, n * 4);
  }
  std::span<float> span() { return {p_.get(), n_}; }
  std::vector<float> copy() const { return {p_.get(), p_.get() + n_}; }

 private:
  struct Free {
    void operator()(float* p) const { std::free(p); }
  };
  std::size_t n_;
  std::unique_ptr<float, Free> p_;
};

// The crowd fixture (four clips, three layouts, partial blocks) with palettes at rest frame 30,
// stepped: every step's matrices.
std::vector<float> run_crowd(const crowd_test::CrowdFixture& fx, CrowdOptions options,
                             int steps = 8) {
  options.palette_rest_frame = 30.0;
  options.max_threads = 1;
  Crowd crowd(options);
  fx.fill(crowd);
  Aligned world(crowd.world_floats());
  std::vector<float> all;
  for (int step = 0; step < steps; ++step) {
    crowd.advance(step == 0 ? 0.0 : 3.25, world.span());
    const std::vector<float> w = world.copy();
    all.insert(all.end(), w.begin(), w.end());
  }
  return all;
}

TEST(EnginePaletteIsa, CrowdBitwiseIdenticalAcrossIsasStoresAndCaches) {
  const crowd_test::CrowdFixture fx;
  for (const WorldLayout layout : {WorldLayout::kColumnMajor4x4, WorldLayout::kRowMajor3x4}) {
    CrowdOptions base;
    base.isa = "scalar";
    base.world_layout = layout;
    const std::vector<float> scalar = run_crowd(fx, base);
    for (const std::string& isa : engine_test::isas())
      for (const auto stores :
           {CrowdOptions::WorldStores::kCached, CrowdOptions::WorldStores::kStreaming})
        for (const auto cache : crowd_test::kCacheModes) {
          CrowdOptions o = base;
          o.isa = isa;
          o.world_stores = stores;
          o.segment_cache = cache;
          EXPECT_EQ(first_difference(scalar, run_crowd(fx, o)), -1)
              << isa << (layout == WorldLayout::kRowMajor3x4 ? " 3x4" : " 4x4")
              << (stores == CrowdOptions::WorldStores::kStreaming ? " streaming" : " cached")
              << (cache == CrowdOptions::SegmentCache::kOn ? " segment cache" : " records");
        }
  }
}

// ---- layouts, Crowd and Evaluator
// ------------------------------------------------------------------

TEST(EnginePalette, RowMajor3x4IsTheFirstThreeRowsOf4x4) {
  const crowd_test::CrowdFixture fx;
  for (const std::string& isa : engine_test::isas())
    for (const auto stores :
         {CrowdOptions::WorldStores::kCached, CrowdOptions::WorldStores::kStreaming}) {
      CrowdOptions o;
      o.isa = isa;
      o.world_stores = stores;
      const std::vector<float> full = run_crowd(fx, o, 3);
      o.world_layout = WorldLayout::kRowMajor3x4;
      const std::vector<float> rows = run_crowd(fx, o, 3);
      ASSERT_EQ(rows.size() * 4, full.size() * 3);
      for (std::size_t n = 0; n < full.size() / 16; ++n) {
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 4; ++c)
            ASSERT_EQ(std::memcmp(&rows[n * 12 + static_cast<std::size_t>(r * 4 + c)],
                                  &full[n * 16 + static_cast<std::size_t>(c * 4 + r)], 4),
                      0)
                << isa << " matrix " << n << " row " << r << " col " << c;
        for (int c = 0; c < 3; ++c)
          ASSERT_EQ(full[n * 16 + static_cast<std::size_t>(c * 4 + 3)], 0.0f) << isa << " " << n;
        ASSERT_EQ(full[n * 16 + 15], 1.0f) << isa << " matrix " << n;
      }
    }
}

TEST(EnginePalette, CrowdWritesWhatAnEvaluatorOfEachInstancesClipWrites) {
  const crowd_test::CrowdFixture fx;
  for (const WorldLayout layout : {WorldLayout::kColumnMajor4x4, WorldLayout::kRowMajor3x4})
    for (const auto cache : crowd_test::kCacheModes) {
      CrowdOptions o = crowd_test::with_cache(cache);
      o.world_layout = layout;
      o.palette_rest_frame = 30.0;
      Crowd crowd(o);
      fx.fill(crowd);
      std::vector<float> world(crowd.world_floats());
      std::vector<Evaluator> evaluators;
      for (std::size_t i = 0; i < crowd.size(); ++i)
        evaluators.emplace_back(fx.clips[i % 4], o);  // CrowdOptions → EvaluatorOptions
      std::vector<float> one;
      for (int step = 0; step < 5; ++step) {
        crowd.advance(step == 0 ? 0.0 : 7.5, world);
        for (std::size_t i = 0; i < crowd.size(); ++i) {
          one.resize(evaluators[i].world_floats());
          const bool looped = i % 3 != 0;  // CrowdFixture::fill
          if (looped)
            evaluators[i].evaluate_looped(crowd.time(i), one);
          else
            evaluators[i].evaluate(crowd.time(i), one);
          ASSERT_EQ(std::memcmp(one.data(), world.data() + crowd.world_offset(i),
                                one.size() * sizeof(float)),
                    0)
              << "instance " << i << " step " << step;
        }
      }
    }
}

TEST(EnginePalette, CrowdAtTheRestFrameIsTheIdentity) {
  const crowd_test::CrowdFixture fx;
  CrowdOptions o;
  o.palette_rest_frame = 12.0;
  Crowd crowd(o);
  for (const auto& clip : fx.clips) crowd.add({clip, 12.0, 0.0, LoopMode::kClamp});
  std::vector<float> world(crowd.world_floats());
  crowd.advance(0.0, world);
  for (std::size_t i = 0; i < crowd.size(); ++i)
    for (std::size_t n = 0; n < crowd.node_count(i); ++n)
      for (int k = 0; k < 16; ++k) {
        const double v = world[crowd.world_offset(i) + n * 16 + static_cast<std::size_t>(k)];
        EXPECT_LE(testlib::tolerance_excess(v, k % 5 == 0 ? 1.0 : 0.0), 1.0)
            << "instance " << i << " node " << n << " entry " << k << ": " << v;
      }
}

// Without a rest frame nothing changes: world matrices, bit for bit.
TEST(EnginePalette, NoRestFrameWritesWorldMatrices) {
  const crowd_test::CrowdFixture fx;
  EvaluatorOptions plain;
  EvaluatorOptions palette;
  palette.palette_rest_frame = 0.0;
  Evaluator a(fx.clips[0], plain), b(fx.clips[0], palette);
  std::vector<float> wa(a.world_floats()), wb(b.world_floats());
  a.evaluate(40.0, wa);
  b.evaluate(40.0, wb);
  EXPECT_NE(first_difference(wa, wb), -1);  // the palette is not the world matrix
  CrowdOptions co;
  EXPECT_FALSE(static_cast<EvaluatorOptions>(co).palette_rest_frame.has_value());
  co.palette_rest_frame = 2.5;
  EXPECT_EQ(static_cast<EvaluatorOptions>(co).palette_rest_frame, 2.5);
}

// ---- no inverse
// -------------------------------------------------------------------------------------

// Obj 0 (the root, translated), obj 1 under it whose y scale goes 1 → 0 → 1 over frames 0, 10,
// 20, obj 2 under obj 1.
File make_vanishing_scale_file() {
  content::ModelBuilder b;
  auto g0 = b.group();
  g0.translation_key(0, {0.0f, 1.0f, 0.0f}).translation_key(20, {1.0f, 1.0f, 0.0f});
  const u32 root = b.obj().anim(g0);
  auto g1 = b.group();
  g1.unique_scale_key(0, {1.0f, 1.0f, 1.0f})
      .unique_scale_key(10, {1.0f, 0.0f, 1.0f})
      .unique_scale_key(20, {1.0f, 1.0f, 1.0f});
  g1.translation(0.0f, 0.5f, 0.0f);
  const u32 mid = b.obj().anim(g1).parent(root);
  auto g2 = b.group();
  g2.translation(0.0f, 0.5f, 0.0f);
  b.obj().anim(g2).parent(mid);
  return b.build();
}

TEST(EnginePalette, SingularRestMatrixThrowsNamingTheNode) {
  const File file = make_vanishing_scale_file();
  const Scene scene(file, "vanish.niff");
  ASSERT_EQ(scene.nodes().size(), 3u);
  // The reference agrees: W(10) of node 1 (and of its child) is singular, W(0) is not.
  EXPECT_FALSE(inverse(reference::evaluate(scene, 10.0)[1].world).has_value());
  ASSERT_TRUE(inverse(reference::evaluate(scene, 0.0)[1].world).has_value());
  const auto clip = compile(scene);
  for (const std::string& isa : engine_test::isas()) {
    EvaluatorOptions o{isa};
    o.palette_rest_frame = 10.0;
    try {
      Evaluator ev(clip, o);
      ADD_FAILURE() << isa << ": no throw";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("node 1 "), std::string::npos) << e.what();
    }
    o.palette_rest_frame = 0.0;
    EXPECT_NO_THROW({ Evaluator ev(clip, o); }) << isa;
    for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()})
      EXPECT_THROW(Evaluator(clip, EvaluatorOptions{isa, WorldLayout::kColumnMajor4x4, bad}),
                   std::invalid_argument);
  }
  // Crowd::add throws and adds nothing; the crowd goes on with the clips it can invert.
  CrowdOptions co;
  co.palette_rest_frame = 10.0;
  Crowd crowd(co);
  const crowd_test::CrowdFixture fx;
  crowd.add({fx.clips[0], 0.0, 1.0, LoopMode::kLoop});
  const std::size_t floats = crowd.world_floats();
  EXPECT_THROW(crowd.add({clip, 0.0, 1.0, LoopMode::kLoop}), std::invalid_argument);
  EXPECT_EQ(crowd.size(), 1u);
  EXPECT_EQ(crowd.world_floats(), floats);
  crowd.add({fx.clips[1], 0.0, 1.0, LoopMode::kLoop});
  std::vector<float> world(crowd.world_floats());
  crowd.advance(1.0, world);
  for (float v : world) ASSERT_TRUE(std::isfinite(v));
}

}  // namespace
}  // namespace niff2
