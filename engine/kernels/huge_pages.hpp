// Memory for the engine's big float tables, the ones read at addresses no prefetcher can guess:
// clips' segment records and crowds' segment caches.
//
// It comes from 2 MiB-aligned mappings that the kernel may back with transparent huge pages
// (Linux: madvise(MADV_HUGEPAGE), honoured when /sys/kernel/mm/transparent_hugepage/enabled is
// "madvise" or "always"). A crowd of distinct clips reads records scattered over hundreds of
// megabytes; on 4 KiB pages every such read also walks the page table (675 MB are 165,000 pages,
// far more than a TLB holds), on 2 MiB pages the whole pool is 330 TLB entries.
//
// Tables of up to kOwnMappingBytes share slabs of kSlabBytes (a clip's records are a few hundred
// kilobytes; many of them fill one slab's huge pages), bigger ones get a mapping of their own.
// Slabs are bump-allocated: a slab's space is used again only when all its tables are freed (then
// it is filled again, or unmapped if it is not the current slab). Meanwhile each of its huge
// pages that no live table touches goes back to the system (madvise(MADV_DONTNEED)), so dead
// space costs address space, and memory only on pages shared with live tables; one page is kept,
// the one the next table goes into (else clips loaded and freed in turn would have the kernel
// zero a fresh 2 MiB page each time). Size a table once (reserve) where possible: a table grown
// step by step (a crowd's segment cache as instances are added) leaves its old copies' space
// behind until its slab empties. Memory is mapped lazily: a slab's untouched part costs address
// space only.
// Thread-safe. Elsewhere than Linux: aligned operator new.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace niff2::kernels {

inline constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
inline constexpr std::size_t kSlabBytes = 8 * kHugePageBytes;
inline constexpr std::size_t kOwnMappingBytes = kSlabBytes / 4;
inline constexpr std::size_t kHugePageAlignment = 64;  // of every allocation

// `bytes` (> 0) of 64-byte aligned memory; throws std::bad_alloc.
void* huge_page_allocate(std::size_t bytes);
// Frees what huge_page_allocate(bytes) returned (the same `bytes`).
void huge_page_free(void* p, std::size_t bytes) noexcept;

// What is mapped now (for tests and resident-size reports).
struct HugePageUsage {
  std::size_t mappings = 0;      // slabs and own mappings
  std::size_t mapped_bytes = 0;  // their sizes (address space, not resident memory)
  std::size_t live_bytes = 0;    // allocated and not yet freed
};
HugePageUsage huge_page_usage();

template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}  // NOLINT(google-explicit-constructor)
  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(huge_page_allocate(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept { huge_page_free(p, n * sizeof(T)); }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
};

using HugePageFloats = std::vector<float, HugePageAllocator<float>>;

}  // namespace niff2::kernels
