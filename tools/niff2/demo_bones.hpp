// Which side of the body a bone is on, guessed from its node's name, so the crowd picture can
// colour left and right apart: "L_Arm", "LeftArm", "Arm_L_1", "LLeg" are left (an L or R before
// a capital is a side prefix); the mirrored names are right; anything else is the centre.
#pragma once

#include <string>

namespace niff2::demo {

inline bool side_prefix(const std::string& n, char side) {
  return n.size() >= 2 && n[0] == side && n[1] >= 'A' && n[1] <= 'Z';
}
inline bool is_left(const std::string& n) {
  return side_prefix(n, 'L') || n.rfind("L_", 0) == 0 || n.rfind("l_", 0) == 0 ||
         n.rfind("Left", 0) == 0 || n.rfind("left", 0) == 0 || n.find("_L_") != std::string::npos;
}
inline bool is_right(const std::string& n) {
  return side_prefix(n, 'R') || n.rfind("R_", 0) == 0 || n.rfind("r_", 0) == 0 ||
         n.rfind("Right", 0) == 0 || n.rfind("right", 0) == 0 || n.find("_R_") != std::string::npos;
}

}  // namespace niff2::demo
