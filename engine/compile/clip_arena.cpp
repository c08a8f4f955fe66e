// One block of memory for a loaded clip's arrays (clip_arena.hpp).
#include "compile/clip_arena.hpp"

#include <cstddef>
#include <cstdint>
#include <new>

#include "kernels/asan_poison.hpp"
#include "kernels/huge_pages.hpp"

namespace niff2::compiler {

static_assert(sizeof(ClipArena) <= ClipArena::kAlignment);

ClipArena* ClipArena::create(std::size_t bytes, bool huge_pages) {
  const std::size_t total = kHeaderBytes + (bytes + kAlignment - 1) / kAlignment * kAlignment;
  // The heap's blocks are 16-byte aligned: 48 bytes more put the header on a 64-byte boundary
  // (cheaper than an aligned operator new, glibc's memalign).
  constexpr std::size_t kSlack = kAlignment - alignof(std::max_align_t);
  void* const block =
      huge_pages ? kernels::huge_page_allocate(total) : ::operator new(total + kSlack);
  const auto misalign = reinterpret_cast<std::uintptr_t>(block) % kAlignment;
  void* const at = static_cast<char*>(block) + (misalign == 0 ? 0 : kAlignment - misalign);
  auto* const arena = ::new (at) ClipArena(total - kHeaderBytes, huge_pages, block);
  // Room not yet taken is poisoned: nothing reads an arena but through its arrays.
  ASAN_POISON_MEMORY_REGION(arena->room(), arena->size_);
  return arena;
}

void* ClipArena::take(std::size_t bytes) noexcept {
  if (bytes == 0 || bytes > size_ - used_) return nullptr;
  const std::size_t n = footprint(bytes);
  if (n > size_ - used_) return nullptr;
  char* const p = room() + used_;
  used_ += n;
  ASAN_UNPOISON_MEMORY_REGION(p, bytes);
  return p;
}

void ClipArena::destroy() noexcept {
  const std::size_t total = kHeaderBytes + size_;
  const bool huge_pages = huge_pages_;
  void* const block = block_;
  ASAN_UNPOISON_MEMORY_REGION(room(), size_);
  this->~ClipArena();
  if (huge_pages)
    kernels::huge_page_free(block, total);
  else
    ::operator delete(block);
}

}  // namespace niff2::compiler
