// Compiled-clip files (clip_file.hpp): save_compiled and load_compiled.
//
// Invariant: a ClipData that load_clip returns satisfies everything playback relies on when it
// reads a clip; each check below names the read it protects. Every count is bounded by the
// input's size before anything is allocated (an array's element count is its byte size over
// its element size), and every pass is linear in the input (but for one sort of each class's
// tracks by first record).
//
// Cost: a small clip's load is mostly fixed cost, so the success path builds no string (the
// messages are built in cold functions, when a check fails), the directory's empty arrays take
// one comparison each, and the clip is two allocations (compile/clip_arena.hpp: one arena for
// the Layout and its arrays, one for the ClipData, its arrays and the CompiledClip), sized from
// the directory before anything is filled; the checks' own arrays come from a buffer on the
// stack (the heap beyond it).
#include "compile/clip_file.hpp"

#include <xxhash.h>
#if defined(NIFF2_XXH3_DISPATCH)
#define XXH_DISPATCH_DISABLE_REPLACE
#include <xxh_x86dispatch.h>
#endif

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <memory_resource>
#include <span>
#include <string>
#include <type_traits>
#include <utility>

#include "compile/clip_arena.hpp"
#include "compile/lod_layout.hpp"
#include "niff2/engine.hpp"

namespace niff2 {
namespace compiler {

namespace {

constexpr std::size_t align_up(std::size_t n) {
  return (n + kArrayAlignment - 1) / kArrayAlignment * kArrayAlignment;
}

constexpr std::size_t kScalarWords = 4 + kTrackClassCount + 1;
constexpr std::size_t kStatsWords = 15;

constexpr const char* kClassNames[kTrackClassCount] = {"scalar",
                                                       "vec3",
                                                       "axis",
                                                       "vec6",
                                                       "vec9",
                                                       "hold9",
                                                       "scalar_keys",
                                                       "vec3_keys",
                                                       "vec6_keys",
                                                       "vec9_keys",
                                                       "vec3_quantised_keys",
                                                       "vec6_quantised_keys",
                                                       "vec9_quantised_keys"};
constexpr const char* kTrackArrayNames[kTrackArrays] = {"records", "spans", "start", "key_bounds",
                                                        "quant"};

// XXH3-64, on the widest vectors the CPU has where libxxhash has its x86 dispatcher (the same
// hash whichever runs it: the checksum is most of a small clip's load).
std::uint64_t checksum(std::span<const std::uint8_t> bytes) {
#if defined(NIFF2_XXH3_DISPATCH)
  return static_cast<std::uint64_t>(XXH3_64bits_dispatch(bytes.data(), bytes.size()));
#else
  return static_cast<std::uint64_t>(XXH3_64bits(bytes.data(), bytes.size()));
#endif
}

std::string hex64(std::uint64_t v) {
  return hex_word(static_cast<std::uint32_t>(v >> 32)) +
         hex_word(static_cast<std::uint32_t>(v)).substr(2);
}

// ---- little fixed records ------------------------------------------------------------------

template <class T>
void put(std::uint8_t* at, std::size_t offset, T v) {
  std::memcpy(at + offset, &v, sizeof v);
}
template <class T>
T get(const std::uint8_t* at, std::size_t offset) {
  T v;
  std::memcpy(&v, at + offset, sizeof v);
  return v;
}

template <class T>
struct Codec;

template <>
struct Codec<Section> {
  static constexpr std::size_t kBytes = 16;
  static void write(const Section& s, std::uint8_t* p) {
    put<std::uint8_t>(p, 0, static_cast<std::uint8_t>(s.cls));
    put<std::uint8_t>(p, 1, s.plane);
    put<std::uint16_t>(p, 2, s.file);
    put<std::uint32_t>(p, 4, s.track_begin);
    put<std::uint32_t>(p, 8, s.count);
    put<std::uint32_t>(p, 12, s.slot_begin);
  }
};
template <>
struct Codec<RotationRun> {
  static constexpr std::size_t kBytes = 12;
  static void write(const RotationRun& r, std::uint8_t* p) {
    put<std::uint8_t>(p, 0, static_cast<std::uint8_t>(r.kind));
    put<std::uint8_t>(p, 1, r.euler_order);
    put<std::uint32_t>(p, 4, r.slot_begin);
    put<std::uint32_t>(p, 8, r.count);
  }
};
template <>
struct Codec<BatchedNode> {
  static constexpr std::size_t kBytes = 16;
  static void write(const BatchedNode& b, std::uint8_t* p) {
    put<std::uint32_t>(p, 0, b.node);
    put<std::uint32_t>(p, 4, b.slot);
    put<std::uint32_t>(p, 8, b.parent_slot);
    put<std::uint8_t>(p, 12, b.flags);
  }
};
template <>
struct Codec<SpecialNode> {
  static constexpr std::size_t kBytes = 56;
  static constexpr std::size_t kAtTarget = 16, kAtLookat = 44, kAtUpper = 48, kAtChain = 52;
  static void write(const SpecialNode& s, std::uint8_t* p) {
    put<std::uint8_t>(p, 0, static_cast<std::uint8_t>(s.kind));
    put<std::uint8_t>(p, 1, s.flags);
    put<std::uint8_t>(p, 2, s.billboard ? 1 : 0);
    put<std::uint32_t>(p, 4, s.node);
    put<std::uint32_t>(p, 8, s.slot);
    put<std::uint32_t>(p, 12, s.parent_slot);
    for (std::size_t c = 0; c < s.target.size(); ++c)
      put<std::int32_t>(p, kAtTarget + 4 * c, s.target[c]);
    put<std::int32_t>(p, kAtLookat, s.lookat_slot);
    put<std::int32_t>(p, kAtUpper, s.upper_slot);
    put<std::uint32_t>(p, kAtChain, s.chain);
  }
};
static_assert(Codec<SpecialNode>::kAtTarget + 4 * kConstraintCount ==
              Codec<SpecialNode>::kAtLookat);
template <>
struct Codec<ChainLayout> {
  static constexpr std::size_t kBytes = 28;
  static void write(const ChainLayout& c, std::uint8_t* p) {
    put<std::uint32_t>(p, 0, c.root_slot);
    put<std::int32_t>(p, 4, c.joint0_slot);
    put<std::int32_t>(p, 8, c.joint1_slot);
    put<std::int32_t>(p, 12, c.effector_slot);
    put<std::int32_t>(p, 16, c.goal_slot);
    put<std::int32_t>(p, 20, c.plane_slot);
    put<std::uint8_t>(p, 24, c.effector_flags);
    put<std::uint8_t>(p, 25, static_cast<std::uint8_t>(c.plane));
    put<std::uint8_t>(p, 26, c.joint0_scaled ? 1 : 0);
    put<std::uint8_t>(p, 27, c.joint1_scaled ? 1 : 0);
  }
};
template <>
struct Codec<Level> {
  static constexpr std::size_t kBytes = 16;
  static void write(const Level& l, std::uint8_t* p) {
    put<std::uint32_t>(p, 0, l.batched_begin);
    put<std::uint32_t>(p, 4, l.batched_end);
    put<std::uint32_t>(p, 8, l.special_begin);
    put<std::uint32_t>(p, 12, l.special_end);
  }
};
template <>
struct Codec<ClipRange> {
  static constexpr std::size_t kBytes = 16;
  static void write(const ClipRange& r, std::uint8_t* p) {
    put<double>(p, 0, r.start);
    put<double>(p, 8, r.end);
  }
};
template <>
struct Codec<ChainParams> {
  static constexpr std::size_t kBytes = 24;
  static void write(const ChainParams& c, std::uint8_t* p) {
    put<float>(p, 0, c.length0);
    put<float>(p, 4, c.length1);
    for (std::size_t k = 0; k < 3; ++k) put<float>(p, 8 + 4 * k, c.resplane[k]);
    put<std::uint8_t>(p, 20, c.bend_down ? 1 : 0);
  }
};

static_assert(sizeof(TrackSpan) == 16 && std::is_trivially_copyable_v<TrackSpan>);

constexpr std::array<std::size_t, kArrayCount> make_element_bytes() {
  std::array<std::size_t, kArrayCount> e{};
  e[kArrayScalars] = kScalarWords * 4;
  e[kArraySections] = Codec<Section>::kBytes;
  e[kArrayRotations] = Codec<RotationRun>::kBytes;
  e[kArrayBatched] = Codec<BatchedNode>::kBytes;
  e[kArraySpecial] = Codec<SpecialNode>::kBytes;
  e[kArrayChains] = Codec<ChainLayout>::kBytes;
  e[kArrayLevels] = Codec<Level>::kBytes;
  e[kArrayLinearIsQ] = 1;
  e[kArrayRanges] = Codec<ClipRange>::kBytes;
  e[kArrayChainParams] = Codec<ChainParams>::kBytes;
  e[kArrayStats] = kStatsWords * 8;
  for (int c = 0; c < kTrackClassCount; ++c) {
    const int a = kArrayTracks + c * kTrackArrays;
    e[a + kTrackRecords] = sizeof(float);
    e[a + kTrackSpans] = sizeof(TrackSpan);
    e[a + kTrackStart] = sizeof(float);
    e[a + kTrackKeyBounds] = sizeof(float);
    e[a + kTrackQuant] = sizeof(float);
  }
  e[kArrayLodBounds] = sizeof(double);
  e[kArrayLodActive] = 1;
  e[kArrayLodFull] = 1;
  return e;
}
constexpr std::array<std::size_t, kArrayCount> kElementBytes = make_element_bytes();

std::array<std::size_t, kStatsWords> stats_words(const ClipStats& s) {
  return {s.nodes,
          s.batched_nodes,
          s.special_nodes,
          s.tracks,
          s.segments,
          s.split_segments,
          s.unsplit_segments,
          s.coarse_pieces,
          s.key_record_bytes,
          s.segment_bytes,
          s.track_bytes,
          s.layout_bytes,
          s.instance_state_bytes,
          s.key_tracks,
          s.quantised_tracks};
}
ClipStats stats_of(const std::array<std::size_t, kStatsWords>& w) {
  ClipStats s;
  std::size_t i = 0;
  for (std::size_t* f : {&s.nodes, &s.batched_nodes, &s.special_nodes, &s.tracks, &s.segments,
                         &s.split_segments, &s.unsplit_segments, &s.coarse_pieces,
                         &s.key_record_bytes, &s.segment_bytes, &s.track_bytes, &s.layout_bytes,
                         &s.instance_state_bytes, &s.key_tracks, &s.quantised_tracks})
    *f = w[i++];
  return s;
}

// ---- save ----------------------------------------------------------------------------------

// One array's bytes: written in place by `fill` into `bytes` bytes.
struct ArrayOut {
  std::size_t bytes = 0;
  const void* raw = nullptr;  // or copied from here
  std::vector<std::uint8_t> encoded;
};

template <class T, class A>
ArrayOut encode(const std::vector<T, A>& items) {
  ArrayOut out;
  out.bytes = items.size() * Codec<T>::kBytes;
  out.encoded.assign(out.bytes, 0);
  for (std::size_t i = 0; i < items.size(); ++i)
    Codec<T>::write(items[i], out.encoded.data() + i * Codec<T>::kBytes);
  return out;
}
template <class T, class A>
ArrayOut raw(const std::vector<T, A>& items) {
  ArrayOut out;
  out.bytes = items.size() * sizeof(T);
  out.raw = items.data();
  return out;
}

}  // namespace

std::size_t element_bytes(int a) {
  return kElementBytes[static_cast<std::size_t>(a)];
}

std::vector<std::uint8_t> save_clip(const ClipData& clip) {
  const Layout& layout = *clip.layout;
  std::array<ArrayOut, kArrayCount> arrays;
  {
    ArrayOut& s = arrays[kArrayScalars];
    s.bytes = kScalarWords * 4;
    s.encoded.assign(s.bytes, 0);
    std::size_t w = 0;
    for (std::uint32_t v :
         {layout.node_count, layout.slot_count, layout.padded_slots, layout.file_count})
      put<std::uint32_t>(s.encoded.data(), 4 * w++, v);
    for (std::uint32_t v : layout.track_count) put<std::uint32_t>(s.encoded.data(), 4 * w++, v);
    put<std::uint32_t>(s.encoded.data(), 4 * w++, layout.needs_kappa ? 1 : 0);
  }
  arrays[kArraySections] = encode(layout.sections);
  arrays[kArrayRotations] = encode(layout.rotations);
  arrays[kArrayBatched] = encode(layout.batched);
  arrays[kArraySpecial] = encode(layout.special);
  arrays[kArrayChains] = encode(layout.chains);
  arrays[kArrayLevels] = encode(layout.levels);
  arrays[kArrayLinearIsQ] = raw(layout.slot_linear_is_q);
  arrays[kArrayRanges] = encode(clip.ranges);
  arrays[kArrayChainParams] = encode(clip.chains);
  {
    ArrayOut& s = arrays[kArrayStats];
    s.bytes = kStatsWords * 8;
    s.encoded.assign(s.bytes, 0);
    const auto words = stats_words(clip.stats);
    for (std::size_t i = 0; i < kStatsWords; ++i)
      put<std::uint64_t>(s.encoded.data(), 8 * i, static_cast<std::uint64_t>(words[i]));
  }
  for (int c = 0; c < kTrackClassCount; ++c) {
    const TrackTable& t = clip.tracks[static_cast<std::size_t>(c)];
    const int a = kArrayTracks + c * kTrackArrays;
    arrays[a + kTrackRecords] = raw(t.records);
    arrays[a + kTrackSpans] = raw(t.spans);
    arrays[a + kTrackStart] = raw(t.start);
    arrays[a + kTrackKeyBounds] = raw(t.key_bounds);
    arrays[a + kTrackQuant] = raw(t.quant);
  }
  arrays[kArrayLodBounds] = raw(layout.lod.bounds);
  arrays[kArrayLodActive] = raw(layout.lod.active);
  arrays[kArrayLodFull] = raw(layout.lod.full);
  // Only the arrays with bytes have a directory entry and a place in the file.
  std::array<std::uint64_t, kPresentWords> present{};
  std::size_t entries = 0;
  for (int a = 0; a < kArrayCount; ++a)
    if (arrays[a].bytes != 0) {
      present[static_cast<std::size_t>(a) / 64] |= std::uint64_t{1} << (a % 64);
      ++entries;
    }
  std::array<std::size_t, kArrayCount> offset{};
  std::size_t at = align_up(kHeaderBytes + entries * kDirectoryEntryBytes);
  for (int a = 0; a < kArrayCount; ++a) {
    if (arrays[a].bytes == 0) continue;
    offset[a] = at;
    at = align_up(at + arrays[a].bytes);
  }
  std::vector<std::uint8_t> out(at, 0);
  std::uint8_t* p = out.data();
  std::memcpy(p, kClipMagic, sizeof kClipMagic);
  put<std::uint32_t>(p, kAtVersion, kCompiledClipVersion);
  put<std::uint32_t>(p, kAtEndian, kEndianMark);
  put<std::uint64_t>(p, kAtFileSize, out.size());
  put<std::uint32_t>(p, kAtArrayCount, kArrayCount);
  put<std::uint32_t>(p, kAtHeaderBytes, kHeaderBytes);
  for (std::size_t w = 0; w < kPresentWords; ++w)
    put<std::uint64_t>(p, kAtPresent + 8 * w, present[w]);
  std::size_t entry = kHeaderBytes;
  for (int a = 0; a < kArrayCount; ++a) {
    if (arrays[a].bytes == 0) continue;
    put<std::uint64_t>(p, entry, offset[a]);
    put<std::uint64_t>(p, entry + 8, arrays[a].bytes);
    entry += kDirectoryEntryBytes;
    std::memcpy(p + offset[a], arrays[a].raw ? arrays[a].raw : arrays[a].encoded.data(),
                arrays[a].bytes);
  }
  put<std::uint64_t>(p, kAtChecksum,
                     checksum(std::span<const std::uint8_t>(out).subspan(kChecksumFrom)));
  return out;
}

// ---- load ----------------------------------------------------------------------------------

namespace {

// Where a problem is, as the error's path, built only for an error: an element of an array
// ("Layout/sections[3]"), a whole array ("tracks/vec3/records") or its directory entry.
struct Where {
  enum Kind : std::uint8_t { kElement, kArray, kDirectory };
  int array = 0;
  std::size_t index = 0;
  Kind kind = kElement;
};

std::string array_path(int a) {
  static constexpr const char* kNames[kArrayTracks] = {"Layout",
                                                       "Layout/sections",
                                                       "Layout/rotations",
                                                       "Layout/batched",
                                                       "Layout/special",
                                                       "Layout/chains",
                                                       "Layout/levels",
                                                       "Layout/slot_linear_is_q",
                                                       "ranges",
                                                       "chains",
                                                       "stats"};
  if (a < kArrayTracks) return kNames[a];
  if (a == kArrayLodBounds) return "Layout/lod/bounds";
  if (a == kArrayLodActive) return "Layout/lod/active";
  if (a == kArrayLodFull) return "Layout/lod/full";
  const int c = (a - kArrayTracks) / kTrackArrays, k = (a - kArrayTracks) % kTrackArrays;
  return std::string("tracks/") + kClassNames[c] + "/" + kTrackArrayNames[k];
}
std::string element_path(int a, std::size_t i) {
  return array_path(a) + "[" + std::to_string(i) + "]";
}

// Bytes [p, p + n) all zero (a few dozen: the header's reserved bytes, the gap before an array),
// in words: the last one overlaps the one before it rather than a loop over the tail's bytes.
bool all_zero(const std::uint8_t* p, std::size_t n) {
  if (n >= 8) {
    std::uint64_t any = get<std::uint64_t>(p, n - 8);
    for (std::size_t i = 0; i + 8 < n; i += 8) any |= get<std::uint64_t>(p, i);
    return any == 0;
  }
  std::uint8_t any = 0;
  for (std::size_t i = 0; i < n; ++i) any |= p[i];
  return any == 0;
}
std::size_t first_nonzero(const std::uint8_t* p, std::size_t n) {
  std::size_t i = 0;
  while (i < n && p[i] == 0) ++i;
  return i;
}

// `bytes` of array a as a count of whole elements (no division for the power-of-two sizes).
bool whole_elements(int a, std::uint64_t bytes, std::size_t& count) {
  const std::size_t e = kElementBytes[static_cast<std::size_t>(a)];
  count = (e & (e - 1)) == 0 ? static_cast<std::size_t>(bytes >> std::countr_zero(e))
                             : static_cast<std::size_t>(bytes / e);
  return count * e == bytes;
}

// Bytes of one element of array a in memory (0: no array of its own, the scalars and stats), and
// which of the clip's two arenas holds it: the Layout's arrays live as long as the Layout, which a
// Crowd may keep after the clip is gone.
constexpr std::array<std::size_t, kArrayCount> make_memory_bytes() {
  std::array<std::size_t, kArrayCount> e{};
  e[kArraySections] = sizeof(Section);
  e[kArrayRotations] = sizeof(RotationRun);
  e[kArrayBatched] = sizeof(BatchedNode);
  e[kArraySpecial] = sizeof(SpecialNode);
  e[kArrayChains] = sizeof(ChainLayout);
  e[kArrayLevels] = sizeof(Level);
  e[kArrayLinearIsQ] = 1;
  e[kArrayRanges] = sizeof(ClipRange);
  e[kArrayChainParams] = sizeof(ChainParams);
  for (int c = 0; c < kTrackClassCount; ++c) {
    const int a = kArrayTracks + c * kTrackArrays;
    e[a + kTrackRecords] = sizeof(float);
    e[a + kTrackSpans] = sizeof(TrackSpan);
    e[a + kTrackStart] = sizeof(float);
    e[a + kTrackKeyBounds] = sizeof(float);
    e[a + kTrackQuant] = sizeof(float);
  }
  e[kArrayLodBounds] = sizeof(double);
  e[kArrayLodActive] = 1;
  e[kArrayLodFull] = 1;
  return e;
}
constexpr std::array<std::size_t, kArrayCount> kMemoryBytes = make_memory_bytes();
constexpr std::array<std::size_t, kArrayCount> make_absent_offsets() {
  std::array<std::size_t, kArrayCount> e{};
  for (int a = 0; a < kArrayCount; ++a) e[a] = kAtPresent + static_cast<std::size_t>(a) / 8;
  return e;
}
constexpr std::array<std::size_t, kArrayCount> kAbsentOffsets = make_absent_offsets();
constexpr bool in_layout(int a) {
  return (a >= kArraySections && a <= kArrayLinearIsQ) || a >= kArrayLodBounds;
}
// Room for an object and the shared_ptr control block that holds it (allocate_shared): a few
// words of counts and the allocator. Should it ever need more, it comes from the heap.
constexpr std::size_t kControlBlockRoom = 64;

// The checked clip of a file's bytes. The success path builds no string and makes two
// allocations (the arenas, sized from the directory before anything is filled); what it needs
// for its checks comes from a buffer of its own (scratch_).
class Loader {
 public:
  explicit Loader(std::span<const std::uint8_t> in) : in_(in) {}

  Result<std::shared_ptr<const CompiledClip>> run() {
    if (!header() || !directory()) return std::move(error_);
    place();
    if (!scalars() || !structure() || !schedule() || !chains() || !inputs() || !tracks() || !lod())
      return std::move(error_);
    data_->layout = std::move(layout_);
    return ClipAccess::make(std::move(data_), data_arena_.get());
  }

 private:
  // ---- errors (cold: a message is built only when a check fails) -----------------------------
  [[gnu::cold, gnu::noinline]] bool fail(std::string_view code, std::size_t offset,
                                         const Where& where, std::string message) {
    switch (where.kind) {
      case Where::kElement:
        return fail(code, offset, element_path(where.array, where.index), std::move(message));
      case Where::kArray:
        return fail(code, offset, array_path(where.array), std::move(message));
      case Where::kDirectory:
      default:
        return fail(
            code, offset,
            "Directory[" + std::to_string(where.index) + "] (" + array_path(where.array) + ")",
            std::move(message));
    }
  }
  [[gnu::cold, gnu::noinline]] bool fail(std::string_view code, std::size_t offset,
                                         std::string path, std::string message) {
    error_.severity = Diagnostic::Severity::kError;
    error_.code = std::string(code);
    error_.offset = offset;
    error_.path = std::move(path);
    error_.message = std::move(message);
    return false;
  }
  // Element i of array a: its byte offset.
  std::size_t at(int a, std::size_t i, std::size_t delta = 0) const {
    return offset_[a] + i * kElementBytes[a] + delta;
  }
  const std::uint8_t* element(int a, std::size_t i) const { return in_.data() + at(a, i); }

  // ---- header and directory ------------------------------------------------------------------
  bool header() {
    const std::size_t n = std::min(in_.size(), sizeof kClipMagic);
    if (in_.empty() || std::memcmp(in_.data(), kClipMagic, n) != 0)
      return fail(clip_error::kNotCompiledClip, 0, "Header",
                  "not a compiled-clip file (no NIFF2CLP magic)");
    if (in_.size() < kHeaderBytes)
      return fail(read_error::kTruncated, in_.size(), "Header",
                  "the header needs " + std::to_string(kHeaderBytes) + " bytes, the input has " +
                      std::to_string(in_.size()));
    const std::uint8_t* p = in_.data();
    const auto mark = get<std::uint32_t>(p, kAtEndian);
    if (mark != kEndianMark)
      return fail(clip_error::kBadEndianness, kAtEndian, "Header",
                  "byte-order mark " + hex_word(mark) +
                      ": written by a machine of another byte "
                      "order, or not a compiled clip");
    const auto version = get<std::uint32_t>(p, kAtVersion);
    if (version != kCompiledClipVersion)
      return fail(clip_error::kBadVersion, kAtVersion, "Header",
                  "format version " + std::to_string(version) + ", this library reads " +
                      std::to_string(kCompiledClipVersion));
    const auto size = get<std::uint64_t>(p, kAtFileSize);
    if (size != in_.size())
      return fail(read_error::kFileSizeMismatch, kAtFileSize, "Header",
                  "file_size " + std::to_string(size) + ", the input has " +
                      std::to_string(in_.size()) + " bytes");
    const auto sum = get<std::uint64_t>(p, kAtChecksum);
    const std::uint64_t actual = checksum(in_.subspan(kChecksumFrom));
    if (sum != actual)
      return fail(clip_error::kBadChecksum, kAtChecksum, "Header",
                  "checksum " + hex64(sum) + ", the bytes give " + hex64(actual));
    if (get<std::uint32_t>(p, kAtArrayCount) != kArrayCount)
      return fail(clip_error::kBadLayout, kAtArrayCount, "Header",
                  "array count " + std::to_string(get<std::uint32_t>(p, kAtArrayCount)) +
                      ", version " + std::to_string(kCompiledClipVersion) + " has " +
                      std::to_string(kArrayCount));
    if (get<std::uint32_t>(p, kAtHeaderBytes) != kHeaderBytes)
      return fail(clip_error::kBadLayout, kAtHeaderBytes, "Header", "header size is not 64");
    constexpr std::size_t kReserved = kAtPresent + 8 * kPresentWords;
    if (!all_zero(p + kReserved, kHeaderBytes - kReserved))
      return fail(clip_error::kBadLayout,
                  kReserved + first_nonzero(p + kReserved, kHeaderBytes - kReserved), "Header",
                  "reserved byte not zero");
    return true;
  }

  // Every array the header marks present has an entry: where the layout puts it (the next
  // multiple of kArrayAlignment after the one before, zeros between), inside the input, a whole
  // number of elements, at least one. An absent array is empty; its offset, which only an error
  // about it uses, is the header byte holding its bit.
  bool directory() {
    const std::uint8_t* const p = in_.data();
    const std::size_t size = in_.size();
    std::array<std::uint64_t, kPresentWords> present;
    std::size_t entries = 0;
    for (std::size_t w = 0; w < kPresentWords; ++w) {
      present[w] = get<std::uint64_t>(p, kAtPresent + 8 * w);
      entries += static_cast<std::size_t>(std::popcount(present[w]));
    }
    constexpr int kSpare = 64 * static_cast<int>(kPresentWords) - kArrayCount;
    constexpr std::uint64_t kBeyond = kSpare == 0 ? 0 : ~std::uint64_t{0} << (64 - kSpare);
    if ((present[kPresentWords - 1] & kBeyond) != 0)
      return fail(clip_error::kBadLayout, kAtPresent + 8 * (kPresentWords - 1), "Header",
                  "an array beyond the " + std::to_string(kArrayCount) + " of version " +
                      std::to_string(kCompiledClipVersion) + " is marked present");
    const std::size_t dir_end = kHeaderBytes + entries * kDirectoryEntryBytes;
    if (size < dir_end)
      return fail(read_error::kTruncated, size, "Directory", "the directory runs past the end");
    std::size_t expected = align_up(dir_end);
    std::size_t previous_end = dir_end;
    std::size_t entry = kHeaderBytes;
    count_.fill(0);
    offset_ = kAbsentOffsets;
    for (std::size_t w = 0; w < kPresentWords; ++w)
      for (std::uint64_t bits = present[w]; bits != 0; bits &= bits - 1) {
        const int a = 64 * static_cast<int>(w) + std::countr_zero(bits);
        const auto offset = get<std::uint64_t>(p, entry);
        const auto bytes = get<std::uint64_t>(p, entry + 8);
        std::size_t count = 0;
        if (offset != expected || offset > size || bytes == 0 || bytes > size - offset ||
            !whole_elements(a, bytes, count) || !all_zero(p + previous_end, offset - previous_end))
          return entry_error(a, entry, previous_end, expected);
        offset_[a] = expected;
        count_[a] = count;
        previous_end = static_cast<std::size_t>(offset + bytes);
        expected = align_up(previous_end);
        entry += kDirectoryEntryBytes;
        // Its room in the clip's arenas (place()).
        if (const std::size_t n = count * kMemoryBytes[a]; n != 0)
          (in_layout(a) ? layout_bytes_ : data_bytes_) += ClipArena::footprint(n);
      }
    if (size != expected)
      return fail(
          clip_error::kBadLayout, previous_end, "Directory",
          "the file ends at " + std::to_string(size) + ", expected at " + std::to_string(expected));
    if (!all_zero(p + previous_end, size - previous_end))
      return fail(clip_error::kBadLayout,
                  previous_end + first_nonzero(p + previous_end, size - previous_end), "Directory",
                  "padding byte not zero");
    return true;
  }
  // Which of directory()'s checks array a's entry (at byte `entry`) fails, in order.
  [[gnu::cold, gnu::noinline]] bool entry_error(int a, std::size_t entry, std::size_t previous_end,
                                                std::size_t expected) {
    const auto offset = get<std::uint64_t>(in_.data(), entry);
    const auto bytes = get<std::uint64_t>(in_.data(), entry + 8);
    const Where where{a, (entry - kHeaderBytes) / kDirectoryEntryBytes, Where::kDirectory};
    if (offset > in_.size())
      return fail(read_error::kTruncated, entry, where,
                  "array at " + std::to_string(offset) + " past the end (" +
                      std::to_string(in_.size()) + ")");
    if (offset != expected)
      return fail(
          clip_error::kBadLayout, entry, where,
          "array at " + std::to_string(offset) + ", expected at " + std::to_string(expected));
    if (bytes == 0)
      return fail(clip_error::kBadLayout, entry + 8, where,
                  "0 bytes: an empty array has no entry (its bit in the header is clear)");
    if (bytes > in_.size() - offset)
      return fail(read_error::kTruncated, entry + 8, where,
                  std::to_string(bytes) + " bytes at " + std::to_string(offset) +
                      " run past the end (" + std::to_string(in_.size()) + ")");
    if (bytes % kElementBytes[a] != 0)
      return fail(read_error::kBadSize, entry + 8, where,
                  std::to_string(bytes) + " bytes are not whole " +
                      std::to_string(kElementBytes[a]) + "-byte elements");
    return fail(clip_error::kBadLayout,
                previous_end + first_nonzero(in_.data() + previous_end, offset - previous_end),
                where, "padding byte not zero");
  }

  // The clip's two arenas, sized from the directory (each array's count is its byte size over
  // its element size, so that the memory is a small constant times the input), its ClipData in
  // one, its Layout in the other, and every array's allocator the arena that will hold it.
  void place() {
    bool records = false;
    for (int c = 0; c < kTrackClassCount; ++c)
      records = records || count_[kArrayTracks + c * kTrackArrays + kTrackRecords] != 0;
    // The records on huge pages, as compile() puts them (kernels/huge_pages.hpp).
    layout_arena_.reset(ClipArena::create(
        layout_bytes_ + ClipArena::footprint(sizeof(Layout) + kControlBlockRoom), false));
    data_arena_.reset(
        ClipArena::create(data_bytes_ + ClipArena::footprint(sizeof(ClipData)) +
                              ClipArena::footprint(sizeof(CompiledClip) + kControlBlockRoom),
                          records));
    ClipArena* const la = layout_arena_.get();
    ClipArena* const da = data_arena_.get();
    data_.reset(ClipData::make(da));
    layout_ = std::allocate_shared<Layout>(ClipAllocator<Layout>(la));
    Layout& l = *layout_;
    give(l.sections, kArraySections, la);
    give(l.rotations, kArrayRotations, la);
    give(l.batched, kArrayBatched, la);
    give(l.special, kArraySpecial, la);
    give(l.chains, kArrayChains, la);
    give(l.levels, kArrayLevels, la);
    give(l.slot_linear_is_q, kArrayLinearIsQ, la);
    give(l.lod.bounds, kArrayLodBounds, la);
    give(l.lod.active, kArrayLodActive, la);
    give(l.lod.full, kArrayLodFull, la);
    give(data_->ranges, kArrayRanges, da);
    give(data_->chains, kArrayChainParams, da);
    for (int c = 0; c < kTrackClassCount; ++c) {
      TrackTable& t = data_->tracks[static_cast<std::size_t>(c)];
      const int base = kArrayTracks + c * kTrackArrays;
      give(t.records, base + kTrackRecords, da);
      give(t.spans, base + kTrackSpans, da);
      give(t.start, base + kTrackStart, da);
      give(t.key_bounds, base + kTrackKeyBounds, da);
      give(t.quant, base + kTrackQuant, da);
    }
  }
  // Array a's vector, which will hold count_[a] elements, gets the arena's allocator (an empty
  // one needs none).
  template <class T, ClipUpstream U>
  void give(std::vector<T, ClipAllocator<T, U>>& v, int a, ClipArena* arena) {
    if (count_[a] != 0) v = std::vector<T, ClipAllocator<T, U>>(ClipAllocator<T, U>(arena));
  }

  // The small checks: inline, their errors out of line.
  bool one_element(int a) { return count_[a] == 1 || count_error(a, 1, nullptr); }
  bool count_is(int a, std::size_t n, const char* what) {
    return count_[a] == n || count_error(a, n, what);
  }
  [[gnu::cold, gnu::noinline]] bool count_error(int a, std::size_t n, const char* what) {
    return fail(read_error::kBadSize, at(a, 0), array_path(a),
                std::to_string(count_[a]) + " elements, expected " + std::to_string(n) +
                    (what != nullptr ? std::string(" (") + what + ")" : std::string()));
  }
  bool boolean(std::uint8_t v, std::size_t offset, const Where& where, const char* what) {
    return v <= 1 || boolean_error(v, offset, where, what);
  }
  [[gnu::cold, gnu::noinline]] bool boolean_error(std::uint8_t v, std::size_t offset,
                                                  const Where& where, const char* what) {
    return fail(clip_error::kBadValue, offset, where,
                std::string(what) + " is " + std::to_string(v) + ", not 0 or 1");
  }
  // Array a, one 0/1 byte an element, copied into `out`.
  bool flags(int a, ClipVector<std::uint8_t>& out, const char* what) {
    const std::uint8_t* p = element(a, 0);
    const std::size_t n = count_[a];
    out.resize(n);
    if (n != 0) std::memcpy(out.data(), p, n);
    std::uint64_t high = 0;  // any bit but the lowest of any byte
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) high |= get<std::uint64_t>(p, i) & 0xfefefefefefefefeull;
    for (; i < n; ++i) high |= p[i] & 0xfeu;
    if (high == 0) return true;
    i = 0;
    while (p[i] <= 1) ++i;
    return boolean_error(p[i], at(a, i), Where{a, i}, what);
  }
  bool zeros(const std::uint8_t* p, std::size_t from, std::size_t to, std::size_t offset,
             const Where& where) {
    return all_zero(p + from, to - from) ||
           fail(clip_error::kBadValue, offset + from + first_nonzero(p + from, to - from), where,
                "padding byte not zero");
  }
  bool index_ok(std::uint64_t v, std::uint64_t limit, std::size_t offset, const Where& where,
                const char* what, const char* limit_name) {
    return v < limit || index_error(v, limit, offset, where, what, limit_name);
  }
  [[gnu::cold, gnu::noinline]] bool index_error(std::uint64_t v, std::uint64_t limit,
                                                std::size_t offset, const Where& where,
                                                const char* what, const char* limit_name) {
    return fail(clip_error::kBadIndex, offset, where,
                std::string(what) + " " + std::to_string(v) + " is not below " + limit_name + " " +
                    std::to_string(limit));
  }
  // ---- the layout's counts -------------------------------------------------------------------
  bool scalars() {
    if (!one_element(kArrayScalars) || !one_element(kArrayStats)) return false;
    const std::uint8_t* p = element(kArrayScalars, 0);
    layout_->node_count = get<std::uint32_t>(p, 0);
    layout_->slot_count = get<std::uint32_t>(p, 4);
    layout_->padded_slots = get<std::uint32_t>(p, 8);
    layout_->file_count = get<std::uint32_t>(p, 12);
    std::uint64_t total = 0;
    for (int c = 0; c < kTrackClassCount; ++c) {
      layout_->track_count[c] = get<std::uint32_t>(p, 16 + 4 * static_cast<std::size_t>(c));
      total += layout_->track_count[c];
    }
    const std::size_t kappa_at = 16 + 4 * kTrackClassCount;
    const auto kappa = get<std::uint32_t>(p, kappa_at);
    if (kappa > 1)
      return fail(clip_error::kBadValue, at(kArrayScalars, 0, kappa_at), "Layout",
                  "needs_kappa is " + std::to_string(kappa) + ", not 0 or 1");
    layout_->needs_kappa = kappa != 0;
    // One slot per node (slots.cpp), whole 16-slot tiles, at least one.
    const std::uint64_t n = layout_->node_count;
    const std::uint64_t padded = std::max<std::uint64_t>(kSlotPadding, (n + 15) / 16 * 16);
    if (layout_->slot_count != layout_->node_count || layout_->padded_slots != padded)
      return fail(clip_error::kBadValue, at(kArrayScalars, 0, 4), "Layout",
                  "slot_count " + std::to_string(layout_->slot_count) + " and padded_slots " +
                      std::to_string(layout_->padded_slots) + " do not fit node_count " +
                      std::to_string(n));
    // Every node is scheduled once, as a batched or a special node (bounds node_count by the
    // input's size before anything per node is allocated).
    if (count_[kArrayBatched] + count_[kArraySpecial] != n)
      return fail(read_error::kBadSize, at(kArrayBatched, 0), "Layout/batched",
                  std::to_string(count_[kArrayBatched]) + " batched and " +
                      std::to_string(count_[kArraySpecial]) + " special nodes for " +
                      std::to_string(n) + " nodes");
    // A section's file indexes the lane's file times (file_count of them) and ranges.
    if (!count_is(kArrayRanges, layout_->file_count, "one clip range a file")) return false;
    if (!count_is(kArrayLinearIsQ, static_cast<std::size_t>(padded) + 1,
                  "one a slot and the root slot"))
      return false;
    if (!count_is(kArrayChainParams, count_[kArrayChains], "one a chain")) return false;
    for (int c = 0; c < kTrackClassCount; ++c)
      if (!count_is(kArrayTracks + c * kTrackArrays + kTrackSpans, layout_->track_count[c],
                    "one a track of the class"))
        return false;
    // Cursors are int32 and counted in uint32 (Layout::total_tracks()).
    if (total > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max()))
      return fail(read_error::kBadSize, at(kArrayScalars, 0, 16), "Layout", "too many tracks");
    std::array<std::size_t, kStatsWords> words{};
    for (std::size_t i = 0; i < kStatsWords; ++i)
      words[i] = static_cast<std::size_t>(get<std::uint64_t>(element(kArrayStats, 0), 8 * i));
    data_->stats = stats_of(words);
    return true;
  }

  // ---- the arrays of structure ---------------------------------------------------------------
  bool structure() {
    const std::uint32_t slots = layout_->slot_count;
    layout_->sections.resize(count_[kArraySections]);
    for (std::size_t i = 0; i < layout_->sections.size(); ++i) {
      const std::uint8_t* p = element(kArraySections, i);
      Section& s = layout_->sections[i];
      const Where where{kArraySections, i};
      const auto cls = get<std::uint8_t>(p, 0);
      if (cls >= kTrackClassCount)
        return fail(clip_error::kBadValue, at(kArraySections, i), where,
                    "track class " + std::to_string(cls));
      s.cls = static_cast<TrackClass>(cls);
      s.plane = get<std::uint8_t>(p, 1);
      s.file = get<std::uint16_t>(p, 2);
      s.track_begin = get<std::uint32_t>(p, 4);
      s.count = get<std::uint32_t>(p, 8);
      s.slot_begin = get<std::uint32_t>(p, 12);
      // A section writes planes plane .. plane + kOut of its slots (a RotateAxis track also its
      // key-i axis, 4..6 past the plane): all within the slot's 16-float input row.
      const int out = s.cls == TrackClass::kAxis ? 7 : class_components(s.cls);
      if (s.plane + out > kInputPlanes)
        return fail(clip_error::kBadIndex, at(kArraySections, i, 1), where,
                    "planes " + std::to_string(s.plane) + " + " + std::to_string(out) +
                        " past the " + std::to_string(kInputPlanes) + " input planes");
      if (!index_ok(s.file, layout_->file_count, at(kArraySections, i, 2), where, "file",
                    "file_count"))
        return false;
      // Tracks track_begin .. + count of the class (spans, cursors, quant grids), slots
      // slot_begin .. + count (never the constant slot padded_slots).
      if (std::uint64_t{s.track_begin} + s.count > layout_->track_count[cls])
        return fail(clip_error::kBadIndex, at(kArraySections, i, 4), where,
                    "tracks " + std::to_string(s.track_begin) + " + " + std::to_string(s.count) +
                        " past the class's " + std::to_string(layout_->track_count[cls]));
      if (std::uint64_t{s.slot_begin} + s.count > slots)
        return fail(clip_error::kBadIndex, at(kArraySections, i, 12), where,
                    "slots " + std::to_string(s.slot_begin) + " + " + std::to_string(s.count) +
                        " past slot_count " + std::to_string(slots));
    }
    layout_->rotations.resize(count_[kArrayRotations]);
    for (std::size_t i = 0; i < layout_->rotations.size(); ++i) {
      const std::uint8_t* p = element(kArrayRotations, i);
      RotationRun& r = layout_->rotations[i];
      const Where where{kArrayRotations, i};
      const auto kind = get<std::uint8_t>(p, 0);
      if (kind > static_cast<std::uint8_t>(RotationKind::kOxy))
        return fail(clip_error::kBadValue, at(kArrayRotations, i), where,
                    "rotation kind " + std::to_string(kind));
      r.kind = static_cast<RotationKind>(kind);
      r.euler_order = get<std::uint8_t>(p, 1);
      if (r.euler_order >= kernels::kEulerOrderCount)
        return fail(clip_error::kBadValue, at(kArrayRotations, i, 1), where,
                    "Euler order " + std::to_string(r.euler_order));
      if (!zeros(p, 2, 4, at(kArrayRotations, i), where)) return false;
      r.slot_begin = get<std::uint32_t>(p, 4);
      r.count = get<std::uint32_t>(p, 8);
      if (std::uint64_t{r.slot_begin} + r.count > slots)
        return fail(clip_error::kBadIndex, at(kArrayRotations, i, 4), where,
                    "slots " + std::to_string(r.slot_begin) + " + " + std::to_string(r.count) +
                        " past slot_count " + std::to_string(slots));
    }
    if (!flags(kArrayLinearIsQ, layout_->slot_linear_is_q, "slot_linear_is_q")) return false;
    layout_->levels.resize(count_[kArrayLevels]);
    std::uint32_t batched_at = 0, special_at = 0;
    for (std::size_t i = 0; i < layout_->levels.size(); ++i) {
      const std::uint8_t* p = element(kArrayLevels, i);
      Level& l = layout_->levels[i];
      l = {get<std::uint32_t>(p, 0), get<std::uint32_t>(p, 4), get<std::uint32_t>(p, 8),
           get<std::uint32_t>(p, 12)};
      // The levels cut the batched and the special nodes into consecutive runs: each node is
      // evaluated once, in order.
      if (l.batched_begin != batched_at || l.batched_end < l.batched_begin ||
          l.batched_end > count_[kArrayBatched] || l.special_begin != special_at ||
          l.special_end < l.special_begin || l.special_end > count_[kArraySpecial])
        return fail(clip_error::kBadIndex, at(kArrayLevels, i), element_path(kArrayLevels, i),
                    "level [" + std::to_string(l.batched_begin) + ", " +
                        std::to_string(l.batched_end) + ") [" + std::to_string(l.special_begin) +
                        ", " + std::to_string(l.special_end) +
                        ") does not continue the levels before it within the nodes");
      batched_at = l.batched_end;
      special_at = l.special_end;
    }
    if (batched_at != count_[kArrayBatched] || special_at != count_[kArraySpecial])
      return fail(clip_error::kBadIndex, at(kArrayLevels, 0), "Layout/levels",
                  "the levels leave nodes out");
    return true;
  }

  // A slot whose state is read: the root slot, or a slot written by a node evaluated before.
  bool state_ready(std::int64_t slot, std::size_t offset, const Where& where, const char* what) {
    return slot == layout_->root_slot() ||
           (slot >= 0 && slot < layout_->slot_count && written_[static_cast<std::size_t>(slot)]) ||
           state_error(slot, offset, where, what);
  }
  [[gnu::cold, gnu::noinline]] bool state_error(std::int64_t slot, std::size_t offset,
                                                const Where& where, const char* what) {
    return fail(clip_error::kBadIndex, offset, where,
                std::string(what) + " slot " + std::to_string(slot) +
                    " is neither the root slot nor a slot evaluated before");
  }
  bool optional_state(std::int32_t slot, std::size_t offset, const Where& where, const char* what) {
    return slot == kNoSlot || state_ready(slot, offset, where, what);
  }
  bool claim(std::uint32_t node, std::uint32_t slot, std::size_t offset, const Where& where) {
    if (!index_ok(node, layout_->node_count, offset, where, "node", "node_count") ||
        !index_ok(slot, layout_->slot_count, offset + 4, where, "slot", "slot_count"))
      return false;
    if (node_seen_[node] || written_[slot])
      return fail(
          clip_error::kBadIndex, offset, where,
          "node " + std::to_string(node) + " or slot " + std::to_string(slot) + " scheduled twice");
    node_seen_[node] = 1;
    return true;
  }

  // Batched and special nodes level by level, in evaluation order: every state a node reads is
  // the root's or one evaluated before (so a block never reads another clip's leftovers), every
  // index is in range.
  bool schedule() {
    node_seen_.assign(layout_->node_count, 0);
    written_.assign(layout_->slot_count, 0);
    solved_.assign(count_[kArrayChains], 0);
    layout_->batched.resize(count_[kArrayBatched]);
    layout_->special.resize(count_[kArraySpecial]);
    decode_chains();
    for (const Level& level : layout_->levels) {
      for (std::uint32_t i = level.batched_begin; i < level.batched_end; ++i)
        if (!batched(i)) return false;
      for (std::uint32_t i = level.special_begin; i < level.special_end; ++i)
        if (!special(i)) return false;
    }
    return true;
  }

  bool batched(std::size_t i) {
    const std::uint8_t* p = element(kArrayBatched, i);
    BatchedNode& b = layout_->batched[i];
    const Where where{kArrayBatched, i};
    b.node = get<std::uint32_t>(p, 0);
    b.slot = get<std::uint32_t>(p, 4);
    b.parent_slot = get<std::uint32_t>(p, 8);
    b.flags = get<std::uint8_t>(p, 12);
    if (!zeros(p, 13, 16, at(kArrayBatched, i), where)) return false;
    if (b.flags >= 128)
      return fail(clip_error::kBadValue, at(kArrayBatched, i, 12), where,
                  "flags " + std::to_string(b.flags));
    if (!state_ready(b.parent_slot, at(kArrayBatched, i, 8), where, "parent")) return false;
    if (!claim(b.node, b.slot, at(kArrayBatched, i), where)) return false;
    written_[b.slot] = 1;
    return true;
  }

  bool special(std::size_t i) {
    const std::uint8_t* p = element(kArraySpecial, i);
    SpecialNode& s = layout_->special[i];
    const Where where{kArraySpecial, i};
    using C = Codec<SpecialNode>;
    const auto kind = get<std::uint8_t>(p, 0);
    if (kind > static_cast<std::uint8_t>(IkMode::kRootFrame))
      return fail(clip_error::kBadValue, at(kArraySpecial, i), where,
                  "kind " + std::to_string(kind));
    s.kind = static_cast<IkMode>(kind);
    s.flags = get<std::uint8_t>(p, 1);
    if (s.flags >= 16)
      return fail(clip_error::kBadValue, at(kArraySpecial, i, 1), where,
                  "flags " + std::to_string(s.flags));
    if (!boolean(p[2], at(kArraySpecial, i, 2), where, "billboard") ||
        !zeros(p, 3, 4, at(kArraySpecial, i), where))
      return false;
    s.billboard = p[2] != 0;
    s.node = get<std::uint32_t>(p, 4);
    s.slot = get<std::uint32_t>(p, 8);
    s.parent_slot = get<std::uint32_t>(p, 12);
    for (std::size_t c = 0; c < s.target.size(); ++c)
      s.target[c] = get<std::int32_t>(p, C::kAtTarget + 4 * c);
    s.lookat_slot = get<std::int32_t>(p, C::kAtLookat);
    s.upper_slot = get<std::int32_t>(p, C::kAtUpper);
    s.chain = get<std::uint32_t>(p, C::kAtChain);
    const bool ordinary = s.kind == IkMode::kOrdinary;
    const bool joint =
        s.kind == IkMode::kJoint0 || s.kind == IkMode::kJoint1 || s.kind == IkMode::kEffector;
    // Only an ordinary node has targets and billboard links (schedule.cpp), only a chain's
    // nodes a chain.
    if (!ordinary) {
      bool none = !s.billboard && s.lookat_slot == kNoSlot && s.upper_slot == kNoSlot;
      for (std::int32_t t : s.target) none = none && t == kNoSlot;
      if (!none)
        return fail(clip_error::kBadValue, at(kArraySpecial, i, C::kAtTarget), where,
                    "targets or billboard links on an IK or frame node");
    }
    if (!joint && s.chain != 0)
      return fail(clip_error::kBadValue, at(kArraySpecial, i, C::kAtChain), where,
                  "a chain index on a node outside chains");
    if (ordinary || s.kind == IkMode::kParentFrame)
      if (!state_ready(s.parent_slot, at(kArraySpecial, i, 12), where, "parent")) return false;
    if (s.parent_slot != layout_->root_slot() && s.parent_slot >= layout_->slot_count)
      return fail(clip_error::kBadIndex, at(kArraySpecial, i, 12), where,
                  "parent slot out of range");
    if (ordinary) {
      for (std::size_t c = 0; c < s.target.size(); ++c)
        if (!optional_state(s.target[c], at(kArraySpecial, i, C::kAtTarget + 4 * c), where,
                            "target"))
          return false;
      if (!optional_state(s.lookat_slot, at(kArraySpecial, i, C::kAtLookat), where, "lookat") ||
          !optional_state(s.upper_slot, at(kArraySpecial, i, C::kAtUpper), where, "upper"))
        return false;
    }
    if (joint) {
      if (!index_ok(s.chain, layout_->chains.size(), at(kArraySpecial, i, C::kAtChain), where,
                    "chain", "the chain count"))
        return false;
      const ChainLayout& chain = layout_->chains[s.chain];
      if (s.kind == IkMode::kJoint0) {
        // joint0() reads the chain root's and the goal's and plane target's states.
        if (!state_ready(chain.root_slot, at(kArraySpecial, i, C::kAtChain), where, "chain root") ||
            !optional_state(chain.goal_slot, at(kArraySpecial, i, C::kAtChain), where, "goal") ||
            (chain.plane != PlaneSource::kRootZ &&
             !state_ready(chain.plane_slot, at(kArraySpecial, i, C::kAtChain), where, "plane")))
          return false;
        solved_[s.chain] = 1;
      } else if (!solved_[s.chain]) {  // chain_tail() reads what Joint0 solved
        return fail(clip_error::kBadIndex, at(kArraySpecial, i, C::kAtChain), where,
                    "chain " + std::to_string(s.chain) + " is not solved before this node");
      }
    }
    if (!claim(s.node, s.slot, at(kArraySpecial, i, 4), where)) return false;
    written_[s.slot] = 1;
    return true;
  }

  void decode_chains() {
    layout_->chains.resize(count_[kArrayChains]);
    for (std::size_t i = 0; i < layout_->chains.size(); ++i) {
      const std::uint8_t* p = element(kArrayChains, i);
      ChainLayout& c = layout_->chains[i];
      c.root_slot = get<std::uint32_t>(p, 0);
      c.joint0_slot = get<std::int32_t>(p, 4);
      c.joint1_slot = get<std::int32_t>(p, 8);
      c.effector_slot = get<std::int32_t>(p, 12);
      c.goal_slot = get<std::int32_t>(p, 16);
      c.plane_slot = get<std::int32_t>(p, 20);
      c.effector_flags = p[24];
      // Checked in chains() before the bytes become an enum and bools; here only what the
      // schedule's checks compare.
      c.plane = p[25] <= static_cast<std::uint8_t>(PlaneSource::kPreferredAxis)
                    ? static_cast<PlaneSource>(p[25])
                    : PlaneSource::kUpVector;
    }
  }

  bool slot_or_none(std::int32_t slot, std::size_t offset, const Where& where, const char* what) {
    return slot == kNoSlot ||
           (slot >= 0 && slot < static_cast<std::int64_t>(layout_->slot_count)) ||
           fail(clip_error::kBadIndex, offset, where,
                std::string(what) + " slot " + std::to_string(slot) + " out of range");
  }

  bool chains() {
    for (std::size_t i = 0; i < layout_->chains.size(); ++i) {
      const std::uint8_t* p = element(kArrayChains, i);
      ChainLayout& c = layout_->chains[i];
      const Where where{kArrayChains, i};
      const std::size_t o = at(kArrayChains, i);
      if (p[25] > static_cast<std::uint8_t>(PlaneSource::kPreferredAxis))
        return fail(clip_error::kBadValue, o + 25, where, "plane source " + std::to_string(p[25]));
      if (c.effector_flags >= 16)
        return fail(clip_error::kBadValue, o + 24, where, "effector flags");
      if (!boolean(p[26], o + 26, where, "joint0_scaled") ||
          !boolean(p[27], o + 27, where, "joint1_scaled"))
        return false;
      c.joint0_scaled = p[26] != 0;
      c.joint1_scaled = p[27] != 0;
      if (c.root_slot != layout_->root_slot() && c.root_slot >= layout_->slot_count)
        return fail(clip_error::kBadIndex, o, where, "chain root slot out of range");
      if (!slot_or_none(c.joint0_slot, o + 4, where, "joint0") ||
          !slot_or_none(c.joint1_slot, o + 8, where, "joint1") ||
          !slot_or_none(c.effector_slot, o + 12, where, "effector") ||
          !slot_or_none(c.goal_slot, o + 16, where, "goal") ||
          !slot_or_none(c.plane_slot, o + 20, where, "plane"))
        return false;
      // The slots joint0() reads inputs of (special_nodes.hpp) exist when it reads them.
      if ((c.joint0_scaled && c.joint0_slot == kNoSlot) ||
          (c.goal_slot == kNoSlot && (c.effector_flags & kHasTranslation) != 0 &&
           c.effector_slot == kNoSlot) ||
          (c.plane != PlaneSource::kRootZ && c.plane_slot == kNoSlot))
        return fail(clip_error::kBadIndex, o, where, "a slot the chain's solve reads is missing");
    }
    data_->chains.resize(count_[kArrayChainParams]);
    for (std::size_t i = 0; i < data_->chains.size(); ++i) {
      const std::uint8_t* p = element(kArrayChainParams, i);
      ChainParams& c = data_->chains[i];
      const Where where{kArrayChainParams, i};
      c.length0 = get<float>(p, 0);
      c.length1 = get<float>(p, 4);
      for (std::size_t k = 0; k < 3; ++k) c.resplane[k] = get<float>(p, 8 + 4 * k);
      if (!boolean(p[20], at(kArrayChainParams, i, 20), where, "bend_down") ||
          !zeros(p, 21, 24, at(kArrayChainParams, i), where))
        return false;
      c.bend_down = p[20] != 0;
    }
    data_->ranges.resize(count_[kArrayRanges]);
    for (std::size_t i = 0; i < data_->ranges.size(); ++i) {
      const std::uint8_t* p = element(kArrayRanges, i);
      data_->ranges[i] = {get<double>(p, 0), get<double>(p, 8)};
    }
    return true;
  }

  // ---- inputs --------------------------------------------------------------------------------
  // Every input plane a slot's flags say it has is written by a section (and its rotation by a
  // rotation run, whose own input planes are written): a block never reads planes left over from
  // another clip or an earlier call, so a loaded clip's matrices depend on its bytes alone.
  bool inputs() {
    std::pmr::vector<std::uint16_t> planes(layout_->slot_count, 0, &scratch_);  // bit q: plane q
    std::pmr::vector<std::uint8_t> rotated(layout_->slot_count, 0, &scratch_);
    for (const Section& sec : layout_->sections) {
      const int out = sec.cls == TrackClass::kAxis ? 7 : class_components(sec.cls);
      const auto bits = static_cast<std::uint16_t>(((1u << out) - 1u) << sec.plane);
      for (std::uint32_t k = 0; k < sec.count; ++k) planes[sec.slot_begin + k] |= bits;
    }
    constexpr std::uint16_t kTranslation = 0x7u << kPlaneT, kEuler = 0x7u << kPlaneEuler,
                            kScale = 0x7u << kPlaneScale, kAxisPlanes = 0x7fu << kPlaneAux,
                            kOxyPlanes = 0x3fu << kPlaneAux;
    for (std::size_t i = 0; i < layout_->rotations.size(); ++i) {
      const RotationRun& r = layout_->rotations[i];
      const std::uint16_t need = r.kind == RotationKind::kEuler  ? kEuler
                                 : r.kind == RotationKind::kAxis ? kAxisPlanes
                                 : r.kind == RotationKind::kOxy  ? kOxyPlanes
                                                                 : 0;
      for (std::uint32_t k = 0; k < r.count; ++k) {
        if ((planes[r.slot_begin + k] & need) != need)
          return fail(clip_error::kBadIndex, at(kArrayRotations, i), Where{kArrayRotations, i},
                      "slot " + std::to_string(r.slot_begin + k) +
                          ": the rotation's input planes are not written by any section");
        rotated[r.slot_begin + k] |= r.kind != RotationKind::kNone ? 1 : 0;
      }
    }
    auto has = [&](std::uint32_t slot, std::uint8_t flags) {
      return ((flags & kHasTranslation) == 0 || (planes[slot] & kTranslation) == kTranslation) &&
             ((flags & (kHasUniqueScale | kHasClassicalScale)) == 0 ||
              (planes[slot] & kScale) == kScale) &&
             ((flags & kHasRotation) == 0 || rotated[slot] != 0);
    };
    for (std::size_t i = 0; i < layout_->batched.size(); ++i)
      if (!has(layout_->batched[i].slot, layout_->batched[i].flags))
        return fail(clip_error::kBadIndex, at(kArrayBatched, i, 12), Where{kArrayBatched, i},
                    "an input the flags name is not written by any section or rotation run");
    for (std::size_t i = 0; i < layout_->special.size(); ++i)
      if (!has(layout_->special[i].slot, layout_->special[i].flags))
        return fail(clip_error::kBadIndex, at(kArraySpecial, i, 1), Where{kArraySpecial, i},
                    "an input the flags name is not written by any section or rotation run");
    for (std::size_t i = 0; i < layout_->chains.size(); ++i) {
      const ChainLayout& c = layout_->chains[i];
      const bool ok =
          (c.effector_slot == kNoSlot ||
           has(static_cast<std::uint32_t>(c.effector_slot),
               static_cast<std::uint8_t>(c.effector_flags & kHasTranslation))) &&
          (!c.joint0_scaled || has(static_cast<std::uint32_t>(c.joint0_slot), kHasUniqueScale)) &&
          (!c.joint1_scaled || c.joint1_slot == kNoSlot ||
           has(static_cast<std::uint32_t>(c.joint1_slot), kHasUniqueScale));
      if (!ok)
        return fail(clip_error::kBadIndex, at(kArrayChains, i), Where{kArrayChains, i},
                    "an input the chain's solve reads is not written by any section");
    }
    return true;
  }

  // ---- track tables --------------------------------------------------------------------------
  template <class V>
  void copy_floats(int a, V& out) {
    out.resize(count_[a]);
    if (!out.empty()) std::memcpy(out.data(), in_.data() + offset_[a], out.size() * sizeof(float));
  }

  bool tracks() {
    for (int c = 0; c < kTrackClassCount; ++c) {
      const std::size_t* n = count_.data() + kArrayTracks + c * kTrackArrays;
      if ((n[kTrackRecords] | n[kTrackSpans] | n[kTrackStart] | n[kTrackKeyBounds] |
           n[kTrackQuant]) == 0)
        continue;  // a class the clip does not use
      if (!table(c)) return false;
    }
    return true;
  }

  // What section(), cached_section(), seek_segment() and seek_key() read of a class's tables
  // (crowd_bodies.hpp, crowd_kernels.cpp), for every track of the class:
  //  * record i (i < count) of a track at first + i · step, its class_stride floats and the
  //    kRecordPadding floats the vector loads may read past a record, within the table; first
  //    and step whole records; start[times .. times + count) (and for a key class its bounds
  //    key_bounds[(times + i) · 4 ..]) within their arrays; the grids of a quantised track;
  //  * the tracks that share `times` (a record group) share count and step: a lane's search
  //    answer for one is taken for the others (SearchMemo);
  //  * the first record's lo is -kBigTime and the last's hi +kBigTime (a time always has a
  //    record, and the forward step "t >= hi" never leaves the last one), a key class's last w
  //    is 0 (it reads no record after the last), starts non-decreasing, each record's lo and
  //    hi the group's starts i and i + 1 (a cursor's check agrees with the search).
  bool table(int c) {
    const auto cls = static_cast<TrackClass>(c);
    const int base = kArrayTracks + c * kTrackArrays;
    TrackTable& t = data_->tracks[static_cast<std::size_t>(c)];
    const std::size_t records = count_[base + kTrackRecords];
    const std::size_t starts = count_[base + kTrackStart];
    const std::size_t tracks = count_[base + kTrackSpans];
    const bool keys = class_keys(cls);
    const auto stride = static_cast<std::int64_t>(class_stride(cls));
    const std::size_t m = static_cast<std::size_t>(class_components(cls));
    if (!count_is(base + kTrackKeyBounds, keys ? starts * kKeyBoundFields : 0,
                  keys ? "4 bounds a start" : "a cubic class has none") ||
        !count_is(base + kTrackQuant, class_quantised(cls) ? tracks * 3 * m : 0,
                  class_quantised(cls) ? "3m grids a track" : "not a quantised class"))
      return false;
    if (tracks == 0) {
      if (!count_is(base + kTrackRecords, 0, "no tracks") ||
          !count_is(base + kTrackStart, 0, "no tracks"))
        return false;
      return true;
    }
    if (records < kRecordPadding ||
        records > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
      return fail(read_error::kBadSize, at(base + kTrackRecords, 0),
                  Where{base + kTrackRecords, 0, Where::kArray},
                  std::to_string(records) + " floats");
    if (starts > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
      return fail(read_error::kBadSize, at(base + kTrackStart, 0),
                  Where{base + kTrackStart, 0, Where::kArray}, "too many");
    copy_floats(base + kTrackRecords, t.records);
    copy_floats(base + kTrackStart, t.start);
    copy_floats(base + kTrackKeyBounds, t.key_bounds);
    copy_floats(base + kTrackQuant, t.quant);
    t.spans.resize(tracks);
    std::memcpy(t.spans.data(), in_.data() + offset_[base + kTrackSpans],
                tracks * sizeof(TrackSpan));
    for (std::size_t i = records - kRecordPadding; i < records; ++i)
      if (t.records[i] != 0.0f || std::signbit(t.records[i]))
        return fail(clip_error::kBadValue, at(base + kTrackRecords, i),
                    Where{base + kTrackRecords, 0, Where::kArray},
                    "the padding after the last record is not zero");
    const auto usable = static_cast<std::int64_t>(records - kRecordPadding);
    // Per group (by times): its count and step, and whether it was checked.
    struct Group {
      std::int32_t count = -1, step = 0;
    };
    std::pmr::vector<Group> group(starts, &scratch_);
    std::pmr::vector<std::int32_t> group_times(&scratch_);  // distinct groups' times, first-seen
    group_times.reserve(tracks);
    for (std::size_t j = 0; j < tracks; ++j) {
      const TrackSpan& s = t.spans[j];
      const Where where{base + kTrackSpans, j};
      const std::size_t o = at(base + kTrackSpans, j);
      if (s.count < 1 || s.first < 0 || s.first % stride != 0 || s.step < stride ||
          s.step % stride != 0 || s.times < 0)
        return fail(clip_error::kBadSpan, o, where,
                    "first " + std::to_string(s.first) + ", step " + std::to_string(s.step) +
                        ", times " + std::to_string(s.times) + ", count " +
                        std::to_string(s.count) + " (records of " + std::to_string(stride) +
                        " floats)");
      const std::int64_t last = s.first + std::int64_t{s.count - 1} * s.step;
      if (last + stride > usable)
        return fail(clip_error::kBadSpan, o, where,
                    "record " + std::to_string(s.count - 1) + " at " + std::to_string(last) +
                        " runs past the " + std::to_string(usable) + " floats of records");
      if (std::int64_t{s.times} + s.count > static_cast<std::int64_t>(starts))
        return fail(clip_error::kBadSpan, o + 8, where,
                    "starts " + std::to_string(s.times) + " + " + std::to_string(s.count) +
                        " past the " + std::to_string(starts) + " starts");
      Group& g = group[static_cast<std::size_t>(s.times)];
      if (g.count < 0) {
        g = {s.count, s.step};
        group_times.push_back(s.times);
      } else if (g.count != s.count || g.step != s.step) {
        return fail(
            clip_error::kBadSpan, o, where,
            "shares times " + std::to_string(s.times) + " with a track of another count or step");
      }
      // The first record's lo and the last's hi (a key class: its group's bounds, and w).
      const float lo =
          keys ? t.key_bounds[static_cast<std::size_t>(s.times) * kKeyBoundFields + kRecordLo]
               : t.records[static_cast<std::size_t>(s.first) + kRecordLo];
      const std::size_t last_bounds =
          (static_cast<std::size_t>(s.times) + static_cast<std::size_t>(s.count) - 1) *
          kKeyBoundFields;
      const float hi = keys ? t.key_bounds[last_bounds + kRecordHi]
                            : t.records[static_cast<std::size_t>(last) + kRecordHi];
      if (lo != -kBigTime || hi != kBigTime ||
          (keys && t.key_bounds[last_bounds + kKeyInvSpan] != 0.0f))
        return fail(clip_error::kBadValue, o, where,
                    "the first record does not start at -kBigTime, or the last does not end at "
                    "+kBigTime (or has a next key)");
    }
    // Tracks that share records share their span (group_records): the distinct tracks, by first
    // record, hold disjoint records, so that checking each distinct track's records reads each
    // record once.
    std::pmr::vector<std::uint32_t> by_first(tracks, &scratch_);
    for (std::size_t j = 0; j < tracks; ++j) by_first[j] = static_cast<std::uint32_t>(j);
    std::sort(by_first.begin(), by_first.end(), [&](std::uint32_t x, std::uint32_t y) {
      return t.spans[x].first != t.spans[y].first ? t.spans[x].first < t.spans[y].first : x < y;
    });
    std::int64_t distinct_records = 0;
    for (std::size_t k = 0; k < tracks; ++k) {
      const TrackSpan& s = t.spans[by_first[k]];
      if (k > 0 && t.spans[by_first[k - 1]].first == s.first) {
        if (!(t.spans[by_first[k - 1]] == s))
          return fail(clip_error::kBadSpan, at(base + kTrackSpans, by_first[k]),
                      Where{base + kTrackSpans, by_first[k]},
                      "shares its first record with a track of another span");
        continue;
      }
      distinct_records += s.count;
      if (distinct_records * stride > usable)
        return fail(clip_error::kBadSpan, at(base + kTrackSpans, by_first[k]),
                    Where{base + kTrackSpans, by_first[k]}, "tracks overlap in the records");
    }
    // Groups' start runs are disjoint (each is written once), so checking every group reads each
    // start once.
    std::sort(group_times.begin(), group_times.end());
    for (std::size_t k = 0; k < group_times.size(); ++k) {
      const auto times = static_cast<std::size_t>(group_times[k]);
      const auto count = static_cast<std::size_t>(group[times].count);
      if (k + 1 < group_times.size() &&
          times + count > static_cast<std::size_t>(group_times[k + 1]))
        return fail(clip_error::kBadSpan, at(base + kTrackStart, times),
                    Where{base + kTrackStart, 0, Where::kArray}, "record groups' starts overlap");
      for (std::size_t i = 0; i < count; ++i) {
        const float lo = t.start[times + i];
        if (std::isnan(lo) || (i > 0 && !(t.start[times + i - 1] <= lo)))
          return fail(clip_error::kBadValue, at(base + kTrackStart, times + i),
                      Where{base + kTrackStart, times + i}, "starts not in order");
        if (keys) {
          const float* b = t.key_bounds.data() + (times + i) * kKeyBoundFields;
          const float hi = i + 1 < count ? t.start[times + i + 1] : kBigTime;
          if (b[kRecordLo] != lo || b[kRecordHi] != hi)
            return fail(clip_error::kBadValue, at(base + kTrackKeyBounds, (times + i) * 4),
                        Where{base + kTrackKeyBounds, (times + i) * 4},
                        "bounds disagree with the group's starts");
        }
      }
    }
    if (!keys) {
      for (std::size_t k = 0; k < tracks; ++k) {
        const std::size_t j = by_first[k];
        const TrackSpan& s = t.spans[j];
        if (k > 0 && t.spans[by_first[k - 1]].first == s.first) continue;
        for (std::int32_t i = 0; i < s.count; ++i) {
          const float* r = t.records.data() + s.first + std::int64_t{i} * s.step;
          const auto at_start = static_cast<std::size_t>(s.times) + static_cast<std::size_t>(i);
          const float hi = i + 1 < s.count ? t.start[at_start + 1] : kBigTime;
          if (r[kRecordLo] != t.start[at_start] || r[kRecordHi] != hi)
            return fail(clip_error::kBadValue,
                        at(base + kTrackRecords,
                           static_cast<std::size_t>(s.first + std::int64_t{i} * s.step)),
                        Where{base + kTrackSpans, j},
                        "record " + std::to_string(i) + "'s bounds disagree with its starts");
        }
      }
    }
    return true;
  }

  // Layout::lod (docs/lod.md): ascending finite-or-infinite bounds (no NaN), a 0/1 flag a node a
  // band, `full` true exactly where a band has every node, and every band's set closed under
  // what its nodes read (lod_gap, reduce_layout's check: a reduced block never reads a slot it
  // skipped).
  bool lod() {
    LodTable& t = layout_->lod;
    const std::size_t bounds = count_[kArrayLodBounds];
    if (bounds == 0) {
      if (!count_is(kArrayLodActive, 0, "no bands without bounds") ||
          !count_is(kArrayLodFull, 0, "no bands without bounds"))
        return false;
      return true;
    }
    const std::size_t bands = bounds + 1;
    if (layout_->node_count > 0 &&
        bands > std::numeric_limits<std::size_t>::max() / layout_->node_count)
      return fail(read_error::kBadSize, at(kArrayLodBounds, 0), "Layout/lod", "too many bands");
    if (!count_is(kArrayLodActive, bands * layout_->node_count, "one a node a band") ||
        !count_is(kArrayLodFull, bands, "one a band"))
      return false;
    t.bounds.resize(bounds);
    for (std::size_t i = 0; i < bounds; ++i) {
      t.bounds[i] = get<double>(element(kArrayLodBounds, i), 0);
      if (std::isnan(t.bounds[i]) || (i > 0 && !(t.bounds[i - 1] < t.bounds[i])))
        return fail(clip_error::kBadValue, at(kArrayLodBounds, i), element_path(kArrayLodBounds, i),
                    "LOD bounds are ascending, without NaN");
    }
    if (!flags(kArrayLodActive, t.active, "LOD flag")) return false;
    t.full.resize(bands);
    for (std::size_t b = 0; b < bands; ++b) {
      t.full[b] = *element(kArrayLodFull, b);
      const auto* a = t.active.data() + b * layout_->node_count;
      const bool all = std::all_of(a, a + layout_->node_count, [](std::uint8_t v) { return v; });
      if (t.full[b] != (all ? 1 : 0))
        return fail(clip_error::kBadValue, at(kArrayLodFull, b), element_path(kArrayLodFull, b),
                    "full is 1 exactly where the band has every node");
    }
    // Every band at once (a band of every node is closed anyway: every slot a node reads is some
    // node's, schedule()); only when one is not, band by band for the first that fails.
    const std::size_t slots = std::size_t{layout_->padded_slots} + 1;
    std::pmr::vector<std::uint64_t> node_bits(layout_->node_count, &scratch_);
    std::pmr::vector<std::uint64_t> slot_bits(slots, &scratch_);
    if (lod_bands_closed(*layout_, t.active, bands, node_bits, slot_bits)) return true;
    return band_gap_error();
  }
  [[gnu::cold, gnu::noinline]] bool band_gap_error() {
    const LodTable& t = layout_->lod;
    std::pmr::vector<std::uint8_t> slot_on(std::size_t{layout_->padded_slots} + 1, 0, &scratch_);
    for (std::size_t b = 0; b < t.full.size(); ++b) {
      if (t.full[b] != 0) continue;
      const auto* a = t.active.data() + b * layout_->node_count;
      if (const auto gap =
              lod_gap(*layout_, std::span<const std::uint8_t>(a, layout_->node_count), slot_on))
        return fail(clip_error::kBadIndex, at(kArrayLodActive, b * layout_->node_count),
                    element_path(kArrayLodActive, b * layout_->node_count),
                    "band " + std::to_string(b) + ": active node " + std::to_string(gap->node) +
                        " reads " + gap->what + " of an inactive node");
    }
    return fail(clip_error::kBadIndex, at(kArrayLodActive, 0), "Layout/lod/active",
                "a band's active nodes read an inactive node");  // lod_gap agrees: unreachable
  }

  std::span<const std::uint8_t> in_;
  // Each array's offset and element count (directory() sets them all before anything reads
  // them), and the room its arrays take in each arena.
  std::array<std::size_t, kArrayCount> offset_, count_;
  std::size_t layout_bytes_ = 0, data_bytes_ = 0;
  ClipArenaRef layout_arena_, data_arena_;
  std::shared_ptr<Layout> layout_;
  std::unique_ptr<ClipData> data_;
  // The checks' own memory (which nodes, slots and chains are done, the planes written, the
  // record groups, the LOD bits): a buffer on the stack that the samples' and benchmark rigs'
  // checks fit in (OyajiGirl's, the largest, took two heap blocks more from a 4 KiB one), then
  // the heap.
  alignas(64) std::byte scratch_buffer_[16384];
  std::pmr::monotonic_buffer_resource scratch_{scratch_buffer_, sizeof scratch_buffer_};
  std::pmr::vector<std::uint8_t> node_seen_{&scratch_}, written_{&scratch_}, solved_{&scratch_};
  ReadError error_;
};

}  // namespace

Result<std::shared_ptr<const CompiledClip>> load_clip(std::span<const std::uint8_t> bytes) {
  return Loader(bytes).run();
}

}  // namespace compiler

std::vector<std::uint8_t> save_compiled(const CompiledClip& clip) {
  return compiler::save_clip(compiler::ClipAccess::data(clip));
}

Result<std::shared_ptr<const CompiledClip>> load_compiled(std::span<const std::uint8_t> bytes) {
  return compiler::load_clip(bytes);
}

Result<std::shared_ptr<const CompiledClip>> load_compiled(const std::filesystem::path& path,
                                                          const ReadOptions& options) {
  auto bytes = read_bytes(path, options);
  if (!bytes) return bytes.error();
  return load_compiled(std::span<const std::uint8_t>(*bytes));
}

}  // namespace niff2
