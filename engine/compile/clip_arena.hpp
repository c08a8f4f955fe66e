// One block of memory for the arrays of a loaded clip (compile/clip_file.cpp, load_compiled), and
// the allocator of every array of a clip (clip_data.hpp: ClipVector, RecordFloats).
//
// A clip that compile() builds grows its arrays one by one: they come from the heap (the record
// tables from the huge-page pool, kernels/huge_pages.hpp), as std::allocator's would. A clip that
// load_compiled() reads knows every array's size from the file's directory before it fills any:
// its arrays are carved out of two ClipArenas instead, one allocation each (the Layout and its
// arrays, which a Crowd may keep after the clip is gone; the ClipData, the CompiledClip and the
// rest), in 64-byte steps. The arrays are the same std::vector types either way, so every engine
// path reads them as it always did.
//
// An arena is freed when the last allocator that refers to it is gone (every array carved out of
// it holds one, so does a shared_ptr control block placed in it), never before: an array cannot
// outlive its memory, however its object is moved. A copy of an array is a heap array
// (select_on_container_copy_construction, which leaves the count alone), so a copied Layout owns
// its own memory. The count is not atomic: an arena serves one object (a Layout, or a ClipData
// and its CompiledClip), built on one thread and destroyed on one, after the atomics of the
// shared_ptr that owns the object; a const object's arrays are never asked for their allocator.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <new>
#include <type_traits>

#include "kernels/huge_pages.hpp"

namespace niff2::compiler {

class ClipArena {
 public:
  static constexpr std::size_t kAlignment = 64;
  // Room an array of `bytes` takes in an arena (with a poisoned gap after it under ASan, so that a
  // read past one array into the next is reported, as it is between heap blocks).
  static constexpr std::size_t footprint(std::size_t bytes) {
    return (bytes + kAlignment - 1) / kAlignment * kAlignment + kRedzone;
  }

  // An arena of `bytes` bytes (the sum of its arrays' footprints), from the huge-page pool or the
  // heap, with one reference: the caller's. Throws std::bad_alloc.
  static ClipArena* create(std::size_t bytes, bool huge_pages);

  // `bytes` (> 0) of 64-byte aligned room, or nullptr when the arena has not that much left.
  void* take(std::size_t bytes) noexcept;
  bool holds(const void* p) const noexcept {
    const std::less<const void*> before;
    return !before(p, room()) && before(p, room() + size_);
  }

  void ref() noexcept { ++refs_; }
  void unref() noexcept {
    if (--refs_ == 0) destroy();
  }

 private:
#if defined(__SANITIZE_ADDRESS__)
  static constexpr std::size_t kRedzone = kAlignment;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  static constexpr std::size_t kRedzone = kAlignment;
#else
  static constexpr std::size_t kRedzone = 0;
#endif
#else
  static constexpr std::size_t kRedzone = 0;
#endif
  static constexpr std::size_t kHeaderBytes = kAlignment;  // this object, then the room

  ClipArena(std::size_t size, bool huge_pages, void* block)
      : size_(size), huge_pages_(huge_pages), block_(block) {}
  char* room() const noexcept {
    return reinterpret_cast<char*>(const_cast<ClipArena*>(this)) + kHeaderBytes;
  }
  void destroy() noexcept;

  std::size_t size_ = 0;  // bytes of room
  std::size_t used_ = 0;
  std::size_t refs_ = 1;
  bool huge_pages_ = false;
  void* block_ = nullptr;  // what was allocated (the heap's block starts before this header)
};

enum class ClipUpstream : std::uint8_t { kHeap, kHugePages };

// std::allocator (kHeap) or kernels::HugePageAllocator (kHugePages) when it has no arena; the
// arena's room while it lasts when it has one (then the upstream, should an array outgrow it).
template <class T, ClipUpstream U = ClipUpstream::kHeap>
class ClipAllocator {
 public:
  using value_type = T;
  using propagate_on_container_copy_assignment = std::false_type;
  using propagate_on_container_move_assignment = std::true_type;
  using propagate_on_container_swap = std::true_type;
  using is_always_equal = std::false_type;
  template <class V>
  struct rebind {
    using other = ClipAllocator<V, U>;
  };
  static_assert(alignof(T) <= ClipArena::kAlignment);

  ClipAllocator() noexcept = default;
  explicit ClipAllocator(ClipArena* arena) noexcept : arena_(arena) {
    if (arena_ != nullptr) arena_->ref();
  }
  ClipAllocator(const ClipAllocator& other) noexcept : ClipAllocator(other.arena_) {}
  template <class V>
  ClipAllocator(const ClipAllocator<V, U>& other) noexcept  // NOLINT(google-explicit-constructor)
      : ClipAllocator(other.arena()) {}
  ClipAllocator& operator=(const ClipAllocator& other) noexcept {
    if (other.arena_ != nullptr) other.arena_->ref();
    if (arena_ != nullptr) arena_->unref();
    arena_ = other.arena_;
    return *this;
  }
  ~ClipAllocator() {
    if (arena_ != nullptr) arena_->unref();
  }
  // A copied array is the copy's own, on the heap.
  ClipAllocator select_on_container_copy_construction() const noexcept { return {}; }

  T* allocate(std::size_t n) {
    if (arena_ != nullptr && n <= static_cast<std::size_t>(-1) / sizeof(T))
      if (void* p = arena_->take(n * sizeof(T))) return static_cast<T*>(p);
    if constexpr (U == ClipUpstream::kHugePages)
      return kernels::HugePageAllocator<T>().allocate(n);
    else
      return std::allocator<T>().allocate(n);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (arena_ != nullptr && arena_->holds(p)) return;  // freed with the arena
    if constexpr (U == ClipUpstream::kHugePages)
      kernels::HugePageAllocator<T>().deallocate(p, n);
    else
      std::allocator<T>().deallocate(p, n);
  }

  ClipArena* arena() const noexcept { return arena_; }
  template <class V>
  bool operator==(const ClipAllocator<V, U>& other) const noexcept {
    return arena_ == other.arena();
  }

 private:
  ClipArena* arena_ = nullptr;
};

// The creator's reference to an arena, released at the end of its scope.
class ClipArenaRef {
 public:
  ClipArenaRef() = default;
  explicit ClipArenaRef(ClipArena* arena) : arena_(arena) {}
  ClipArenaRef(const ClipArenaRef&) = delete;
  ClipArenaRef& operator=(const ClipArenaRef&) = delete;
  ~ClipArenaRef() { reset(); }
  void reset(ClipArena* arena = nullptr) {
    if (arena_ != nullptr) arena_->unref();
    arena_ = arena;
  }
  ClipArena* get() const { return arena_; }

 private:
  ClipArena* arena_ = nullptr;
};

}  // namespace niff2::compiler
