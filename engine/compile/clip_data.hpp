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
#include <vector>

#include <xsimd/memory/xsimd_aligned_allocator.hpp>

#include "niff2/engine.hpp"
#include "niff2/reference.hpp"

namespace niff2::engine {

using FloatBuffer = std::vector<float, xsimd::aligned_allocator<float, 64>>;

// Instances evaluated together; also the lane count of every block plane.
inline constexpr std::uint32_t kBlockLanes = 16;
// Slots are padded to a multiple of this (whole 16x16 transpose tiles).
inline constexpr std::uint32_t kSlotPadding = 16;

// ---- tracks ------------------------------------------------------------------------------------

// A track is one stream of key segments over one time axis with `components` values per key.
// Records are AoS: cubic classes [k, c0[m], c1[m], c2[m], c3[m]], hold classes [k, c0[m]], where
// k is the segment's start key and value = c0 + u(c1 + u(c2 + u c3)), u = max(t - k, 0).
enum class TrackClass : std::uint8_t {
  kAngle = 0,      // RotateX / RotateY / RotateZ                       m = 1
  kVec3 = 1,       // Translation, UniqueScale, ClassicalScale          m = 3
  kAxis = 2,       // RotateAxis axis xyz + angle (+ key-i axis = c0)   m = 4
  kOxy = 3,        // OrientationXY X xyz, Y xyz                        m = 6
  kNiff1Key = 4,   // NIFF 1.0 KEY: translate, rotate, scale            m = 9
  kNiff1Hold = 5,  // NIFF 1.0 STATIC / FULL (constant segments)        m = 9
};
inline constexpr int kTrackClassCount = 6;

constexpr int class_components(TrackClass c) {
  constexpr int m[kTrackClassCount] = {1, 3, 4, 6, 9, 9};
  return m[static_cast<int>(c)];
}
constexpr bool class_cubic(TrackClass c) {
  return c != TrackClass::kNiff1Hold;
}
constexpr int class_stride(TrackClass c) {  // floats per record
  return class_cubic(c) ? 1 + 4 * class_components(c) : 1 + class_components(c);
}

// ---- planes ------------------------------------------------------------------------------------

// Input planes of a slot (what the tracks produce).
enum InputPlane : std::uint8_t {
  kPlaneT = 0,    // translation x y z
  kPlaneU = 3,    // unique scale
  kPlaneC = 6,    // classical scale
  kPlaneRot = 9,  // rotation inputs: Euler angles (3) | axis xyz, angle, key-i axis xyz (7) |
                  // OrientationXY X xyz, Y xyz (6)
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
  kHasT = 1,  // translation planes written (else t = 0)
  kHasR = 2,  // rotation planes written (else R = I)
  kHasU = 4,  // unique scale (else 1)
  kHasC = 8,  // classical scale (else 1)
};

// A run of consecutive tracks of one class feeding consecutive slots: track track_begin + i
// writes component j to input plane plane[j] of slot slot_begin + i.
struct Section {
  TrackClass cls = TrackClass::kVec3;
  std::uint16_t file = 0;  // time axis
  std::uint32_t track_begin = 0;
  std::uint32_t count = 0;
  std::uint32_t slot_begin = 0;
  std::array<std::uint8_t, 9> plane{};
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
  std::uint8_t flags = 0;         // LocalFlags
  friend bool operator==(const BatchedNode&, const BatchedNode&) = default;
};

enum class SpecialKind : std::uint8_t {
  kOrdinary,  // constraints and/or billboard (evaluate.cpp ordinary())
  kJoint0,    // solves the chain
  kJoint1,
  kEffector,
  kParentFrame,  // broken chain: the parent's state
  kRootFrame,    // no chain: the scene root's state
};

inline constexpr std::int32_t kNoSlot = -1;

struct SpecialNode {
  SpecialKind kind = SpecialKind::kOrdinary;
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

enum class PlaneSource : std::uint8_t { kRootZ, kUpVector, kPreferredAxis };

struct ChainLayout {
  std::uint32_t root_slot = 0;  // the ChainRoot's slot
  std::int32_t joint0_slot = kNoSlot;
  std::int32_t joint1_slot = kNoSlot;  // kNoSlot: one-joint chain
  std::int32_t effector_slot = kNoSlot;
  std::uint8_t effector_flags = 0;   // LocalFlags of the effector (kHasT: its own goal)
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

struct Layout {
  std::uint32_t node_count = 0;
  std::uint32_t slot_count = 0;    // slots in use (one per node)
  std::uint32_t padded_slots = 0;  // slot_count rounded up to kSlotPadding (at least one tile)
  std::uint32_t file_count = 0;
  std::array<std::uint32_t, kTrackClassCount> track_count{};
  std::uint16_t used_input_planes = 0;  // bit q: some section writes input plane q
  std::vector<Section> sections;
  std::vector<RotationRun> rotations;
  std::vector<BatchedNode> batched;
  std::vector<SpecialNode> special;
  std::vector<ChainLayout> chains;
  std::vector<Level> levels;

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
// kernels gather field f of a lane's record at offset + f without a multiply.
struct TrackTable {
  FloatBuffer records;              // AoS, class_stride floats a record, plus one pad record
  std::vector<std::int32_t> first;  // per track: offset of its first record
  std::vector<std::int32_t> last;   // per track: offset of its last record
};

struct ClipData {
  std::shared_ptr<const Layout> layout;
  std::array<TrackTable, kTrackClassCount> tracks;
  std::vector<ClipRange> ranges;  // per file
  std::vector<ChainParams> chains;
  ClipStats stats;
};

}  // namespace niff2::engine
