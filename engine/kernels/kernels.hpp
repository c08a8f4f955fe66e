// The rotation kernels: batched evaluation of thousands of rotations per call, and the segment
// cubics and Euler orders that the compiler and the crowd share with them.
//
// Every kernel works on structure-of-arrays "planes": one float array per scalar quantity,
// element j belonging to stream j (docs/data-layout.md). Allocate planes with PlaneSet (64-byte
// aligned, padded to 16 floats, plane_stride apart); the kernels accept any alignment, any
// stride and any n (tails are handled), but unaligned or power-of-two-strided planes are slower.
//
// A matrix output is 9 planes (3x3), column-major like reference::Mat3: plane[col * 3 + row].
//
// An output plane may be the same array as an input plane of the same call (in-place);
// partially overlapping planes are not allowed.
//
// The kernels are called through the table of the active ISA (simd/implementation.hpp). Each
// implementation (scalar, SSE2, AVX2, AVX-512) performs the same IEEE operations in the same
// order, without fused multiply-add or approximate reciprocals, so all of them return bitwise
// identical results (docs/isa-dispatch.md).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <xsimd/memory/xsimd_aligned_allocator.hpp>

namespace niff2::kernels {

// ---- layout helpers ------------------------------------------------------------------------

inline constexpr std::size_t kPlaneAlignment = 64;  // bytes
inline constexpr std::size_t kPlanePadding = 16;    // floats (one AVX-512 register)

// Always spell the alignment: the default of aligned_allocator depends on the TU's -m flags.
using FloatBuffer = std::vector<float, xsimd::aligned_allocator<float, kPlaneAlignment>>;

// n rounded up to a multiple of kPlanePadding.
constexpr std::size_t padded_size(std::size_t n) {
  return (n + kPlanePadding - 1) / kPlanePadding * kPlanePadding;
}

// Distance in floats between consecutive planes allocated in one buffer: padded_size(n), then
// rounded up to an odd number of 64-byte lines (at least one). With a power-of-two stride every
// plane's element j maps to the same L1/L2 cache set and a 17-plane kernel thrashes (measured
// 3x slower for the scalar path, 2x for AVX-512 at n = 4096); an odd line count spreads them.
constexpr std::size_t plane_stride(std::size_t n) {
  const std::size_t s = padded_size(n);
  return (s / kPlanePadding) % 2 == 0 ? s + kPlanePadding : s;
}

// `count` planes of n floats in one 64-byte aligned allocation, plane_stride(n) apart and
// zero-initialised (the padding too).
class PlaneSet {
 public:
  PlaneSet() = default;
  PlaneSet(std::size_t count, std::size_t n)
      : n_(n), count_(count), stride_(plane_stride(n)), data_(count * stride_, 0.0f) {}
  float* operator[](std::size_t p) { return data_.data() + p * stride_; }
  const float* operator[](std::size_t p) const { return data_.data() + p * stride_; }
  std::size_t size() const { return n_; }  // floats in use per plane
  std::size_t count() const { return count_; }
  std::size_t stride() const { return stride_; }

 private:
  std::size_t n_ = 0;
  std::size_t count_ = 0;
  std::size_t stride_ = 0;
  FloatBuffer data_;
};

// ---- segment cubics (SEMANTICS §1) ---------------------------------------------------------

// One component of one key segment [k0, k1) as a cubic in local time u = t - k0:
// value(u) = c[0] + u*(c[1] + u*(c[2] + u*c[3])).
struct SegmentCubic {
  float k0 = 0;
  std::array<float, 4> c{};
};

// The cubic of segment i for `type` (key i's interpolation_type, niff2::interp), keys k0 < k1,
// values p0, p1 and per-frame differentials v0 (key i's) and v1 (key i+1's). Computed in double
// precision and rounded once per coefficient. CONST, FULL, an unknown type (§8.2), or k1 <= k0,
// give the constant p0.
SegmentCubic make_segment_cubic(std::uint32_t type, double k0, double k1, double p0, double p1,
                                double v0, double v1);

// The same cubic's coefficients before rounding: c[0] + u*(c[1] + u*(c[2] + u*c[3])) in double.
std::array<double, 4> segment_polynomial(std::uint32_t type, double k0, double k1, double p0,
                                         double p1, double v0, double v1);

// ---- Euler orders (SEMANTICS §2) -----------------------------------------------------------

// Named by application order: kXYZ applies X first, R = Rz·Ry·Rx.
enum class EulerOrder : std::uint8_t { kXYZ, kXZY, kYXZ, kYZX, kZXY, kZYX };
inline constexpr int kEulerOrderCount = 6;

// The order of an anim_rot_mtx_order word (byte 2 = rank of X, byte 1 = rank of Y, byte 0 =
// rank of Z), or false in `valid` (and kXYZ) when the word is not one of the six orders.
EulerOrder euler_order_from_word(std::uint32_t word, bool* valid = nullptr);
// The word for an order (inverse of the above), e.g. kXYZ -> 0x00010203.
std::uint32_t euler_order_word(EulerOrder order);
// The axes in application order: 0 = X, 1 = Y, 2 = Z; kZXY -> {2, 0, 1}.
std::array<int, 3> euler_axes(EulerOrder order);

// ---- kernel arguments ----------------------------------------------------------------------

// OrientationXY (SEMANTICS §2): x = n(X) (x̂ if |X| < 1e-6); y = GS(Y, x), or GS(e, x) with e the
// axis of smallest |e·x| (first on ties) if |Y - (Y·x)x| < 1e-6; z = x × y; R = [x y z].
struct OrthonormalizeArgs {
  std::size_t n = 0;
  const float* x[3] = {};
  const float* y[3] = {};
  float* r[9] = {};  // r[col * 3 + row]
};

// Euler rotation (SEMANTICS §2) R = R_rank3·R_rank2·R_rank1 of angles (radians) about X, Y, Z.
// Angles are accurate for |angle| < 1e5 (see detail::sincos for the accuracy and range).
struct EulerArgs {
  std::size_t n = 0;
  EulerOrder order = EulerOrder::kXYZ;
  const float* angle[3] = {};  // about X, Y, Z
  float* r[9] = {};
};

// RotateAxis (SEMANTICS §2): a = n(axis); R = cos θ I + sin θ [a]x + (1 - cos θ) a aᵀ. If
// |axis| < 1e-6 the fallback axis is used (key i's axis, §8.4), when given; if that is also
// shorter than 1e-6 (or not given), R = I.
struct RotateAxisArgs {
  std::size_t n = 0;
  const float* axis[3] = {};
  const float* angle = nullptr;
  const float* fallback_axis[3] = {};  // all three or none (nullptr)
  float* r[9] = {};
};

// Layer blending (docs/blending.md) over n slot-lanes of planes (n a multiple of 16): layer k's
// translation, scale planes (UniqueScale or ClassicalScale, whichever the slot has) and rotation,
// and its weight W_k = w_k · m_k at the slot. Where some W_k > 0, layer 0's planes (in place)
// become t = Σ W·t / Σ W, s likewise, and the rotation of Σ W·q, each layer's quaternion q
// (Shepperd's method) turned into the hemisphere of the first layer that counts (2/|q|² in
// place of a normalisation); elsewhere they are left as they are. Sums in layer order. Then
// each additive layer k (add_weight[k]) adds its difference from its reference values (rule 7):
// t += A·(t_k − t°), s ⊙= 1 + A·(s_k ⊘ s° − 1) (1 where s° = 0), q ⊗= (1 − A)·1 + A·d with d
// the quaternion of the rotation from R° to R_k, d_w ≥ 0; where some A_k > 0, the planes take
// the result too.
inline constexpr std::size_t kMaxBlendLayers = 4;
struct BlendArgs {
  std::size_t n = 0;
  std::size_t layers = 0;  // 2 .. kMaxBlendLayers
  const float* t[kMaxBlendLayers][3] = {};
  const float* s[kMaxBlendLayers][3] = {};
  const float* r[kMaxBlendLayers][9] = {};
  // W_k: a plane of n (slot-lane i at weight[k][i]), or, where weight_row[k], one row of 16
  // lanes that every slot shares (slot-lane i at weight[k][i % 16]: no mask).
  const float* weight[kMaxBlendLayers] = {};
  bool weight_row[kMaxBlendLayers] = {};
  // Additive layers: A_k as weight[k] is (W_k is then 0 where A_k is not), or nullptr where no
  // lane adds layer k; its reference values t°, s°, R° (planes like t, s and r), or, where
  // ref_shared[k], one value a slot that every lane shares (slot-lane i at ref_t[k][j][i / 16]).
  const float* add_weight[kMaxBlendLayers] = {};
  bool add_weight_row[kMaxBlendLayers] = {};
  bool ref_shared[kMaxBlendLayers] = {};
  const float* ref_t[kMaxBlendLayers][3] = {};
  const float* ref_s[kMaxBlendLayers][3] = {};
  const float* ref_r[kMaxBlendLayers][9] = {};
  // Layer 0's planes, written: the same arrays as t[0], s[0] and r[0].
  float* out_t[3] = {};
  float* out_s[3] = {};
  float* out_r[9] = {};
};

}  // namespace niff2::kernels
