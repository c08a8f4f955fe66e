// The per-node rules of SEMANTICS.md as pure double-precision functions: sampling (§1),
// channels to a local transform (§2, §2.1), aim frames (§4.2) and the two-bone IK solve (§6).
// The reference evaluator (evaluate.cpp) walks the Scene's schedule and calls these; they know
// nothing about graphs. Written to be read side by side with SEMANTICS.md.
//
// Not a public header, but the few declarations marked NIFF2_API are exported from a shared
// libniff2_engine.so for the in-tree libraries above the runtime: niff2::import (import/) and
// the tool's curve plots (tools/niff2/plot.cpp) sample channels with them.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "niff2/export.hpp"
#include "niff2/file.hpp"
#include "reference/rule_bodies.hpp"

namespace niff2::reference {

using Vec3 = std::array<double, 3>;
// 3x3 matrix, column-major: m[col * 3 + row]. Columns are the images of x̂, ŷ, ẑ.
struct Mat3 {
  std::array<double, 9> m{1, 0, 0, 0, 1, 0, 0, 0, 1};
  double operator()(int row, int col) const { return m[col * 3 + row]; }
  double& operator()(int row, int col) { return m[col * 3 + row]; }
  Vec3 column(int col) const { return {m[col * 3], m[col * 3 + 1], m[col * 3 + 2]}; }
  static Mat3 from_columns(const Vec3& x, const Vec3& y, const Vec3& z);
  static Mat3 identity() { return {}; }
  static Mat3 diagonal(const Vec3& d);
  Mat3 transposed() const;
};

Vec3 operator+(const Vec3& a, const Vec3& b);
Vec3 operator-(const Vec3& a, const Vec3& b);
Vec3 operator*(double s, const Vec3& a);
Vec3 operator*(const Mat3& m, const Vec3& v);
Mat3 operator*(const Mat3& a, const Mat3& b);
double dot(const Vec3& a, const Vec3& b);
Vec3 cross(const Vec3& a, const Vec3& b);
double length(const Vec3& a);
Vec3 hadamard(const Vec3& a, const Vec3& b);  // component-wise product ⊙

inline constexpr double kEpsilon = 1e-6;  // ε of SEMANTICS.md

// Helpers shared by the rules below.
// The unit axis x̂ (0), ŷ (1) or ẑ (2).
Vec3 unit_axis(int i);
// GS(v, a) = n(v − (v·a)a) for a unit a, or nullopt when the residual |v − (v·a)a| is shorter
// than min_residual (strictly less; an exactly zero residual is always nullopt).
std::optional<Vec3> gram_schmidt(const Vec3& v, const Vec3& a, double min_residual);
// The world axis among x̂, ŷ, ẑ with the smallest |e·a|, the first of them on a tie.
Vec3 least_aligned_axis(const Vec3& a);

// ---- §1 sampling ---------------------------------------------------------------------------

// True when keys strictly increase (§1). An empty array counts as increasing.
template <std::size_t N>
NIFF2_API bool keys_increasing(const std::vector<Key<N>>& keys);

// Sample a key array at frame t per §1 and §8.1–8.3. Returns nullopt when the array is empty or
// its keys do not strictly increase (the channel is then absent).
template <std::size_t N>
NIFF2_API std::optional<std::array<double, N>> sample_keys(const std::vector<Key<N>>& keys,
                                                           double t);
// The same on keys already known to be non-empty and strictly increasing (a channel that
// local_sources found present), without scanning them again.
template <std::size_t N>
std::array<double, N> sample_increasing_keys(const std::vector<Key<N>>& keys, double t);

// The index of the key whose value a clamped sample returns, or of the segment start (§8.4).
template <std::size_t N>
std::size_t segment_index(const std::vector<Key<N>>& keys, double t);

// ---- §2 rotations --------------------------------------------------------------------------

Mat3 rotation_x(double angle);
Mat3 rotation_y(double angle);
Mat3 rotation_z(double angle);
// R = R_rank3 · R_rank2 · R_rank1 for Euler angles (x, y, z); an invalid order means XYZ.
NIFF2_API Mat3 euler_rotation(const Vec3& angles, u32 order);
// RotateAxis channel at t (§2, §8.4). Requires a non-empty, increasing array.
Mat3 rotate_axis_rotation(const std::vector<RotateAxisKey>& keys, double t);
// OrientationXY channel at t (§2). Requires a non-empty, increasing array.
NIFF2_API Mat3 orientation_xy_rotation(const std::vector<OrientationXYKey>& keys, double t);

// ---- §2 / §2.1 channels → local transform -------------------------------------------------

enum class LocalPath {
  kIdentity,   // no AnimGroup
  kChannels,   // NIFF2 keyed channels (some bit 0..7 set)
  kNiff1,      // NIFF 1.0 STATIC / FULL / KEY records (or anim_num = 0: identity)
  kBillboard,  // NIFF 1.0 BILLBOARD_OBJ: rotation is an aim frame the caller builds (§8.6)
};

// The channel that feeds the rotation after §2 precedence: RotateAxis > OrientationXY >
// RotateX/Y/Z (kEuler: any of the three; an absent axis is angle 0).
enum class RotationSource : std::uint8_t { kNone, kEuler, kRotateAxis, kOrientationXY };
// The channel that feeds the scale after §2 precedence: UniqueScale > ClassicalScale.
enum class ScaleSource : std::uint8_t { kNone, kUnique, kClassical };
// The NIFF 1.0 records that feed t, R (Euler angles by rot_order) and the classical scale.
enum class Niff1Source : std::uint8_t {
  kNone,    // identity: anim_num = 0, a bad-anim-record (§8.7) or non-increasing KEY keys (§8.1)
  kStatic,  // record 0
  kFull,    // record clamp(floor(t), 0, anim_num − 1)
  kKey,     // KEY records, interpolated (§2.1)
};

// Which inputs feed a node's local transform (§2, §2.1): the one statement of presence (bit set,
// keys present, keys strictly increasing: §2, §8.1), precedence and the NIFF 1.0 path choice.
// The reference samples it, the compiler compiles it, the Scene queries it. A part whose source
// is kNone (or false) takes its default: t = 0, R = I, scale 1.
struct LocalSources {
  LocalPath path = LocalPath::kIdentity;
  // kChannels:
  bool translation = false;
  RotationSource rotation = RotationSource::kNone;
  std::array<bool, 3> euler_axes{};  // kEuler: RotateX, RotateY, RotateZ present
  ScaleSource scale = ScaleSource::kNone;
  // kNiff1:
  Niff1Source niff1 = Niff1Source::kNone;

  // Whether channel c feeds the transform (always false off the channel path).
  bool uses(Channel c) const;
};

// The choice for a node's AnimGroup (nullptr: identity).
LocalSources local_sources(const AnimGroup* group);

struct LocalTransform {
  Vec3 t{0, 0, 0};
  Mat3 R;  // rotation from the node's own channels: R_loc of §4.2
  Vec3 u{1, 1, 1};
  Vec3 c{1, 1, 1};
  LocalPath path = LocalPath::kIdentity;
  // Which channels actually contributed (after §2 precedence, count-mismatch and
  // non-increasing rules). Indexed by Channel.
  std::array<bool, kChannelCount> channel_used{};
  // Billboard links (kBillboard only).
  u32 lookat_obj = kNone;
  u32 upper_obj = kNone;
};

// The node's local transform at frame t from its AnimGroup (nullptr: identity).
LocalTransform sample_local(const AnimGroup* group, double t);

// ---- layer blending (docs/blending.md) ------------------------------------------------------

using Quat = std::array<double, 4>;  // w, x, y, z
// A unit quaternion of the rotation matrix r (Shepperd's method; its sign is either).
Quat quaternion_of(const Mat3& r);
// The rotation of q / |q| (q not zero).
Mat3 rotation_of(const Quat& q);
// One layer's local values at a node and its weight there, W = w · m(node).
struct WeightedLocal {
  const LocalTransform* local = nullptr;
  double weight = 0;
  // An additive layer's values at its reference frames, or nullptr (the layer is blended).
  const LocalTransform* reference = nullptr;
};
// The blend of docs/blending.md over the layers whose weight is positive: t, u and c the
// weighted means, R the rotation of the weighted sum of their quaternions, each turned into the
// hemisphere of the first of them. No positive weight: layer 0's values as they are. Then each
// additive layer with a positive weight, in layer order, adds its difference from its reference
// (docs/blending.md rule 7). Everything but t, R, u and c is layer 0's.
LocalTransform blend_locals(std::span<const WeightedLocal> layers);

// A NIFF 1.0 record's tag and body layout fit the group's anim_type (§2.1, §8.7); an anim_type
// outside {0, 2, 3, 4} fits no record. The fast engine's compiler asks the same question.
bool record_matches(const AnimRecord& r, u32 anim_type);

// ---- §4.2 aim frames -------------------------------------------------------------------------

enum class Axis { kX = 0, kY = 1, kZ = 2 };

struct AimSpec {
  Axis primary = Axis::kX;
  Vec3 primary_target{};             // p_T of the primary
  std::optional<Axis> secondary;     // nullopt: no secondary (use Q_ref·e)
  Vec3 secondary_target{};           // p_T of the secondary, when present
  bool primary_target_valid = true;  // false: degenerate primary (billboard look-at missing)
};

// The frame R_cns of §4.2 (with the degenerate fallbacks of §4.2 and §8.15) for a node at world
// position p with reference rotation q_ref = Q_p. Rows of the table: X|Y, X|Z, Y|Z, Z|Y, Z|none
// (X|none and Y|none use the reference axes). The rule itself is detail::aim_frame
// (rule_bodies.hpp), which the engine shares.
Mat3 aim_frame(const AimSpec& spec, const Vec3& p, const Mat3& q_ref);

// ---- §6 two-bone IK --------------------------------------------------------------------------

// PlaneSource: rule_bodies.hpp.
struct IkInput {
  Vec3 root_position;  // p: the ChainRoot's world origin
  Mat3 root_rotation;  // Q_C
  Vec3 goal;           // g
  double length0 = 0;  // a (already scaled and clamped at 0)
  double length1 = 0;  // b
  PlaneSource plane = PlaneSource::kRootZ;
  Vec3 plane_target{};          // p_U or p_P
  Vec3 resplane_axis{0, 0, 1};  // Joint0's (ax, ay, az)
  bool bend_down = false;       // Joint0's joint_type & 0x00010000
};

struct IkSolution {
  Vec3 joint0_position;  // p
  Mat3 joint0_rotation;  // R0
  Vec3 joint1_position;  // knee k
  Mat3 joint1_rotation;  // R1
  Vec3 tip;              // q
};

// The rule itself is detail::solve_two_bone (rule_bodies.hpp), which the engine shares.
IkSolution solve_two_bone(const IkInput& in);

}  // namespace niff2::reference
