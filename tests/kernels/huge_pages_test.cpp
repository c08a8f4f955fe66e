// The huge-page memory of the big float tables (kernels/huge_pages.hpp): alignment, slabs shared
// by small tables and returned when their last table goes, own mappings for big ones, the
// madvise advice on Linux, and concurrent use. The pool is process-wide, so each test compares
// huge_page_usage() before and after its own allocations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "kernels/huge_pages.hpp"

namespace niff2::kernels::testing {
namespace {

bool aligned(const void* p, std::size_t to) {
  return reinterpret_cast<std::uintptr_t>(p) % to == 0;
}

TEST(HugePages, SmallTablesShareASlabAreAlignedAndDoNotOverlap) {
  std::vector<std::pair<char*, std::size_t>> blocks;
  const std::size_t sizes[] = {1, 63, 64, 65, 4096, 333'333, 1'000'000};
  for (std::size_t n : sizes) {
    auto* p = static_cast<char*>(huge_page_allocate(n));
    ASSERT_NE(p, nullptr);
    EXPECT_TRUE(aligned(p, kHugePageAlignment)) << n;
    std::memset(p, 0x5a, n);  // writable to its last byte
    blocks.emplace_back(p, n);
  }
  std::sort(blocks.begin(), blocks.end());
  for (std::size_t i = 1; i < blocks.size(); ++i)
    EXPECT_LE(blocks[i - 1].first + blocks[i - 1].second, blocks[i].first) << "overlap";
  for (auto [p, n] : blocks) {
    EXPECT_EQ(static_cast<unsigned char>(p[n - 1]), 0x5a);  // nobody else wrote there
    huge_page_free(p, n);
  }
}

TEST(HugePages, LiveBytesFollowAllocationsRoundedToTheAlignment) {
  const HugePageUsage before = huge_page_usage();
  void* a = huge_page_allocate(100);  // 128 bytes
  void* b = huge_page_allocate(64);
  EXPECT_EQ(huge_page_usage().live_bytes, before.live_bytes + 128 + 64);
  huge_page_free(a, 100);
  huge_page_free(b, 64);
  EXPECT_EQ(huge_page_usage().live_bytes, before.live_bytes);
}

TEST(HugePages, ABigTableGetsItsOwnHugePageAlignedMappingAndReturnsIt) {
  const HugePageUsage before = huge_page_usage();
  const std::size_t n = kOwnMappingBytes + 1;
  auto* p = static_cast<char*>(huge_page_allocate(n));
  EXPECT_TRUE(aligned(p, kHugePageBytes));
  const HugePageUsage during = huge_page_usage();
  EXPECT_EQ(during.mappings, before.mappings + 1);
  // Rounded up to whole huge pages: kOwnMappingBytes is a multiple of them, so one more.
  EXPECT_EQ(during.mapped_bytes, before.mapped_bytes + kOwnMappingBytes + kHugePageBytes);
  p[0] = 1;
  p[n - 1] = 2;
  huge_page_free(p, n);
  const HugePageUsage after = huge_page_usage();
  EXPECT_EQ(after.mappings, before.mappings);
  EXPECT_EQ(after.mapped_bytes, before.mapped_bytes);
}

TEST(HugePages, AFullSlabIsReturnedWhenItsLastTableIsFreed) {
  // Tables of a quarter slab (the biggest a slab takes): at most four fit one slab, so eight of
  // them span at least two slabs, and freeing all of them leaves at most the current slab.
  const HugePageUsage before = huge_page_usage();
  std::vector<void*> tables;
  for (int i = 0; i < 8; ++i) tables.push_back(huge_page_allocate(kOwnMappingBytes));
  const HugePageUsage during = huge_page_usage();
  EXPECT_GE(during.mappings, before.mappings + 1);
  EXPECT_GE(during.mapped_bytes, before.mapped_bytes + kSlabBytes);
  for (void* t : tables) huge_page_free(t, kOwnMappingBytes);
  const HugePageUsage after = huge_page_usage();
  EXPECT_EQ(after.live_bytes, before.live_bytes);
  // The slabs filled by these tables alone are gone; the current one may stay (empty, reused).
  EXPECT_LE(after.mappings, before.mappings + 1);
  EXPECT_LE(after.mapped_bytes, before.mapped_bytes + kSlabBytes);
}

TEST(HugePages, AVectorOfFloatsGrowsAndKeepsItsValues) {
  const HugePageUsage before = huge_page_usage();
  {
    HugePageFloats v;
    for (int i = 0; i < 3'000'000; ++i) v.push_back(static_cast<float>(i));  // past 4 MiB
    EXPECT_TRUE(aligned(v.data(), kHugePageAlignment));
    for (int i = 0; i < 3'000'000; i += 99'999) EXPECT_EQ(v[static_cast<std::size_t>(i)], i);
  }
  EXPECT_EQ(huge_page_usage().live_bytes, before.live_bytes);
}

TEST(HugePages, AnImpossibleSizeIsBadAllocNotAWrappedRounding) {
  EXPECT_THROW(huge_page_allocate(static_cast<std::size_t>(-1)), std::bad_alloc);
  EXPECT_THROW(huge_page_allocate(static_cast<std::size_t>(-1) - kHugePageBytes), std::bad_alloc);
  HugePageAllocator<float> allocator;
  EXPECT_THROW(static_cast<void>(allocator.allocate(static_cast<std::size_t>(-1) / 2)),
               std::bad_array_new_length);
}

#if defined(__linux__)
// The flags of the mapping that holds p, from /proc/self/smaps ("hg": MADV_HUGEPAGE given).
std::string vm_flags_of(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  const auto at = reinterpret_cast<std::uintptr_t>(p);
  while (std::getline(smaps, line)) {
    const auto dash = line.find('-');
    const auto space = line.find(' ');
    if (dash != std::string::npos && space != std::string::npos && dash < space &&
        line.find_first_not_of("0123456789abcdef") == dash) {
      const std::uintptr_t lo = std::stoull(line.substr(0, dash), nullptr, 16);
      const std::uintptr_t hi = std::stoull(line.substr(dash + 1, space - dash - 1), nullptr, 16);
      inside = lo <= at && at < hi;
    } else if (inside && line.rfind("VmFlags:", 0) == 0) {
      return line;
    }
  }
  return "";
}

TEST(HugePages, MappingsAreAdvisedForHugePages) {
  // The control: a mapping advised here directly. Where it shows no "hg" the advice is not
  // applied (qemu-user accepts madvise and ignores it), and nothing can be checked.
  const std::size_t control_bytes = 4 * kHugePageBytes;
  void* control =
      mmap(nullptr, control_bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(control, MAP_FAILED);
  ASSERT_EQ(madvise(control, control_bytes, MADV_HUGEPAGE), 0);
  const bool applied = vm_flags_of(control).find(" hg") != std::string::npos;
  munmap(control, control_bytes);
  if (!applied)
    GTEST_SKIP() << "madvise(MADV_HUGEPAGE) is accepted but not applied here (qemu-user)";
  const std::size_t n = kOwnMappingBytes * 2;
  void* big = huge_page_allocate(n);
  void* small = huge_page_allocate(4096);
  const std::string big_flags = vm_flags_of(big), small_flags = vm_flags_of(small);
  EXPECT_NE(big_flags.find(" hg"), std::string::npos) << big_flags;
  EXPECT_NE(small_flags.find(" hg"), std::string::npos) << small_flags;
  huge_page_free(big, n);
  huge_page_free(small, 4096);
}
#endif

#if defined(__linux__)
// Whether the 4 KiB page at p is resident (mincore).
bool resident(const void* p) {
  unsigned char in = 0;
  void* page = reinterpret_cast<void*>(reinterpret_cast<std::uintptr_t>(p) / 4096 * 4096);
  EXPECT_EQ(mincore(page, 4096, &in), 0);
  return (in & 1) != 0;
}

TEST(HugePages, AFreedTablesWholePagesGoBackWhileItsSlabLives) {
  // A quarter-slab table (the biggest a slab takes) covers at least one whole huge page of its
  // own; a small table after it keeps the slab alive.
  auto* big = static_cast<char*>(huge_page_allocate(kOwnMappingBytes));
  void* keeper = huge_page_allocate(64);
  std::memset(big, 1, kOwnMappingBytes);
  const auto first_page = (reinterpret_cast<std::uintptr_t>(big) + kHugePageBytes - 1) /
                          kHugePageBytes * kHugePageBytes;
  const auto* own_page = reinterpret_cast<const char*>(first_page);
  ASSERT_LE(own_page + kHugePageBytes, big + kOwnMappingBytes);
  EXPECT_TRUE(resident(own_page));
  EXPECT_TRUE(resident(own_page + kHugePageBytes - 1));
  huge_page_free(big, kOwnMappingBytes);
  EXPECT_FALSE(resident(own_page));
  EXPECT_FALSE(resident(own_page + kHugePageBytes - 1));
  huge_page_free(keeper, 64);
}

// The page the next table goes into stays when its last table is freed (a clip loaded and freed
// in turn reuses it instead of the kernel zeroing a fresh one), and goes back once the next
// tables go elsewhere.
TEST(HugePages, ThePageTheNextTableGoesIntoStays) {
  // More than a page: its last page holds nothing else (earlier tables end on earlier pages, and
  // the next table goes after it).
  const std::size_t n = kHugePageBytes + 3000;
  auto* t = static_cast<char*>(huge_page_allocate(n));
  std::memset(t, 1, n);
  huge_page_free(t, n);
  EXPECT_TRUE(resident(t + n - 1));
  // A quarter-slab table starts on that page (or, not fitting, in a new slab): freed, the next
  // table goes past the page, which goes back.
  auto* far = static_cast<char*>(huge_page_allocate(kOwnMappingBytes));
  std::memset(far, 1, kOwnMappingBytes);
  huge_page_free(far, kOwnMappingBytes);
  EXPECT_FALSE(resident(t + n - 1));
}
#endif

#if defined(__SANITIZE_ADDRESS__)
#define NIFF2_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define NIFF2_TEST_ASAN 1
#endif
#endif
#if defined(NIFF2_TEST_ASAN)
// Slab space outside live tables is poisoned: ASan reports a read past a table's end as it
// would for a heap block, and a read of a freed table.
TEST(HugePagesDeathTest, AsanReportsAReadPastATableAndOfAFreedOne) {
  auto* small = static_cast<volatile char*>(huge_page_allocate(100));
  EXPECT_DEATH(static_cast<void>(small[100]), "AddressSanitizer");
  huge_page_free(const_cast<char*>(small), 100);
  EXPECT_DEATH(static_cast<void>(small[0]), "AddressSanitizer");
  const std::size_t n = kOwnMappingBytes + 100;
  auto* big = static_cast<volatile char*>(huge_page_allocate(n));
  EXPECT_DEATH(static_cast<void>(big[n]), "AddressSanitizer");
  huge_page_free(const_cast<char*>(big), n);
}
#endif

TEST(HugePages, ThreadsAllocateAndFreeConcurrently) {
  const HugePageUsage before = huge_page_usage();
  auto work = [](unsigned seed) {
    std::vector<std::pair<float*, std::size_t>> mine;
    for (int i = 0; i < 2000; ++i) {
      const std::size_t n = 16 + (seed * 7919u + static_cast<unsigned>(i) * 104729u) % 50'000;
      auto* p = static_cast<float*>(huge_page_allocate(n * sizeof(float)));
      p[0] = static_cast<float>(i);
      p[n - 1] = static_cast<float>(seed);
      mine.emplace_back(p, n);
      if (i % 3 == 0) {  // free an older one, so that slabs empty and fill while others allocate
        auto [q, m] = mine[mine.size() / 2];
        EXPECT_EQ(q[m - 1], static_cast<float>(seed));
        huge_page_free(q, m * sizeof(float));
        mine.erase(mine.begin() + static_cast<std::ptrdiff_t>(mine.size() / 2));
      }
    }
    for (auto [q, m] : mine) {
      EXPECT_EQ(q[m - 1], static_cast<float>(seed));
      huge_page_free(q, m * sizeof(float));
    }
  };
  std::thread a(work, 1u), b(work, 2u);
  a.join();
  b.join();
  EXPECT_EQ(huge_page_usage().live_bytes, before.live_bytes);
}

}  // namespace
}  // namespace niff2::kernels::testing
