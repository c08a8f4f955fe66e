// The kernels, written once for every ISA.
//
// Each kernel is a template on a lane policy L (ScalarLanes in simd/scalar/implementation.cpp,
// SimdLanes<Arch> in simd/lanes.hpp) that supplies the value type V (float or xsimd::batch<float,
// Arch>), its mask type M and a handful of primitives (load, store, sqrt, abs, select, mask logic,
// the sincos quadrant fix-up). The arithmetic is spelled out here, once, with explicit operation
// order and no fused multiply-add, so every instantiation performs the same IEEE operations on
// each lane and the results are bitwise identical across ISAs.
//
// ODR rule (docs/isa-dispatch.md): this header is included by TUs compiled with different -m
// flags. Everything in it must be a template whose arguments name the lane policy (so every
// instantiation is distinct per ISA); no non-template inline functions, no std:: function
// templates instantiated on plain float.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "kernels/kernels.hpp"

namespace niff2::kernels::detail {

// ---- driver --------------------------------------------------------------------------------

// Runs body(in_values, out_values) over n lanes: in[p][j] for p < NIN are loaded, out[p][j]
// for p < NOUT stored. Full vectors are read and written in place; the last partial vector
// goes through zero-filled staging buffers, so nothing outside [0, n) is touched. All loads of
// a vector happen before its stores, which makes exact in-place aliasing safe.
template <class L, std::size_t NIN, std::size_t NOUT, class Body>
void run_planes(std::size_t n, const float* const (&in)[NIN], float* const (&out)[NOUT],
                Body body) {
  using V = typename L::V;
  constexpr std::size_t W = L::width;
  std::size_t i = 0;
  for (; i + W <= n; i += W) {
    V vin[NIN];
    V vout[NOUT];
    for (std::size_t p = 0; p < NIN; ++p) vin[p] = L::load(in[p] + i);
    body(vin, vout);
    for (std::size_t p = 0; p < NOUT; ++p) L::store(out[p] + i, vout[p]);
  }
  if constexpr (W > 1) {
    if (i < n) {
      const std::size_t rest = n - i;
      alignas(64) float stage_in[NIN][W];
      alignas(64) float stage_out[NOUT][W];
      std::memset(stage_in, 0, sizeof(stage_in));
      for (std::size_t p = 0; p < NIN; ++p)
        std::memcpy(stage_in[p], in[p] + i, rest * sizeof(float));
      V vin[NIN];
      V vout[NOUT];
      for (std::size_t p = 0; p < NIN; ++p) vin[p] = L::load(stage_in[p]);
      body(vin, vout);
      for (std::size_t p = 0; p < NOUT; ++p) L::store(stage_out[p], vout[p]);
      for (std::size_t p = 0; p < NOUT; ++p)
        std::memcpy(out[p] + i, stage_out[p], rest * sizeof(float));
    }
  }
}

// ---- shared math ---------------------------------------------------------------------------

// sin and cos of x (radians), float.
//
// Range reduction: x = q·π/2 + r with q = nearest integer to x·2/π (ties to even, by adding and
// subtracting 1.5·2^23) and r = ((x − q·C1) − q·C2) − q·C3 (Cody–Waite). C1 and C2 carry 8
// significant bits each, so q·C1 and q·C2 are exact for |q| < 2^16 (|x| < ~1.03e5); C3 is
// π/2 − C1 − C2 rounded to float, leaving a 5.1e-14 representation error per unit of q.
// Polynomials on |r| <= π/4: the Cephes sinf/cosf minimax fits (degree 7 odd, degree 8 even).
// Quadrant: the low two bits of q select (sin r, cos r) or (cos r, −sin r) etc. by select and
// sign-bit xor, no branches.
//
// Accuracy against double sin/cos (tests/kernels/kernel_bodies_test.cpp checks the first two
// bounds):
//   * absolute error <= 1.2e-7 on |x| < 1e5 (measured maximum 7.9e-8);
//   * <= 2 ulp where the result is at least 0.25 in magnitude (measured maximum 1.7 ulp);
//   * near a zero of sin or cos the error is absolute, about 8e-14·|x| (3.7e-13 for |x| < 10,
//     7e-9 at |x| = 1e5), from the 3-part constant; so in ulps of a tiny result it can be large.
// Documented range |x| < 1e5. Beyond 2^16·π/2 the products q·C1, q·C2 start to round and accuracy
// degrades (error 0.03 at 1e6); beyond ~4e6 the rounding trick no longer yields q and the results
// are meaningless, but r is clamped to ±1 so they stay within [-1, 1] for every finite x (NaN
// and ±inf give NaN), and they are bitwise identical across ISAs everywhere.
template <class L>
void sincos(typename L::V x, typename L::V& s, typename L::V& c) {
  using V = typename L::V;
  const V two_over_pi(0.636619772367581343f);
  const V round_magic(12582912.0f);           // 1.5 * 2^23
  const V pio2_1(1.5703125f);                 // 0x1.92p+0
  const V pio2_2(4.825592041015625e-4f);      // 0x1.fap-12
  const V pio2_3(1.2675908465098473e-6f);     // 0x1.54442ep-20
  const V y = x * two_over_pi + round_magic;  // q in the low mantissa bits
  const V q = y - round_magic;
  const V r_raw = ((x - q * pio2_1) - q * pio2_2) - q * pio2_3;
  // For |x| < 1e5, |r_raw| <= π/4 + 0.0075 (x·2/π rounds, so q can be off by one within 0.0045
  // of a half-integer); the clamp at 1 never triggers there and only bounds huge |x|.
  const V r_max(1.0f);
  const V r = L::select(r_raw > r_max, r_max, L::select(r_raw < -r_max, -r_max, r_raw));
  const V z = r * r;
  const V sin_r =
      r + (r * z) * ((V(-1.9515295891e-4f) * z + V(8.3321608736e-3f)) * z + V(-1.6666654611e-1f));
  const V cos_r = ((z * z) * ((V(2.443315711809948e-5f) * z + V(-1.388731625493765e-3f)) * z +
                              V(4.166664568298827e-2f)) -
                   V(0.5f) * z) +
                  V(1.0f);
  L::quadrant(y, sin_r, cos_r, s, c);
}

// ---- kernels -------------------------------------------------------------------------------

template <class L>
void orthonormalize_xy(const OrthonormalizeArgs& a) {
  using V = typename L::V;
  using M = typename L::M;
  const float* const in[6] = {a.x[0], a.x[1], a.x[2], a.y[0], a.y[1], a.y[2]};
  float* const out[9] = {a.r[0], a.r[1], a.r[2], a.r[3], a.r[4], a.r[5], a.r[6], a.r[7], a.r[8]};
  run_planes<L>(a.n, in, out, [](const V* v, V* o) {
    const V one(1.0f);
    const V zero(0.0f);
    const V eps(1e-6f);
    // x = n(X), or x̂ when |X| < ε.
    const V len_x = L::sqrt((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]);
    const M x_degenerate = len_x < eps;
    const V inv_x = one / len_x;
    const V x0 = L::select(x_degenerate, one, v[0] * inv_x);
    const V x1 = L::select(x_degenerate, zero, v[1] * inv_x);
    const V x2 = L::select(x_degenerate, zero, v[2] * inv_x);
    // Residual of Y against x; |r| < ε is tested as |r|² < ε² to save a square root (the two
    // differ only within an ulp of the threshold).
    const V d = (v[3] * x0 + v[4] * x1) + v[5] * x2;
    const V r0 = v[3] - d * x0;
    const V r1 = v[4] - d * x1;
    const V r2 = v[5] - d * x2;
    const V len2_r = (r0 * r0 + r1 * r1) + r2 * r2;
    const M y_degenerate = len2_r < V(1e-12f);
    // Fallback e: the axis with the smallest |e·x| = |x_i|, first on ties; residual e − x_i·x
    // (never short: |x_i|² <= 1/3).
    const V a0 = L::abs(x0);
    const V a1 = L::abs(x1);
    const V a2 = L::abs(x2);
    const M pick_x = L::mask_and(a0 <= a1, a0 <= a2);
    const M pick_y = L::mask_andnot(a1 <= a2, pick_x);  // (a1 <= a2) and not pick_x
    const V xi = L::select(pick_x, x0, L::select(pick_y, x1, x2));
    const V e0 = L::select(pick_x, one, zero);
    const V e1 = L::select(pick_y, one, zero);
    const V e2 = L::select(L::mask_or(pick_x, pick_y), zero, one);
    const V f0 = e0 - xi * x0;
    const V f1 = e1 - xi * x1;
    const V f2 = e2 - xi * x2;
    const V len2_f = (f0 * f0 + f1 * f1) + f2 * f2;
    const V inv_r = one / L::sqrt(L::select(y_degenerate, len2_f, len2_r));
    const V y0 = L::select(y_degenerate, f0, r0) * inv_r;
    const V y1 = L::select(y_degenerate, f1, r1) * inv_r;
    const V y2 = L::select(y_degenerate, f2, r2) * inv_r;
    o[0] = x0;
    o[1] = x1;
    o[2] = x2;
    o[3] = y0;
    o[4] = y1;
    o[5] = y2;
    o[6] = x1 * y2 - x2 * y1;
    o[7] = x2 * y0 - x0 * y2;
    o[8] = x0 * y1 - x1 * y0;
  });
}

// m = R_axis (column-major, m[col * 3 + row]).
template <class L, int Axis>
void set_axis_rotation(typename L::V* m, typename L::V s, typename L::V c) {
  using V = typename L::V;
  constexpr int i = (Axis + 1) % 3;
  constexpr int j = (Axis + 2) % 3;
  for (int e = 0; e < 9; ++e) m[e] = V(0.0f);
  m[Axis * 3 + Axis] = V(1.0f);
  m[i * 3 + i] = c;
  m[j * 3 + i] = L::neg(s);  // row i, column j (L::neg: −0 for +0 on every ISA)
  m[i * 3 + j] = s;          // row j, column i
  m[j * 3 + j] = c;
}

// m = R_axis · m: rows i and j (the axes after Axis, cyclically) rotate.
template <class L, int Axis>
void rotate_rows(typename L::V* m, typename L::V s, typename L::V c) {
  using V = typename L::V;
  constexpr int i = (Axis + 1) % 3;
  constexpr int j = (Axis + 2) % 3;
  for (int col = 0; col < 3; ++col) {
    const V mi = m[col * 3 + i];
    const V mj = m[col * 3 + j];
    m[col * 3 + i] = c * mi - s * mj;
    m[col * 3 + j] = s * mi + c * mj;
  }
}

// R = R_A3 · R_A2 · R_A1 (A1 applied first).
template <class L, int A1, int A2, int A3>
void euler_order(const EulerArgs& a) {
  using V = typename L::V;
  const float* const in[3] = {a.angle[0], a.angle[1], a.angle[2]};
  float* const out[9] = {a.r[0], a.r[1], a.r[2], a.r[3], a.r[4], a.r[5], a.r[6], a.r[7], a.r[8]};
  run_planes<L>(a.n, in, out, [](const V* v, V* o) {
    V s[3];
    V c[3];
    sincos<L>(v[0], s[0], c[0]);
    sincos<L>(v[1], s[1], c[1]);
    sincos<L>(v[2], s[2], c[2]);
    set_axis_rotation<L, A1>(o, s[A1], c[A1]);
    rotate_rows<L, A2>(o, s[A2], c[A2]);
    rotate_rows<L, A3>(o, s[A3], c[A3]);
  });
}

template <class L>
void euler(const EulerArgs& a) {
  switch (a.order) {
    case EulerOrder::kXYZ:
      return euler_order<L, 0, 1, 2>(a);
    case EulerOrder::kXZY:
      return euler_order<L, 0, 2, 1>(a);
    case EulerOrder::kYXZ:
      return euler_order<L, 1, 0, 2>(a);
    case EulerOrder::kYZX:
      return euler_order<L, 1, 2, 0>(a);
    case EulerOrder::kZXY:
      return euler_order<L, 2, 0, 1>(a);
    case EulerOrder::kZYX:
      return euler_order<L, 2, 1, 0>(a);
  }
  euler_order<L, 0, 1, 2>(a);  // an out-of-range enum value evaluates as XYZ, like §2
}

// Rodrigues' formula for a unit axis (a0, a1, a2); identity where `identity` is set.
template <class L>
void rodrigues(typename L::V a0, typename L::V a1, typename L::V a2, typename L::V angle,
               typename L::M identity, typename L::V* o) {
  using V = typename L::V;
  V s;
  V c;
  sincos<L>(angle, s, c);
  const V one(1.0f);
  const V zero(0.0f);
  const V k = one - c;
  const V k01 = (k * a0) * a1;
  const V k02 = (k * a0) * a2;
  const V k12 = (k * a1) * a2;
  const V s0 = s * a0;
  const V s1 = s * a1;
  const V s2 = s * a2;
  o[0] = L::select(identity, one, c + (k * a0) * a0);  // row 0, col 0
  o[1] = L::select(identity, zero, k01 + s2);          // row 1, col 0
  o[2] = L::select(identity, zero, k02 - s1);          // row 2, col 0
  o[3] = L::select(identity, zero, k01 - s2);          // row 0, col 1
  o[4] = L::select(identity, one, c + (k * a1) * a1);  // row 1, col 1
  o[5] = L::select(identity, zero, k12 + s0);          // row 2, col 1
  o[6] = L::select(identity, zero, k02 + s1);          // row 0, col 2
  o[7] = L::select(identity, zero, k12 - s0);          // row 1, col 2
  o[8] = L::select(identity, one, c + (k * a2) * a2);  // row 2, col 2
}

template <class L>
void rotate_axis(const RotateAxisArgs& a) {
  using V = typename L::V;
  using M = typename L::M;
  float* const out[9] = {a.r[0], a.r[1], a.r[2], a.r[3], a.r[4], a.r[5], a.r[6], a.r[7], a.r[8]};
  if (a.fallback_axis[0] == nullptr) {
    const float* const in[4] = {a.axis[0], a.axis[1], a.axis[2], a.angle};
    run_planes<L>(a.n, in, out, [](const V* v, V* o) {
      const V len = L::sqrt((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]);
      const M degenerate = len < V(1e-6f);
      const V inv = V(1.0f) / len;
      rodrigues<L>(v[0] * inv, v[1] * inv, v[2] * inv, v[3], degenerate, o);
    });
    return;
  }
  const float* const in[7] = {a.axis[0],          a.axis[1],          a.axis[2],         a.angle,
                              a.fallback_axis[0], a.fallback_axis[1], a.fallback_axis[2]};
  run_planes<L>(a.n, in, out, [](const V* v, V* o) {
    const V len = L::sqrt((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]);
    const V len_fallback = L::sqrt((v[4] * v[4] + v[5] * v[5]) + v[6] * v[6]);
    const M use_fallback = len < V(1e-6f);
    const M degenerate = L::mask_and(use_fallback, len_fallback < V(1e-6f));
    const V inv = V(1.0f) / L::select(use_fallback, len_fallback, len);
    const V a0 = L::select(use_fallback, v[4], v[0]) * inv;
    const V a1 = L::select(use_fallback, v[5], v[1]) * inv;
    const V a2 = L::select(use_fallback, v[6], v[2]) * inv;
    rodrigues<L>(a0, a1, a2, v[3], degenerate, o);
  });
}

// ---- layer blending ----------------------------------------------------------------------------

// The quaternion (w, x, y, z) of a rotation r (column-major planes' values), Shepperd's method
// as reference::quaternion_of: the largest of the four diagonal forms (the first on a tie) by
// compares and selects, h = √max / 2 and the other three from f = 1 / (4h).
template <class L>
[[gnu::always_inline]] inline void quaternion_of(const typename L::V* r, typename L::V* q) {
  using V = typename L::V;
  using M = typename L::M;
  const V one(1.0f);
  const V t0 = ((one + r[0]) + r[4]) + r[8];
  const V t1 = ((one + r[0]) - r[4]) - r[8];
  const V t2 = ((one - r[0]) + r[4]) - r[8];
  const V t3 = ((one - r[0]) - r[4]) + r[8];
  const M b1 = t1 > t0;
  V big = L::select(b1, t1, t0);
  const M b2 = t2 > big;
  big = L::select(b2, t2, big);
  const M b3 = t3 > big;
  big = L::select(b3, t3, big);
  const M is3 = b3;
  const M is2 = L::mask_andnot(b2, b3);
  const M is1 = L::mask_andnot(L::mask_andnot(b1, b2), b3);
  const V h = V(0.5f) * L::sqrt(big);
  const V f = V(0.25f) / h;
  const V wx = f * (r[5] - r[7]), wy = f * (r[6] - r[2]), wz = f * (r[1] - r[3]);
  const V xy = f * (r[3] + r[1]), xz = f * (r[6] + r[2]), yz = f * (r[7] + r[5]);
  // Case 0 is the default: the selects below go from case 3 down to case 1.
  q[0] = L::select(is3, wz, L::select(is2, wy, L::select(is1, wx, h)));
  q[1] = L::select(is3, xz, L::select(is2, xy, L::select(is1, h, wx)));
  q[2] = L::select(is3, yz, L::select(is2, h, L::select(is1, xy, wy)));
  q[3] = L::select(is3, h, L::select(is2, yz, L::select(is1, xz, wz)));
}

// Additive layer k at slot-lanes [i, i + W) (rule 7) on the blend so far (t, s and the
// unnormalised quaternion Q), where its weight A is positive; q: R_k's quaternion (blend's first
// pass made it). Returns where A is positive.
template <class L>
[[gnu::always_inline]] inline typename L::M add_difference(const BlendArgs& a, std::size_t k,
                                                           std::size_t i, const typename L::V* q,
                                                           typename L::V* t, typename L::V* s,
                                                           typename L::V* Q) {
  using V = typename L::V;
  using M = typename L::M;
  const V zero(0.0f), one(1.0f);
  const V A = L::load(a.add_weight[k] + (a.add_weight_row[k] ? i % 16 : i));
  const M counts = A > zero;
  // A vector's lanes are one slot's (W divides 16): a shared reference is one value for all.
  const bool shared = a.ref_shared[k];
  const auto ref = [&](const float* p) { return shared ? V(p[i / 16]) : L::load(p + i); };
  V r[9], c[4];  // R°'s quaternion
  for (int j = 0; j < 9; ++j) r[j] = ref(a.ref_r[k][j]);
  quaternion_of<L>(r, c);
  // d = conj(c) ⊗ q, turned to d_w >= 0.
  V d[4];
  d[0] = ((c[0] * q[0] + c[1] * q[1]) + c[2] * q[2]) + c[3] * q[3];
  d[1] = ((c[0] * q[1] - q[0] * c[1]) - c[2] * q[3]) + c[3] * q[2];
  d[2] = ((c[0] * q[2] - q[0] * c[2]) - c[3] * q[1]) + c[1] * q[3];
  d[3] = ((c[0] * q[3] - q[0] * c[3]) - c[1] * q[2]) + c[2] * q[1];
  const M flip = d[0] < zero;
  for (int j = 0; j < 4; ++j) d[j] = L::select(flip, L::neg(d[j]), d[j]);
  const V p[4] = {(one - A) + A * d[0], A * d[1], A * d[2], A * d[3]};
  // Q ⊗ p
  const V n[4] = {((Q[0] * p[0] - Q[1] * p[1]) - Q[2] * p[2]) - Q[3] * p[3],
                  ((Q[0] * p[1] + p[0] * Q[1]) + Q[2] * p[3]) - Q[3] * p[2],
                  ((Q[0] * p[2] + p[0] * Q[2]) + Q[3] * p[1]) - Q[1] * p[3],
                  ((Q[0] * p[3] + p[0] * Q[3]) + Q[1] * p[2]) - Q[2] * p[1]};
  for (int j = 0; j < 4; ++j) Q[j] = L::select(counts, n[j], Q[j]);
  for (int j = 0; j < 3; ++j) {
    const V tk = L::load(a.t[k][j] + i), t_ref = ref(a.ref_t[k][j]);
    t[j] = L::select(counts, t[j] + A * (tk - t_ref), t[j]);
    const V sk = L::load(a.s[k][j] + i), s_ref = ref(a.ref_s[k][j]);
    // == and a swapped select, not !=: xsimd 8.1's AVX and AVX-512 != is ordered (false for a
    // NaN s°), SSE2's and scalar's is not, so a NaN reference would be 1 on some ISAs only.
    const M no_ref = s_ref == zero;
    const V ratio = L::select(no_ref, one, sk / L::select(no_ref, one, s_ref));
    s[j] = L::select(counts, s[j] * (one + A * (ratio - one)), s[j]);
  }
  return counts;
}

// Every layer of a slot-lane vector in registers: loads of all layers, then layer 0's stores.
template <class L>
void blend(const BlendArgs& a) {
  using V = typename L::V;
  using M = typename L::M;
  constexpr std::size_t W = L::width;
  const V zero(0.0f);
  for (std::size_t i = 0; i < a.n; i += W) {
    V sum_t[3] = {zero, zero, zero}, sum_s[3] = {zero, zero, zero};
    V sum_q[4] = {zero, zero, zero, zero}, ref[4] = {zero, zero, zero, zero};
    V sum_w = zero;
    // Each layer's quaternion before its hemisphere turn: layer 0's is additive layers' base
    // where no layer blends, an additive layer's gives its difference.
    V layer_q[kMaxBlendLayers][4];
    for (std::size_t k = 0; k < a.layers; ++k) {
      const V w = L::load(a.weight[k] + (a.weight_row[k] ? i % 16 : i));
      const M counts = w > zero;
      const M first = L::mask_and(counts, sum_w == zero);
      V r[9];
      for (int j = 0; j < 9; ++j) r[j] = L::load(a.r[k][j] + i);
      V* q = layer_q[k];
      quaternion_of<L>(r, q);
      for (int j = 0; j < 4; ++j) ref[j] = L::select(first, q[j], ref[j]);
      const M flip = (((q[0] * ref[0] + q[1] * ref[1]) + q[2] * ref[2]) + q[3] * ref[3]) < zero;
      for (int j = 0; j < 4; ++j)
        sum_q[j] = L::select(counts, sum_q[j] + w * L::select(flip, L::neg(q[j]), q[j]), sum_q[j]);
      for (int j = 0; j < 3; ++j) {
        sum_t[j] = L::select(counts, sum_t[j] + w * L::load(a.t[k][j] + i), sum_t[j]);
        sum_s[j] = L::select(counts, sum_s[j] + w * L::load(a.s[k][j] + i), sum_s[j]);
      }
      sum_w = L::select(counts, sum_w + w, sum_w);
    }
    M changed = sum_w > zero;
    // One division for the six means (divisions bound this kernel; the product is within an ulp).
    const V inv_w = V(1.0f) / sum_w;
    V t[3], s[3], r0[9], Q[4];
    for (int j = 0; j < 3; ++j) {
      t[j] = L::select(changed, sum_t[j] * inv_w, L::load(a.t[0][j] + i));
      s[j] = L::select(changed, sum_s[j] * inv_w, L::load(a.s[0][j] + i));
    }
    for (int j = 0; j < 4; ++j) Q[j] = L::select(changed, sum_q[j], layer_q[0][j]);
    for (std::size_t k = 0; k < a.layers; ++k)
      if (a.add_weight[k] != nullptr)
        changed = L::mask_or(changed, add_difference<L>(a, k, i, layer_q[k], t, s, Q));
    const V w = Q[0], x = Q[1], y = Q[2], z = Q[3];
    const V one(1.0f);
    const V f = V(2.0f) / (((w * w + x * x) + y * y) + z * z);
    const V r[9] = {
        one - f * (y * y + z * z), f * (x * y + w * z),       f * (x * z - w * y),
        f * (x * y - w * z),       one - f * (x * x + z * z), f * (y * z + w * x),
        f * (x * z + w * y),       f * (y * z - w * x),       one - f * (x * x + y * y)};
    for (int j = 0; j < 9; ++j) r0[j] = L::select(changed, r[j], L::load(a.r[0][j] + i));
    for (int j = 0; j < 3; ++j) {
      L::store(a.out_t[j] + i, t[j]);
      L::store(a.out_s[j] + i, s[j]);
    }
    for (int j = 0; j < 9; ++j) L::store(a.out_r[j] + i, r0[j]);
  }
}

}  // namespace niff2::kernels::detail
