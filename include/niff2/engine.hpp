// The fast engine: compiled clips, a random-access Evaluator and batched Crowd playback.
//
//   niff2::Scene scene(file, "walk.niff");
//   std::shared_ptr<const niff2::CompiledClip> clip = niff2::compile(scene);
//
//   niff2::Evaluator ev(clip);                       // one instance, any frame, any order
//   std::vector<float> world(ev.world_floats());
//   ev.evaluate(12.5, world);                        // world[node * 16 + col * 4 + row]
//
//   niff2::Crowd crowd;                              // many instances, one call per step
//   for (int i = 0; i < 1000; ++i)
//     crowd.add({clip, /*start=*/i * 0.1, /*speed=*/1, niff2::LoopMode::kLoop});
//   std::vector<float> worlds(crowd.world_floats());
//   crowd.advance(0.5, worlds);                      // TBB, every instance
//   niff2::CrowdScratch scratch = crowd.make_scratch();
//   crowd.advance_range(0.5, 0, 500, worlds, scratch);  // or on the caller's own threads
//
// A CompiledClip is immutable and self-contained (it keeps no pointer to the Scene or Files) and
// may be shared by any number of instances, crowds and threads. World matrices are floats,
// column-major like reference::NodePose::world, one 16-float matrix per node in Scene::nodes()
// order. Results agree with reference::evaluate to 1e-4·max(1, |value|) (evaluation-rules.md §7)
// and are bitwise identical whichever ISA runs them (a NaN, from a non-finite input only, is NaN on
// every ISA with its sign and payload unspecified). docs/fast-engine.md describes the engine,
// docs/data-layout.md its memory layout.
//
// No xsimd or TBB type appears here: users need neither, nor any -m flag.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "niff2/clip_range.hpp"
#include "niff2/io.hpp"
#include "niff2/scene.hpp"

#include "niff2/export.hpp"  // NIFF2_API: exported from a shared niff2 (docs/packaging.md)

namespace niff2 {

namespace compiler {
struct ClipData;
struct ClipAccess;  // the engine's way to a CompiledClip's data (engine/compile/clip_data.hpp)
}  // namespace compiler
namespace crowd {
struct ScratchData;
struct ScratchAccess;  // the crowd's way to a CrowdScratch's buffers (engine/crowd/playback.hpp)
struct CrowdData;
struct EvaluatorData;
}  // namespace crowd

// Sizes of a compiled clip (docs/data-layout.md, "Compiled clips").
struct NIFF2_API ClipStats {
  std::size_t nodes = 0;
  std::size_t batched_nodes = 0;  // evaluated by the SIMD hierarchy pass
  std::size_t special_nodes = 0;  // constraints, IK, billboards, root/parent frames: per node
  std::size_t tracks = 0;         // scalar-time streams (one per channel and node)
  std::size_t segments = 0;       // compiled segment records
  // Segments whose single float cubic could miss evaluation-rules.md §7 (long HERMITE segments with
  // large tangents, cubics from large values to near 0), stored as several records instead
  // (docs/data-layout.md, "Long segments"), and segments with a piece that needed splitting but
  // was kept whole: the clip's budget of extra records (256 + one per 32 key bytes) ran out, a
  // RotateAxis track (whose records hold key i's axis), or frames beyond float's 2^24.
  std::size_t split_segments = 0;
  std::size_t unsplit_segments = 0;
  // One-frame pieces (the finest) whose rounding check failed all the same: their float cubic
  // may miss §7 where the reference is well conditioned (a value far larger than its segment's
  // ends, reached through a huge tangent), or meet it (the check is a bound: a vector §2
  // normalises that shrinks to 0 at a key).
  std::size_t coarse_pieces = 0;
  // Bytes of the key records the clip came from: NIFF 2.0 key arrays (40/16/16/16/56/32/32/32
  // bytes a key) and NIFF 1.0 Anim records (52 STATIC/FULL, 64 KEY) of every AnimGroup a node
  // uses, each group counted once.
  std::size_t key_record_bytes = 0;
  std::size_t segment_bytes = 0;  // compiled segment records (incl. one pad record a class)
  std::size_t track_bytes = 0;    // per-track tables (where its records are)
  std::size_t layout_bytes = 0;   // node tables, sections, schedule
  std::size_t compiled_bytes() const { return segment_bytes + track_bytes + layout_bytes; }
  // Per-instance playback state a Crowd keeps for this clip: one segment cursor per track.
  std::size_t instance_state_bytes = 0;
  // Tracks stored as key records (CompileOptions::records = RecordForm::kKeys or
  // kQuantisedKeys, quantised ones included); the others hold cubic (or NIFF 1.0 hold) records.
  std::size_t key_tracks = 0;
  // Of those, the tracks stored quantised (RecordForm::kQuantisedKeys).
  std::size_t quantised_tracks = 0;
};

// How compile stores a clip's key segments (docs/data-layout.md, "Tracks and segment records").
//   kCubic  one record a segment with its cubic's four coefficients a component (the default):
//           the fewest operations a step.
//   kKeys   the keys themselves (value and differential a component), the segment's cubic built
//           from two neighbouring keys when it is read: about half the memory, the same §7
//           tolerance. For the tracks of a role (e.g. every merged Translation + Euler + scale
//           track of the clip) whose segments are all HERMITE or constant and well conditioned
//           (segment_conditioning's stricter test for the float cubic built at run time); the
//           other tracks keep cubic records. Results are bitwise the same on every ISA and with
//           or without a segment cache, but not the same bits as kCubic's.
//   kQuantisedKeys  kKeys, and each such track whose keys can be quantised (values on a 24-bit
//           grid, differentials on a 16-bit one, per track and component) at a cost, in world
//           space, of at most half of §7's tolerance at every node (measured by the reference
//           evaluator with the quantised keys against the exact ones at the clip's key frames
//           and between, up to 2,048 frames) stores them so: 16, 32 or 48 bytes a key of 3, 6 or 9 components where
//           kKeys takes 24, 48 or 72 (scalar tracks stay exact: 8 bytes either way). The other
//           tracks keep kKeys's exact records. Compiling evaluates the scene at each of those
//           frames, twice or more; results are bitwise the same on every ISA and with or without a
//           segment cache (docs/data-layout.md, "Quantised key records").
enum class RecordForm : std::uint8_t { kCubic, kKeys, kQuantisedKeys };

struct NIFF2_API CompileOptions {
  RecordForm records = RecordForm::kCubic;
};

class NIFF2_API CompiledClip {
 public:
  ~CompiledClip();
  CompiledClip(const CompiledClip&) = delete;
  CompiledClip& operator=(const CompiledClip&) = delete;

  std::size_t node_count() const;
  std::size_t file_count() const;
  ClipRange range(std::size_t file) const;  // evaluation-rules.md §7 clip range of file `file`
  const ClipStats& stats() const;

 private:
  friend struct compiler::ClipAccess;
  friend NIFF2_API std::shared_ptr<const CompiledClip> compile(const Scene& scene,
                                                               const CompileOptions& options);
  explicit CompiledClip(std::unique_ptr<compiler::ClipData> data);
  std::unique_ptr<compiler::ClipData> data_;
};

// Builds the compiled clip of every node of the scene (all files).
NIFF2_API std::shared_ptr<const CompiledClip> compile(const Scene& scene);
NIFF2_API std::shared_ptr<const CompiledClip> compile(const Scene& scene,
                                                      const CompileOptions& options);

// ---- compiled-clip files (docs/compiled-files.md) -----------------------------------------------
//
// A CompiledClip as bytes, to be loaded without reading, building or compiling the scene again:
//
//   std::vector<std::uint8_t> bytes = niff2::save_compiled(*clip);   // or `niff2 compile`
//   auto loaded = niff2::load_compiled(bytes);                       // one pass over the bytes
//   if (!loaded) report(loaded.error());      // a ReadError: code (clip_error), offset, path
//   niff2::Evaluator ev(*loaded);             // the same matrices, bit for bit, as `clip`'s
//
// The file is the clip's arrays as they lie in memory (records raw, 64-byte aligned) behind a
// versioned header with a checksum (XXH3-64) of the rest. load_compiled checks the header, every
// size and offset, the checksum, and every index and range the engine relies on (slots, nodes,
// tracks, files, chains, record spans and their bounds), in one pass bounded by the input's size:
// any byte string gives a clip or an error, never a crash, and allocates no more than a small
// constant times the input. A clip that loads evaluates in Evaluator and Crowd like a compiled
// one. Files are written in the machine's byte order; another order is refused
// (clip_error::kBadEndianness), as is another format version (clip_error::kBadVersion).
namespace clip_error {
// Besides read_error::kTruncated (an array or the header runs past the input),
// read_error::kFileSizeMismatch (the header's size differs from the input's) and
// read_error::kBadSize (an array's size is not a whole number of elements, or disagrees with a
// count), read_error::kTooLarge (load_compiled(path): over ReadOptions::max_input_bytes):
inline constexpr std::string_view kNotCompiledClip = "not-compiled-clip";  // no magic
inline constexpr std::string_view kBadVersion = "bad-version";             // another format version
inline constexpr std::string_view kBadEndianness = "bad-endianness";       // another byte order
inline constexpr std::string_view kBadChecksum = "bad-checksum";           // the checksum differs
inline constexpr std::string_view kBadLayout = "bad-layout";  // arrays not where they belong
inline constexpr std::string_view kBadIndex = "bad-index";  // a slot, node, track, ... out of range
inline constexpr std::string_view kBadSpan = "bad-span";    // a track's records out of its tables
inline constexpr std::string_view kBadValue = "bad-value";  // an enum, flag, bound or order invalid
}  // namespace clip_error

// The compiled-clip file of a clip (format version kCompiledClipVersion).
// 2: level of detail (docs/lod.md); 3: a directory of the arrays present only.
inline constexpr std::uint32_t kCompiledClipVersion = 3;
NIFF2_API std::vector<std::uint8_t> save_compiled(const CompiledClip& clip);
// The clip of a compiled-clip file's bytes, or why not. save_compiled(*load_compiled(b)) == b.
NIFF2_API Result<std::shared_ptr<const CompiledClip>> load_compiled(
    std::span<const std::uint8_t> bytes);
// read_bytes(path, options), then load_compiled on the bytes.
NIFF2_API Result<std::shared_ptr<const CompiledClip>> load_compiled(
    const std::filesystem::path& path, const ReadOptions& options = {});

// How world matrices are laid out in the caller's span (EvaluatorOptions::world_layout,
// CrowdOptions::world_layout).
//   kColumnMajor4x4  16 floats a node: world[node * 16 + col * 4 + row], like
//                    reference::NodePose::world.
//   kRowMajor3x4     12 floats a node: world[node * 12 + row * 4 + col], the first three rows of
//                    the same matrix (the fourth is always 0 0 0 1), bit for bit: the layout GPU
//                    skinning palettes read, a quarter fewer bytes written.
enum class WorldLayout : std::uint8_t { kColumnMajor4x4, kRowMajor3x4 };
constexpr std::size_t world_floats_per_node(WorldLayout layout) {
  return layout == WorldLayout::kRowMajor3x4 ? 12 : 16;
}

// Options of an Evaluator: which implementation runs it and how it lays out its matrices.
struct NIFF2_API EvaluatorOptions {
  // "scalar", "sse2", "avx2" or "avx512" to run one implementation (tests, benchmarks); empty:
  // the process-wide choice (niff2::active_isa_name(), NIFF2_FORCE_ISA). An ISA this CPU cannot
  // run throws std::invalid_argument.
  std::string isa;
  // The layout of the world matrices written (world_floats() follows it).
  WorldLayout world_layout = WorldLayout::kColumnMajor4x4;
  // A skinning palette instead of world matrices: with a rest frame r, every matrix written is
  //   P(t) = W(t) · W(r)⁻¹
  // for each node, W(r) being the node's world matrix in the instance's own clip at frame r
  // (clamped playback, every file at r). W(r)⁻¹ is computed once per distinct clip, when the
  // Evaluator is made or the clip first comes to a Crowd (Crowd::add): the engine evaluates W(r),
  // inverts it in double and rounds it to float. P is affine like W (its fourth row 0 0 0 1),
  // laid out as world_layout says, written with the same stores; bitwise identical on every ISA;
  // within §7's tolerance of the reference's W(t) · W(r)⁻¹ where W(r) is well conditioned. A
  // W(r) with no inverse (a zero scale at r, or columns within 1e-6 of linear dependence:
  // |det| <= 1e-6·|c0||c1||c2|) or a non-finite r throws std::invalid_argument naming the node
  // (by its index in Scene::nodes()). docs/fast-engine.md, "Skinning palettes".
  std::optional<double> palette_rest_frame = std::nullopt;
};

// Options of a Crowd: which implementation runs it, and how it spreads, stores and reads.
struct NIFF2_API CrowdOptions {
  std::string isa;  // as EvaluatorOptions::isa
  // Crowd::advance: the most TBB worker threads to use (0: TBB's default).
  int max_threads = 0;
  // How world matrices are written. Streaming (non-temporal) stores bypass the caches: a big
  // crowd's matrices then do not evict the clip data the next instances need, and the memory
  // bus carries each matrix once instead of twice (no read for ownership). They need a 64-byte
  // aligned world span (otherwise ordinary stores are used). kAuto streams when the crowd's
  // matrices exceed 2 MiB (twice a core's L2 on the reference machine).
  enum class WorldStores : std::uint8_t { kAuto, kCached, kStreaming };
  WorldStores world_stores = WorldStores::kAuto;
  // Whether each block of 16 instances keeps its current key segments in a segment cache of its
  // own (docs/data-layout.md, "Segment cache"; up to 160 bytes per track and instance). A step
  // then reads the cache as one contiguous stream and goes to the clips' records only when an
  // instance crosses a key; without it, every step reads each instance's current records.
  // kAuto keeps the cache for the instances of one rig when their distinct clips' records
  // outweigh it (many distinct clips: the records would be read from all over memory), and
  // reads the records when few clips are shared by many instances (they stay in the caches),
  // but for a rig with quantised key records (RecordForm::kQuantisedKeys), whose decoding costs
  // more a step than reading the cache. Results are bitwise the same either way.
  enum class SegmentCache : std::uint8_t { kAuto, kOn, kOff };
  SegmentCache segment_cache = SegmentCache::kAuto;
  WorldLayout world_layout = WorldLayout::kColumnMajor4x4;  // as EvaluatorOptions::world_layout
  // As EvaluatorOptions::palette_rest_frame: every instance's palette against its own clip's rest
  // pose (one W(r)⁻¹ per distinct clip, shared by the instances that play it).
  std::optional<double> palette_rest_frame = std::nullopt;

  // A crowd's options also choose an Evaluator's implementation, layout and palette (the rest
  // does not concern it).
  operator EvaluatorOptions() const {  // NOLINT: implicit by design
    return {isa, world_layout, palette_rest_frame};
  }
};

// The one options struct of both classes before they were told apart; code written with it
// keeps compiling: it is a CrowdOptions, which an Evaluator takes as its EvaluatorOptions.
using EngineOptions = CrowdOptions;

// Per-thread scratch memory for one evaluation call (block buffers). Make one per thread with
// Crowd::make_scratch(); reuse it for every call on that thread. Movable, not copyable.
class NIFF2_API CrowdScratch {
 public:
  CrowdScratch();
  ~CrowdScratch();
  CrowdScratch(CrowdScratch&&) noexcept;
  CrowdScratch& operator=(CrowdScratch&&) noexcept;
  std::size_t bytes() const;

 private:
  friend struct crowd::ScratchAccess;
  std::unique_ptr<crowd::ScratchData> data_;
};

// One instance, random access: evaluate the clip at any frame, in any order. Keeps segment
// cursors between calls, so nearby frames are cheap and far jumps cost a binary search per track.
class NIFF2_API Evaluator {
 public:
  explicit Evaluator(std::shared_ptr<const CompiledClip> clip, EvaluatorOptions options = {});
  ~Evaluator();
  Evaluator(Evaluator&&) noexcept;
  Evaluator& operator=(Evaluator&&) noexcept;

  std::size_t world_floats() const;  // node_count() * world_floats_per_node(world_layout)
  // The same frame for every file (clamped per channel, §1). world.size() >= world_floats().
  void evaluate(double frame, std::span<float> world);
  // One frame per file (file_frames.size() == file_count()).
  void evaluate(std::span<const double> file_frames, std::span<float> world);
  // Looped playback: each file's frame wrapped into its clip range (§7 wrap_time).
  void evaluate_looped(double frame, std::span<float> world);

 private:
  std::unique_ptr<crowd::EvaluatorData> data_;
};

enum class LoopMode : std::uint8_t {
  kClamp,  // sample the raw time (each channel clamps to its first/last key, §1)
  kLoop,   // wrap into each file's clip range (§7)
};

struct NIFF2_API CrowdInstance {
  std::shared_ptr<const CompiledClip> clip;
  double start = 0;  // playback time at creation, frames
  double speed = 1;  // frames of clip time per frame of dt (negative plays backwards)
  LoopMode loop = LoopMode::kClamp;
};

// The most clips one Crowd instance blends at once (CrowdLayer).
inline constexpr std::size_t kMaxCrowdLayers = 4;

// One clip of an instance that blends several (Crowd::set_layers, Crowd::crossfade;
// docs/blending.md). Every layer of an instance plays the same rig: clips whose Layouts are equal.
// At a node v, layer k weighs W_k = weight · mask[v]; translation and scale are the W-weighted
// means of the layers', the rotation that of the W-weighted sum of their quaternions in one
// hemisphere, before the hierarchy, constraints and IK (which act on the blended values). Weights
// are relative (a sum other than 1 is normalised); where no layer weighs more than 0, layer 0's
// own values. An instance with one layer plays it unblended, whatever its weight.
// An additive layer (any but layer 0) instead adds, at W_k, its difference from its own values
// at reference_frame to the blend of the others: translation W·(t − t°), scale ⊙ 1 + W·(s ⊘ s° −
// 1), rotation ⊗ the fraction W of the rotation from R° to R (docs/blending.md rule 7).
struct NIFF2_API CrowdLayer {
  std::shared_ptr<const CompiledClip> clip;
  double start = 0;  // the layer's playback time now, frames
  double speed = 1;  // frames of clip time per frame of dt
  LoopMode loop = LoopMode::kClamp;
  double weight = 1;        // finite, >= 0
  std::vector<float> mask;  // one weight in [0, 1] a node (Scene::nodes() order); empty: all 1
  bool additive = false;
  // An additive layer's reference: the clip time whose values it adds the difference from
  // (wrapped into each file's clip range when the layer loops, as its time is). Finite.
  double reference_frame = 0;
};

// Many instances. Each advance step moves every instance's time by dt·speed and writes every
// node's world matrix into caller memory at world_offset(instance). Instances whose clips have
// the same structure (the same rig with different keys counts as the same) are evaluated
// together, 16 at a time, whatever clip each of them plays.
class NIFF2_API Crowd {
 public:
  explicit Crowd(CrowdOptions options = {});
  ~Crowd();
  Crowd(Crowd&&) noexcept;
  Crowd& operator=(Crowd&&) noexcept;

  // Adds an instance; returns its index: the lowest removed instance's whose room holds the
  // new instance's matrices (it then takes that world_offset), else the next (0, 1, ...). Not
  // thread-safe; allocates.
  std::size_t add(CrowdInstance instance);
  // Removes an instance: it is no longer evaluated (its matrices are left as they are), its clips
  // are released, and its index, state and world room wait for the next add(). The other
  // instances keep their indices and offsets and play on unchanged. Calls on a removed instance
  // throw std::out_of_range (but removed()).
  void remove(std::size_t instance);
  bool removed(std::size_t instance) const;
  std::size_t size() const;                              // indices in use, removed ones included
  std::size_t world_floats() const;                      // floats of all instances' matrices
  std::size_t world_offset(std::size_t instance) const;  // first float of its matrices
  std::size_t node_count(std::size_t instance) const;
  double time(std::size_t instance) const;       // current (unwrapped) playback time of layer 0
  void seek(std::size_t instance, double time);  // layer 0
  void set_speed(std::size_t instance, double speed);  // layer 0

  // Blending (docs/blending.md). An instance plays 1 to kMaxCrowdLayers layers; add() gives it
  // one. The calls below throw std::out_of_range for an instance or layer that does not exist and
  // std::invalid_argument for a bad value (a weight not finite and >= 0, a mask of the wrong size
  // or outside [0, 1], a clip of another rig than the instance's other layers, an additive layer
  // 0 or crossfade target, a reference_frame not finite).
  //
  // Replaces every layer of the instance (and ends a crossfade). The new clips may be another rig
  // than before (Layouts differ): the instance then moves to that rig's blocks, and when the rig
  // has more nodes its matrices move to new room at the end of the world span (world_offset and
  // world_floats change; the old room is left unwritten). One layer: replaces the instance's clip.
  void set_layers(std::size_t instance, std::span<const CrowdLayer> layers);
  std::size_t layer_count(std::size_t instance) const;
  double time(std::size_t instance, std::size_t layer) const;
  void seek(std::size_t instance, std::size_t layer, double time);
  void set_speed(std::size_t instance, std::size_t layer, double speed);
  double weight(std::size_t instance, std::size_t layer) const;  // w now (crossfades move it)
  void set_weight(std::size_t instance, std::size_t layer, double weight);  // ends a crossfade
  // Adds `to` as a new last layer and moves the weights linearly over `duration` frames of |dt|:
  // each step sets the new layer's weight to f + (1 - f)·a and every other layer's to w0·(1 - a),
  // a = min(1, elapsed / duration), f and w0 the weights when the crossfade began (to.weight is
  // ignored: f = 0). At a = 1 the new layer is left alone as layer 0 with weight 1. A crossfade
  // while another is under way starts from the weights of the moment. An instance with
  // kMaxCrowdLayers layers first drops the one of least weight (the last of them on a tie).
  // duration <= 0: set_layers with `to` alone.
  void crossfade(std::size_t instance, CrowdLayer to, double duration);

  // Level of detail (docs/lod.md). Both kinds leave an instance's results otherwise unchanged:
  // every matrix written is bitwise the one written without them.
  //
  // Distance LOD: with a camera distance d, an instance evaluates only the nodes its rig's LOD
  // links select (niff2::lod_active_nodes of its scene at d: each Obj with obj_lod_link[] keeps
  // LOD child i, the first with d < obj_lod_dist[i], or none when d >= every distance or d is
  // NaN, and drops the others' subtrees but for what active nodes need). The other nodes'
  // matrices are not written: they keep what the span held (the last evaluation that had them,
  // or the caller's). Instances are grouped into blocks by rig and selection at each step, so a
  // changed selection applies at the next step; the first instance of a rig to select a given
  // band builds its reduced schedule here (allocates), advance() and advance_range() never do.
  // Without a distance (the default, or after clear_camera_distance) every node is evaluated.
  // A rig without LOD links evaluates every node at any distance.
  void set_camera_distance(std::size_t instance, double distance);
  void clear_camera_distance(std::size_t instance);
  // Nodes the instance evaluates now (node_count(instance) without a distance).
  std::size_t active_node_count(std::size_t instance) const;
  // Update-rate LOD: the instance is evaluated on one step in `interval` (>= 1; 1, the default:
  // every step; 0 throws std::invalid_argument). Every step still moves its times by dt·speed
  // (and its crossfade); a skipped step writes nothing, so its matrices stay as they were. Phases
  // are staggered: the n-th instance given interval k (n = 0, 1, ... over the crowd's calls with
  // that k) is evaluated at steps s = p, p + k, p + 2k, ... counted from 0 after the call, with
  // p = (n / 16) mod k (whole blocks of 16 consecutive instances together), so that each step
  // evaluates about 1/k of them. A "step" is one advance() or advance_range() call covering the
  // instance.
  void set_update_interval(std::size_t instance, std::uint32_t interval);
  std::uint32_t update_interval(std::size_t instance) const;

  // Every instance, in parallel with TBB. world.size() >= world_floats(). Scratch comes from
  // per-thread storage created on a thread's first call.
  void advance(double dt, std::span<float> world);
  // Instances [begin, end) on the calling thread, with the caller's scratch: no heap allocation
  // when the scratch was made after the last add(). Calls on disjoint ranges may run
  // concurrently (each with its own scratch).
  void advance_range(double dt, std::size_t begin, std::size_t end, std::span<float> world,
                     CrowdScratch& scratch);
  CrowdScratch make_scratch() const;

  // Bytes the crowd holds per instance state (cursors, times) and in total (with the segment
  // caches and, with a palette_rest_frame, each distinct clip's inverse rest matrices).
  std::size_t state_bytes() const;

 private:
  std::unique_ptr<crowd::CrowdData> data_;
};

}  // namespace niff2
