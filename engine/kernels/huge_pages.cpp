// Slabs and own mappings for the big float tables (huge_pages.hpp). Baseline TU.
#include "kernels/huge_pages.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cstdint>
#include <map>
#include <mutex>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif
// ASan sees tables in slabs as it sees heap blocks: slab space outside a live table is
// poisoned, so a read past a table's end is still reported (no-ops without ASan).
#include "kernels/asan_poison.hpp"

namespace niff2::kernels {

namespace {

constexpr std::size_t round_up(std::size_t n, std::size_t to) {
  return (n + to - 1) / to * to;
}

#if defined(__linux__)
// `bytes` (a multiple of kHugePageBytes) of zeroed memory on a kHugePageBytes boundary, advised
// for huge pages. mmap aligns to 4 KiB only: map one huge page more and trim both ends.
char* map_aligned(std::size_t bytes) {
  const std::size_t span = bytes + kHugePageBytes;
  void* p = mmap(nullptr, span, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  char* const raw = static_cast<char*>(p);
  const auto misalign = reinterpret_cast<std::uintptr_t>(raw) % kHugePageBytes;
  char* const base = raw + (misalign == 0 ? 0 : kHugePageBytes - misalign);
  if (base > raw) munmap(raw, static_cast<std::size_t>(base - raw));
  char* const end = base + bytes;
  if (raw + span > end) munmap(end, static_cast<std::size_t>(raw + span - end));
  // Advice only: where transparent huge pages are off, the mapping keeps small pages.
  madvise(base, bytes, MADV_HUGEPAGE);
  return base;
}
void unmap(char* base, std::size_t bytes) {
  munmap(base, bytes);
}
// The memory of [base, base + bytes) back to the system; the range stays mapped and reads zero.
void release(char* base, std::size_t bytes) {
  madvise(base, bytes, MADV_DONTNEED);
}
#else
char* map_aligned(std::size_t bytes) {
  return static_cast<char*>(::operator new (bytes, std::align_val_t{kHugePageBytes}));
}
void unmap(char* base, std::size_t) {
  ::operator delete (base, std::align_val_t{kHugePageBytes});
}
void release(char*, std::size_t) {}
#endif

constexpr std::size_t kMaxRequest = std::size_t{1} << (sizeof(std::size_t) * 8 - 2);

constexpr std::size_t kSlabPages = kSlabBytes / kHugePageBytes;

struct Mapping {
  std::size_t bytes = 0;  // mapped
  std::size_t used = 0;   // a slab's next free offset
  std::size_t live = 0;   // allocations in it not yet freed
  bool slab = false;
  // A slab's live tables on each of its huge pages (a table counts on every page it touches). A
  // page that loses its last one is released at once, so a slab kept by one small table holds
  // one or two pages of memory, not 16 MiB; except the page the current slab's next table goes
  // into (`kept`), which the next tables would fault in again, zeroed: clips loaded and freed
  // over and over (a level's clips, streamed) reuse it. At most one such page a pool, the
  // current slab's.
  std::array<std::uint32_t, kSlabPages> page_tables{};
  static constexpr std::size_t kNone = kSlabPages;
  std::size_t kept = kNone;  // a page without live tables left resident

  std::size_t frontier() const { return used / kHugePageBytes; }
  void release_page(std::size_t page, char* base) {
    release(base + page * kHugePageBytes, kHugePageBytes);
  }
  // `current`: this slab is where the next table goes.
  void count_pages(std::size_t offset, std::size_t n, char* base, bool add, bool current) {
    for (std::size_t page = offset / kHugePageBytes; page <= (offset + n - 1) / kHugePageBytes;
         ++page) {
      if (add) {
        ++page_tables[page];
        if (page == kept) kept = kNone;  // in use again
      } else if (--page_tables[page] == 0) {
        if (current && page == frontier())
          kept = page;
        else
          release_page(page, base);
      }
    }
  }
  // The kept page back to the system: the slab is no longer where tables go.
  void drop_kept(char* base) {
    if (kept == kNone) return;
    release_page(kept, base);
    kept = kNone;
  }
};

class Pool {
 public:
  void* allocate(std::size_t requested) {
    // No table comes near this; the roundings below must not wrap.
    if (requested > kMaxRequest) throw std::bad_alloc();
    const std::size_t bytes = round_up(std::max<std::size_t>(requested, 1), kHugePageAlignment);
    const std::lock_guard<std::mutex> lock(mutex_);
    if (bytes > kOwnMappingBytes) {
      char* const base = add_mapping(round_up(bytes, kHugePageBytes));
      Mapping& m = maps_[base];
      m.used = bytes;
      m.live = 1;
      live_bytes_ += bytes;
      ASAN_UNPOISON_MEMORY_REGION(base, requested);
      return base;
    }
    // The current slab is never empty with used > 0 (free() resets it), and a table fits an
    // empty slab, so a full slab is the only reason for a new one; the old one is unmapped when
    // its last table is freed.
    if (current_ == nullptr || maps_[current_].used + bytes > kSlabBytes) {
      if (current_ != nullptr) maps_[current_].drop_kept(current_);
      current_ = add_mapping(kSlabBytes);
      maps_[current_].slab = true;
    }
    Mapping& m = maps_[current_];
    char* const p = current_ + m.used;
    m.count_pages(m.used, bytes, current_, true, true);
    m.used += bytes;
    ++m.live;
    live_bytes_ += bytes;
    ASAN_UNPOISON_MEMORY_REGION(p, requested);
    return p;
  }

  void free(void* p, std::size_t bytes) noexcept {
    bytes = round_up(std::max<std::size_t>(bytes, 1), kHugePageAlignment);
    const std::lock_guard<std::mutex> lock(mutex_);
    auto it = maps_.upper_bound(static_cast<char*>(p));
    assert(it != maps_.begin());  // p is the pool's
    --it;                         // the mapping that holds p: the last one starting at or before it
    live_bytes_ -= bytes;
    ASAN_POISON_MEMORY_REGION(p, bytes);
    const bool current = it->first == current_;
    if (it->second.slab)
      it->second.count_pages(static_cast<std::size_t>(static_cast<char*>(p) - it->first), bytes,
                             it->first, false, current);
    if (--it->second.live != 0) return;
    if (current) {
      // The slab is empty: fill it again from its start (its kept page, if any, stays until a
      // table reaches it or the slab stops being current).
      it->second.used = 0;
      return;
    }
    ASAN_UNPOISON_MEMORY_REGION(it->first, it->second.bytes);  // the address range is reused
    unmap(it->first, it->second.bytes);
    maps_.erase(it);
  }

  HugePageUsage usage() {
    const std::lock_guard<std::mutex> lock(mutex_);
    HugePageUsage u;
    u.mappings = maps_.size();
    for (const auto& [base, m] : maps_) u.mapped_bytes += m.bytes;
    u.live_bytes = live_bytes_;
    return u;
  }

 private:
  char* add_mapping(std::size_t bytes) {
    char* const base = map_aligned(bytes);
    ASAN_POISON_MEMORY_REGION(base, bytes);
    try {
      maps_[base].bytes = bytes;
    } catch (...) {
      ASAN_UNPOISON_MEMORY_REGION(base, bytes);
      unmap(base, bytes);
      throw;
    }
    return base;
  }

  std::mutex mutex_;
  std::map<char*, Mapping> maps_;  // by base address
  char* current_ = nullptr;        // the slab small tables come from
  std::size_t live_bytes_ = 0;
};

// Never destroyed: clips and crowds in static storage may be freed after any static pool would be.
Pool& pool() {
  static Pool& p = *new Pool;
  return p;
}

}  // namespace

void* huge_page_allocate(std::size_t bytes) {
  return pool().allocate(bytes);
}

void huge_page_free(void* p, std::size_t bytes) noexcept {
  if (p != nullptr) pool().free(p, bytes);
}

HugePageUsage huge_page_usage() {
  return pool().usage();
}

}  // namespace niff2::kernels
