// The compiled clip's internal data (docs/data-layout.md, "Compiled clips").
//
// A clip is two parts:
//  * Layout: the structure. Which node sits in which slot, which tracks feed which input planes
//    of which slots (sections), the rotation kernel runs, the hierarchy schedule (levels of
//    batched nodes and per-node "special" steps), IK chain wiring. Clips whose layouts compare
//    equal (the same rig with different keys) are evaluated together in one block, lane by lane.
//  * Key data: per track class an AoS table of segment records, per track its first and last
//    record, and the numbers that are not structure (clip ranges, IK bone lengths).
//
// Evaluation of a block of kBlockLanes instances (engine/crowd/) works on planes indexed
// [plane][slot][lane]: inputs (kInputPlanes) and rotations (9) plane-major, node states
// slot-major ([slot][state][lane]) so that a parent's whole state is one contiguous chunk.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <utility>
#include <vector>

#include "compile/clip_arena.hpp"
#include "kernels/huge_pages.hpp"
#include "kernels/kernels.hpp"
#include "niff2/engine.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"
#include "reference/rule_bodies.hpp"

namespace niff2::compiler {

// Every array of a clip: from the heap (the record tables from the huge-page pool) when compile()
// builds it, carved out of one arena when load_compiled() reads it (compile/clip_arena.hpp).
template <class T>
using ClipVector = std::vector<T, ClipAllocator<T>>;
using RecordFloats = std::vector<float, ClipAllocator<float, ClipUpstream::kHugePages>>;

// Instances evaluated together; also the lane count of every block plane.
inline constexpr std::uint32_t kBlockLanes = 16;
// Slots are padded to a multiple of this (whole 16x16 transpose tiles).
inline constexpr std::uint32_t kSlotPadding = 16;

// ---- tracks ------------------------------------------------------------------------------------

// A track is one stream of key segments over one time axis with m values per key: one channel,
// or several channels whose keys fall on the same frames merged into one (RotateX/Y/Z into an
// Euler triple; Translation, rotation and scale into one 6- or 9-component track), so that one
// cursor and one segment check serve them all.
//
// Records are AoS, one per key, class_stride floats, 64-byte aligned tables:
//   cubic classes [lo, hi, k, c0[m], c1[m], c2[m], c3[m]]   hold class [lo, hi, k, c0[m]]
//   key classes   [p[m], v[m]], their bounds [lo, hi, k, w] once a record group (TrackTable)
// The record is the segment valid for lo <= t < hi (lo = -kBigTime on a track's first record,
// hi = +kBigTime on its last), k is its start key and value = c0 + u(c1 + u(c2 + u c3)) with
// u = max(t - k, 0): t before the first key gives the first key's value (§1), and the last
// record is the constant last value. The strides of the small cubic classes are padded so that
// a record never straddles a cache line (scalar 32 bytes, vec3 64 bytes); the key classes are
// not padded (their point is memory).
//
// A key class (CompileOptions::records = RecordForm::kKeys) stores a HERMITE track's keys
// themselves: key i's values p and differentials v, and the cubic of segment i is built from
// record i and record i + 1 (the next record of the track, span step floats on) and the bounds
// of record i, w = 1 / (k_{i+1} - k_i) among them (0 on the last record), when it is read
// (key_cubic in crowd/crowd_bodies.hpp): under half the floats of a cubic record, since
// neighbouring segments share their keys and the tracks of a record group their bounds.
enum class TrackClass : std::uint8_t {
  kScalar = 0,      // RotateX / RotateY / RotateZ                                   m = 1
  kVec3 = 1,        // Translation, UniqueScale, ClassicalScale, merged Euler angles  m = 3
  kAxis = 2,        // RotateAxis axis xyz + angle (+ key i's axis = c0 of 0..2)     m = 4
  kVec6 = 3,        // OrientationXY X, Y; merged Translation + Euler                m = 6
  kVec9 = 4,        // merged Translation + Euler + scale; NIFF 1.0 KEY              m = 9
  kHold9 = 5,       // NIFF 1.0 STATIC / FULL (constant segments)                    m = 9
  kScalarKeys = 6,  // the key form of kScalar, kVec3, kVec6 and kVec9
  kVec3Keys = 7,
  kVec6Keys = 8,
  kVec9Keys = 9,
  kVec3QuantisedKeys = 10,  // kVec3Keys .. kVec9Keys quantised (RecordForm::kQuantisedKeys;
  kVec6QuantisedKeys = 11,  // a scalar key would take its 8 bytes either way)
  kVec9QuantisedKeys = 12,
};
inline constexpr int kTrackClassCount = 13;
inline constexpr float kBigTime = 3e38f;  // beyond every sample time (sample_time clamps to 1e30)
inline constexpr int kRecordLo = 0, kRecordHi = 1, kRecordKey = 2, kRecordCoef = 3;
// Key classes: a record group's bounds of record i, TrackTable::key_bounds[(times + i) · 4 + f],
// f = kRecordLo, kRecordHi, kRecordKey or kKeyInvSpan (w). The record writer writes a key record
// with its bounds in front, [lo, hi, k, w, p[m], v[m]] (written_stride); group_records moves the
// bounds out.
inline constexpr int kKeyInvSpan = 3, kKeyBoundFields = 4, kKeyValues = 4;

constexpr int class_components(TrackClass c) {
  constexpr int m[kTrackClassCount] = {1, 3, 4, 6, 9, 9, 1, 3, 6, 9, 3, 6, 9};
  return m[static_cast<int>(c)];
}
constexpr bool class_keys(TrackClass c) {  // exact or quantised key records
  return c >= TrackClass::kScalarKeys;
}
constexpr bool class_quantised(TrackClass c) {
  return c >= TrackClass::kVec3QuantisedKeys;
}
// Every class but the hold class is a cubic in u: stored (cubic classes) or built (key classes).
constexpr bool class_cubic(TrackClass c) {
  return c != TrackClass::kHold9;
}
constexpr int class_stride(TrackClass c) {  // floats per record
  constexpr int stride[kTrackClassCount] = {8, 16, 20, 28, 39, 12, 2, 6, 12, 18, 4, 8, 12};
  return stride[static_cast<int>(c)];
}
// Floats per record as the record writer writes it: a key record's bounds in front.
constexpr int written_stride(TrackClass c) {
  return class_keys(c) ? kKeyBoundFields + class_stride(c) : class_stride(c);
}
// The key class of a cubic class, or the class itself when it has none (kAxis: its records hold
// key i's axis for §8.4; kHold9; the key classes).
constexpr TrackClass key_class(TrackClass c) {
  switch (c) {
    case TrackClass::kScalar:
      return TrackClass::kScalarKeys;
    case TrackClass::kVec3:
      return TrackClass::kVec3Keys;
    case TrackClass::kVec6:
      return TrackClass::kVec6Keys;
    case TrackClass::kVec9:
      return TrackClass::kVec9Keys;
    default:
      return c;
  }
}
// The quantised class of a key class, or the class itself when it has none (kScalarKeys).
constexpr TrackClass quantised_class(TrackClass key) {
  switch (key) {
    case TrackClass::kVec3Keys:
      return TrackClass::kVec3QuantisedKeys;
    case TrackClass::kVec6Keys:
      return TrackClass::kVec6QuantisedKeys;
    case TrackClass::kVec9Keys:
      return TrackClass::kVec9QuantisedKeys;
    default:
      return key;
  }
}
static_assert(class_stride(TrackClass::kScalar) >= kRecordCoef + 4 * 1);
static_assert(class_stride(TrackClass::kVec3) >= kRecordCoef + 4 * 3);
static_assert(class_stride(TrackClass::kAxis) >= kRecordCoef + 4 * 4);
static_assert(class_stride(TrackClass::kVec6) >= kRecordCoef + 4 * 6);
static_assert(class_stride(TrackClass::kVec9) >= kRecordCoef + 4 * 9);
static_assert(class_stride(TrackClass::kHold9) >= kRecordCoef + 9);
static_assert(class_stride(TrackClass::kScalarKeys) == 2 * 1);
static_assert(class_stride(TrackClass::kVec3Keys) == 2 * 3);
static_assert(class_stride(TrackClass::kVec6Keys) == 2 * 6);
static_assert(class_stride(TrackClass::kVec9Keys) == 2 * 9);
static_assert(quantised_class(TrackClass::kScalarKeys) == TrackClass::kScalarKeys);

// Quantised key records (RecordForm::kQuantisedKeys): key i's value of component q is a 24-bit
// grid index, its differential a signed 16-bit one, on the track's own grid per component,
// quant = [base[m], step[m], dstep[m]] (TrackTable::quant):
//   p = base[q] + step[q] · float(lo16[q] | hi8[q] << 16),   v = dstep[q] · float(d16[q])
// in float, in that order, on every ISA (compile writes the same floats into the scene it checks,
// compiler/quantise.hpp). A record is its bytes [lo16[m] u16][d16[m] i16][hi8[m] u8], zero-padded
// to whole floats: 5m bytes and the padding (16, 32, 48 for m = 3, 6, 9) where an exact key
// record has 8m.
// The byte offsets of component q's fields in a record of m components: lo16 at 2q, d16 at
// 2m + 2q, hi8 at 4m + q (spelled out where they are used: the kernels' helpers must be templates).
inline constexpr int kQuantBits = 24, kQuantDiffBits = 16;
static_assert(class_stride(TrackClass::kVec3QuantisedKeys) * 4 >= 5 * 3);
static_assert(class_stride(TrackClass::kVec6QuantisedKeys) * 4 >= 5 * 6);
static_assert(class_stride(TrackClass::kVec9QuantisedKeys) * 4 >= 5 * 9);

// ---- planes ------------------------------------------------------------------------------------

// Input planes of a slot (what the tracks produce). A lane's inputs of one slot are one 16-float
// row in this order, so that every track writes one contiguous run of it (a merged
// Translation + Euler + scale track writes 0..8 in one store).
enum InputPlane : std::uint8_t {
  kPlaneT = 0,      // translation x y z
  kPlaneEuler = 3,  // Euler angles about X, Y, Z
  kPlaneScale = 6,  // UniqueScale (kHasUniqueScale) or ClassicalScale (kHasClassicalScale)
  kPlaneAux = 9,    // RotateAxis: axis xyz, angle, key i's axis xyz (9..15) |
                    // OrientationXY: X xyz, Y xyz (9..14)
};
inline constexpr int kInputPlanes = 16;
inline constexpr int kRotationPlanes = 9;  // R, column-major

// Node state (SEMANTICS §3), indices into a slot's state chunk.
enum StateIndex : std::uint8_t {
  kStateP = 0,       // p (3)
  kStateQ = 3,       // Q (9, column-major)
  kStateL = 12,      // L (9)
  kStateSigma = 21,  // σ (3)
  kStateKappa = 24,  // κ (3)
};
inline constexpr int kStateFloats = 27;

// Local-transform flags of a slot: which inputs it has (the others take their defaults).
enum LocalFlags : std::uint8_t {
  kHasTranslation = 1,     // translation planes written (else t = 0)
  kHasRotation = 2,        // rotation planes written (else R = I)
  kHasUniqueScale = 4,     // unique scale in the scale planes (else 1)
  kHasClassicalScale = 8,  // classical scale in the scale planes (else 1)
};

// Hierarchy flags of a batched node (BatchedNode::flags, above the LocalFlags bits).
enum StateFlags : std::uint8_t {
  kLinearIsQ = 16,        // L = Q for this node (no classical scale on its path): L not stored
  kParentLinearIsQ = 32,  // the same for its parent: read Q_p for L_p
  kStateUnread = 64,      // no node reads this node's state (a leaf, no constraint or IK link)
};

// A run of consecutive tracks of one class feeding consecutive slots: track track_begin + i
// writes its component j to input plane plane + j of slot slot_begin + i (and a RotateAxis track
// its key-i axis to kPlaneAux + 4..6).
struct Section {
  TrackClass cls = TrackClass::kVec3;
  std::uint8_t plane = 0;
  std::uint16_t file = 0;  // time axis
  std::uint32_t track_begin = 0;
  std::uint32_t count = 0;
  std::uint32_t slot_begin = 0;
  friend bool operator==(const Section&, const Section&) = default;
};

enum class RotationKind : std::uint8_t { kNone, kEuler, kAxis, kOxy };

// Slots [slot_begin, slot_begin + count) get R from one kernel call.
struct RotationRun {
  RotationKind kind = RotationKind::kEuler;
  std::uint8_t euler_order = 0;  // kernels::EulerOrder
  std::uint32_t slot_begin = 0;
  std::uint32_t count = 0;
  friend bool operator==(const RotationRun&, const RotationRun&) = default;
};

// A plain hierarchy step (§3 without constraints), batched over the block's lanes.
struct BatchedNode {
  std::uint32_t node = 0;
  std::uint32_t slot = 0;
  std::uint32_t parent_slot = 0;  // the root slot (Layout::root_slot()) for the scene root
  std::uint8_t flags = 0;         // LocalFlags | StateFlags
  friend bool operator==(const BatchedNode&, const BatchedNode&) = default;
};

inline constexpr std::int32_t kNoSlot = -1;

struct SpecialNode {
  // kOrdinary: constraints and/or billboard (evaluate.cpp ordinary()); kJoint0 solves the chain;
  // kParentFrame takes the parent's state, kRootFrame the scene root's.
  IkMode kind = IkMode::kOrdinary;
  std::uint8_t flags = 0;  // LocalFlags
  bool billboard = false;
  std::uint32_t node = 0;
  std::uint32_t slot = 0;
  std::uint32_t parent_slot = 0;
  std::array<std::int32_t, kConstraintCount> target{};  // active targets' slots, else kNoSlot
  std::int32_t lookat_slot = kNoSlot;                   // billboard links
  std::int32_t upper_slot = kNoSlot;
  std::uint32_t chain = 0;  // kJoint0 / kJoint1 / kEffector
  friend bool operator==(const SpecialNode&, const SpecialNode&) = default;
};

using reference::PlaneSource;  // the IK rule's own (reference/rule_bodies.hpp)

struct ChainLayout {
  std::uint32_t root_slot = 0;  // the ChainRoot's slot
  std::int32_t joint0_slot = kNoSlot;
  std::int32_t joint1_slot = kNoSlot;  // kNoSlot: one-joint chain
  std::int32_t effector_slot = kNoSlot;
  std::uint8_t effector_flags = 0;   // LocalFlags of the effector (kHasTranslation: its own goal)
  std::int32_t goal_slot = kNoSlot;  // the Effector's active PositionConstraint target
  PlaneSource plane = PlaneSource::kRootZ;
  std::int32_t plane_slot = kNoSlot;
  bool joint0_scaled = false;  // s0 from Joint0's UniqueScale planes (else 1)
  bool joint1_scaled = false;
  friend bool operator==(const ChainLayout&, const ChainLayout&) = default;
};

// One Kahn level: its batched nodes (one SIMD pass), then its special nodes.
struct Level {
  std::uint32_t batched_begin = 0, batched_end = 0;
  std::uint32_t special_begin = 0, special_end = 0;
  friend bool operator==(const Level&, const Level&) = default;
};

// Level of detail (docs/lod.md, niff2::lod_active_nodes): the camera distances at which the set
// of evaluated nodes changes, and each band's set. Band j holds the distances d with
// bounds[j - 1] <= d < bounds[j] (band 0: d < bounds[0]; the last band: d >= bounds.back(), and
// NaN). Consecutive bands with the same set are merged. Empty (one band, every node) for a scene
// without LOD links. Structure: clips whose tables differ are different rigs.
struct LodTable {
  ClipVector<double> bounds;        // ascending
  ClipVector<std::uint8_t> active;  // band-major: active[band · node_count + node], 1: evaluated
  ClipVector<std::uint8_t> full;    // per band: every node active (the band is the whole rig)
  std::size_t band_count() const { return bounds.size() + 1; }
  std::size_t band(double distance) const;  // NaN: the last band
  friend bool operator==(const LodTable&, const LodTable&) = default;
};

struct Layout {
  std::uint32_t node_count = 0;
  std::uint32_t slot_count = 0;    // slots in use (one per node)
  std::uint32_t padded_slots = 0;  // slot_count rounded up to kSlotPadding (at least one tile)
  std::uint32_t file_count = 0;
  std::array<std::uint32_t, kTrackClassCount> track_count{};
  ClipVector<Section> sections;
  ClipVector<RotationRun> rotations;
  ClipVector<BatchedNode> batched;
  ClipVector<SpecialNode> special;
  ClipVector<ChainLayout> chains;
  ClipVector<Level> levels;
  // Per slot (and the root slot): L equals Q, so only Q is stored (StateFlags). No classical
  // scale, no ClassicalScaleConstraint on the node's path.
  ClipVector<std::uint8_t> slot_linear_is_q;
  // Some node reads κ (an active ClassicalScaleConstraint); otherwise κ is not kept at all.
  bool needs_kappa = false;
  LodTable lod;  // camera-distance bands (compile/lod_layout.hpp)

  std::uint32_t root_slot() const { return padded_slots; }  // identity state, never written
  std::uint32_t total_tracks() const {
    std::uint32_t n = 0;
    for (std::uint32_t c : track_count) n += c;
    return n;
  }
  std::size_t bytes() const;
  friend bool operator==(const Layout&, const Layout&) = default;
};

// Numbers of an IK chain (SEMANTICS §6) that are data, not structure.
struct ChainParams {
  float length0 = 0;  // joint_length of Joint0, Joint1 (0 for a one-joint chain)
  float length1 = 0;
  std::array<float, 3> resplane{0, 0, 1};
  bool bend_down = false;
};

// Tracks and cursors address records by float offset (record index · class_stride), so the
// kernels gather field f of a lane's record at offset + f without a multiply; a key class's
// cursor is its record index i, which also finds the bounds (TrackTable::key_bounds).
// Record tables end with kRecordPadding zero floats: the kernels load whole vectors of
// coefficients and may read past a table's last record.
inline constexpr std::size_t kRecordPadding = 16;

// Where a track's records are. Consecutive tracks of a class whose records have the same bounds
// (the same key frames: a rig keyed on common frames) form one *record group*, whose records are
// interleaved in playback order, [record i][track of the group], and share one `start` run:
//   record i of the track is at first + i · step, valid from start[times + i].
// A step that crosses a key then reads the group's next records as one contiguous run, and a
// jump searches one short array that every track of the group shares (it stays in L1 from the
// first track's search to the last). A track alone in its group has step = class_stride.
struct TrackSpan {
  std::int32_t first = 0;  // offset of record 0
  std::int32_t step = 0;   // floats from record i to record i + 1: stride × the group's tracks
  std::int32_t times = 0;  // index into TrackTable::start of record 0's lo
  std::int32_t count = 0;  // records (at least 1: they cover all time)
  friend bool operator==(const TrackSpan&, const TrackSpan&) = default;
};

struct TrackTable {
  // AoS, class_stride floats a record, then the padding; on huge pages (kernels/huge_pages.hpp):
  // a crowd of distinct clips reads them scattered over the whole pool.
  RecordFloats records;
  ClipVector<TrackSpan> spans;  // per track
  // Per record group: its records' lo, in order, for the binary search of a jump (2 cache lines
  // for 32 keys where the records themselves would be 5 to 32).
  ClipVector<float> start;
  // Key classes, per record group: record i's [lo, hi, k, w] at (times + i) · kKeyBoundFields,
  // shared by the group's tracks (a rig keyed on common frames stores them once a clip).
  ClipVector<float> key_bounds;
  // Quantised key classes, per track (parallel to spans): its grids [base[m], step[m], dstep[m]].
  ClipVector<float> quant;
};

struct ClipData {
  std::shared_ptr<const Layout> layout;
  std::array<TrackTable, kTrackClassCount> tracks;
  ClipVector<ClipRange> ranges;  // per file
  ClipVector<ChainParams> chains;
  ClipStats stats;

  // A ClipData in `arena` (load_compiled: the arena of its arrays, which it keeps a reference
  // to), or on the heap without one (compile() makes them with new).
  static ClipData* make(ClipArena* arena);
  // `delete` (CompiledClip's unique_ptr): the destructor, then the heap's memory freed or the
  // arena's reference dropped.
  static void operator delete(ClipData* p, std::destroying_delete_t) noexcept;

 private:
  // Where this object itself lives: never copied or moved with its arrays (a copy's arrays and
  // the copy are the heap's).
  struct Home {
    ClipArena* arena = nullptr;
    Home() = default;
    Home(const Home&) noexcept {}
    Home& operator=(const Home&) noexcept { return *this; }
  };
  Home home_;
};

// A CompiledClip's data, which the public class keeps private: the engine reads it from here.
struct ClipAccess {
  static const ClipData& data(const CompiledClip& clip) { return *clip.data_; }
  // A clip of data that is already whole (load_compiled: checked by compile/clip_file.cpp), with
  // its shared_ptr's control block in `arena` when there is one (then the heap).
  static std::shared_ptr<const CompiledClip> make(std::unique_ptr<ClipData> data,
                                                  ClipArena* arena = nullptr) {
    struct Made : CompiledClip {
      explicit Made(std::unique_ptr<ClipData> d) : CompiledClip(std::move(d)) {}
    };
    return std::allocate_shared<Made>(ClipAllocator<Made>(arena), std::move(data));
  }
};

}  // namespace niff2::compiler
