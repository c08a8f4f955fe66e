// engine/crowd/playback.cpp: block evaluation, as the Evaluator (one lane) and the Crowd (16 lanes
// a block) run it.
//  * sample_time: the float a track is sampled at is the largest float <= t, so the segment
//    chosen is the one the double-precision rules choose (SEMANTICS §1); non-finite and huge
//    times are clamped to ±1e30. Expected bit patterns worked out by hand.
//  * World layouts (EvaluatorOptions::world_layout, CrowdOptions::world_layout, written by the
//    block, WorldWrite): kRowMajor3x4 writes the first three rows of the kColumnMajor4x4 matrices,
//    bit for bit, whichever ISA, store kind and track path runs, for batched and special nodes
//    alike (the constrained rig has constraints and two-bone IK), and the fourth row it leaves out
//    is always 0 0 0 1.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "crowd/playback.hpp"
#include "crowd_rigs.hpp"
#include "engine_test_util.hpp"
#include "generate.hpp"
#include "niff2/isa.hpp"

namespace niff2 {
namespace {

// ---- sample_time --------------------------------------------------------------------------------

TEST(CrowdPlayback, SampleTimeKeepsTimesThatAreFloats) {
  EXPECT_EQ(crowd::sample_time(0.0), 0.0f);
  EXPECT_EQ(crowd::sample_time(3.0), 3.0f);
  EXPECT_EQ(crowd::sample_time(-2.5), -2.5f);
  EXPECT_EQ(crowd::sample_time(0.375), 0.375f);
}

TEST(CrowdPlayback, SampleTimeIsTheLargestFloatNotAfterT) {
  // 0.1 = 1.6 · 2^-4: mantissa 0.6 · 2^23 = 5033164.8, so the floats either side are 0x3dcccccc
  // (0.099999994) and 0x3dcccccd (0.100000001, the nearest, after 0.1).
  EXPECT_EQ(std::bit_cast<std::uint32_t>(crowd::sample_time(0.1)), 0x3dccccccu);
  // 1/3 = 1.333… · 2^-2: mantissa 2796202.67, nearest 0x3eaaaaab (after 1/3), below it 0x3eaaaaaa.
  EXPECT_EQ(std::bit_cast<std::uint32_t>(crowd::sample_time(1.0 / 3.0)), 0x3eaaaaaau);
  // −0.1: the nearest float, 0xbdcccccd (−0.100000001), is already before −0.1 and stays.
  EXPECT_EQ(std::bit_cast<std::uint32_t>(crowd::sample_time(-0.1)), 0xbdcccccdu);
  // Just before key 10, still the segment before it: 10 = 1.25 · 2^3 is 0x41200000 and the float
  // below it 0x411fffff (9.99999905), where the nearest float would be 10 itself.
  EXPECT_EQ(std::bit_cast<std::uint32_t>(crowd::sample_time(10.0 - 0x1p-40)), 0x411fffffu);
  EXPECT_EQ(crowd::sample_time(10.0), 10.0f);
}

TEST(CrowdPlayback, SampleTimeClampsNonFiniteAndHugeTimes) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // NaN is placed before every key, like t <= k_0 in the reference's segment search.
  EXPECT_EQ(crowd::sample_time(std::numeric_limits<double>::quiet_NaN()), -1e30f);
  EXPECT_EQ(crowd::sample_time(-kInf), -1e30f);
  EXPECT_EQ(crowd::sample_time(kInf), 1e30f);
  EXPECT_EQ(crowd::sample_time(-5e30), -1e30f);
  EXPECT_EQ(crowd::sample_time(5e30), 1e30f);
  EXPECT_EQ(crowd::sample_time(1e300), 1e30f);
}

// ---- world layouts ------------------------------------------------------------------------------

std::uint32_t bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

// A 64-byte aligned float buffer (streaming stores need it).
class Aligned {
 public:
  explicit Aligned(std::size_t n)
      : n_(n), p_(static_cast<float*>(std::aligned_alloc(64, (n * 4 + 63) / 64 * 64))) {
    std::memset(p_.get(), 0xff, n * 4);  // NaNs: a float left unwritten cannot pass
  }
  std::span<float> span() { return {p_.get(), n_}; }
  const float* data() const { return p_.get(); }

 private:
  struct Free {
    void operator()(float* p) const { std::free(p); }
  };
  std::size_t n_;
  std::unique_ptr<float, Free> p_;
};

std::vector<std::shared_ptr<const CompiledClip>> clips() {
  const File plain = crowd_rigs::make_plain_rig(31, 12, 100);
  const File constrained = crowd_rigs::make_constrained_rig(32, 12, 100);
  const File demo = content::make_demo_file(9, 6);
  // A compiled clip keeps nothing of its Scene or File.
  return {compile(Scene(plain, "plain.niff")), compile(Scene(constrained, "constrained.niff")),
          compile(Scene(demo, "demo.niff"))};
}

// rows (3×4 row-major) against full (4×4 column-major) for `nodes` matrices.
void expect_rows_of(const float* full, const float* rows, std::size_t nodes,
                    const std::string& what) {
  for (std::size_t n = 0; n < nodes; ++n) {
    const float* f = full + n * 16;
    const float* r = rows + n * 12;
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 4; ++col)
        ASSERT_EQ(bits(r[row * 4 + col]), bits(f[col * 4 + row]))
            << what << " node " << n << " row " << row << " col " << col;
    for (int col = 0; col < 3; ++col) ASSERT_EQ(f[col * 4 + 3], 0.0f) << what << " node " << n;
    ASSERT_EQ(f[15], 1.0f) << what << " node " << n;
  }
}

TEST(CrowdPlayback, CrowdRowMajor3x4IsTheFirstThreeRowsOnEveryPath) {
  const auto c = clips();
  for (std::string_view isa : supported_isa_names()) {
    for (const auto stores :
         {CrowdOptions::WorldStores::kCached, CrowdOptions::WorldStores::kStreaming}) {
      for (const auto cache : {CrowdOptions::SegmentCache::kOn, CrowdOptions::SegmentCache::kOff}) {
        CrowdOptions full_options;
        full_options.isa = std::string(isa);
        full_options.world_stores = stores;
        full_options.segment_cache = cache;
        CrowdOptions rows_options = full_options;
        rows_options.world_layout = WorldLayout::kRowMajor3x4;
        Crowd full(full_options), rows(rows_options);
        for (int i = 0; i < 40; ++i) {  // partial and whole blocks of every clip
          const CrowdInstance in{c[static_cast<std::size_t>(i) % c.size()], -2.0 + 1.75 * i,
                                 i % 4 == 0 ? -0.5 : 1.0, LoopMode::kLoop};
          full.add(in);
          rows.add(in);
        }
        ASSERT_EQ(rows.world_floats() * 4, full.world_floats() * 3);
        Aligned wf(full.world_floats()), wr(rows.world_floats());
        for (int step = 0; step < 6; ++step) {
          full.advance(step == 0 ? 0 : 2.5, wf.span());
          rows.advance(step == 0 ? 0 : 2.5, wr.span());
          for (std::size_t i = 0; i < full.size(); ++i) {
            ASSERT_EQ(rows.world_offset(i) * 4, full.world_offset(i) * 3);
            const std::string what =
                std::string(isa) +
                (stores == CrowdOptions::WorldStores::kStreaming ? " streaming"
                                                                 : " cached stores") +
                (cache == CrowdOptions::SegmentCache::kOn ? " segment cache" : " records") +
                " step " + std::to_string(step) + " instance " + std::to_string(i);
            expect_rows_of(wf.data() + full.world_offset(i), wr.data() + rows.world_offset(i),
                           full.node_count(i), what);
            if (testing::Test::HasFatalFailure()) return;
          }
        }
      }
    }
  }
}

TEST(CrowdPlayback, EvaluatorRowMajor3x4IsTheFirstThreeRows) {
  const auto c = clips();
  for (std::string_view isa : supported_isa_names()) {
    for (const auto& clip : c) {
      EvaluatorOptions full_options;
      full_options.isa = std::string(isa);
      EvaluatorOptions rows_options = full_options;
      rows_options.world_layout = WorldLayout::kRowMajor3x4;
      Evaluator full(clip, full_options), rows(clip, rows_options);
      ASSERT_EQ(rows.world_floats(), clip->node_count() * 12);
      std::vector<float> wf(full.world_floats());
      std::vector<float> wr(rows.world_floats() + 4, -7.0f);  // one float past the end: untouched
      for (double t : {-3.0, 0.0, 17.25, 55.5, 99.0, 140.0}) {
        full.evaluate(t, wf);
        rows.evaluate(t, std::span<float>(wr.data(), rows.world_floats()));
        expect_rows_of(wf.data(), wr.data(), clip->node_count(),
                       std::string(isa) + " t " + std::to_string(t));
        if (testing::Test::HasFatalFailure()) return;
        EXPECT_EQ(wr[rows.world_floats()], -7.0f);
      }
    }
  }
}

// A span sized for 3×4 is enough for a 3×4 crowd, and too small for a 4×4 one.
TEST(CrowdPlayback, WorldFloatsFollowTheLayout) {
  const auto c = clips();
  CrowdOptions rows_options;
  rows_options.world_layout = WorldLayout::kRowMajor3x4;
  Crowd rows(rows_options), full;
  rows.add({c[0], 0.0, 1.0, LoopMode::kLoop});
  full.add({c[0], 0.0, 1.0, LoopMode::kLoop});
  EXPECT_EQ(rows.world_floats(), c[0]->node_count() * 12);
  std::vector<float> w(rows.world_floats());
  EXPECT_NO_THROW(rows.advance(1.0, w));
  EXPECT_THROW(full.advance(1.0, w), std::invalid_argument);
  EXPECT_EQ(world_floats_per_node(WorldLayout::kColumnMajor4x4), 16u);
  EXPECT_EQ(world_floats_per_node(WorldLayout::kRowMajor3x4), 12u);
}

}  // namespace
}  // namespace niff2
