// The aim frame of SEMANTICS.md §4.2 (with the degenerate fallbacks of §4.2 and §8.15), the §3
// composition with the §4 constraints and §8.6 billboards, and the two-bone IK solve of §6
// (§8.22, §8.23), written once on a number policy N (vector_bodies.hpp): the reference evaluates
// them on plain doubles (rules_aim.cpp, rules_ik.cpp, evaluate.cpp), the engine on vectors of
// doubles, one block lane a vector lane (crowd/special_nodes.hpp). Every
// data-dependent branch of the rules (degenerate aims, Gram-Schmidt fallbacks, reach cases) is a
// select, so both run the same operations in the same order; what the caller knows as structure
// (which targets exist, the plane source) stays a branch.
//
// One difference is allowed by the policy, N::kAngles: the knee angle α and the joint angle γ of
// §6 are given by their cosines. The reference takes the angles (acos, then cos and sin) as §6
// writes them; the engine has no vector trigonometry and takes cos α = c, sin α = sqrt(1 − c²)
// (and the same for β = π − γ), the same numbers to ~1e-16.
//
// ODR rule: as vector_bodies.hpp.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

#include "reference/vector_bodies.hpp"

namespace niff2::reference {

// Where the IK plane comes from (§6, §8.22): Joint0's active UpVector target, else its active
// PreferredAxis target, else the ChainRoot's Z axis.
enum class PlaneSource : std::uint8_t { kRootZ, kUpVector, kPreferredAxis };

}  // namespace niff2::reference

namespace niff2::reference::detail {

// How a rule turns an angle given by its cosine into cos and sin (see the header comment).
enum class Angles {
  kTrigonometric,  // α = acos(c), then cos α, sin α: §6 as written (the reference)
  kFromCosine,     // cos α = c, sin α = sqrt(1 − c²) (the engine)
};

inline constexpr int kNoAxis = -1;

// ---- §4.2 aim frames ---------------------------------------------------------------------------

template <class N>
struct AimInput {
  int primary = 0;                   // the primary axis: 0 X, 1 Y, 2 Z
  bool primary_target_valid = true;  // false: degenerate primary (billboard look-at missing)
  Vec<N> primary_target{};           // p_T of the primary
  int secondary = kNoAxis;           // the secondary's axis, or kNoAxis (use Q_ref·e)
  Vec<N> secondary_target{};         // p_T of the secondary, when there is one
};

// The frame R_cns of §4.2 for a node at world position p with reference rotation q_ref = Q_p.
// Rows of §4.2: X|Y (or none): z = x×y. X|Z: y = z×x. Y|Z (or none): x = y×z. Z|Y: x = y×z.
// Z|none: y = z×x. Every row is "the third axis completes a right-handed frame": for a cyclic pair
// (X,Y), (Y,Z), (Z,X) the third is primary × secondary, for an anti-cyclic pair (X,Z), (Z,Y)
// secondary × primary.
template <class N>
Mat<N> aim_frame(const AimInput<N>& in, const Vec<N>& p, const Mat<N>& q_ref) {
  using D = typename N::D;
  const D eps(1e-6), zero(0.0), one(1.0);
  const int ip = in.primary;
  // The axis the secondary slot stands for (§8.15): the secondary's own axis, or without one the
  // reference axis e: ŷ for X, ẑ for Y, x̂ for Z. A secondary equal to the primary is no table
  // row; it is read as none.
  const bool has_secondary = in.secondary != kNoAxis && in.secondary != ip;
  const int is = has_secondary ? in.secondary : (ip + 1) % 3;
  const int it = 3 - ip - is;  // the remaining (third) axis

  // Primary axis a = n(p_T − p); degenerate (|p_T − p| < ε or no valid target): Q_ref·primary.
  const Vec<N> to_primary = sub(in.primary_target, p);
  const D len = length(to_primary);
  const Vec<N> fallback = mul(q_ref, unit<N>(ip));
  Vec<N> a = fallback;
  if (in.primary_target_valid) {
    const auto ok = len >= eps;
    a = select(ok, scale(one / N::select(ok, len, one), to_primary), fallback);
  }

  // Secondary axis b = GS(candidate, a), the first valid of (§4.2, §8.15): the secondary target
  // direction (when there is a secondary), Q_ref·e, Q_ref·(third axis), then the world axis with
  // the smallest |e·a| (whose residual is at least √(2/3)).
  OptionalUnit<N> b = gram_schmidt(mul(q_ref, unit<N>(is)), a, eps);
  if (has_secondary) b = first_valid(gram_schmidt(sub(in.secondary_target, p), a, eps), b);
  b = first_valid(b, gram_schmidt(mul(q_ref, unit<N>(it)), a, eps));
  b = first_valid(b, gram_schmidt(least_aligned_axis(a), a, zero));

  const bool cyclic = (ip + 1) % 3 == is;
  const Vec<N> third = cyclic ? cross(a, b.v) : cross(b.v, a);
  Vec<N> cols[3];
  cols[ip] = a;
  cols[is] = b.v;
  cols[it] = third;
  return from_columns(cols[0], cols[1], cols[2]);
}

// ---- §3 with the §4 constraints -----------------------------------------------------------------

// §3: what each node keeps.
template <class N>
struct NodeState {
  Vec<N> p;
  Mat<N> Q, L;
  Vec<N> sigma, kappa;
};

// A node's own inputs (§2): translation, rotation R_loc, unique and classical scale.
template <class N>
struct LocalInputs {
  Vec<N> t;
  Mat<N> R;
  Vec<N> u, c;
};

// What a node's active constraint targets and billboard links give (each read only when present).
template <class N>
struct ConstraintTargets {
  bool has_position = false;
  Vec<N> position{};  // the PositionConstraint target's p
  bool has_orientation = false;
  Mat<N> orientation{};  // the OrientationConstraint target's Q
  // Direction (aims X), UpVector (Y), PreferredAxis (Z): the targets' p.
  bool has_aim[3] = {false, false, false};
  Vec<N> aim_target[3]{};
  bool billboard = false;  // §8.6 (without an aim constraint)
  bool has_lookat = false, has_upper = false;
  Vec<N> lookat{}, upper{};  // the linked Objs' p
  bool has_unique_scale = false;
  Vec<N> unique_scale{};  // the UniqueScaleConstraint target's σ
  bool has_classical_scale = false;
  Vec<N> classical_scale{};  // the ClassicalScaleConstraint target's κ
};

// §3 composition with the §4 constraints in the order position, rotation, scale, and the §8.6
// billboard frame.
template <class N>
NodeState<N> constrained_state(const NodeState<N>& parent, const LocalInputs<N>& local,
                               const ConstraintTargets<N>& targets) {
  using D = typename N::D;
  NodeState<N> s;
  // Position.
  s.p = add(mul(parent.L, hadamard(parent.sigma, local.t)), parent.p);
  if (targets.has_position) s.p = targets.position;
  // The node aims from its position as it is kept (N::kept), where its targets' positions come
  // from: an aim at a target the engine keeps at the node's own position is then exactly 0 and
  // takes §4.2's degenerate branch, as in the reference, not the direction of a rounding.
  for (auto& x : s.p.v) x = N::kept(x);

  // Rotation (§4.2): a constraint frame R_cns gives Q = R_cns·R_loc, L = Q·diag(c).
  bool constrained = true;
  Mat<N> r_cns;
  if (targets.has_orientation) {
    r_cns = targets.orientation;
  } else {
    // In priority order Direction > UpVector > PreferredAxis; a third is ignored
    // (rotation-constraint-conflict).
    AimInput<N> aim;
    int aims = 0;
    for (int axis = 0; axis < 3 && aims < 2; ++axis) {
      if (!targets.has_aim[axis]) continue;
      if (aims == 0) {
        aim.primary = axis;
        aim.primary_target = targets.aim_target[axis];
      } else {
        aim.secondary = axis;
        aim.secondary_target = targets.aim_target[axis];
      }
      ++aims;
    }
    if (aims > 0) {
      r_cns = aim_frame(aim, s.p, parent.Q);
    } else if (targets.billboard) {  // §8.6: row Z | Y, or Z | none without the upper Obj
      aim.primary = 2;
      aim.primary_target_valid = targets.has_lookat;
      if (targets.has_lookat) aim.primary_target = targets.lookat;
      if (targets.has_upper) {
        aim.secondary = 1;
        aim.secondary_target = targets.upper;
      }
      r_cns = aim_frame(aim, s.p, parent.Q);
    } else {
      constrained = false;
    }
  }
  Mat<N> base;  // L before the node's own classical scale
  if (constrained) {
    s.Q = mul(r_cns, local.R);
    base = s.Q;  // classical shear from the ancestors is dropped
  } else {
    s.Q = mul(parent.Q, local.R);
    base = mul(parent.L, local.R);
  }
  s.L = mul_diagonal(base, local.c);

  // Scale.
  s.sigma = hadamard(parent.sigma, local.u);
  s.kappa = hadamard(parent.kappa, local.c);
  if (targets.has_unique_scale) s.sigma = targets.unique_scale;
  if (targets.has_classical_scale) {
    const D zero(0.0), one(1.0);
    Vec<N> ratio;  // κ_T / κ_p, 0 where κ_p is 0
    for (int i = 0; i < 3; ++i) {
      const auto z = parent.kappa.v[i] == zero;
      ratio.v[i] =
          N::select(z, zero, targets.classical_scale.v[i] / N::select(z, one, parent.kappa.v[i]));
    }
    s.L = mul_diagonal(base, ratio);
    s.kappa = targets.classical_scale;  // §8.14, also where κ_p has a 0
  }
  return s;
}

// ---- §6 two-bone IK ----------------------------------------------------------------------------

// Bone-length scaling and goal selection are the caller's: the input carries a, b and g.
template <class N>
struct TwoBoneInput {
  Vec<N> root_position;   // p: the ChainRoot's world origin
  Mat<N> root_rotation;   // Q_C
  Vec<N> goal;            // g
  typename N::D length0;  // a (already scaled and clamped at 0)
  typename N::D length1;  // b
  PlaneSource plane = PlaneSource::kRootZ;
  Vec<N> plane_target;       // p_U or p_P (read only when plane is not kRootZ)
  typename N::D resplane_y;  // Joint0's resplane_axis (ax, ay, az): the tilt uses ay, az
  typename N::D resplane_z;
  typename N::D bend_sign;  // s: +1 (UP) unless Joint0's DOWN flag, then −1
};

template <class N>
struct TwoBoneSolution {
  Vec<N> joint0_position;  // p
  Mat<N> joint0_rotation;  // R0
  Vec<N> joint1_position;  // knee k
  Mat<N> joint1_rotation;  // R1
  Vec<N> tip;              // q
};

// Root-Z base normal: Ẑb = GS(Q_C·ẑ, X̂), falling back to X̂ × GS(Q_C·ŷ, X̂), then
// X̂ × GS(Q_C·x̂, X̂); these use the absolute ε (§8.23). For an orthonormal Q_C one of the three
// always succeeds; the last resort (the world axis least aligned with X̂, as in the IK research
// §3.6) is reached only with a degenerate Q_C.
template <class N>
Vec<N> root_z_normal(const Mat<N>& q_c, const Vec<N>& x_hat) {
  using D = typename N::D;
  const D eps(1e-6), zero(0.0);
  const OptionalUnit<N> z = gram_schmidt(mul(q_c, unit<N>(2)), x_hat, eps);
  const OptionalUnit<N> y = gram_schmidt(mul(q_c, unit<N>(1)), x_hat, eps);
  const OptionalUnit<N> x = gram_schmidt(mul(q_c, unit<N>(0)), x_hat, eps);
  const OptionalUnit<N> last = gram_schmidt(least_aligned_axis(x_hat), x_hat, zero);
  Vec<N> r = select(x.valid, cross(x_hat, x.v), last.v);
  r = select(y.valid, cross(x_hat, y.v), r);
  return select(z.valid, z.v, r);
}

template <class N>
TwoBoneSolution<N> solve_two_bone(const TwoBoneInput<N>& in) {
  using D = typename N::D;
  const D zero(0.0), one(1.0), eps(1e-6);
  const Vec<N>& p = in.root_position;
  const Mat<N>& q_c = in.root_rotation;
  const D a = in.length0, b = in.length1;

  // Plane: A = g − p, d = |A|, X̂ = A/d; if d ≤ 1e-6·max(1, a+b): X̂ = Q_C·x̂, d = 0.
  const Vec<N> to_goal = sub(in.goal, p);
  const D goal_distance = length(to_goal);
  const auto near = goal_distance <= D(1e-6) * N::max(one, a + b);
  const Vec<N> x_hat =
      select(near, mul(q_c, unit<N>(0)), scale(one / N::select(near, one, goal_distance), to_goal));
  const D d = N::select(near, zero, goal_distance);

  // Base frame from Joint0's AnimGroup: UpVector, PreferredAxis, else root-Z. A target residual
  // shorter than ε·max(1, |target − p|) falls to root-Z.
  Vec<N> z_b = root_z_normal(q_c, x_hat);
  Vec<N> y_b = cross(z_b, x_hat);
  if (in.plane != PlaneSource::kRootZ) {
    const Vec<N> to_target = sub(in.plane_target, p);
    const OptionalUnit<N> r = gram_schmidt(to_target, x_hat, eps * N::max(one, length(to_target)));
    if (in.plane == PlaneSource::kUpVector) {  // Ŷb = GS(p_U − p, X̂), Ẑb = X̂ × Ŷb
      y_b = select(r.valid, r.v, y_b);
      z_b = select(r.valid, cross(x_hat, r.v), z_b);
    } else {  // Ẑb = GS(p_P − p, X̂), Ŷb = Ẑb × X̂
      z_b = select(r.valid, r.v, z_b);
      y_b = select(r.valid, cross(r.v, x_hat), y_b);
    }
  }

  // Tilt by resplane_axis (ax, ay, az): Ẑ = n(ay·Ŷb + az·Ẑb) (Ẑb if shorter than ε), Ŷ = Ẑ × X̂.
  const Vec<N> tilt = add(scale(in.resplane_y, y_b), scale(in.resplane_z, z_b));
  const D tilt_length = length(tilt);
  const auto flat = tilt_length < eps;
  const Vec<N> z_hat = select(flat, z_b, scale(one / N::select(flat, one, tilt_length), tilt));
  const Vec<N> y_hat = cross(z_hat, x_hat);

  // Knee angle α by reach case: 0 out of reach (or a = b = 0: straight toward the goal); too
  // close 0 (a ≥ b) or π; else cos α = clamp((a² + d² − b²)/(2ad), −1, 1).
  const D s = in.bend_sign;
  const auto reach = d >= a + b;
  const auto close = d <= N::abs(a - b);
  const D safe = N::select(N::mask_or(reach, close), one, D(2.0) * a * d);
  const D c_alpha = N::clamp1((a * a + d * d - b * b) / safe);
  const D cos_alpha =
      N::select(reach, one, N::select(close, N::select(a >= b, one, D(-1.0)), c_alpha));
  D knee_cos, knee_sin;  // cos α, sin α
  if constexpr (N::kAngles == Angles::kTrigonometric) {
    const D alpha = std::acos(cos_alpha);
    knee_cos = std::cos(alpha);
    knee_sin = std::sin(alpha);
  } else {
    knee_cos = cos_alpha;
    knee_sin = N::select(N::mask_or(reach, close), zero, N::sqrt(one - c_alpha * c_alpha));
  }
  // k = p + x·X̂ − s·h·Ŷ with x = a cos α, h = a sin α.
  const D kx = a * knee_cos;
  const D kh = a * knee_sin;
  const Vec<N> bone0 = sub(scale(kx, x_hat), scale(s * kh, y_hat));
  const Vec<N> knee = add(p, bone0);

  // Frames: X0 = (x·X̂ − s·h·Ŷ)/a (X̂ when a = 0 exactly), R0 = [X0, Ẑ×X0, Ẑ].
  const auto zero_a = a == zero;
  const Vec<N> x0 = select(zero_a, x_hat, scale(one / N::select(zero_a, one, a), bone0));
  const Mat<N> r0 = from_columns(x0, cross(z_hat, x0), z_hat);
  // cos γ = clamp((a²+b²−d²)/(2ab), −1, 1) (γ = π when ab = 0), β = π − γ, R1 = R0·Rz(s·β).
  const D ab = a * b;
  const auto no_ab = ab == zero;
  const D c_gamma = N::select(
      no_ab, D(-1.0), N::clamp1((a * a + b * b - d * d) / (D(2.0) * N::select(no_ab, one, ab))));
  D bend_cos, bend_sin, bend_minus_sin;  // cos(s·β), sin(s·β), −sin(s·β)
  if constexpr (N::kAngles == Angles::kTrigonometric) {
    const D beta = std::numbers::pi - std::acos(c_gamma);
    const D angle = s * beta;
    bend_cos = std::cos(angle);
    bend_sin = std::sin(angle);
    bend_minus_sin = -bend_sin;
  } else {  // cos β = −cos γ, sin β = sin γ
    bend_cos = zero - c_gamma;
    bend_sin = s * N::sqrt(one - c_gamma * c_gamma);
    bend_minus_sin = zero - bend_sin;
  }
  const Mat<N> bend{{bend_cos, bend_sin, zero, bend_minus_sin, bend_cos, zero, zero, zero, one}};
  const Mat<N> r1 = mul(r0, bend);

  TwoBoneSolution<N> out;
  out.joint0_position = p;
  out.joint0_rotation = r0;
  out.joint1_position = knee;
  out.joint1_rotation = r1;
  out.tip = add(knee, scale(b, column(r1, 0)));  // q = k + b·X1
  return out;
}

}  // namespace niff2::reference::detail
