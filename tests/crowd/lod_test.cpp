// Level of detail in the Crowd (engine/crowd/lod.cpp, Crowd::set_camera_distance and
// set_update_interval; docs/lod.md): against the same crowd without LOD, on the LOD bench rig
// (crowd_rigs::make_lod_rig), LMS-lod.niff and random files with LOD links, on every ISA, with and
// without the segment cache, through advance() and advance_range(), blended or not, as 4×4, 3×4
// streamed and skinning palettes: the nodes lod_active_nodes keeps are bitwise those of the crowd
// without LOD, the others are never written (a sentinel in the world span stays). Update
// intervals: an instance is evaluated exactly at the steps its documented phase gives (bitwise
// the crowd without intervals at the same time) and writes nothing otherwise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "crowd_rigs.hpp"
#include "crowd_test_util.hpp"
#include "engine_test_util.hpp"
#include "generate.hpp"
#include "niff2/engine.hpp"
#include "niff2/scene.hpp"
#include "samples.hpp"

namespace niff2 {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::uint32_t kSentinel = 0x7fa11ce5u;  // a NaN no evaluation writes

struct LodCase {
  std::string name;
  std::unique_ptr<File> file;
  std::unique_ptr<Scene> scene;
  std::shared_ptr<const CompiledClip> clip;
  std::vector<double> distances;  // on both sides of every bound, and beyond
};

LodCase make_case(std::string name, File file) {
  LodCase c;
  c.name = std::move(name);
  c.file = std::make_unique<File>(std::move(file));
  c.scene = std::make_unique<Scene>(*c.file, c.name);
  c.clip = compile(*c.scene);
  c.distances = {-1.0};
  for (double b : lod_distances(*c.scene)) {
    c.distances.push_back(std::nextafter(b, -1e300));
    c.distances.push_back(b);
  }
  c.distances.push_back(1e30);
  c.distances.push_back(kNaN);
  return c;
}

// The LOD rig, LMS-lod.niff when present, and the first random files where some distance leaves a
// node out.
std::vector<LodCase> lod_cases(int random_files = 5) {
  std::vector<LodCase> out;
  out.push_back(make_case("lod_rig", crowd_rigs::make_lod_rig(7, 12, 100)));
  if (const auto dir = testlib::shared_dir())
    if (auto f = engine_test::load_file(*dir / "samples" / "LMS-lod.niff"))
      out.push_back(make_case("LMS-lod.niff", std::move(*f)));
  for (std::uint64_t seed = 0; static_cast<int>(out.size()) < 2 + random_files && seed < 200;
       ++seed) {
    File f = content::make_random_file(seed);
    const Scene s(f, "random.niff");
    bool drops = false;  // some distance leaves a node out (LOD links may all be needed)
    for (double d : {-1.0, 1e30})
      for (bool x : lod_active_nodes(s, d)) drops = drops || !x;
    for (double b : lod_distances(s))
      for (bool x : lod_active_nodes(s, b)) drops = drops || !x;
    if (!drops) continue;
    out.push_back(make_case("random " + std::to_string(seed), std::move(f)));
  }
  return out;
}

// A world span of floats, 64-byte aligned (streaming stores need it).
class Span {
 public:
  explicit Span(std::size_t n)
      : n_(n), p_(static_cast<float*>(std::aligned_alloc(64, (n * 4 + 63) / 64 * 64 + 64))) {}
  ~Span() { std::free(p_); }
  Span(const Span&) = delete;
  Span& operator=(const Span&) = delete;
  std::span<float> span() { return {p_, n_}; }
  float* data() { return p_; }
  void fill_sentinel() {
    for (std::size_t i = 0; i < n_; ++i) std::memcpy(p_ + i, &kSentinel, 4);
  }

 private:
  std::size_t n_;
  float* p_;
};

// How the crowds are driven and what they write.
struct Drive {
  std::string isa;
  CrowdOptions::SegmentCache cache = CrowdOptions::SegmentCache::kOn;
  bool ranges = false;  // advance_range on two uneven halves, else advance()
  WorldLayout layout = WorldLayout::kColumnMajor4x4;
  bool stream = false;
  bool palette = false;
  CrowdOptions options() const {
    CrowdOptions o;
    o.isa = isa;
    o.segment_cache = cache;
    o.world_layout = layout;
    o.world_stores =
        stream ? CrowdOptions::WorldStores::kStreaming : CrowdOptions::WorldStores::kCached;
    if (palette) o.palette_rest_frame = 3.0;
    return o;
  }
  std::string name() const {
    return (isa.empty() ? "default" : isa) +
           (cache == CrowdOptions::SegmentCache::kOn ? " cache" : " records") +
           (ranges ? " ranges" : " advance") + (layout == WorldLayout::kRowMajor3x4 ? " 3x4" : "") +
           (stream ? " streamed" : "") + (palette ? " palette" : "");
  }
  void step(Crowd& c, double dt, std::span<float> world, CrowdScratch& s) const {
    if (!ranges) return c.advance(dt, world);
    const std::size_t cut = c.size() * 3 / 7;
    c.advance_range(dt, 0, cut, world, s);
    c.advance_range(dt, cut, c.size(), world, s);
  }
};

// Instance i: 0..15 one distance (a whole block: its cache), 16..39 a distance each, 40..47 none.
// `shift` rotates the distances (instances change bands). NaN: no distance.
double distance_of(const LodCase& c, std::size_t i, std::size_t shift) {
  if (i >= 40) return kNaN;
  const std::size_t k = i < 16 ? shift : i + shift;
  return c.distances[k % c.distances.size()];
}

void add_instances(Crowd& crowd, const std::shared_ptr<const CompiledClip>& clip, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    CrowdInstance in;
    in.clip = clip;
    in.start = -2.0 + 1.75 * static_cast<double>(i);
    in.speed = i % 5 == 0 ? -0.5 : 0.25 + 0.125 * static_cast<double>(i % 3);
    in.loop = i % 3 == 0 ? LoopMode::kClamp : LoopMode::kLoop;
    crowd.add(in);
  }
}

// Runs the crowd without LOD (a) and with distances (b) over 10 steps, distances moving at step
// 5, checking every instance's every node after each step.
void check_distances(const LodCase& c, const Drive& drive, bool blended,
                     const std::shared_ptr<const CompiledClip>& second = nullptr) {
  SCOPED_TRACE(c.name + ", " + drive.name() + (blended ? ", blended" : ""));
  constexpr std::size_t kInstances = 48;
  Crowd a(drive.options()), b(drive.options());
  add_instances(a, c.clip, kInstances);
  add_instances(b, c.clip, kInstances);
  if (blended)
    for (Crowd* crowd : {&a, &b})
      for (std::size_t i = 0; i < kInstances; i += 2) {
        CrowdLayer l0{c.clip, 0.5 * static_cast<double>(i), 1.0, LoopMode::kLoop, 0.4, {}};
        CrowdLayer l1{second, 3.0 + static_cast<double>(i), 0.5, LoopMode::kLoop, 0.6, {}};
        const CrowdLayer ls[] = {l0, l1};
        crowd->set_layers(i, ls);
        if (i % 6 == 0) crowd->crossfade(i, {c.clip, 1.0, 1.0, LoopMode::kClamp, 1, {}}, 3.0);
      }
  const std::size_t floats_per_node = world_floats_per_node(drive.layout);
  Span wa(a.world_floats()), wb(b.world_floats());
  std::memset(wa.data(), 0, a.world_floats() * 4);
  CrowdScratch sa = a.make_scratch(), sb = b.make_scratch();
  std::vector<std::vector<bool>> active(kInstances);
  auto set_distances = [&](std::size_t shift) {
    for (std::size_t i = 0; i < kInstances; ++i) {
      const double d = distance_of(c, i, shift);
      if (i >= 40) {
        b.clear_camera_distance(i);
        active[i].assign(c.scene->nodes().size(), true);
      } else {
        b.set_camera_distance(i, d);
        active[i] = lod_active_nodes(*c.scene, d);
      }
      std::size_t count = 0;
      for (bool x : active[i]) count += x ? 1 : 0;
      EXPECT_EQ(b.active_node_count(i), count) << "instance " << i;
    }
  };
  set_distances(0);
  std::size_t checked_inactive = 0;
  for (int step = 0; step < 10; ++step) {
    if (step == 5) set_distances(3);
    if (step == 7) {
      a.seek(17, 40.0);
      b.seek(17, 40.0);
    }
    wb.fill_sentinel();
    drive.step(a, 0.75, wa.span(), sa);
    drive.step(b, 0.75, wb.span(), sb);
    for (std::size_t i = 0; i < kInstances; ++i)
      for (std::size_t v = 0; v < active[i].size(); ++v) {
        const std::size_t at = b.world_offset(i) + v * floats_per_node;
        ASSERT_EQ(a.world_offset(i), b.world_offset(i));
        if (active[i][v]) {
          ASSERT_EQ(std::memcmp(wa.data() + at, wb.data() + at, floats_per_node * 4), 0)
              << "step " << step << " instance " << i << " active node " << v;
        } else {
          for (std::size_t k = 0; k < floats_per_node; ++k) {
            std::uint32_t bits;
            std::memcpy(&bits, wb.data() + at + k, 4);
            ASSERT_EQ(bits, kSentinel)
                << "step " << step << " instance " << i << " inactive node " << v << " written";
          }
          ++checked_inactive;
        }
      }
  }
  EXPECT_GT(checked_inactive, 0u) << "no instance left a node out";
}

TEST(CrowdLod, ActiveNodesBitwiseInactiveUntouched) {
  const std::vector<LodCase> cases = lod_cases();
  ASSERT_GE(cases.size(), 6u);
  for (const LodCase& c : cases)
    for (const std::string& isa : engine_test::isas())
      for (const auto cache : crowd_test::kCacheModes)
        for (const bool ranges : {false, true}) {
          Drive d;
          d.isa = isa;
          d.cache = cache;
          d.ranges = ranges;
          check_distances(c, d, false);
        }
}

TEST(CrowdLod, StagedWritesAndPalettes) {
  const std::vector<LodCase> cases = lod_cases(2);
  for (const LodCase& c : cases)
    for (const auto cache : crowd_test::kCacheModes)
      for (const WorldLayout layout : {WorldLayout::kColumnMajor4x4, WorldLayout::kRowMajor3x4})
        for (const bool stream : {false, true})
          for (const bool palette : {false, true}) {
            if (palette && c.name == "LMS-lod.niff") continue;  // its rest pose is singular
            Drive d;
            d.cache = cache;
            d.ranges = stream;
            d.layout = layout;
            d.stream = stream;
            d.palette = palette;
            check_distances(c, d, false);
          }
}

TEST(CrowdLod, BlendedInstances) {
  // Two clips of one LOD rig (different keys, equal layouts) blended, some crossfading.
  LodCase c = make_case("lod_rig", crowd_rigs::make_lod_rig(7, 12, 100));
  const File other = crowd_rigs::make_lod_rig(8, 12, 100);
  const auto second = compile(Scene(other, "lod_rig_8.niff"));
  for (const std::string& isa : engine_test::isas())
    for (const auto cache : crowd_test::kCacheModes)
      for (const bool ranges : {false, true}) {
        Drive d;
        d.isa = isa;
        d.cache = cache;
        d.ranges = ranges;
        check_distances(c, d, true, second);
      }
}

// The LOD rig's documented counts (crowd_rigs::kLodActiveNodes, worked out by hand) and the
// reference's, at each band.
TEST(CrowdLod, LodRigActiveCounts) {
  const LodCase c = make_case("lod_rig", crowd_rigs::make_lod_rig(7, 12, 100));
  ASSERT_EQ(c.scene->nodes().size(), 90u);
  Crowd crowd;
  crowd.add({c.clip});
  EXPECT_EQ(crowd.active_node_count(0), 90u);
  const double at[] = {0, 19.5, 20, 59, 60, 149, 150, 1e9, kNaN};
  const std::size_t want[] = {66, 66, 30, 30, 14, 14, 10, 10, 10};
  for (std::size_t k = 0; k < std::size(at); ++k) {
    crowd.set_camera_distance(0, at[k]);
    EXPECT_EQ(crowd.active_node_count(0), want[k]) << at[k];
    std::size_t n = 0;
    for (bool x : lod_active_nodes(*c.scene, at[k])) n += x ? 1 : 0;
    EXPECT_EQ(n, want[k]) << at[k];
  }
  crowd.clear_camera_distance(0);
  EXPECT_EQ(crowd.active_node_count(0), 90u);
}

// Another rig keeps the distance: set_layers to a rig without LOD evaluates every node, back to
// the LOD rig its band again.
TEST(CrowdLod, DistanceFollowsTheRig) {
  const LodCase c = make_case("lod_rig", crowd_rigs::make_lod_rig(7, 12, 100));
  const File plain = crowd_rigs::make_plain_rig(3, 4, 20);
  const auto plain_clip = compile(Scene(plain, "plain.niff"));
  Crowd crowd;
  crowd.add({c.clip});
  crowd.add({c.clip});
  crowd.set_camera_distance(0, 70);
  EXPECT_EQ(crowd.active_node_count(0), 14u);
  const CrowdLayer to_plain{plain_clip, 0, 1, LoopMode::kLoop, 1, {}};
  crowd.set_layers(0, {&to_plain, 1});
  EXPECT_EQ(crowd.active_node_count(0), 64u);
  const CrowdLayer back{c.clip, 0, 1, LoopMode::kLoop, 1, {}};
  crowd.set_layers(0, {&back, 1});
  EXPECT_EQ(crowd.active_node_count(0), 14u);
  EXPECT_EQ(crowd.active_node_count(1), 90u);
  std::vector<float> world(crowd.world_floats());
  crowd.advance(1.0, world);  // runs
}

TEST(CrowdLod, BadCalls) {
  const LodCase c = make_case("lod_rig", crowd_rigs::make_lod_rig(7, 4, 20));
  Crowd crowd;
  crowd.add({c.clip});
  EXPECT_THROW(crowd.set_camera_distance(1, 5), std::out_of_range);
  EXPECT_THROW(crowd.clear_camera_distance(1), std::out_of_range);
  EXPECT_THROW(crowd.active_node_count(1), std::out_of_range);
  EXPECT_THROW(crowd.set_update_interval(1, 2), std::out_of_range);
  EXPECT_THROW(crowd.update_interval(1), std::out_of_range);
  EXPECT_THROW(crowd.set_update_interval(0, 0), std::invalid_argument);
  EXPECT_EQ(crowd.update_interval(0), 1u);
  crowd.set_update_interval(0, 3);
  EXPECT_EQ(crowd.update_interval(0), 3u);
}

// Intervals: instances 0..63 get k = 4 in order (the n-th given k = 4 has phase n / 16 mod 4:
// instance i evaluated at steps s with s mod 4 = i / 16), 64..79 k = 2 (phase 0: even steps),
// 80..94 none (every step), 95 k = 3 (the first given 3: phase 0). Some have distances too.
void check_intervals(const Drive& drive) {
  SCOPED_TRACE(drive.name());
  const LodCase c = make_case("lod_rig", crowd_rigs::make_lod_rig(7, 12, 100));
  constexpr std::size_t kInstances = 96;
  Crowd a(drive.options()), b(drive.options());
  add_instances(a, c.clip, kInstances);
  add_instances(b, c.clip, kInstances);
  std::vector<std::uint32_t> k(kInstances, 1), phase(kInstances, 0);
  for (std::size_t i = 0; i < kInstances; ++i) {
    if (i < 64)
      k[i] = 4, phase[i] = static_cast<std::uint32_t>(i / 16);
    else if (i < 80)
      k[i] = 2;
    else if (i == 95)
      k[i] = 3;
    if (k[i] > 1) b.set_update_interval(i, k[i]);
  }
  std::vector<std::vector<bool>> active(kInstances);
  for (std::size_t i = 0; i < kInstances; ++i) {
    const double d = i % 3 == 0 ? 30.0 : kNaN;
    if (i % 3 == 0) {
      a.set_camera_distance(i, d);  // the same LOD: only the intervals differ
      b.set_camera_distance(i, d);
    }
    active[i] = i % 3 == 0 ? lod_active_nodes(*c.scene, d)
                           : std::vector<bool>(c.scene->nodes().size(), true);
  }
  Span wa(a.world_floats()), wb(b.world_floats());
  CrowdScratch sa = a.make_scratch(), sb = b.make_scratch();
  const std::size_t nodes = c.scene->nodes().size();
  for (std::uint32_t step = 0; step < 12; ++step) {
    wa.fill_sentinel();
    wb.fill_sentinel();
    drive.step(a, 0.5, wa.span(), sa);
    drive.step(b, 0.5, wb.span(), sb);
    std::size_t evaluated_k4 = 0;
    for (std::size_t i = 0; i < kInstances; ++i) {
      const bool due = step % k[i] == phase[i];
      if (due && k[i] == 4) ++evaluated_k4;
      EXPECT_DOUBLE_EQ(b.time(i), a.time(i)) << "step " << step << " instance " << i;
      for (std::size_t v = 0; v < nodes; ++v) {
        const std::size_t at = b.world_offset(i) + v * 16;
        if (due && active[i][v]) {
          ASSERT_EQ(std::memcmp(wa.data() + at, wb.data() + at, 64), 0)
              << "step " << step << " instance " << i << " node " << v << " (due)";
        } else {
          std::uint32_t bits;
          std::memcpy(&bits, wb.data() + at, 4);
          ASSERT_EQ(bits, kSentinel) << "step " << step << " instance " << i << " node " << v
                                     << (due ? " (inactive)" : " (skipped) written");
        }
      }
    }
    EXPECT_EQ(evaluated_k4, 16u);  // balanced: a quarter of the 64 every step
  }
}

TEST(CrowdLod, UpdateIntervals) {
  for (const std::string& isa : engine_test::isas())
    for (const auto cache : crowd_test::kCacheModes)
      for (const bool ranges : {false, true}) {
        Drive d;
        d.isa = isa;
        d.cache = cache;
        d.ranges = ranges;
        check_intervals(d);
      }
}

// A skipped instance's matrices stay as they were (no sentinel: the span kept between steps).
TEST(CrowdLod, SkippedInstanceKeepsItsMatrices) {
  const LodCase c = make_case("lod_rig", crowd_rigs::make_lod_rig(7, 12, 100));
  Crowd crowd;
  add_instances(crowd, c.clip, 20);
  crowd.set_update_interval(3, 3);  // phase 0: evaluated at steps 0, 3, 6
  std::vector<float> world(crowd.world_floats());
  std::vector<float> before;
  const std::size_t at = crowd.world_offset(3), n = crowd.node_count(3) * 16;
  for (int step = 0; step < 7; ++step) {
    before.assign(world.begin() + static_cast<std::ptrdiff_t>(at),
                  world.begin() + static_cast<std::ptrdiff_t>(at + n));
    crowd.advance(1.5, world);
    const bool same = std::memcmp(before.data(), world.data() + at, n * 4) == 0;
    EXPECT_EQ(same, step % 3 != 0) << "step " << step;
  }
}

}  // namespace
}  // namespace niff2
