#include "biped.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "generate.hpp"
#include "model_builder.hpp"
#include "niff2/io.hpp"

namespace niff2::content {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kOmega = 2 * kPi;  // one cycle per phase unit
constexpr u32 kCycle = kBipedCycleFrames;

template <std::size_t N>
using Vec = std::array<double, N>;

// A channel being authored in double precision: keys with values and per-frame slopes.
template <std::size_t N>
struct CurveKey {
  u32 frame = 0;
  u32 interpolation = interp::kConst;
  Vec<N> value{};
  Vec<N> slope{};
};
template <std::size_t N>
using Curve = std::vector<CurveKey<N>>;

// The phase in [0, 1) of a frame; frame kCycle gives 0, so first and last keys come out equal.
double phase_of(u32 frame) {
  return static_cast<double>(frame % kCycle) / static_cast<double>(kCycle);
}

// Keys every `step` frames over one cycle of a periodic function of the phase, slopes (per
// frame) from a central difference. The last key is a copy of the first.
template <std::size_t N, class F>
Curve<N> sampled(u32 step, u32 interpolation, F f) {
  Curve<N> c;
  for (u32 frame = 0; frame < kCycle; frame += step) {
    const double ph = phase_of(frame);
    const double h = 1e-4;
    const Vec<N> a = f(ph + h), b = f(ph - h);
    CurveKey<N> k;
    k.frame = frame;
    k.interpolation = interpolation;
    k.value = f(ph);
    if (interpolation == interp::kHermite)
      for (std::size_t i = 0; i < N; ++i) k.slope[i] = (a[i] - b[i]) / (2 * h * kCycle);
    c.push_back(k);
  }
  CurveKey<N> last = c.front();
  last.frame = kCycle;
  c.push_back(last);
  return c;
}

template <std::size_t N>
Curve<N> constant(Vec<N> v) {
  return {CurveKey<N>{0, interp::kConst, v, {}}};
}

// Value and slope of a curve at time t (SEMANTICS.md §1), t inside [first key, last key].
template <std::size_t N>
std::pair<Vec<N>, Vec<N>> sample(const Curve<N>& c, double t) {
  std::size_t i = 0;
  while (i + 2 < c.size() && static_cast<double>(c[i + 1].frame) <= t) ++i;
  const CurveKey<N>& k0 = c[i];
  const CurveKey<N>& k1 = c[i + 1];
  const double d = static_cast<double>(k1.frame - k0.frame);
  const double u = (t - static_cast<double>(k0.frame)) / d;
  Vec<N> v{}, s{};
  for (std::size_t j = 0; j < N; ++j) {
    const double p0 = k0.value[j], p1 = k1.value[j];
    switch (k0.interpolation) {
      case interp::kLinear:
        v[j] = p0 + u * (p1 - p0);
        s[j] = (p1 - p0) / d;
        break;
      case interp::kHermite: {
        const double v0 = k0.slope[j], v1 = k1.slope[j];
        const double u2 = u * u, u3 = u2 * u;
        v[j] = (2 * u3 - 3 * u2 + 1) * p0 + (-2 * u3 + 3 * u2) * p1 +
               d * ((u3 - 2 * u2 + u) * v0 + (u3 - u2) * v1);
        s[j] = ((6 * u2 - 6 * u) * p0 + (-6 * u2 + 6 * u) * p1) / d + (3 * u2 - 4 * u + 1) * v0 +
               (3 * u2 - 2 * u) * v1;
        break;
      }
      default:  // CONST, FULL: held
        v[j] = p0;
        break;
    }
  }
  return {v, s};
}

// The same looping curve played `shift` frames later: key k moves to (k + shift) mod kCycle, and
// the segment that wraps is split where it crosses the cycle start (a split Hermite segment is
// the same cubic: value and slope of the split point are taken from it).
template <std::size_t N>
Curve<N> shifted(const Curve<N>& c, u32 shift) {
  const u32 wrap = kCycle - shift;  // the old time that becomes the new frame 0
  Curve<N> out;
  bool split_exists = false;
  for (std::size_t i = 0; i + 1 < c.size(); ++i) {
    CurveKey<N> k = c[i];
    if (k.frame == wrap) split_exists = true;
    k.frame = (k.frame + shift) % kCycle;
    out.push_back(k);
  }
  if (!split_exists) {
    std::size_t i = 0;
    while (i + 2 < c.size() && c[i + 1].frame <= wrap) ++i;
    CurveKey<N> k;
    k.frame = 0;
    k.interpolation = c[i].interpolation;
    auto [v, s] = sample(c, static_cast<double>(wrap));
    k.value = v;
    k.slope = k.interpolation == interp::kHermite ? s : Vec<N>{};
    out.push_back(k);
  }
  std::sort(out.begin(), out.end(),
            [](const CurveKey<N>& a, const CurveKey<N>& b) { return a.frame < b.frame; });
  CurveKey<N> last = out.front();
  last.frame = kCycle;
  out.push_back(last);
  return out;
}

// Stored values are rounded to 1e-5 first, so the file does not depend on the last bit of a
// libm's sin and cos.
Float32 quantize(double v) {
  return Float32(static_cast<float>(std::round(v * 1e5) / 1e5));
}

template <std::size_t N>
std::vector<Key<N>> keys_of(const Curve<N>& c) {
  std::vector<Key<N>> keys;
  for (const CurveKey<N>& ck : c) {
    Key<N> k;
    k.interpolation = ck.interpolation;
    k.key = ck.frame;
    for (std::size_t i = 0; i < N; ++i) {
      k.value[i] = quantize(ck.value[i]);
      k.differential[i] = quantize(ck.slope[i]);
    }
    keys.push_back(k);
  }
  return keys;
}

ChannelBlock& block(GroupBuilder& g) {
  return *g.raw().channels;  // ModelBuilder::group() always creates the block
}

void set_translation(GroupBuilder& g, const Curve<3>& c) {
  block(g).translation = keys_of(c);
  block(g).use_animation_channel |= channel_bit(Channel::kTranslation);
}
void set_unique_scale(GroupBuilder& g, const Curve<3>& c) {
  block(g).unique_scale = keys_of(c);
  block(g).use_animation_channel |= channel_bit(Channel::kUniqueScale);
}
void set_rotate(GroupBuilder& g, Channel axis, const Curve<1>& c) {
  ChannelBlock& b = block(g);
  auto& keys = axis == Channel::kRotateX   ? b.rotate_x
               : axis == Channel::kRotateY ? b.rotate_y
                                           : b.rotate_z;
  keys = keys_of(c);
  b.use_animation_channel |= channel_bit(axis);
}
void set_orientation_xy(GroupBuilder& g, const Curve<6>& c) {
  block(g).orientation_xy = keys_of(c);
  block(g).use_animation_channel |= channel_bit(Channel::kOrientationXY);
}

Vec<3> v3(double x, double y, double z) {
  return {x, y, z};
}
Vec<1> v1(double a) {
  return {a};
}

// ---- the walk ---------------------------------------------------------------------------------
// Phase 0: the left heel strikes at z = +kStride (forward), the right foot is mid-stance.

constexpr double kStride = 0.27;    // foot travel ±kStride along z in stance
constexpr double kAnkle = 0.08;     // ankle height of a planted foot (heel and toe at y = 0)
constexpr double kFootX = 0.11;     // feet's lateral offset
constexpr u32 kHeelRise = 14;       // left heel leaves the ground
constexpr u32 kToeOff = 20;         // left toe leaves the ground (stance 0..20, 62.5 %)
constexpr u32 kMidSwing = 26;       // left foot at its highest
constexpr double kSwingTop = 0.19;  // ankle height mid-swing
constexpr double kToeOffY = 0.137;  // ankle height at toe-off (the foot pivots on the toe)
constexpr double kToeOffPitch = 0.45;

// The stance foot slides back at a constant speed (the treadmill).
constexpr double kStanceSpeed = -2 * kStride / kToeOff;

// The left foot target's translation: LINEAR in flat stance, HERMITE from heel rise on.
Curve<3> left_foot_translation() {
  const double zr = kStride + kStanceSpeed * kHeelRise;  // where the heel rises
  return {
      {0, interp::kLinear, v3(kFootX, kAnkle, kStride), v3(0, 0, 0)},
      {kHeelRise, interp::kHermite, v3(kFootX, kAnkle, zr), v3(0, 0.006, kStanceSpeed)},
      {kToeOff, interp::kHermite, v3(kFootX, kToeOffY, -kStride), v3(0, 0.009, kStanceSpeed)},
      {kMidSwing, interp::kHermite, v3(kFootX, kSwingTop, 0), v3(0, 0, 0.075)},
      {kCycle, interp::kLinear, v3(kFootX, kAnkle, kStride), v3(0, 0, 0)},
  };
}

// The left foot's pitch (RotateX, positive tips the toe down): flat (CONST) in stance, heel
// rise to toe-off, a little toe-up before the heel strikes.
Curve<1> left_foot_pitch() {
  return {
      {0, interp::kConst, v1(0), v1(0)},
      {kHeelRise, interp::kHermite, v1(0), v1(0)},
      {kToeOff, interp::kHermite, v1(kToeOffPitch), v1(0.1)},
      {kMidSwing, interp::kHermite, v1(0.05), v1(-0.03)},
      {kCycle, interp::kConst, v1(0), v1(0)},
  };
}

Curve<3> mirrored_x(Curve<3> c) {
  for (auto& k : c) {
    k.value[0] = -k.value[0];
    k.slope[0] = -k.slope[0];
  }
  return c;
}

}  // namespace

File make_biped() {
  ModelBuilder b;
  b.file() = make_minimal_niff2();  // every list of a NIFF2 file, in physical order
  b.scene().name_index = b.name("biped_scene");

  std::vector<u32> top_level;
  auto make_obj = [&](const std::string& name, u32 parent) {
    ObjBuilder o = b.obj(name);
    if (parent != kNone) {
      o.parent(parent);
      b.obj_at(parent).child(o);
    }
    return o;
  };
  auto make_group = [&](const std::string& node) {
    GroupBuilder g = b.group(node + "_Animation");
    g.raw().frame_rate = kBipedFrameRate;
    return g;
  };
  // An Obj with its own AnimGroup and a constant translation (the bone offset from its parent).
  auto bone = [&](const std::string& name, u32 parent, Vec<3> offset) {
    ObjBuilder o = make_obj(name, parent);
    GroupBuilder g = make_group(name);
    set_translation(g, constant(offset));
    o.anim(g);
    return std::pair<ObjBuilder, GroupBuilder>{o, g};
  };

  // ---- torso and head
  auto [pelvis, pelvis_g] = bone("Pelvis", kNone, {});
  top_level.push_back(pelvis);
  pelvis_g.rot_order(rot_order::kZXY);
  set_translation(pelvis_g, sampled<3>(4, interp::kHermite, [](double ph) {
                    return v3(0.025 * std::sin(kOmega * ph),
                              1.02 + 0.022 * std::cos(2 * kOmega * (ph - 0.31)), 0);
                  }));
  set_rotate(pelvis_g, Channel::kRotateY, sampled<1>(4, interp::kHermite, [](double ph) {
               return v1(-0.09 * std::cos(kOmega * ph));
             }));
  set_rotate(pelvis_g, Channel::kRotateZ, sampled<1>(4, interp::kHermite, [](double ph) {
               return v1(0.04 * std::sin(kOmega * (ph - 0.06)));
             }));

  auto [spine, spine_g] = bone("Spine", pelvis, v3(0, 0.12, 0));
  set_rotate(spine_g, Channel::kRotateX, sampled<1>(8, interp::kLinear, [](double ph) {
               return v1(0.05 + 0.02 * std::cos(2 * kOmega * (ph - 0.31)));
             }));
  auto [chest, chest_g] = bone("Chest", spine, v3(0, 0.26, 0));
  set_rotate(chest_g, Channel::kRotateY, sampled<1>(4, interp::kHermite, [](double ph) {
               return v1(0.11 * std::cos(kOmega * ph));
             }));
  set_unique_scale(chest_g, sampled<3>(8, interp::kHermite, [](double ph) {
                     const double s = std::sin(2 * kOmega * ph);
                     return v3(1 + 0.01 * s, 1, 1 + 0.015 * s);
                   }));
  auto [neck, neck_g] = bone("Neck", chest, v3(0, 0.13, 0));
  set_rotate(neck_g, Channel::kRotateX, constant(v1(-0.06)));
  auto [head, head_g] = bone("Head", neck, v3(0, 0.09, 0));
  bone("HeadTop", head, v3(0, 0.17, 0));  // the head's Y axis is up (UpVector)
  bone("Nose", head, v3(0.11, 0.04, 0));  // its X axis looks at the target (Direction)

  // ---- arms (the left arm swings back while the left leg is forward)
  for (int side = 0; side < 2; ++side) {
    const std::string p = side == 0 ? "L_" : "R_";
    const double sx = side == 0 ? 1.0 : -1.0;
    const double lag = side == 0 ? 0.0 : 0.5;
    auto [clavicle, clavicle_g] = bone(p + "Clavicle", chest, v3(sx * 0.03, 0.09, 0));
    auto [shoulder, shoulder_g] = bone(p + "Shoulder", clavicle, v3(sx * 0.15, -0.02, 0));
    set_rotate(shoulder_g, Channel::kRotateX, sampled<1>(4, interp::kHermite, [lag](double ph) {
                 return v1(0.38 * std::cos(kOmega * (ph - lag)));
               }));
    set_rotate(shoulder_g, Channel::kRotateZ, constant(v1(sx * 0.08)));
    auto [elbow, elbow_g] = bone(p + "Elbow", shoulder, v3(0, -0.28, 0));
    set_rotate(elbow_g, Channel::kRotateX, sampled<1>(4, interp::kLinear, [lag](double ph) {
                 return v1(-(0.22 + 0.28 * (0.5 - 0.5 * std::cos(kOmega * (ph - lag)))));
               }));
    auto [wrist, wrist_g] = bone(p + "Wrist", elbow, v3(0, -0.25, 0));
    set_orientation_xy(wrist_g, sampled<6>(8, interp::kHermite, [lag](double ph) {
                         const double beta = -0.1 - 0.08 * std::sin(kOmega * (ph - lag));
                         return Vec<6>{1, 0, 0, 0, std::cos(beta), std::sin(beta)};
                       }));
    auto [hand, hand_g] = bone(p + "Hand", wrist, v3(0, -0.08, 0));
    set_rotate(hand_g, Channel::kRotateX, sampled<1>(1, interp::kFull, [lag](double ph) {
                 return v1(-0.1 - 0.1 * std::sin(kOmega * (ph - lag)));
               }));
    bone(p + "Fingers", hand, v3(0, -0.07, 0));
  }

  // ---- helpers on the scene root: IK goals, foot orientations, look-at and knee pole targets
  auto helper = [&](const std::string& name) {
    auto og = bone(name, kNone, {});
    top_level.push_back(og.first);
    return og;
  };
  const Curve<3> left_foot = left_foot_translation();
  const Curve<3> right_foot = mirrored_x(shifted(left_foot, kCycle / 2));
  auto [l_target, l_target_g] = helper("L_FootTarget");
  set_translation(l_target_g, left_foot);
  set_rotate(l_target_g, Channel::kRotateX, left_foot_pitch());
  auto [r_target, r_target_g] = helper("R_FootTarget");
  set_translation(r_target_g, right_foot);
  set_rotate(r_target_g, Channel::kRotateX, shifted(left_foot_pitch(), kCycle / 2));
  auto [look, look_g] = helper("LookTarget");
  set_translation(look_g, sampled<3>(1, interp::kFull, [](double ph) {
                    return v3(0.35 * std::sin(kOmega * ph), 1.55 + 0.04 * std::sin(2 * kOmega * ph),
                              3.0);
                  }));
  auto [head_up, head_up_g] = helper("HeadUp");
  set_translation(head_up_g, constant(v3(0, 2.5, 0)));
  auto [pole, pole_g] = helper("R_KneePole");
  set_translation(pole_g, constant(v3(-kFootX, 0.5, 1.5)));

  head_g.constraint(Constraint::kDirection, NodeList::kObj, look);
  head_g.constraint(Constraint::kUpVector, NodeList::kObj, head_up);

  // ---- legs: ChainRoot (hip) → Joint0 (thigh) → Joint1 (shin) → Effector (ankle) → foot
  for (int side = 0; side < 2; ++side) {
    const std::string p = side == 0 ? "L_" : "R_";
    const double sx = side == 0 ? 1.0 : -1.0;
    ChainRootBuilder hip = b.chain_root(p + "Hip");
    GroupBuilder hip_g = make_group(p + "Hip");
    set_translation(hip_g, constant(v3(sx * 0.10, -0.07, 0)));
    hip.anim(hip_g);
    pelvis.chain_root(hip);

    JointBuilder thigh = b.joint(0.46f, p + "Thigh");
    JointBuilder shin = b.joint(0.45f, p + "Shin");
    shin.second();
    EffectorBuilder ankle = b.effector(p + "Ankle");
    hip.first_joint(thigh);
    thigh.next(shin);
    shin.effector(ankle);
    GroupBuilder ankle_g = make_group(p + "Ankle");
    ankle.anim(ankle_g);
    if (side == 0) {
      // Knee plane from the resplane axis: Ẑ = Ŷb (lateral), the knee bends forward (UP).
      thigh.resplane({0, 1, 0});
      ankle_g.constraint(Constraint::kPosition, NodeList::kObj, l_target);
    } else {
      // Knee plane toward a pole in front of the knee; DOWN bends the knee toward it.
      GroupBuilder thigh_g = make_group(p + "Thigh");
      thigh_g.constraint(Constraint::kUpVector, NodeList::kObj, pole);
      thigh.anim(thigh_g);
      thigh.down();
      set_translation(ankle_g, right_foot);  // the goal, a world position
    }

    ObjBuilder foot = make_obj(p + "Foot", kNone);
    GroupBuilder foot_g = make_group(p + "Foot");
    foot_g.constraint(Constraint::kOrientation, NodeList::kObj, side == 0 ? l_target : r_target);
    foot.anim(foot_g);
    ankle.hang(foot);
    bone(p + "Heel", foot, v3(0, -kAnkle, -0.05));
    bone(p + "Toe", foot, v3(0, -kAnkle, 0.15));
  }

  b.scene().obj_links = top_level;
  File f = b.build();
  finalize_sizes(f);
  return f;
}

}  // namespace niff2::content
