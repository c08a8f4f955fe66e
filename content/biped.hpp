// The bundled character: a walking biped, generated in code (data/biped.niff is its output,
// `niff2 make-biped OUT` writes it again).
//
//   niff2::File walk = niff2::content::make_biped();          // sizes finalised, validates clean
//   std::vector<std::uint8_t> bytes = niff2::write_file(walk); // == data/biped.niff
//
// Conventions: Y up, metres, the figure faces +Z and walks in place (a treadmill walk: the
// stance foot slides back under the body), ground plane y = 0. One walk cycle (a left and a
// right step) is kBipedCycleFrames frames at kBipedFrameRate frames per second; every channel
// loops: its first and last keys (frames 0 and kBipedCycleFrames) are equal, value,
// differential and interpolation type. The clip range is [0, kBipedCycleFrames].
//
// The rig (38 nodes: 30 Objs, 2 ChainRoots, 4 Joints, 2 Effectors):
//
//   Pelvis ── Spine ── Chest ── Neck ── Head ── HeadTop, Nose
//     │                  ├── L_Clavicle ── L_Shoulder ── L_Elbow ── L_Wrist ── L_Hand ── L_Fingers
//     │                  └── R_Clavicle ── R_Shoulder ── R_Elbow ── R_Wrist ── R_Hand ── R_Fingers
//     ├── ChainRoot L_Hip ── Joint L_Thigh ── Joint L_Shin ── Effector L_Ankle ── L_Foot ── L_Heel,
//     L_Toe └── ChainRoot R_Hip ── Joint R_Thigh ── Joint R_Shin ── Effector R_Ankle ── R_Foot ──
//     R_Heel, R_Toe
//   helpers on the scene root: L_FootTarget, R_FootTarget, LookTarget, HeadUp, R_KneePole
//
// Channels (every NIFF2 interpolation type, each rotation representation but RotateAxis):
//  * Pelvis: HERMITE Translation (bob twice a cycle, lateral sway), HERMITE RotateY (hip twist)
//    and RotateZ (hip tilt), order ZXY. Spine: LINEAR RotateX (lean). Chest: HERMITE RotateY
//    (counter-twist) and HERMITE UniqueScale (breathing). Neck: CONST RotateX.
//  * Head: a look-at, DirectionConstraint (its X axis) toward LookTarget, UpVector (its Y axis)
//    toward HeadUp. LookTarget has FULL Translation keys (one a frame), sweeping side to side.
//  * Arms: HERMITE RotateX swing opposite the legs and CONST RotateZ on the shoulders, LINEAR
//    RotateX on the elbows, HERMITE OrientationXY on the wrists, FULL RotateX on the fingers.
//  * Legs: two-bone IK chains. The left Effector's goal is a PositionConstraint on
//    L_FootTarget; the right Effector's goal is its own keyed Translation (a world position).
//    The left knee plane comes from Joint0's resplane axis (0, 1, 0); the right from an
//    UpVector constraint of Joint0 toward R_KneePole (knee DOWN, so it bends toward the pole).
//    Both foot targets move on LINEAR (stance) and HERMITE (heel rise, swing) Translation keys;
//    the right one is the left one half a cycle later.
//  * Feet: L_Foot and R_Foot hang on the Effectors and take their foot target's orientation
//    through an OrientationConstraint (the targets' HERMITE/CONST RotateX pitch: flat in stance,
//    heel rise to toe-off, toe up before heel strike). Heel and toe sit on the ground (y = 0)
//    while the foot is planted.
#pragma once

#include <cstdint>

#include "niff2/file.hpp"

namespace niff2::content {

inline constexpr std::uint32_t kBipedCycleFrames = 32;
inline constexpr std::uint32_t kBipedFrameRate = 30;

// The walking biped described above. Same result on every call.
File make_biped();

}  // namespace niff2::content
