// Compiled-clip files (niff2/engine.hpp save_compiled / load_compiled; docs/compiled-files.md):
// a ClipData's arrays behind a versioned header, and the loader's checks of everything the
// engine relies on when it reads a clip (engine/crowd/: playback.cpp, crowd_bodies.hpp,
// crowd_kernels.cpp, special_block.hpp, special_nodes.hpp).
//
// Layout of a file (native byte order, checked by kEndianMark):
//   header, kHeaderBytes:  magic[8] "NIFF2CLP" | u32 version | u32 kEndianMark | u64 file_size |
//                          u64 XXH3-64 of bytes [kChecksumFrom, file_size) | u32 kArrayCount |
//                          u32 kHeaderBytes | u64 present[2] (bit a: array a is not empty) |
//                          zeros
//   directory:             one {u64 offset, u64 bytes} per array present, in ClipArray order
//                          (bytes > 0; a small clip fills about 14 of the 79 arrays)
//   arrays:                the present ones in ClipArray order, each at the next multiple of
//                          kArrayAlignment after the one before (zero bytes between), the file's
//                          end the next multiple after the last
// Structure arrays (sections, nodes, chains, ...) are fixed-size little records of explicit fields
// (kElementBytes); the track tables (records, spans, start, key_bounds, quant) are the engine's
// own arrays, byte for byte.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "compile/clip_data.hpp"
#include "niff2/io.hpp"

namespace niff2::compiler {

inline constexpr char kClipMagic[8] = {'N', 'I', 'F', 'F', '2', 'C', 'L', 'P'};
inline constexpr std::uint32_t kEndianMark = 0x01020304u;
inline constexpr std::size_t kHeaderBytes = 64;
inline constexpr std::size_t kChecksumFrom = 32;  // the checksum covers the array count onwards
inline constexpr std::size_t kArrayAlignment = 64;
inline constexpr std::size_t kDirectoryEntryBytes = 16;

// Header fields' offsets.
inline constexpr std::size_t kAtVersion = 8, kAtEndian = 12, kAtFileSize = 16, kAtChecksum = 24,
                             kAtArrayCount = 32, kAtHeaderBytes = 36, kAtPresent = 40;
inline constexpr std::size_t kPresentWords = 2;  // bits of kArrayCount arrays

enum ClipArray : int {
  kArrayScalars = 0,  // Layout's counts and flags: one element
  kArraySections,
  kArrayRotations,
  kArrayBatched,
  kArraySpecial,
  kArrayChains,
  kArrayLevels,
  kArrayLinearIsQ,
  kArrayRanges,
  kArrayChainParams,
  kArrayStats,   // one element
  kArrayTracks,  // then per track class c: kArrayTracks + c · kTrackArrays + TrackArray
};
enum TrackArray : int { kTrackRecords, kTrackSpans, kTrackStart, kTrackKeyBounds, kTrackQuant };
inline constexpr int kTrackArrays = 5;
// After the tracks (version 2): Layout::lod, its bounds (f64), band sets (u8, band-major) and
// full flags (u8, one a band); all empty for a clip without LOD links (docs/lod.md).
inline constexpr int kArrayLodBounds = kArrayTracks + kTrackArrays * kTrackClassCount;
inline constexpr int kArrayLodActive = kArrayLodBounds + 1;
inline constexpr int kArrayLodFull = kArrayLodBounds + 2;
inline constexpr int kArrayCount = kArrayLodBounds + 3;
static_assert(kArrayCount <= 64 * static_cast<int>(kPresentWords));

// Bytes of one element of array `a`.
std::size_t element_bytes(int a);

std::vector<std::uint8_t> save_clip(const ClipData& clip);
// The checked clip of a file's bytes, or the first problem found.
Result<std::shared_ptr<const CompiledClip>> load_clip(std::span<const std::uint8_t> bytes);

}  // namespace niff2::compiler
