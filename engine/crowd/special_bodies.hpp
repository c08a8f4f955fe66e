// The special nodes of a block (constraints, billboards, IK, root and parent frames), all lanes at
// once in double precision: engine/reference/evaluate.cpp's ordinary(), joint0(), joint1(),
// effector() and the rules aim_frame() and solve_two_bone() (engine/reference/rules_*.cpp),
// written again on vectors of doubles (lane l = block lane l) with every data-dependent branch
// of the rules (degenerate aims, Gram-Schmidt fallbacks, reach cases) turned into selects. Which
// constraints and links a node has is structure (Layout), so those branches stay branches.
//
// Differences from the scalar rules, all of rounding size: the knee and joint angles are not
// computed with acos and cos/sin but from their cosines (cos α = c, sin α = sqrt(1 − c²), and
// Rz(s·β) with cos β = −cos γ, sin β = sqrt(1 − cos² γ)), which are the same numbers to ~1e-16.
//
// D is a lane policy of doubles (DoubleLanes<Arch> in crowd_lanes.hpp, ScalarDoubles in
// crowd_scalar.cpp) with width WD; every function here is a template on it (ODR rule of
// crowd_bodies.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include "crowd/crowd_kernels.hpp"

namespace niff2::engine::special {

template <class P>
struct Vec {
  typename P::D v[3];
};
template <class P>
struct Mat {
  typename P::D m[9];  // column-major, m[col * 3 + row]
};
template <class P>
struct St {
  Vec<P> p;
  Mat<P> Q, L;
  Vec<P> sigma, kappa;
};

template <class P>
Vec<P> add(const Vec<P>& a, const Vec<P>& b) {
  return {{a.v[0] + b.v[0], a.v[1] + b.v[1], a.v[2] + b.v[2]}};
}
template <class P>
Vec<P> sub(const Vec<P>& a, const Vec<P>& b) {
  return {{a.v[0] - b.v[0], a.v[1] - b.v[1], a.v[2] - b.v[2]}};
}
template <class P>
Vec<P> scale(const typename P::D& s, const Vec<P>& a) {
  return {{s * a.v[0], s * a.v[1], s * a.v[2]}};
}
template <class P>
Vec<P> hadamard(const Vec<P>& a, const Vec<P>& b) {
  return {{a.v[0] * b.v[0], a.v[1] * b.v[1], a.v[2] * b.v[2]}};
}
template <class P>
typename P::D dot(const Vec<P>& a, const Vec<P>& b) {
  return a.v[0] * b.v[0] + a.v[1] * b.v[1] + a.v[2] * b.v[2];
}
template <class P>
Vec<P> cross(const Vec<P>& a, const Vec<P>& b) {
  return {{a.v[1] * b.v[2] - a.v[2] * b.v[1], a.v[2] * b.v[0] - a.v[0] * b.v[2],
           a.v[0] * b.v[1] - a.v[1] * b.v[0]}};
}
template <class P>
typename P::D length(const Vec<P>& a) {
  return P::sqrt(dot(a, a));
}
template <class P>
Vec<P> mul(const Mat<P>& m, const Vec<P>& v) {
  Vec<P> r;
  for (int row = 0; row < 3; ++row)
    r.v[row] = m.m[row] * v.v[0] + m.m[3 + row] * v.v[1] + m.m[6 + row] * v.v[2];
  return r;
}
template <class P>
Mat<P> mul(const Mat<P>& a, const Mat<P>& b) {
  Mat<P> r;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col)
      r.m[col * 3 + row] = a.m[row] * b.m[col * 3] + a.m[3 + row] * b.m[col * 3 + 1] +
                           a.m[6 + row] * b.m[col * 3 + 2];
  return r;
}
template <class P>
Mat<P> mul_diagonal(const Mat<P>& a, const Vec<P>& d) {  // a · diag(d), as Mat3 * diagonal
  const typename P::D zero(0.0);
  Mat<P> r;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) {
      const typename P::D d0 = col == 0 ? d.v[0] : zero, d1 = col == 1 ? d.v[1] : zero,
                          d2 = col == 2 ? d.v[2] : zero;
      r.m[col * 3 + row] = a.m[row] * d0 + a.m[3 + row] * d1 + a.m[6 + row] * d2;
    }
  return r;
}
template <class P>
Vec<P> column(const Mat<P>& m, int c) {
  return {{m.m[c * 3], m.m[c * 3 + 1], m.m[c * 3 + 2]}};
}
template <class P>
Mat<P> from_columns(const Vec<P>& x, const Vec<P>& y, const Vec<P>& z) {
  Mat<P> r;
  for (int k = 0; k < 3; ++k) {
    r.m[k] = x.v[k];
    r.m[3 + k] = y.v[k];
    r.m[6 + k] = z.v[k];
  }
  return r;
}
template <class P>
Vec<P> select(const typename P::M& m, const Vec<P>& a, const Vec<P>& b) {
  return {
      {P::select(m, a.v[0], b.v[0]), P::select(m, a.v[1], b.v[1]), P::select(m, a.v[2], b.v[2])}};
}
template <class P>
Mat<P> select(const typename P::M& m, const Mat<P>& a, const Mat<P>& b) {
  Mat<P> r;
  for (int k = 0; k < 9; ++k) r.m[k] = P::select(m, a.m[k], b.m[k]);
  return r;
}
template <class P>
Vec<P> unit(int i) {
  const typename P::D zero(0.0), one(1.0);
  return {{i == 0 ? one : zero, i == 1 ? one : zero, i == 2 ? one : zero}};
}

// GS(v, a) with its validity: invalid where the residual is shorter than min_residual or zero.
template <class P>
struct Gs {
  Vec<P> v;
  typename P::M valid;
};
template <class P>
Gs<P> gram_schmidt(const Vec<P>& v, const Vec<P>& a, const typename P::D& min_residual) {
  const Vec<P> r = sub(v, scale(dot(v, a), a));
  const typename P::D len = length(r);
  const typename P::D zero(0.0), one(1.0);
  const auto valid = P::mask_not(P::mask_or(len < min_residual, len == zero));
  return {scale(one / P::select(valid, len, one), r), valid};
}
// The first valid of `a` and `b`.
template <class P>
Gs<P> first_valid(const Gs<P>& a, const Gs<P>& b) {
  return {select(a.valid, a.v, b.v), P::mask_or(a.valid, b.valid)};
}
// The world axis with the smallest |e·a| (first on ties).
template <class P>
Vec<P> least_aligned_axis(const Vec<P>& a) {
  const typename P::D a0 = P::abs(a.v[0]), a1 = P::abs(a.v[1]), a2 = P::abs(a.v[2]);
  const auto pick1 = a1 < a0;
  const typename P::D best = P::select(pick1, a1, a0);
  const auto pick2 = a2 < best;
  const typename P::D zero(0.0), one(1.0);
  return {{P::select(P::mask_or(pick1, pick2), zero, one),
           P::select(P::mask_andnot(pick1, pick2), one, zero), P::select(pick2, one, zero)}};
}

// rules_aim.cpp aim_frame(): primary axis ip toward primary_target (unless !primary_valid),
// secondary slot axis is (a target when has_secondary), reference rotation q_ref.
template <class P>
Mat<P> aim_frame(int ip, bool primary_valid, const Vec<P>& primary_target, int is,
                 bool has_secondary, const Vec<P>& secondary_target, const Vec<P>& p,
                 const Mat<P>& q_ref) {
  using D = typename P::D;
  const D eps(1e-6), zero(0.0), one(1.0);
  const int it = 3 - ip - is;
  const Vec<P> to_primary = sub(primary_target, p);
  const D len = length(to_primary);
  const Vec<P> fallback = mul(q_ref, unit<P>(ip));
  Vec<P> a = fallback;
  if (primary_valid) {
    const auto ok = len >= eps;
    a = select(ok, scale(one / P::select(ok, len, one), to_primary), fallback);
  }
  Gs<P> b = gram_schmidt(mul(q_ref, unit<P>(is)), a, eps);
  if (has_secondary) b = first_valid(gram_schmidt(sub(secondary_target, p), a, eps), b);
  b = first_valid(b, gram_schmidt(mul(q_ref, unit<P>(it)), a, eps));
  b = first_valid(b, gram_schmidt(least_aligned_axis(a), a, zero));
  const bool cyclic = (ip + 1) % 3 == is;
  const Vec<P> third = cyclic ? cross(a, b.v) : cross(b.v, a);
  Vec<P> cols[3];
  cols[ip] = a;
  cols[is] = b.v;
  cols[it] = third;
  return from_columns(cols[0], cols[1], cols[2]);
}

// rules_ik.cpp root_z_normal().
template <class P>
Vec<P> root_z_normal(const Mat<P>& q_c, const Vec<P>& x_hat) {
  using D = typename P::D;
  const D eps(1e-6), zero(0.0);
  const Gs<P> z = gram_schmidt(mul(q_c, unit<P>(2)), x_hat, eps);
  const Gs<P> y = gram_schmidt(mul(q_c, unit<P>(1)), x_hat, eps);
  const Gs<P> x = gram_schmidt(mul(q_c, unit<P>(0)), x_hat, eps);
  const Gs<P> last = gram_schmidt(least_aligned_axis(x_hat), x_hat, zero);
  Vec<P> r = select(x.valid, cross(x_hat, x.v), last.v);
  r = select(y.valid, cross(x_hat, y.v), r);
  return select(z.valid, z.v, r);
}

// ---- the block ---------------------------------------------------------------------------------

// Doubles kept per lane for a solved chain (joint1, effector): knee, tip, R1, s0, s1, σ_C, κ_C.
inline constexpr int kChainDoubles = 3 + 3 + 9 + 3 + 3 + 3 + 3;

template <class P>
class Lanes {
 public:
  using D = typename P::D;
  static constexpr std::size_t WD = P::width;

  Lanes(const SpecialArgs& a, std::size_t lane) : a_(a), lane_(lane) {}

  D state(std::uint32_t slot, int k) const {
    return P::loadf(a_.state + (static_cast<std::size_t>(slot) * kStateFloats + k) * kBlockLanes +
                    lane_);
  }
  D input(std::uint32_t slot, int q) const {
    return P::loadf(a_.in + (static_cast<std::size_t>(q) * a_.plane_slots + slot) * kBlockLanes +
                    lane_);
  }
  D rotation(std::uint32_t slot, int r) const {
    return P::loadf(a_.rot + (static_cast<std::size_t>(r) * a_.plane_slots + slot) * kBlockLanes +
                    lane_);
  }
  bool linear_is_q(std::uint32_t slot) const { return a_.layout->slot_linear_is_q[slot] != 0; }

  St<P> read(std::uint32_t slot) const {
    St<P> s;
    const int l = linear_is_q(slot) ? kStateQ : kStateL;
    for (int k = 0; k < 3; ++k) s.p.v[k] = state(slot, kStateP + k);
    for (int k = 0; k < 9; ++k) s.Q.m[k] = state(slot, kStateQ + k);
    for (int k = 0; k < 9; ++k) s.L.m[k] = state(slot, l + k);
    for (int k = 0; k < 3; ++k) s.sigma.v[k] = state(slot, kStateSigma + k);
    const D one(1.0);
    for (int k = 0; k < 3; ++k) s.kappa.v[k] = a_.kappa ? state(slot, kStateKappa + k) : one;
    return s;
  }
  Vec<P> read_p(std::int32_t slot) const {
    const auto s = static_cast<std::uint32_t>(slot);
    return {{state(s, kStateP), state(s, kStateP + 1), state(s, kStateP + 2)}};
  }
  Vec<P> input3(std::uint8_t flags, std::uint8_t flag, int q, std::uint32_t slot,
                double def) const {
    if ((flags & flag) == 0) return {{D(def), D(def), D(def)}};
    return {{input(slot, q), input(slot, q + 1), input(slot, q + 2)}};
  }
  Mat<P> local_rotation(std::uint8_t flags, std::uint32_t slot) const {
    Mat<P> r;
    const D zero(0.0), one(1.0);
    for (int k = 0; k < 9; ++k)  // + 0: one sign of zero on every ISA (bodies::hierarchy)
      r.m[k] = (flags & kHasRotation) ? rotation(slot, k) + zero : ((k % 4 == 0) ? one : zero);
    return r;
  }

  // This chunk's world matrices.
  void write_world(std::uint32_t node, const St<P>& s) const {
    alignas(64) float w[16][WD];
    for (int c = 0; c < 3; ++c) {
      for (int r = 0; r < 3; ++r) P::storef(w[c * 4 + r], s.L.m[c * 3 + r] * s.sigma.v[c]);
      P::storef(w[c * 4 + 3], D(0.0));
    }
    for (int r = 0; r < 3; ++r) P::storef(w[12 + r], s.p.v[r]);
    P::storef(w[15], D(1.0));
    for (std::size_t l = 0; l < WD; ++l) {
      float* out = a_.world[lane_ + l] + static_cast<std::size_t>(node) * 16;
      for (int k = 0; k < 16; ++k) out[k] = w[k][l];
    }
  }

  // Per-lane chain numbers (each lane's clip has its own).
  D chain_param(std::uint32_t chain, int which) const {
    alignas(64) double v[WD];
    for (std::size_t l = 0; l < WD; ++l) {
      const ChainParams& cp = a_.chain_params[lane_ + l][chain];
      v[l] = which == 0   ? static_cast<double>(cp.length0)
             : which == 1 ? static_cast<double>(cp.length1)
             : which < 5  ? static_cast<double>(cp.resplane[static_cast<std::size_t>(which - 2)])
                          : (cp.bend_down ? -1.0 : 1.0);
    }
    return P::load(v);
  }
  double* chain_store(std::uint32_t chain, int k) const {
    return a_.chain_scratch +
           (static_cast<std::size_t>(chain) * kChainDoubles + static_cast<std::size_t>(k)) *
               kBlockLanes +
           lane_;
  }
  void put_chain(std::uint32_t chain, int k, const D& v) const {
    P::store(chain_store(chain, k), v);
  }
  D get_chain(std::uint32_t chain, int k) const { return P::load(chain_store(chain, k)); }

 private:
  const SpecialArgs& a_;
  std::size_t lane_;
};

template <class P>
St<P> ordinary(const Lanes<P>& x, const SpecialNode& sn) {
  using D = typename P::D;
  auto target = [&](Constraint c) { return sn.target[static_cast<std::size_t>(c)]; };
  const St<P> parent = x.read(sn.parent_slot);
  const Vec<P> t = x.input3(sn.flags, kHasTranslation, kPlaneT, sn.slot, 0.0);
  const Mat<P> r_loc = x.local_rotation(sn.flags, sn.slot);
  const Vec<P> u = x.input3(sn.flags, kHasUniqueScale, kPlaneScale, sn.slot, 1.0);
  const Vec<P> c = x.input3(sn.flags, kHasClassicalScale, kPlaneScale, sn.slot, 1.0);
  St<P> s;
  s.p = add(mul(parent.L, hadamard(parent.sigma, t)), parent.p);
  if (target(Constraint::kPosition) != kNoSlot) s.p = x.read_p(target(Constraint::kPosition));

  bool constrained = true;
  Mat<P> r_cns;
  if (target(Constraint::kOrientation) != kNoSlot) {
    r_cns = x.read(static_cast<std::uint32_t>(target(Constraint::kOrientation))).Q;
  } else {
    const Constraint kAims[3] = {Constraint::kDirection, Constraint::kUpVector,
                                 Constraint::kPreferredAxis};
    int axes[2] = {0, 0};
    std::int32_t slots[2] = {kNoSlot, kNoSlot};
    int aims = 0;
    for (int k = 0; k < 3 && aims < 2; ++k) {
      if (target(kAims[k]) == kNoSlot) continue;
      axes[aims] = k;  // Direction aims X, UpVector Y, PreferredAxis Z
      slots[aims] = target(kAims[k]);
      ++aims;
    }
    if (aims > 0) {
      // A missing secondary stands for the reference axis: ŷ for X, ẑ for Y, x̂ for Z.
      const int is = aims > 1 ? axes[1] : (axes[0] + 1) % 3;
      const Vec<P> second = aims > 1 ? x.read_p(slots[1]) : Vec<P>{};
      r_cns = aim_frame<P>(axes[0], true, x.read_p(slots[0]), is, aims > 1, second, s.p, parent.Q);
    } else if (sn.billboard) {  // §8.6: row Z | Y, or Z | none
      const bool upper = sn.upper_slot != kNoSlot;
      const bool lookat = sn.lookat_slot != kNoSlot;
      r_cns = aim_frame<P>(2, lookat, lookat ? x.read_p(sn.lookat_slot) : Vec<P>{}, upper ? 1 : 0,
                           upper, upper ? x.read_p(sn.upper_slot) : Vec<P>{}, s.p, parent.Q);
    } else {
      constrained = false;
    }
  }
  Mat<P> base;
  if (constrained) {
    s.Q = mul(r_cns, r_loc);
    base = s.Q;
  } else {
    s.Q = mul(parent.Q, r_loc);
    base = mul(parent.L, r_loc);
  }
  s.L = mul_diagonal(base, c);
  s.sigma = hadamard(parent.sigma, u);
  s.kappa = hadamard(parent.kappa, c);
  if (target(Constraint::kUniqueScale) != kNoSlot)
    s.sigma = x.read(static_cast<std::uint32_t>(target(Constraint::kUniqueScale))).sigma;
  if (target(Constraint::kClassicalScale) != kNoSlot) {
    const St<P> tg = x.read(static_cast<std::uint32_t>(target(Constraint::kClassicalScale)));
    const D zero(0.0), one(1.0);
    Vec<P> cc;
    for (int i = 0; i < 3; ++i) {
      const auto z = parent.kappa.v[i] == zero;
      cc.v[i] = P::select(z, zero, tg.kappa.v[i] / P::select(z, one, parent.kappa.v[i]));
    }
    s.L = mul_diagonal(base, cc);
    s.kappa = tg.kappa;
  }
  return s;
}

// §6 and evaluate.cpp joint0(): solves the chain; keeps what joint1 and the effector need.
template <class P>
St<P> joint0(const Lanes<P>& x, const SpecialNode& sn, const ChainLayout& cl) {
  using D = typename P::D;
  const D zero(0.0), one(1.0), eps(1e-6);
  const std::uint32_t ch = sn.chain;
  const St<P> root = x.read(cl.root_slot);
  const Vec<P> ones{{one, one, one}};
  const Vec<P> s0 = cl.joint0_scaled ? x.input3(kHasUniqueScale, kHasUniqueScale, kPlaneScale,
                                                static_cast<std::uint32_t>(cl.joint0_slot), 1.0)
                                     : ones;
  const D a = P::max0(x.chain_param(ch, 0) * s0.v[0]);
  Vec<P> s1 = ones;
  D b = zero;
  if (cl.joint1_slot != kNoSlot) {
    if (cl.joint1_scaled)
      s1 = x.input3(kHasUniqueScale, kHasUniqueScale, kPlaneScale,
                    static_cast<std::uint32_t>(cl.joint1_slot), 1.0);
    b = P::max0(x.chain_param(ch, 1) * s1.v[0]);
  }
  const Vec<P> goal = cl.goal_slot != kNoSlot
                          ? x.read_p(cl.goal_slot)
                          : x.input3(cl.effector_flags, kHasTranslation, kPlaneT,
                                     static_cast<std::uint32_t>(cl.effector_slot), 0.0);
  // rules_ik.cpp solve_two_bone().
  const Vec<P>& p = root.p;
  const Mat<P>& q_c = root.Q;
  const Vec<P> A = sub(goal, p);
  const D len_a = length(A);
  const auto near = len_a <= D(1e-6) * P::max(one, a + b);
  const Vec<P> x_hat =
      select(near, mul(q_c, unit<P>(0)), scale(one / P::select(near, one, len_a), A));
  const D d = P::select(near, zero, len_a);

  Vec<P> z_b = root_z_normal(q_c, x_hat);
  Vec<P> y_b = cross(z_b, x_hat);
  if (cl.plane != PlaneSource::kRootZ) {
    const Vec<P> to_target = sub(x.read_p(cl.plane_slot), p);
    const Gs<P> r = gram_schmidt(to_target, x_hat, eps * P::max(one, length(to_target)));
    if (cl.plane == PlaneSource::kUpVector) {
      y_b = select(r.valid, r.v, y_b);
      z_b = select(r.valid, cross(x_hat, r.v), z_b);
    } else {
      z_b = select(r.valid, r.v, z_b);
      y_b = select(r.valid, cross(r.v, x_hat), y_b);
    }
  }
  const Vec<P> tilt = add(scale(x.chain_param(ch, 3), y_b), scale(x.chain_param(ch, 4), z_b));
  const D tilt_len = length(tilt);
  const auto flat = tilt_len < eps;
  const Vec<P> z_hat = select(flat, z_b, scale(one / P::select(flat, one, tilt_len), tilt));
  const Vec<P> y_hat = cross(z_hat, x_hat);

  const D s = x.chain_param(ch, 5);  // +1 UP, -1 DOWN
  // Knee angle α by reach case: cos α, sin α.
  const auto reach = d >= a + b;
  const auto close = d <= P::abs(a - b);
  const D safe = P::select(P::mask_or(reach, close), one, D(2.0) * a * d);
  const D c_alpha = P::clamp1((a * a + d * d - b * b) / safe);
  const D cos_alpha =
      P::select(reach, one, P::select(close, P::select(a >= b, one, D(-1.0)), c_alpha));
  const D sin_alpha = P::select(P::mask_or(reach, close), zero, P::sqrt(one - c_alpha * c_alpha));
  const D kx = a * cos_alpha;
  const D kh = a * sin_alpha;
  const Vec<P> bone0 = sub(scale(kx, x_hat), scale(s * kh, y_hat));
  const Vec<P> knee = add(p, bone0);
  const auto zero_a = a == zero;
  const Vec<P> x0 = select(zero_a, x_hat, scale(one / P::select(zero_a, one, a), bone0));
  const Mat<P> r0 = from_columns(x0, cross(z_hat, x0), z_hat);
  const D ab = a * b;
  const auto no_ab = ab == zero;
  const D c_gamma = P::select(
      no_ab, D(-1.0), P::clamp1((a * a + b * b - d * d) / (D(2.0) * P::select(no_ab, one, ab))));
  // β = π − γ: cos β = −cos γ, sin β = sin γ; Rz(s·β).
  const D cz = zero - c_gamma;
  const D sz = s * P::sqrt(one - c_gamma * c_gamma);
  Mat<P> rz;
  for (int k = 0; k < 9; ++k) rz.m[k] = zero;
  rz.m[0] = cz;
  rz.m[1] = sz;
  rz.m[3] = zero - sz;
  rz.m[4] = cz;
  rz.m[8] = one;
  const Mat<P> r1 = mul(r0, rz);
  const Vec<P> tip = add(knee, scale(b, column(r1, 0)));

  for (int k = 0; k < 3; ++k) {
    x.put_chain(ch, k, knee.v[k]);
    x.put_chain(ch, 3 + k, tip.v[k]);
    x.put_chain(ch, 15 + k, s0.v[k]);
    x.put_chain(ch, 18 + k, s1.v[k]);
    x.put_chain(ch, 21 + k, root.sigma.v[k]);
    x.put_chain(ch, 24 + k, root.kappa.v[k]);
  }
  for (int k = 0; k < 9; ++k) x.put_chain(ch, 6 + k, r1.m[k]);

  St<P> out;
  out.p = p;
  out.Q = out.L = r0;
  out.sigma = hadamard(root.sigma, s0);
  out.kappa = root.kappa;
  return out;
}

template <class P>
St<P> chain_tail(const Lanes<P>& x, std::uint32_t ch, bool tip) {
  St<P> out;
  Vec<P> s0, s1, rs;
  for (int k = 0; k < 3; ++k) {
    out.p.v[k] = x.get_chain(ch, (tip ? 3 : 0) + k);
    s0.v[k] = x.get_chain(ch, 15 + k);
    s1.v[k] = x.get_chain(ch, 18 + k);
    rs.v[k] = x.get_chain(ch, 21 + k);
    out.kappa.v[k] = x.get_chain(ch, 24 + k);
  }
  for (int k = 0; k < 9; ++k) out.Q.m[k] = x.get_chain(ch, 6 + k);
  out.L = out.Q;
  out.sigma = hadamard(hadamard(rs, s0), s1);
  return out;
}

// The node's state for two consecutive chunks in one store of 2·WD floats a state entry: the
// hierarchy kernel reads 2·WD-float vectors, and a load spanning two narrower stores cannot be
// forwarded from them (it would wait for both to reach the cache).
template <class P>
void write_states(const SpecialArgs& a, std::uint32_t slot, const St<P>* chunk, std::size_t count) {
  constexpr std::size_t WD = P::width;
  float* base = a.state + static_cast<std::size_t>(slot) * kStateFloats * kBlockLanes;
  const bool lq = a.layout->slot_linear_is_q[slot] != 0;
  for (std::size_t c = 0; c < count; c += 2) {
    const St<P>& x = chunk[c];
    const St<P>& y = chunk[c + 1 < count ? c + 1 : c];
    float* at = base + c * WD;
    auto put = [&](int k, const typename P::D& u, const typename P::D& v) {
      P::storef_pair(at + static_cast<std::size_t>(k) * kBlockLanes, u, v);
    };
    for (int k = 0; k < 3; ++k) put(kStateP + k, x.p.v[k], y.p.v[k]);
    for (int k = 0; k < 9; ++k) put(kStateQ + k, x.Q.m[k], y.Q.m[k]);
    if (!lq)
      for (int k = 0; k < 9; ++k) put(kStateL + k, x.L.m[k], y.L.m[k]);
    for (int k = 0; k < 3; ++k) put(kStateSigma + k, x.sigma.v[k], y.sigma.v[k]);
    if (a.kappa)
      for (int k = 0; k < 3; ++k) put(kStateKappa + k, x.kappa.v[k], y.kappa.v[k]);
  }
}

template <class P>
St<P> evaluate(const Lanes<P>& x, const SpecialArgs& a, const SpecialNode& sn) {
  switch (sn.kind) {
    case IkMode::kOrdinary:
      return ordinary(x, sn);
    case IkMode::kJoint0:
      return joint0(x, sn, a.layout->chains[sn.chain]);
    case IkMode::kJoint1:
      return chain_tail(x, sn.chain, false);
    case IkMode::kEffector: {
      St<P> s = chain_tail(x, sn.chain, true);
      s.Q = s.L = mul(s.Q, x.local_rotation(sn.flags, sn.slot));
      return s;
    }
    case IkMode::kParentFrame:
      return x.read(sn.parent_slot);
    case IkMode::kRootFrame:
    default: {
      St<P> s;
      const typename P::D zero(0.0), one(1.0);
      for (int k = 0; k < 3; ++k) s.p.v[k] = zero;
      for (int k = 0; k < 9; ++k) s.Q.m[k] = s.L.m[k] = (k % 4 == 0) ? one : zero;
      for (int k = 0; k < 3; ++k) s.sigma.v[k] = s.kappa.v[k] = one;
      return s;
    }
  }
}

template <class P>
void node(const SpecialArgs& a) {
  constexpr std::size_t WD = P::width;
  constexpr std::size_t kChunks = kBlockLanes / WD;
  const SpecialNode& sn = *a.node;
  St<P> chunk[kChunks];
  std::size_t count = 0;  // chunks holding lanes in use
  for (std::size_t lane = 0; lane < a.lanes; lane += WD, ++count) {
    const Lanes<P> x(a, lane);
    chunk[count] = evaluate(x, a, sn);
    x.write_world(sn.node, chunk[count]);
  }
  write_states(a, sn.slot, chunk, count);
}

}  // namespace niff2::engine::special
