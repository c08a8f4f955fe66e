// No heap allocation while playing: advance_range() and Evaluator::evaluate() make none once
// their scratch exists, read through the segment cache and from the records, over forward steps,
// jumps and seeks, writing world matrices or skinning palettes (palette_rest_frame), with level
// of detail (camera distances, update intervals) once its bands are known. Counted by
// interposing malloc and friends for this test binary (every operator new goes through them),
// checked first to see an allocation that does happen.
#include <gtest/gtest.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <span>
#include <vector>

#include "crowd_rigs.hpp"
#include "crowd_test_util.hpp"
#include "kernels/huge_pages.hpp"
#include "model_builder.hpp"
#include "niff2/engine.hpp"
#include "niff2/io.hpp"
#include "samples.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define NIFF2_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || \
    __has_feature(thread_sanitizer)
#define NIFF2_COUNT_MALLOC 0
#endif
#endif
#if !defined(NIFF2_COUNT_MALLOC) && defined(__GLIBC__)
#define NIFF2_COUNT_MALLOC 1
#endif
#if !defined(NIFF2_COUNT_MALLOC)
#define NIFF2_COUNT_MALLOC 0
#endif

#if NIFF2_COUNT_MALLOC
namespace {
thread_local bool t_counting = false;
thread_local std::size_t t_allocations = 0;
void count() {
  if (t_counting) ++t_allocations;
}
}  // namespace

// glibc's own entry points; the definitions below interpose the public names for this binary.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t align, std::size_t n) {
  count();
  return __libc_memalign(align, n);
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  count();
  return __libc_memalign(align, n);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  count();
  void* p = __libc_memalign(align, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}

namespace {
// Allocations made by the calling thread while f runs.
template <class F>
std::size_t allocations_during(F&& f) {
  t_allocations = 0;
  t_counting = true;
  f();
  t_counting = false;
  return t_allocations;
}
}  // namespace
#endif

namespace niff2 {
namespace {

using crowd_test::CrowdFixture;
using crowd_test::kCacheModes;
using crowd_test::with_cache;

#if NIFF2_COUNT_MALLOC
TEST(EngineAllocations, AdvanceRangeMakesNoHeapAllocation) {
  // The counter sees allocations that do happen.
  ASSERT_GE(allocations_during([] {
              auto p = std::make_unique<std::vector<int>>(100);
              EXPECT_EQ(p->size(), 100u);
            }),
            2u);
  const CrowdFixture fx;
  for (const auto mode : kCacheModes) {
    for (const bool palette : {false, true}) {  // CrowdOptions::palette_rest_frame
      SCOPED_TRACE(mode == CrowdOptions::SegmentCache::kOn ? "segment cache" : "records");
      SCOPED_TRACE(palette ? "palettes" : "world matrices");
      CrowdOptions options = with_cache(mode);
      if (palette) options.palette_rest_frame = 20.0;
      Crowd crowd(options);
      fx.fill(crowd);
      std::vector<float> world(crowd.world_floats());
      CrowdScratch scratch = crowd.make_scratch();
      const std::size_t n = crowd.size();
      for (int step = 0; step < 30; ++step) {
        const double dt = step % 10 == 9 ? 37.0 : 0.5;  // forward steps and jumps
        if (step % 5 == 4) crowd.seek(static_cast<std::size_t>(step) % n, -1.0 * step);
        const kernels::HugePageUsage pages = kernels::huge_page_usage();
        const std::size_t count = allocations_during([&] {
          crowd.advance_range(dt, 0, n / 2, world, scratch);
          crowd.advance_range(dt, n / 2, n, world, scratch);
        });
        EXPECT_EQ(count, 0u) << "step " << step;
        // Nor from the huge-page pool (mmap, which the malloc counter does not see).
        EXPECT_EQ(kernels::huge_page_usage().live_bytes, pages.live_bytes) << "step " << step;
        EXPECT_EQ(kernels::huge_page_usage().mappings, pages.mappings) << "step " << step;
      }
    }
  }
  // Blended instances, masks and crossfades that end during the steps (docs/blending.md).
  for (const auto mode : kCacheModes) {
    SCOPED_TRACE(mode == CrowdOptions::SegmentCache::kOn ? "blended, segment cache"
                                                         : "blended, records");
    Crowd crowd(with_cache(mode));
    fx.fill(crowd);
    const std::size_t n = crowd.size();
    for (std::size_t i = 0; i < n; i += 3) {
      const auto& clip = fx.clips[i % 4];
      // Clips 0 and 3 are one rig with other keys; 1 and 2 blend with themselves.
      const auto& other = fx.clips[i % 4 == 0 ? 3 : i % 4 == 3 ? 0 : i % 4];
      std::vector<float> mask(clip->node_count(), 0.5f);
      const CrowdLayer layers[3] = {
          {clip, static_cast<double>(i), 1, LoopMode::kLoop, 1, {}},
          {other, 2.0 * static_cast<double>(i), 0.5, LoopMode::kLoop, 0.5, mask},
          {clip, 5.0, 1, LoopMode::kClamp, 0.25, {}}};
      crowd.set_layers(i, {layers, 1 + (i / 3) % 3});
      if (i % 2 == 0) crowd.crossfade(i, {other, 0, 1, LoopMode::kLoop, 1, {}}, 4);
    }
    std::vector<float> world(crowd.world_floats());
    CrowdScratch scratch = crowd.make_scratch();
    for (int step = 0; step < 12; ++step) {
      const std::size_t count = allocations_during([&] {
        crowd.advance_range(0.75, 0, n / 2, world, scratch);
        crowd.advance_range(0.75, n / 2, n, world, scratch);
      });
      EXPECT_EQ(count, 0u) << "step " << step;
    }
    EXPECT_EQ(crowd.layer_count(0), 1u);  // its crossfade has ended
    EXPECT_EQ(crowd.layer_count(3), 2u);  // set to two layers
    // Instances removed, another added into a removed index: still none.
    crowd.remove(4);
    crowd.remove(11);
    EXPECT_EQ(crowd.add({fx.clips[2], 1, 1, LoopMode::kLoop}), 4u);
    scratch = crowd.make_scratch();
    for (int step = 0; step < 4; ++step)
      EXPECT_EQ(allocations_during([&] { crowd.advance_range(0.75, 0, n, world, scratch); }), 0u)
          << "after remove, step " << step;
  }
  EvaluatorOptions palette;
  palette.palette_rest_frame = 20.0;
  for (const EvaluatorOptions& options : {EvaluatorOptions{}, palette}) {
    Evaluator ev(fx.clips[1], options);
    std::vector<float> w(ev.world_floats());
    for (double t : {0.0, 50.5, 3.25, 99.0, -4.0}) {
      EXPECT_EQ(allocations_during([&] { ev.evaluate(t, w); }), 0u) << "Evaluator at " << t;
      EXPECT_EQ(allocations_during([&] { ev.evaluate_looped(t, w); }), 0u) << "looped " << t;
    }
  }
}

// Level of detail (docs/lod.md): once every band in use has been selected (set_camera_distance
// builds its reduced layout), advance_range allocates nothing, with instances moving between
// bands between steps, update intervals skipping some, blended instances, cache on or off.
TEST(EngineAllocations, AdvanceRangeWithLodMakesNoHeapAllocation) {
  const File rig = crowd_rigs::make_lod_rig(5, 8, 60);
  const File rig2 = crowd_rigs::make_lod_rig(6, 8, 60);
  const auto clip = compile(Scene(rig, "lod.niff"));
  const auto clip2 = compile(Scene(rig2, "lod2.niff"));
  const double distances[] = {1, 30, 70, 500};  // one in each band
  for (const auto mode : kCacheModes) {
    SCOPED_TRACE(mode == CrowdOptions::SegmentCache::kOn ? "segment cache" : "records");
    Crowd crowd(with_cache(mode));
    for (int i = 0; i < 70; ++i) crowd.add({clip, 0.5 * i, 1, LoopMode::kLoop});
    for (std::size_t i = 0; i < 70; i += 7) {
      const CrowdLayer layers[] = {{clip, 1, 1, LoopMode::kLoop, 0.5, {}},
                                   {clip2, 2, 1, LoopMode::kLoop, 0.5, {}}};
      crowd.set_layers(i, layers);
    }
    for (std::size_t i = 0; i < 70; ++i) crowd.set_camera_distance(i, distances[i % 4]);
    for (std::size_t i = 0; i < 70; i += 3)
      crowd.set_update_interval(i, static_cast<std::uint32_t>(2 + i % 3));
    std::vector<float> world(crowd.world_floats());
    CrowdScratch scratch = crowd.make_scratch();
    for (int step = 0; step < 12; ++step) {
      for (std::size_t i = 0; i < 70; i += 5)  // known bands only
        crowd.set_camera_distance(i, distances[(i + static_cast<std::size_t>(step)) % 4]);
      if (step == 6) crowd.clear_camera_distance(9);
      const std::size_t count = allocations_during([&] {
        crowd.advance_range(0.5, 0, 33, world, scratch);
        crowd.advance_range(0.5, 33, 70, world, scratch);
      });
      EXPECT_EQ(count, 0u) << "step " << step;
    }
  }
}

// load_compiled (docs/compiled-files.md): a loaded clip's arrays, its Layout, ClipData and their
// shared_ptrs are carved out of two arenas (compile/clip_arena.hpp), and a small clip's checks
// fit the loader's own buffer: at most two heap allocations a load (one when the record tables'
// arena comes from the huge-page pool, which this counter does not see), where a vector an array
// would be a dozen or more.
TEST(EngineAllocations, LoadCompiledMakesAtMostTwoHeapAllocations) {
  const File rig = crowd_rigs::make_constrained_rig(2, 4, 24);  // IK, special nodes, 3 forms
  content::ModelBuilder still;                                  // no track: no records
  still.obj("root");
  still.obj("child").parent(0);
  const File still_file = still.build();
  const File lod = crowd_rigs::make_lod_rig(2, 2, 8);  // LOD bands
  // The benchmark rigs (bench_clip_file.cpp) and the samples: their checks fit the loader's
  // buffer too (OyajiGirl's, the largest, needed two heap blocks more from a 4 KiB one).
  const File plain = crowd_rigs::make_plain_rig(1),
             constrained = crowd_rigs::make_constrained_rig(1);
  std::vector<std::shared_ptr<const CompiledClip>> clips;
  for (const RecordForm form : {RecordForm::kCubic, RecordForm::kKeys, RecordForm::kQuantisedKeys})
    clips.push_back(compile(Scene(rig, "rig.niff"), CompileOptions{form}));
  clips.push_back(compile(Scene(still_file, "still.niff")));
  clips.push_back(compile(Scene(lod, "lod.niff")));
  clips.push_back(compile(Scene(plain, "plain.niff")));
  clips.push_back(compile(Scene(constrained, "constrained.niff")));
  const auto samples = testlib::shared_files("samples");
  if (samples.empty()) std::printf("no samples folder: the samples' loads are not counted\n");
  for (const auto& path : samples) {
    auto bytes = read_bytes(path);
    auto file = bytes ? read_file(*bytes) : Result<File>(ReadError{});
    ASSERT_TRUE(file.ok()) << path;
    clips.push_back(compile(Scene(*file, path.filename().string())));
  }
  for (std::size_t c = 0; c < clips.size(); ++c) {
    const std::vector<std::uint8_t> bytes = save_compiled(*clips[c]);
    ASSERT_TRUE(load_compiled(std::span<const std::uint8_t>(bytes)).ok());  // the pool's slab
    std::vector<std::shared_ptr<const CompiledClip>> kept;
    kept.reserve(4);
    for (int i = 0; i < 4; ++i) {
      bool ok = false;
      const std::size_t count = allocations_during([&] {
        auto loaded = load_compiled(std::span<const std::uint8_t>(bytes));
        ok = loaded.ok();
        if (ok) kept.push_back(std::move(*loaded));
      });
      ASSERT_TRUE(ok) << "clip " << c;
      EXPECT_LE(count, 2u) << "clip " << c << ", load " << i;
    }
  }
}
#else
TEST(EngineAllocations, AdvanceRangeMakesNoHeapAllocation) {
  GTEST_SKIP() << "malloc is not interposable here (sanitizer or non-glibc build)";
}
TEST(EngineAllocations, AdvanceRangeWithLodMakesNoHeapAllocation) {
  GTEST_SKIP() << "malloc is not interposable here (sanitizer or non-glibc build)";
}
TEST(EngineAllocations, LoadCompiledMakesAtMostTwoHeapAllocations) {
  GTEST_SKIP() << "malloc is not interposable here (sanitizer or non-glibc build)";
}
#endif

}  // namespace
}  // namespace niff2
