// SEMANTICS.md §6 two-bone IK on doubles: the rule body of rule_bodies.hpp, which the engine
// shares, on the reference's number policy.
#include "reference/reference_doubles.hpp"
#include "reference/rules.hpp"

namespace niff2::reference {

IkSolution solve_two_bone(const IkInput& in) {
  detail::TwoBoneInput<ReferenceDoubles> body;
  body.root_position = to_bodies(in.root_position);
  body.root_rotation = to_bodies(in.root_rotation);
  body.goal = to_bodies(in.goal);
  body.length0 = in.length0;
  body.length1 = in.length1;
  body.plane = in.plane;
  body.plane_target = to_bodies(in.plane_target);
  body.resplane_y = in.resplane_axis[1];
  body.resplane_z = in.resplane_axis[2];
  body.bend_sign = in.bend_down ? -1.0 : 1.0;
  const detail::TwoBoneSolution<ReferenceDoubles> solved = detail::solve_two_bone(body);

  IkSolution out;
  out.joint0_position = from_bodies(solved.joint0_position);
  out.joint0_rotation = from_bodies(solved.joint0_rotation);
  out.joint1_position = from_bodies(solved.joint1_position);
  out.joint1_rotation = from_bodies(solved.joint1_rotation);
  out.tip = from_bodies(solved.tip);
  return out;
}

}  // namespace niff2::reference
