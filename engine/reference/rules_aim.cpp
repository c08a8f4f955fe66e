// SEMANTICS.md §4.2 aim frames on doubles: the rule body of rule_bodies.hpp, which the engine
// shares, on the reference's number policy.
#include "reference/reference_doubles.hpp"
#include "reference/rules.hpp"

namespace niff2::reference {

Mat3 aim_frame(const AimSpec& spec, const Vec3& p, const Mat3& q_ref) {
  detail::AimInput<ReferenceDoubles> in;
  in.primary = static_cast<int>(spec.primary);
  in.primary_target_valid = spec.primary_target_valid;
  in.primary_target = to_bodies(spec.primary_target);
  if (spec.secondary) {
    in.secondary = static_cast<int>(*spec.secondary);
    in.secondary_target = to_bodies(spec.secondary_target);
  }
  return from_bodies(detail::aim_frame(in, to_bodies(p), to_bodies(q_ref)));
}

}  // namespace niff2::reference
