// The rigs of bench/bench_crowd.cpp, which the tests in tests/crowd/ check against the reference
// (grep for crowd_rigs.hpp there): a 64-node humanoid skeleton with dense HERMITE channels, and
// the same skeleton with IK legs and constraints, and a rig with three levels of detail.
//
//   niff2::File f = niff2::crowd_rigs::make_plain_rig(seed);   // distinct keys per seed
//
// Skeleton (parent of each Obj): hips → spine ×3 → neck → head (+ 12 face bones); per side a
// clavicle → upper arm → forearm → hand → 5 fingers × 3; per side thigh → calf → foot → toe.
// Eleven levels deep, like a game character.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "model_builder.hpp"
#include "niff2/file.hpp"

namespace niff2::crowd_rigs {

inline constexpr std::size_t kRigNodes = 64;

// parents[i] of the 64 skeleton nodes (kNone for the hips).
inline std::array<u32, kRigNodes> skeleton_parents() {
  std::array<u32, kRigNodes> p{};
  p.fill(kNone);
  u32 n = 0;
  const u32 hips = n++;
  u32 spine = hips;
  for (int i = 0; i < 3; ++i) {
    p[n] = spine;
    spine = n++;
  }
  const u32 neck = n++;
  p[neck] = spine;
  const u32 head = n++;
  p[head] = neck;
  for (int side = 0; side < 2; ++side) {
    u32 at = spine;
    for (int i = 0; i < 4; ++i) {  // clavicle, upper arm, forearm, hand
      p[n] = at;
      at = n++;
    }
    const u32 hand = at;
    for (int f = 0; f < 5; ++f) {
      u32 bone = hand;
      for (int i = 0; i < 3; ++i) {
        p[n] = bone;
        bone = n++;
      }
    }
  }
  for (int side = 0; side < 2; ++side) {
    u32 at = hips;
    for (int i = 0; i < 4; ++i) {  // thigh, calf, foot, toe
      p[n] = at;
      at = n++;
    }
  }
  while (n < kRigNodes) p[n++] = head;  // face bones
  return p;
}

// splitmix64
class RigRng {
 public:
  explicit RigRng(std::uint64_t seed) : s_(seed * 0x9e3779b97f4a7c15ull + 1) {}
  float uniform(float lo, float hi) {
    std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return lo + (hi - lo) * static_cast<float>(z >> 40) / 16777216.0f;
  }

 private:
  std::uint64_t s_;
};

// Key frames: `keys` keys spread over [0, frames].
inline std::vector<u32> key_frames(std::size_t keys, u32 frames) {
  std::vector<u32> k(keys);
  for (std::size_t i = 0; i < keys; ++i)
    k[i] = keys == 1 ? 0 : static_cast<u32>((i * frames + (keys - 1) / 2) / (keys - 1));
  return k;
}

// Translation, RotateX/Y/Z and UniqueScale HERMITE keys on one group.
inline void add_dense_channels(content::GroupBuilder g, RigRng& rng, std::size_t keys, u32 frames,
                               std::array<float, 3> offset) {
  const std::vector<u32> at = key_frames(keys, frames);
  ChannelBlock& cb = *g.raw().channels;
  for (std::size_t i = 0; i < keys; ++i) {
    Vec3Key t;
    t.interpolation = interp::kHermite;
    t.key = at[i];
    Vec3Key s = t;
    for (std::size_t c = 0; c < 3; ++c) {
      t.value[c] = offset[c] + rng.uniform(-0.05f, 0.05f);
      t.differential[c] = rng.uniform(-0.01f, 0.01f);
      s.value[c] = rng.uniform(0.9f, 1.1f);
      s.differential[c] = rng.uniform(-0.005f, 0.005f);
    }
    cb.translation.push_back(t);
    cb.unique_scale.push_back(s);
    std::vector<AngleKey>* angle[3] = {&cb.rotate_x, &cb.rotate_y, &cb.rotate_z};
    for (auto* a : angle) {
      AngleKey k;
      k.interpolation = interp::kHermite;
      k.key = at[i];
      k.value[0] = rng.uniform(-0.8f, 0.8f);
      k.differential[0] = rng.uniform(-0.05f, 0.05f);
      a->push_back(k);
    }
  }
  cb.use_animation_channel |= channel_bit(Channel::kTranslation) |
                              channel_bit(Channel::kUniqueScale) | channel_bit(Channel::kRotateX) |
                              channel_bit(Channel::kRotateY) | channel_bit(Channel::kRotateZ);
}

// The 64-node skeleton, every node with Translation, RotateX/Y/Z and UniqueScale, HERMITE,
// `keys` keys per channel over [0, frames]. Different seeds give different keys, same structure.
inline File make_plain_rig(std::uint64_t seed, std::size_t keys = 32, u32 frames = 240) {
  RigRng rng(seed);
  content::ModelBuilder b;
  const auto parents = skeleton_parents();
  for (std::size_t i = 0; i < kRigNodes; ++i) {
    auto g = b.group();
    add_dense_channels(g, rng, keys, frames, {0.0f, i == 0 ? 1.0f : 0.2f, 0.0f});
    auto o = b.obj().anim(g);
    if (parents[i] != kNone) o.parent(parents[i]);
  }
  return b.build();
}

// The skeleton with constraints and IK: the legs are two-bone IK chains (ChainRoot on the hips,
// Joint0 thigh, Joint1 calf, Effector with keyed world-space goals; the foot and toe Objs hang on
// the Effector; Joint0 aims its knee at an animated UpVector target), the head aims at an
// animated look target (Direction), and a prop follows the right hand (Position + Orientation).
inline File make_constrained_rig(std::uint64_t seed, std::size_t keys = 32, u32 frames = 240) {
  RigRng rng(seed);
  content::ModelBuilder b;
  const auto parents = skeleton_parents();
  std::vector<u32> obj(kRigNodes);
  // Skeleton nodes except the leg chains (thigh, calf: replaced by joints).
  const u32 head = 5;
  const u32 right_hand = 6 + 19 + 3;  // second arm: clavicle 25, upper 26, fore 27, hand 28
  for (std::size_t i = 0; i < kRigNodes; ++i) {
    auto g = b.group();
    add_dense_channels(g, rng, keys, frames, {0.0f, i == 0 ? 1.0f : 0.2f, 0.0f});
    obj[i] = b.obj().anim(g);
    if (parents[i] != kNone) b.obj_at(obj[i]).parent(obj[parents[i]]);
  }
  // Look target and knee targets under the hips, with slow translation keys.
  auto animated_target = [&](std::array<float, 3> base) {
    auto g = b.group();
    const std::vector<u32> at = key_frames(8, frames);
    for (u32 k : at)
      g.translation_key(k,
                        {base[0] + rng.uniform(-0.3f, 0.3f), base[1] + rng.uniform(-0.1f, 0.1f),
                         base[2] + rng.uniform(-0.3f, 0.3f)},
                        interp::kLinear);
    return static_cast<u32>(b.obj().anim(g).parent(obj[0]));
  };
  const u32 look = animated_target({0.0f, 1.0f, 2.0f});
  b.group_at(b.objs().elements[obj[head]].anim_link)
      .constraint(Constraint::kDirection, NodeList::kObj, look);
  // A prop following the right hand.
  {
    auto g = b.group();
    g.constraint(Constraint::kPosition, NodeList::kObj, obj[right_hand]);
    g.constraint(Constraint::kOrientation, NodeList::kObj, obj[right_hand]);
    g.rotate_y(0.5f);
    b.obj().anim(g);
  }
  // Leg chains: nodes 44.. (thigh, calf, foot, toe) of each side; thigh and calf Objs stay in the
  // file but hang on the joints instead, the foot and toe hang on the effector.
  for (int side = 0; side < 2; ++side) {
    const u32 thigh = static_cast<u32>(44 + 4 * side);
    const u32 knee_target = animated_target({side == 0 ? 0.3f : -0.3f, 0.5f, 1.0f});
    auto cr = b.chain_root();
    auto j0 = b.joint(0.45f);
    auto j1 = b.joint(0.42f);
    auto e = b.effector();
    cr.first_joint(j0);
    j0.next(j1);
    j1.effector(e);
    if (side == 1) j0.down();
    auto j0g = b.group();
    j0g.constraint(Constraint::kUpVector, NodeList::kObj, knee_target);
    j0.anim(j0g);
    auto eg = b.group();
    for (u32 k : key_frames(keys / 2, frames))
      eg.translation_key(
          k, {side == 0 ? 0.2f : -0.2f, rng.uniform(0.0f, 0.3f), rng.uniform(-0.3f, 0.3f)},
          interp::kLinear);
    e.anim(eg);
    b.obj_at(obj[0]).chain_root(cr);
    b.objs().elements[obj[thigh]].parent_link = kNone;
    b.objs().elements[obj[thigh + 1]].parent_link = kNone;
    j0.hang(obj[thigh]);
    j1.hang(obj[thigh + 1]);
    b.objs().elements[obj[thigh + 2]].parent_link = kNone;
    e.hang(obj[thigh + 2]);
  }
  return b.build();
}

// A rig with three levels of detail (docs/lod.md), like LMS-lod.niff: Obj 0, the switch, has
// obj_lod_link[] to the hips of three skeletons, at kLodDistances:
//   LOD 0 (d < 20): the 64-node skeleton (Objs 1..64);
//   LOD 1 (d < 60): its first 16 nodes (Objs 65..80), with a two-bone IK leg on its hips
//                   (ChainRoot, Joint0, Joint1, Effector with keyed goals: nodes 86..89);
//   LOD 2 (d < 150): its first 4 nodes (Objs 81..84);
// and Obj 85, a prop child of the switch (not LOD-gated), follows LOD 0's right hand (Position +
// Orientation), which keeps that hand's path (hips, spine ×3, clavicle, upper arm, forearm, hand:
// 8 nodes of LOD 0) at every distance. 90 nodes; every Obj but the switch has dense channels.
// Active nodes by hand: d < 20: 66 (every node but LOD 1's 20 and LOD 2's 4); 20 <= d < 60: 30
// (switch, prop, LOD 1's 20, the hand's 8); 60 <= d < 150: 14 (switch, prop, LOD 2's 4, the 8);
// d >= 150: 10 (switch, prop, the 8).
inline constexpr std::array<float, 3> kLodDistances = {20, 60, 150};
inline constexpr std::array<std::size_t, 4> kLodActiveNodes = {66, 30, 14, 10};
inline File make_lod_rig(std::uint64_t seed, std::size_t keys = 32, u32 frames = 240) {
  RigRng rng(seed);
  content::ModelBuilder b;
  const auto parents = skeleton_parents();
  auto sw = b.obj("switch");
  auto skeleton = [&](std::size_t nodes) {
    const u32 first = static_cast<u32>(b.objs().elements.size());
    for (std::size_t i = 0; i < nodes; ++i) {
      auto g = b.group();
      add_dense_channels(g, rng, keys, frames, {0.0f, i == 0 ? 1.0f : 0.2f, 0.0f});
      auto o = b.obj().anim(g);
      if (parents[i] != kNone) o.parent(first + parents[i]);
    }
    return first;
  };
  const u32 lod0 = skeleton(kRigNodes);
  const u32 lod1 = skeleton(16);
  const u32 lod2 = skeleton(4);
  sw.lod(lod0, kLodDistances[0]).lod(lod1, kLodDistances[1]).lod(lod2, kLodDistances[2]);
  {
    const u32 right_hand = lod0 + 6 + 19 + 3;
    auto g = b.group();
    g.constraint(Constraint::kPosition, NodeList::kObj, right_hand);
    g.constraint(Constraint::kOrientation, NodeList::kObj, right_hand);
    g.rotate_y(0.5f);
    b.obj("prop").anim(g).parent(sw);
  }
  auto cr = b.chain_root();
  auto j0 = b.joint(0.45f);
  auto j1 = b.joint(0.42f);
  auto e = b.effector();
  cr.first_joint(j0);
  j0.next(j1);
  j1.effector(e);
  auto eg = b.group();
  for (u32 k : key_frames(keys / 2, frames))
    eg.translation_key(k, {0.2f, rng.uniform(0.0f, 0.3f), rng.uniform(-0.3f, 0.3f)},
                       interp::kLinear);
  e.anim(eg);
  b.obj_at(lod1).chain_root(cr);
  return b.build();
}

}  // namespace niff2::crowd_rigs
