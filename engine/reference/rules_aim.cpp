// SEMANTICS.md §4.2 aim frames, with the degenerate fallbacks of §4.2 and §8.15.
#include "reference/rules.hpp"

namespace niff2::reference {

namespace {

int index_of(Axis a) {
  return static_cast<int>(a);
}

// The reference axis e used without a secondary (§4.2): ŷ for X, ẑ for Y, x̂ for Z. It is also
// the axis the missing secondary stands for, i.e. the table's second column for "none".
Axis reference_axis(Axis primary) {
  switch (primary) {
    case Axis::kX:
      return Axis::kY;
    case Axis::kY:
      return Axis::kZ;
    case Axis::kZ:
    default:
      return Axis::kX;
  }
}

}  // namespace

// Rows of §4.2: X|Y (or none): z = x×y. X|Z: y = z×x. Y|Z (or none): x = y×z. Z|Y: x = y×z.
// Z|none: y = z×x. Every row is "the third axis completes a right-handed frame", which is how it
// is computed here: for a cyclic pair (X,Y), (Y,Z), (Z,X) the third is primary × secondary, for an
// anti-cyclic pair (X,Z), (Z,Y) it is secondary × primary.
Mat3 aim_frame(const AimSpec& spec, const Vec3& p, const Mat3& q_ref) {
  const int ip = index_of(spec.primary);
  // The axis the secondary slot stands for (§8.15): the secondary's own axis, or the reference
  // axis without one. A secondary equal to the primary is no table row; it is read as none.
  const bool has_secondary = spec.secondary.has_value() && *spec.secondary != spec.primary;
  const int is = index_of(has_secondary ? *spec.secondary : reference_axis(spec.primary));
  const int it = 3 - ip - is;  // the remaining (third) axis

  // Primary axis a = n(p_T − p); degenerate (|p_T − p| < ε or no valid target): Q_ref·primary.
  Vec3 a;
  const Vec3 to_primary = spec.primary_target - p;
  if (spec.primary_target_valid && length(to_primary) >= kEpsilon)
    a = (1.0 / length(to_primary)) * to_primary;
  else
    a = q_ref * unit_axis(ip);

  // Secondary axis b = GS(candidate, a), trying in turn (§4.2, §8.15): the secondary target
  // direction (when there is a secondary), Q_ref·e, Q_ref·(third axis), then the world axis
  // with the smallest |e·a|.
  std::optional<Vec3> b;
  if (has_secondary) b = gram_schmidt(spec.secondary_target - p, a, kEpsilon);
  if (!b) b = gram_schmidt(q_ref * unit_axis(is), a, kEpsilon);
  if (!b) b = gram_schmidt(q_ref * unit_axis(it), a, kEpsilon);
  if (!b) b = gram_schmidt(least_aligned_axis(a), a, 0.0);

  const bool cyclic = (ip + 1) % 3 == is;
  const Vec3 third = cyclic ? cross(a, *b) : cross(*b, a);

  Vec3 cols[3];
  cols[ip] = a;
  cols[is] = *b;
  cols[it] = third;
  return Mat3::from_columns(cols[0], cols[1], cols[2]);
}

}  // namespace niff2::reference
