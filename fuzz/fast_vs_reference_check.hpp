// The fast engine against reference::evaluate on a Scene of one or more files, shared by
// fuzz_fast_vs_reference (one file) and fuzz_scene_files_vs_reference (several files with
// external references between them). For every Scene:
//   1. the Scene's diagnostics are well formed (diagnostic_check.hpp); compile() and every
//      evaluation run without a crash, an exception or a sanitizer report;
//   2. every ISA this CPU runs gives matrices bitwise identical to "scalar" (engine.hpp; every
//      NaN one value, testlib/float_bits.hpp), for the Evaluator (plain, looped, one frame per file) and for a
//      Crowd, at every frame;
//   3. every node that is in range at a frame (below), at frames before the first key, on and
//      between keys (fractional) and after the last, plain and looped, in a non-monotonic order
//      (so the Evaluator's cursors move both ways), and with a different frame per file when
//      there are several: the Evaluator and a Crowd (three instances in one block: the clip
//      clamped, the clip looped, and a second clip of the same rig) agree with
//      reference::evaluate to SEMANTICS §7's 1e-4·max(1, |ref|) per matrix entry (the rule of
//      testlib/tolerance.hpp, as in tests/crowd/engine_test_util.hpp compare()).
// A mismatch aborts with the worst entry on stderr.
//
// "In range" (SEMANTICS §7: "on well-conditioned inputs") is decided per node and per frame, so
// that one bad channel or one unstable frame leaves the rest of the input compared:
//   a. every float the node's own evaluation reads at that frame is finite with |x| <= 1e4, as
//      in fuzz_scene_eval.cpp: the values and differentials of the keys around the frame in each
//      key array (key_window: the segment holding the frame and one key either side), the NIFF
//      1.0 records it reads, a Joint's length and resplane axis; a bad key elsewhere in a long
//      channel, or in an AnimGroup no node uses, does not count;
//   b. those keys' frames are <= 2^20 (so they, the probe frames, multiples of 1/8, and their
//      differences are exact in float; a key beyond 2^24 elsewhere in the array does not count:
//      rounding to float keeps the keys in order, so the segment search still finds the frame's
//      segment), a FULL group has at most 2^20 records; and, for the whole clip,
//      compile() kept no piece longer than a frame whole that its rounding check failed
//      (ClipStats::unsplit_segments == 0: budget, RotateAxis, docs/data-layout.md "Long
//      segments") and no one-frame piece failed it either (ClipStats::coarse_pieces == 0: the
//      seed-3 finding of 2026-12-24, regress_coarse_piece.niff, a RotateZ tangent of 2884 whose
//      one-frame piece's float cubic is 1.23 times the tolerance off where the reference is
//      stable); a second clip with such pieces only loses the Crowd instance that plays it;
//   c. the reference is stable at that node and frame: with every nonzero input float x moved
//      by ±2^-22·|x| (two sign patterns; 2 to 4 float ulps of x whatever its size; a key's
//      value by 2^-22 of the largest |value| of its component among it and its neighbours,
//      perturbed() says why), each of the
//      node's reference entries moves by at most half the tolerance (kPerturbation,
//      kStableExcess) and stays finite. This rules out where float and double legitimately part
//      (cancellation between large translations, IK at full extension, aim vectors of nearly
//      coincident nodes, scales near 0): the fast engine rounds its inputs and intermediates by
//      a few float ulps, so a reference that moves by under half the tolerance there leaves the
//      fast engine inside it. The perturbation is relative so that short vectors and small
//      scales get ulps too, not thousands of them (an absolute 2^-22 is 2,000 ulps at 1e-3);
//   d. no reference world entry of the node at that frame, or of a node it depends on, is
//      nonzero and under 2^-102 in magnitude. Below float's normal range (2^-126) a float has
//      fewer than 24 significant bits, too few for §7's relative tolerance once a later
//      division (a ClassicalScaleConstraint's κ_T ⊘ κ_p) carries the rounding into values of
//      order 1 (tests/crowd/subnormal_test.cpp shows this is the whole error). The 2^24 margin
//      covers the products such an entry goes through before the engine stores it.
//   e. every aim of the node at that frame (its aim constraints, a billboard's look-at and upper
//      Obj, a Joint0's goal and plane target) is a vector long enough to be taken from float
//      world positions (keep_aims_resolvable below): the fast engine stores positions in float,
//      and a vector much shorter than the positions it joins is mostly their rounding; an aim of
//      length exactly 0 in the reference only where its two ends are the same floats in the
//      output compared (keep_zero_aims_coincident, after each evaluation, on each output's own).
// a, b, d and e pass to every node that depends on the node (Scene::dependencies(), and every node
// of an IK chain on every other), since its result is computed from the node's; c is measured
// on the node's own result, which already carries its inputs' sensitivity.
//
// The clips are compiled with cubic records, key records or quantised key records
// (CompileOptions::records) by the input's total size in 4-byte words (a file read_file accepts
// is a whole number of them): even, kCubic; 1 modulo 4, kKeys; 3 modulo 4, kQuantisedKeys; so
// that a corpus covers every form; every check is the same for all.
//
// fuzz_crowd_api.cpp (crowd_api_check.hpp) drives the rest of the Crowd's API (layers and
// crossfades against reference::evaluate_blend, remove and add, level of detail, update intervals,
// palettes, the 3×4 layout) with these conditions and four of its own.
//
// Checks 1 and 2 run on every input, in range or not. The counters (Tally) say how much of a
// corpus was compared; the replay prints them, and with NIFF2_FUZZ_VERBOSE set each input
// prints its own.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "diagnostic_check.hpp"
#include "float_bits.hpp"
#include "niff2/engine.hpp"
#include "niff2/io.hpp"
#include "niff2/isa.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"
#include "tolerance.hpp"

namespace niff2::fuzz {

using reference::NodePose;

constexpr float kMaxValue = 1e4f;
constexpr u32 kMaxFrame = 1u << 20;
constexpr double kPerturbation = 0x1p-22;
constexpr double kStableExcess = 0.5;

// How much of a corpus reached the comparison with the reference.
struct Tally {
  std::size_t inputs = 0;       // every input
  std::size_t read = 0;         // a Scene was built (the reader accepted a file)
  std::size_t compared = 0;     // at least one node at one frame compared with the reference
  std::size_t node_frames = 0;  // nodes × frames × (plain, looped, ...) of read inputs
  std::size_t node_frames_compared = 0;  // of those, compared
};
inline Tally tally;

inline void print_tally(const char* target) {
  const auto percent = [](std::size_t a, std::size_t b) {
    return b ? 100.0 * static_cast<double>(a) / static_cast<double>(b) : 0.0;
  };
  std::printf(
      "%s: %zu inputs, %zu read, %zu compared with the reference (%.1f %% of the inputs, "
      "%.1f %% of those read); node-frames compared %zu of %zu (%.1f %%)\n",
      target, tally.inputs, tally.read, tally.compared, percent(tally.compared, tally.inputs),
      percent(tally.compared, tally.read), tally.node_frames_compared, tally.node_frames,
      percent(tally.node_frames_compared, tally.node_frames));
  // NIFF2_FUZZ_MIN_COMPARED=P (the corpus ctests): fail when under P % of the inputs or of
  // their node-frames were compared, so that a condition grown too wide cannot pass unseen.
  if (const char* min = std::getenv("NIFF2_FUZZ_MIN_COMPARED")) {
    const double p = std::atof(min);
    if (percent(tally.compared, tally.inputs) < p ||
        percent(tally.node_frames_compared, tally.node_frames) < p) {
      std::printf("%s: under NIFF2_FUZZ_MIN_COMPARED=%s %% compared\n", target, min);
      std::exit(1);
    }
  }
}

inline bool verbose() {
  static const bool on = std::getenv("NIFF2_FUZZ_VERBOSE") != nullptr;
  return on;
}

// ---- a and b, per node -------------------------------------------------------------------

inline bool moderate(float x) {
  return std::isfinite(x) && std::fabs(x) <= kMaxValue;
}

template <class Channels, class F>  // Channels: [const] ChannelBlock
void for_each_key_array(Channels& c, F&& f) {
  f(c.rotate_axis);
  f(c.rotate_x);
  f(c.rotate_y);
  f(c.rotate_z);
  f(c.orientation_xy);
  f(c.translation);
  f(c.unique_scale);
  f(c.classical_scale);
}

// Calls f(Float32&) on every float of one AnimGroup the evaluator reads, in file order, but
// value(keys, k, q) for component q of key k's value (keys: its array).
template <class Group, class F, class Value>
void for_each_group_float(Group& g, F&& f, Value&& value) {
  auto transform = [&](auto& t) {
    for (auto* v : {&t.translate, &t.rotate, &t.scale})
      for (auto& x : *v) f(x);
  };
  for (auto& r : g.records) {
    if (auto* t = std::get_if<AnimTransform>(&r.body)) transform(*t);
    if (auto* k = std::get_if<AnimKeyBody>(&r.body)) transform(k->transform);
  }
  if (!g.channels) return;
  for_each_key_array(*g.channels, [&](auto& keys) {
    for (std::size_t k = 0; k < keys.size(); ++k) {
      for (std::size_t q = 0; q < keys[k].value.size(); ++q) value(keys, k, q);
      for (auto& d : keys[k].differential) f(d);
    }
  });
}

template <class Joint, class F>
void for_each_joint_float(Joint& j, F&& f) {
  f(j.length);
  for (auto& x : j.resplane_axis) f(x);
}

// The keys of one array (indices [first, last)) an evaluation at `frame` may read: the segment
// that holds the frame, clamped into the array's range (before the first key and after the last
// the engine may evaluate the end segment's cubic), and one key either side, since at a key's
// own frame either neighbouring segment may be taken.
struct KeyWindow {
  std::size_t first = 0, last = 0;
};
template <class Keys>  // anything with .key, in array order
KeyWindow key_window(const Keys& keys, double frame) {
  std::size_t i = 0;  // the last key at or before the frame, or the first
  while (i + 1 < keys.size() && static_cast<double>(keys[i + 1].key) <= frame) ++i;
  return {i == 0 ? 0 : i - 1, std::min(keys.size(), i + 3)};
}

// Conditions a and b of one AnimGroup at one frame: the floats and key frames of the keys and
// NIFF 1.0 records an evaluation at `frame` reads (both paths, whichever the group takes), so
// that a bad key elsewhere in a long channel leaves the frames away from it compared.
inline bool group_in_range_at(const AnimGroup& g, double frame) {
  bool ok = true;
  const auto transform = [&](const AnimTransform& t) {
    for (const auto* v : {&t.translate, &t.rotate, &t.scale})
      for (const Float32& x : *v) ok = ok && moderate(x);
  };
  if (g.channels)
    for_each_key_array(*g.channels, [&](const auto& keys) {
      const KeyWindow w = key_window(keys, frame);
      for (std::size_t i = w.first; i < w.last; ++i) {
        ok = ok && keys[i].key <= kMaxFrame;
        for (const Float32& v : keys[i].value) ok = ok && moderate(v);
        for (const Float32& d : keys[i].differential) ok = ok && moderate(d);
      }
    });
  if (g.anim_type == static_cast<u32>(AnimType::kFull)) {
    if (g.records.size() > kMaxFrame) return false;
    const double at = std::clamp(std::floor(frame), 0.0, static_cast<double>(g.records.size()));
    const auto r = static_cast<std::size_t>(at);
    for (std::size_t j = r == 0 ? 0 : r - 1; j < std::min(g.records.size(), r + 2); ++j)
      if (const auto* t = std::get_if<AnimTransform>(&g.records[j].body)) transform(*t);
  } else if (g.anim_type == static_cast<u32>(AnimType::kKey)) {
    struct KeyRecord {
      u32 key;
      const AnimKeyBody* body;
    };
    std::vector<KeyRecord> keys;
    for (const auto& r : g.records)
      if (const auto* k = std::get_if<AnimKeyBody>(&r.body)) keys.push_back({k->key, k});
    const KeyWindow w = key_window(keys, frame);
    for (std::size_t i = w.first; i < w.last; ++i) {
      ok = ok && keys[i].key <= kMaxFrame;
      transform(keys[i].body->transform);
    }
  } else {  // STATIC (record 0), BILLBOARD_OBJ (no transform), or identity
    for (const auto& r : g.records)
      if (const auto* t = std::get_if<AnimTransform>(&r.body)) transform(*t);
  }
  return ok;
}

// Each node only as good as every node it depends on (a dependency, or the rest of its IK
// chain). Iterates to a fixed point; the dependencies sorted by evaluation order of their
// target make that one pass in most scenes.
class Spreader {
 public:
  explicit Spreader(const Scene& scene) : scene_(scene) {
    std::vector<std::size_t> position(scene.nodes().size(), 0);
    for (std::size_t i = 0; i < scene.order().size(); ++i) position[scene.order()[i]] = i;
    edges_.assign(scene.dependencies().begin(), scene.dependencies().end());
    std::stable_sort(edges_.begin(), edges_.end(), [&](const Dependency& a, const Dependency& b) {
      return position[a.to] < position[b.to];
    });
  }
  void spread(std::vector<char>& ok) const {
    const std::size_t n = ok.size();
    for (bool changed = true; changed;) {
      changed = false;
      for (const Dependency& d : edges_) {
        if (d.from < n && d.to < n && !ok[d.from] && ok[d.to]) {
          ok[d.to] = 0;
          changed = true;
        }
      }
      for (const IkChain& c : scene_.chains()) {
        bool all = c.chain_root >= n || ok[c.chain_root];
        for (NodeId id : c.reached) all = all && (id >= n || ok[id]);
        if (all) continue;
        if (c.chain_root < n && ok[c.chain_root]) ok[c.chain_root] = 0, changed = true;
        for (NodeId id : c.reached)
          if (id < n && ok[id]) ok[id] = 0, changed = true;
      }
    }
  }

 private:
  const Scene& scene_;
  std::vector<Dependency> edges_;
};

// Conditions a and b of each node at one frame per file (`frames[f]` for the nodes of file f),
// spread to its dependents.
inline std::vector<char> nodes_in_range(const Scene& scene, const Spreader& spreader,
                                        std::span<const double> frames) {
  std::vector<char> ok(scene.nodes().size(), 1);
  for (std::size_t n = 0; n < ok.size(); ++n) {
    const SceneNode& node = scene.nodes()[n];
    if (node.group && !group_in_range_at(*node.group, frames[node.ref.file])) ok[n] = 0;
    if (node.ref.list == NodeList::kJoint) {
      const JointList* joints = scene.file(node.ref.file).joints();
      if (joints && node.ref.index < joints->elements.size())
        for_each_joint_float(joints->elements[node.ref.index],
                             [&](const Float32& x) { ok[n] = ok[n] && moderate(x); });
    }
  }
  spreader.spread(ok);
  return ok;
}

// ---- c and d, per node and frame ---------------------------------------------------------

// Every nonzero float the evaluator may read in a file moved by ±kPerturbation·|x|, the sign
// from a hash of its position (in file order). A key's value moves by kPerturbation times the
// largest |value| of that component among it and the keys beside it: the fast engine's float
// cubic of a segment errs in proportion to the segment's size, not to each end's own, so a value
// near 0 beside one near 2 is known only to about 2^-23 absolute. The finding
// regress_small_key_next_to_large.niff: a ClassicalScale falling from 1.78 to 4e-39 over 47,166
// frames, within §7 on its own node, and a chain root dividing by it, 10% off near the end.
inline File perturbed(const File& file, std::uint64_t pattern) {
  File out = file;
  std::uint64_t i = 0;
  auto move = [&](Float32& x, double size) {
    std::uint64_t h = (++i + pattern * 0x9e3779b97f4a7c15ull) * 0xbf58476d1ce4e5b9ull;
    h ^= h >> 31;
    const double sign = (h & 1) ? 1.0 : -1.0;
    const double v = static_cast<float>(x);
    if (v != 0.0) x = Float32(static_cast<float>(v + sign * kPerturbation * size));
  };
  auto relative = [&](Float32& x) { move(x, std::fabs(static_cast<float>(x))); };
  // A key's size: the largest |value| of component q among key k and its neighbours, before
  // any of them moved (keys move in array order: key k − 1's is kept in `previous`).
  double previous[8] = {};
  auto key_value = [&](auto& keys, std::size_t k, std::size_t q) {
    double size = std::fabs(static_cast<double>(static_cast<float>(keys[k].value[q])));
    if (k + 1 < keys.size())
      size =
          std::max(size, std::fabs(static_cast<double>(static_cast<float>(keys[k + 1].value[q]))));
    if (k > 0) size = std::max(size, previous[q]);
    previous[q] = std::fabs(static_cast<double>(static_cast<float>(keys[k].value[q])));
    move(keys[k].value[q], size);
  };
  for (auto& list : out.lists) {
    if (auto* anims = std::get_if<AnimList>(&list)) {
      for (auto& g : anims->elements) for_each_group_float(g, relative, key_value);
    } else if (auto* joints = std::get_if<JointList>(&list)) {
      for (auto& j : joints->elements) for_each_joint_float(j, relative);
    }
  }
  return out;
}

// Clears stable[n] where node n's reference moved by more than kStableExcess tolerances (or
// is not finite) between a and b.
inline void keep_stable(const std::vector<NodePose>& a, const std::vector<NodePose>& b,
                        std::vector<char>& stable) {
  for (std::size_t n = 0; n < a.size(); ++n) {
    for (std::size_t k = 0; k < 16 && stable[n]; ++k) {
      const double r = a[n].world[k];
      const double p = b[n].world[k];
      if (!std::isfinite(r) || !std::isfinite(p) ||
          !(std::abs(p - r) / (1e-4 * std::max(1.0, std::abs(r))) <= kStableExcess))
        stable[n] = 0;
    }
  }
}

// Condition d: clears ok[n] where a nonzero world entry is under 2^-102 (float's smallest
// normal 2^-126, with a margin of 2^24 for the products it goes through): it may have come from
// float values with fewer than 24 significant bits, so whatever the fast engine derives from
// them is only that precise (corpus regress_denormal_world.niff: a classical scale key of
// −164·2^-149 gives obj0 entries of −56.87 and 153.82 steps of 2^-149, which float holds as −57
// and 154; the chain root's ClassicalScaleConstraint divides by that scale, so its column is
// 1.0022 and 1.0011 times the reference's). The caller spreads it to the dependents.
inline void keep_in_float_range(const std::vector<NodePose>& poses, std::vector<char>& ok) {
  for (std::size_t n = 0; n < poses.size(); ++n)
    for (double x : poses[n].world)
      if (x != 0 && std::fabs(x) < 0x1p-102) ok[n] = 0;
}

// Condition e: clears ok[n] where an aim of node n (§4.2: its aim constraints' primary and
// secondary, a billboard's look-at and upper Obj; §6: a Joint0's goal and plane target, from its
// chain root) is a vector too short for the float world positions it is taken from. The fast
// engine keeps world positions in float and takes the aim vector p_T − p_n from them, so each
// component carries about 2^-24·|p| of rounding from each end, whatever the double rules do
// with it after. A unit vector made from a vector of length |d| then turns by up to
// 2·√3·kPerturbation·P/|d| (P the largest |component| of the two positions, kPerturbation the
// few ulps condition c also allows); the aim is compared only where that is at most half the
// tolerance. Condition c cannot see this: it moves the file's floats, and two positions computed
// from the same floats move together (corpus regress_short_billboard_aim.niff: a billboard whose
// look-at Obj is 5e-4 from it at |p| ≈ 8, through a Joint of length 0.001; 6.9 times the
// tolerance off on obj2 and 15.6 on its child). For the secondary the length is that of its
// Gram–Schmidt residual against the primary.
//
// An aim of exactly zero in the reference (a vector of length 0, a zero residual, a secondary
// target where the primary's is) takes §4.2's or §6's degenerate branch there (ε = 1e-6), and is
// compared only where the fast engine's own world positions of its two ends (the target and the
// node, the two targets, the goal or plane target and the chain root) are the same floats too, a
// zero of either sign. Equal doubles in the reference need not be equal floats: the fast engine
// may compute the two along different float paths, a few ulps apart, and then aims at their
// rounding (corpus regress_zero_aim_float_ends.niff: ChainRoot[0] aims its UpVector and
// PreferredAxis at Obj[2], which sits at its own position, 15.57363411785042 in both of the
// reference's; the fast engine's x are 15.573634147644043 and 15.57363510131836, and its rotation
// was 7,110 times the tolerance off). That needs the output compared: keep_aims_resolvable
// returns these aims (ZeroAim), and keep_zero_aims_coincident clears, after each evaluation and
// on that output's own world floats, the nodes whose ends differ there; the caller spreads both.
// Where the ends are the same floats, the fast engine's vector is 0: it reads the targets from
// its float world state and aims from the node's own position rounded to float (N::kept in
// reference/rule_bodies.hpp; corpus regress_zero_aim_large_position.niff: aiming from the double
// position, a chain root at 13,953 from the origin aimed at the half ulp, 5e-4, between the two).
inline constexpr double kAimShortest =
    2 * 1.7320508075688772 * kPerturbation / (kStableExcess * 1e-4);

// One aim vector of the reference, as condition e sees it.
enum class AimLength { kZero, kShort, kLong };

inline AimLength aim_length(const NodePose& target, const NodePose& node) {
  double d[3], largest = 0;
  for (int k = 0; k < 3; ++k) {
    d[k] = target.world[12 + k] - node.world[12 + k];
    largest = std::max({largest, std::fabs(target.world[12 + k]), std::fabs(node.world[12 + k])});
  }
  const double length = std::hypot(d[0], d[1], d[2]);
  if (length == 0) return AimLength::kZero;
  return length >= kAimShortest * largest ? AimLength::kLong : AimLength::kShort;
}

// The secondary's residual d2 − (d2·a)a against the same bound, for the primary axis a (a unit
// vector).
inline AimLength residual_length(const double a[3], const NodePose& secondary,
                                 const NodePose& node) {
  double d2[3], largest = 0;
  for (int k = 0; k < 3; ++k) {
    d2[k] = secondary.world[12 + k] - node.world[12 + k];
    largest =
        std::max({largest, std::fabs(secondary.world[12 + k]), std::fabs(node.world[12 + k])});
  }
  const double dot = d2[0] * a[0] + d2[1] * a[1] + d2[2] * a[2];
  double r[3];
  for (int k = 0; k < 3; ++k) r[k] = d2[k] - dot * a[k];
  const double residual = std::hypot(r[0], r[1], r[2]);
  if (residual == 0) return AimLength::kZero;
  return residual >= kAimShortest * largest ? AimLength::kLong : AimLength::kShort;
}

// Whether the secondary's vector is the primary's (one vector: a degenerate residual).
inline bool one_vector(const NodePose& primary, const NodePose& secondary, const NodePose& node) {
  for (int k = 0; k < 3; ++k)
    if (primary.world[12 + k] - node.world[12 + k] != secondary.world[12 + k] - node.world[12 + k])
      return false;
  return true;
}

// The residual with a = n(p_primary − p_n). A zero primary vector is §4.2's degenerate primary,
// a = Q_ref·(primary axis) (`degenerate`, the reference's own frame: exact in both engines).
inline AimLength secondary_length(const NodePose& primary, const NodePose& secondary,
                                  const NodePose& node, const double degenerate[3]) {
  double d1[3];
  for (int k = 0; k < 3; ++k) d1[k] = primary.world[12 + k] - node.world[12 + k];
  const double length = std::hypot(d1[0], d1[1], d1[2]);
  if (!(length > 0)) return residual_length(degenerate, secondary, node);
  const double a[3] = {d1[0] / length, d1[1] / length, d1[2] / length};
  return residual_length(a, secondary, node);
}

// An aim of `node` of exactly zero in the reference, whose ends are the world positions of
// `from` and `to`.
struct ZeroAim {
  NodeId node = kNoNode, from = kNoNode, to = kNoNode;
};

// Clears ok[n] for the short aims; returns the zero ones (keep_zero_aims_coincident).
inline std::vector<ZeroAim> keep_aims_resolvable(const Scene& scene,
                                                 const std::vector<NodePose>& poses,
                                                 std::vector<char>& ok) {
  const auto& nodes = scene.nodes();
  const auto active = [](const SceneNode& n, Constraint c) {
    return n.constraints[static_cast<std::size_t>(c)].active();
  };
  const auto target = [](const SceneNode& n, Constraint c) {
    return n.constraints[static_cast<std::size_t>(c)].target;
  };
  std::vector<ZeroAim> zero;
  const auto take = [&](std::size_t n, AimLength length, NodeId from, NodeId to) {
    if (length == AimLength::kShort) ok[n] = 0;
    if (length == AimLength::kZero) zero.push_back({static_cast<NodeId>(n), from, to});
  };
  for (std::size_t n = 0; n < nodes.size() && n < poses.size(); ++n) {
    const SceneNode& node = nodes[n];
    const auto self = static_cast<NodeId>(n);
    NodeId primary = kNoNode, secondary = kNoNode;
    int axis = 0;  // the primary's axis: X for Direction, Y for UpVector, Z otherwise
    bool billboard = false;
    if (node.ik == IkMode::kOrdinary && !active(node, Constraint::kOrientation)) {
      int at = 0;
      for (Constraint c :
           {Constraint::kDirection, Constraint::kUpVector, Constraint::kPreferredAxis}) {
        ++at;
        if (!active(node, c)) continue;
        if (primary == kNoNode) axis = at - 1;
        (primary == kNoNode ? primary : secondary) = target(node, c);
        if (secondary != kNoNode) break;
      }
      if (primary == kNoNode && node.billboard.enabled) {
        billboard = true;
        primary = node.billboard.lookat;
        secondary = node.billboard.upper;
        axis = 2;
      }
    }
    // §4.2's degenerate primary a = Q_ref·(primary axis), Q_ref = Q_p: a column of the parent's
    // rotation (the identity's under the scene root).
    double degenerate[3] = {0, 0, 0};
    degenerate[axis] = 1;
    if (node.parent < poses.size())
      for (int k = 0; k < 3; ++k) degenerate[k] = poses[node.parent].rotation[axis * 3 + k];
    if (primary < poses.size()) take(n, aim_length(poses[primary], poses[n]), primary, self);
    if (secondary < poses.size()) {
      if (primary < poses.size()) {
        if (one_vector(poses[primary], poses[secondary], poses[n]))
          take(n, AimLength::kZero, primary, secondary);
        else
          take(n, secondary_length(poses[primary], poses[secondary], poses[n], degenerate),
               secondary, self);
      } else if (billboard) {  // look-at Obj out of range: the degenerate primary, upper Obj kept
                               // (§2.1)
        take(n, residual_length(degenerate, poses[secondary], poses[n]), secondary, self);
      }
    }
  }
  // §6: the goal and the plane target, seen from the chain root, for the chain's Joint0 (the
  // Spreader passes it to the rest of the chain).
  for (const Dependency& d : scene.dependencies()) {
    if (d.kind != EdgeKind::kGoal && d.kind != EdgeKind::kPlane) continue;
    if (d.to >= nodes.size() || d.from >= poses.size() ||
        nodes[d.to].chain >= scene.chains().size())
      continue;
    const NodeId root = scene.chains()[nodes[d.to].chain].chain_root;
    if (root < poses.size()) take(d.to, aim_length(poses[d.from], poses[root]), d.from, root);
  }
  return zero;
}

// After the evaluation: clears ok[n] where a zero aim of node n has ends that are not the same
// floats (a zero of either sign) in `fast`, the world floats (4×4) of the output compared.
inline void keep_zero_aims_coincident(std::span<const ZeroAim> zero, std::span<const float> fast,
                                      std::vector<char>& ok) {
  for (const ZeroAim& z : zero)
    for (std::size_t k = 12; k < 15; ++k)
      if (!(fast[z.from * std::size_t{16} + k] == fast[z.to * std::size_t{16} + k])) ok[z.node] = 0;
}

// ---- comparisons -------------------------------------------------------------------------

struct Worst {
  double excess = 0;  // |fast − ref| / (1e-4·max(1, |ref|)); <= 1 passes
  std::size_t node = 0, entry = 0;
  double fast = 0, ref = 0;
};

// The nodes with mask[n] set; returns how many were compared.
inline std::size_t compare(const std::vector<NodePose>& ref, std::span<const float> fast,
                           const std::vector<char>& mask, Worst& worst) {
  std::size_t compared = 0;
  for (std::size_t n = 0; n < ref.size(); ++n) {
    if (!mask[n]) continue;
    ++compared;
    for (std::size_t k = 0; k < 16; ++k) {
      const double r = ref[n].world[k];
      const double f = fast[n * 16 + k];
      const double e = testlib::tolerance_excess(f, r);
      if (e > worst.excess) worst = {e, n, k, f, r};
    }
  }
  return compared;
}

[[noreturn]] inline void mismatch(const char* target, const char* what, double frame,
                                  const Worst& w) {
  std::fprintf(stderr,
               "%s: %s at frame %.17g: node %zu entry %zu: fast %.9g reference %.17g (%.3g "
               "times the tolerance)\n",
               target, what, frame, w.node, w.entry, w.fast, w.ref, w.excess);
  std::abort();
}

// Bit for bit, zeros and infinities by their sign, every NaN one value (testlib/float_bits.hpp:
// engine.hpp, identical whichever ISA runs them).
inline void check_same_bits(const char* target, std::string_view isa, const char* what,
                            std::span<const float> a, std::span<const float> scalar, double frame) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (testlib::canonical_bits(a[i]) != testlib::canonical_bits(scalar[i])) {
      std::fprintf(stderr,
                   "%s: %s: %.*s differs from scalar at frame %.17g, float %zu: %.9g (0x%08x) vs "
                   "%.9g (0x%08x)\n",
                   target, what, static_cast<int>(isa.size()), isa.data(), frame, i,
                   static_cast<double>(a[i]), std::bit_cast<std::uint32_t>(a[i]),
                   static_cast<double>(scalar[i]), std::bit_cast<std::uint32_t>(scalar[i]));
      std::abort();
    }
  }
}

// Probe frames on multiples of 1/8 (exact in float), deliberately out of order: fixed ones,
// then for each file before, inside and after its clip range.
inline std::vector<double> probe_frames(std::span<const File> files) {
  std::vector<double> out = {-7.5, 0.5, -1, 0, 0.25, 1, 1.5, 3, 12.125, 10.5, 7.75};
  for (const File& file : files) {
    const ClipRange r = clip_range(file);
    const double len = r.end - r.start;
    for (double x : {1.0, 0.375, 0.0, 0.125, 0.5, 0.875})
      out.push_back(r.start + std::floor(x * len * 8) / 8);
    out.push_back(r.end + 0.5);
    out.push_back(r.end + 100);
    out.push_back(r.start + 0.25);
  }
  return out;
}

// One frame per file, different for each (Evaluator::evaluate(span)), all multiples of 1/8.
inline std::vector<double> staggered_frames(std::size_t files, double t) {
  std::vector<double> out(files);
  for (std::size_t f = 0; f < files; ++f) out[f] = t - 1.5 * static_cast<double>(f);
  return out;
}

// The engine of one ISA: an Evaluator and a Crowd of three instances (clip clamped, clip
// looped, second clip clamped).
struct IsaEngine {
  std::string isa;
  Evaluator evaluator;
  Crowd crowd;
  CrowdScratch scratch;
  std::vector<float> world, worlds;

  IsaEngine(std::string name, const std::shared_ptr<const CompiledClip>& clip,
            const std::shared_ptr<const CompiledClip>& second)
      : isa(std::move(name)),
        evaluator(clip, EvaluatorOptions{isa}),
        crowd(CrowdOptions{isa}),
        world(evaluator.world_floats()) {
    crowd.add({clip, 0, 1, LoopMode::kClamp});
    crowd.add({clip, 0, 1, LoopMode::kLoop});
    crowd.add({second, 0, 1, LoopMode::kClamp});
    worlds.resize(crowd.world_floats());
    scratch = crowd.make_scratch();
  }
  std::span<const float> instance(std::size_t i) const {
    return std::span<const float>(worlds).subspan(crowd.world_offset(i), world.size());
  }
  void advance_crowd(double t) {
    for (std::size_t k = 0; k < crowd.size(); ++k) crowd.seek(k, t);
    crowd.advance_range(0, 0, crowd.size(), worlds, scratch);
  }
};

struct NamedFile {
  File file;
  std::string name;
};

// The whole check on a Scene of `files`; sizes[i] is the byte size file i was read from.
inline void check_fast_vs_reference(const char* target, std::span<const NamedFile> named,
                                    std::span<const std::size_t> sizes) {
  std::vector<File> files;
  std::vector<SceneFile> scene_files;
  files.reserve(named.size());
  for (const NamedFile& f : named) files.push_back(f.file);
  for (std::size_t i = 0; i < files.size(); ++i) scene_files.push_back({&files[i], named[i].name});
  const Scene scene(scene_files);
  for (std::size_t f = 0; f < files.size(); ++f) {
    std::vector<Diagnostic> own;
    for (const Diagnostic& d : scene.diagnostics())
      if (d.file == f) own.push_back(d);
    check_diagnostics(target, own, f, sizes[f], /*validator=*/false);
  }
  for (const Diagnostic& d : scene.diagnostics())
    if (d.file >= files.size()) diagnostic_failure(target, "wrong file index", d);
  ++tally.read;

  std::size_t total_size = 0;
  for (std::size_t size : sizes) total_size += size;
  const std::size_t words = total_size / 4;
  const CompileOptions options{words % 2 == 0   ? RecordForm::kCubic
                               : words % 4 == 1 ? RecordForm::kKeys
                                                : RecordForm::kQuantisedKeys};
  const auto clip = compile(scene, options);
  if (clip->node_count() != scene.nodes().size()) {
    std::fprintf(stderr, "%s: %zu compiled nodes for %zu scene nodes\n", target, clip->node_count(),
                 scene.nodes().size());
    std::abort();
  }

  // A second file set of the same rig (its floats moved as in condition c) for the Crowd's
  // third instance, and one more for condition c.
  std::vector<File> files_a, files_b;
  for (const File& f : files) {
    files_a.push_back(perturbed(f, 1));
    files_b.push_back(perturbed(f, 2));
  }
  std::vector<SceneFile> scene_files_a = scene_files, scene_files_b = scene_files;
  for (std::size_t i = 0; i < files.size(); ++i) {
    scene_files_a[i].file = &files_a[i];
    scene_files_b[i].file = &files_b[i];
  }
  const Scene scene_a(scene_files_a);
  const Scene scene_b(scene_files_b);
  const auto clip_a = compile(scene_a, options);

  // Check 2 (and the engines check 3 compares): every ISA, scalar first.
  std::vector<IsaEngine> engines;
  engines.reserve(supported_isa_names().size() + 1);
  engines.emplace_back("scalar", clip, clip_a);
  for (std::string_view isa : supported_isa_names())
    if (isa != "scalar") engines.emplace_back(std::string(isa), clip, clip_a);
  const bool several_files = files.size() > 1;
  auto run_all = [&](auto&& evaluate, const char* what, double t, auto&& output) {
    for (IsaEngine& e : engines) evaluate(e);
    for (std::size_t i = 1; i < engines.size(); ++i)
      check_same_bits(target, engines[i].isa, what, output(engines[i]), output(engines[0]), t);
  };

  const std::vector<double> frames = probe_frames(files);
  const std::size_t node_count = scene.nodes().size();
  const Spreader spreader(scene);
  auto conditioned = [](const ClipStats& s) {
    return s.unsplit_segments == 0 && s.coarse_pieces == 0;
  };
  const bool clip_in_range = conditioned(clip->stats());
  const bool second_in_range = conditioned(clip_a->stats());
  const auto world_of = [](IsaEngine& e) { return std::span<const float>(e.world); };

  std::size_t compared_here = 0, node_frames_here = 0;
  for (double t : frames) {
    // The reference and its stability (c) and float range (d) at this frame.
    const std::vector<double> looped = reference::looped_frames(scene, t);
    const std::vector<double> staggered = staggered_frames(files.size(), t);
    const auto plain_ref = reference::evaluate(scene, t);
    const auto looped_ref = reference::evaluate(scene, looped);
    const auto plain_a = reference::evaluate(scene_a, t);
    std::vector<char> plain_mask(node_count, 0), looped_mask(node_count, 0),
        staggered_mask(node_count, 0);
    std::vector<NodePose> staggered_ref;
    // Condition e's aims of length 0 in each reference, for the outputs compared with it.
    std::vector<ZeroAim> plain_zero, looped_zero, second_zero, staggered_zero;
    if (clip_in_range) {
      const std::vector<double> plain_frames(files.size(), t);
      plain_mask = nodes_in_range(scene, spreader, plain_frames);
      looped_mask = nodes_in_range(scene, spreader, looped);
      keep_stable(plain_ref, plain_a, plain_mask);
      keep_stable(plain_ref, reference::evaluate(scene_b, t), plain_mask);
      keep_stable(looped_ref, reference::evaluate(scene_a, reference::looped_frames(scene_a, t)),
                  looped_mask);
      keep_stable(looped_ref, reference::evaluate(scene_b, reference::looped_frames(scene_b, t)),
                  looped_mask);
      std::vector<char> normal(node_count, 1);
      for (const auto* poses : {&plain_ref, &looped_ref, &plain_a})
        keep_in_float_range(*poses, normal);
      plain_zero = keep_aims_resolvable(scene, plain_ref, normal);
      looped_zero = keep_aims_resolvable(scene, looped_ref, normal);
      second_zero = keep_aims_resolvable(scene, plain_a, normal);
      if (several_files) {
        staggered_ref = reference::evaluate(scene, staggered);
        staggered_mask = nodes_in_range(scene, spreader, staggered);
        keep_stable(staggered_ref, reference::evaluate(scene_a, staggered), staggered_mask);
        keep_stable(staggered_ref, reference::evaluate(scene_b, staggered), staggered_mask);
        keep_in_float_range(staggered_ref, normal);
        staggered_zero = keep_aims_resolvable(scene, staggered_ref, normal);
      }
      spreader.spread(normal);
      for (std::size_t n = 0; n < node_count; ++n) {
        plain_mask[n] = plain_mask[n] && normal[n];
        looped_mask[n] = looped_mask[n] && normal[n];
        staggered_mask[n] = staggered_mask[n] && normal[n];
      }
    }

    // The mask of one output: without the nodes whose zero aims have ends that are not the same
    // floats in it (condition e), spread to their dependents.
    const auto matched = [&](const std::vector<char>& mask, const std::vector<ZeroAim>& zero,
                             std::span<const float> output) {
      if (zero.empty()) return mask;
      std::vector<char> coincident(node_count, 1);
      keep_zero_aims_coincident(zero, output, coincident);
      spreader.spread(coincident);
      std::vector<char> out = mask;
      for (std::size_t n = 0; n < node_count; ++n) out[n] = out[n] && coincident[n];
      return out;
    };

    Worst w;
    std::size_t compared = 0;
    IsaEngine& fast = engines.back();  // the best ISA; the others are bitwise identical to it
    run_all([&](IsaEngine& e) { e.evaluator.evaluate(t, e.world); }, "Evaluator::evaluate", t,
            world_of);
    compared += compare(plain_ref, fast.world, matched(plain_mask, plain_zero, fast.world), w);
    if (w.excess > 1) mismatch(target, "Evaluator::evaluate", t, w);

    run_all([&](IsaEngine& e) { e.evaluator.evaluate_looped(t, e.world); },
            "Evaluator::evaluate_looped", t, world_of);
    w = {};
    compared += compare(looped_ref, fast.world, matched(looped_mask, looped_zero, fast.world), w);
    if (w.excess > 1) mismatch(target, "Evaluator::evaluate_looped", t, w);

    if (several_files) {
      run_all([&](IsaEngine& e) { e.evaluator.evaluate(staggered, e.world); },
              "Evaluator::evaluate, a frame per file", t, world_of);
      w = {};
      compared += compare(staggered_ref, fast.world,
                          matched(staggered_mask, staggered_zero, fast.world), w);
      if (w.excess > 1) mismatch(target, "Evaluator::evaluate, a frame per file", t, w);
    }

    for (IsaEngine& e : engines) e.advance_crowd(t);
    for (std::size_t i = 1; i < engines.size(); ++i)
      for (std::size_t k = 0; k < engines[i].crowd.size(); ++k)
        check_same_bits(target, engines[i].isa, "Crowd", engines[i].instance(k),
                        engines[0].instance(k), t);
    w = {};
    compare(plain_ref, fast.instance(0), matched(plain_mask, plain_zero, fast.instance(0)), w);
    if (w.excess > 1) mismatch(target, "Crowd, clamped instance", t, w);
    w = {};
    compare(looped_ref, fast.instance(1), matched(looped_mask, looped_zero, fast.instance(1)), w);
    if (w.excess > 1) mismatch(target, "Crowd, looped instance", t, w);
    if (second_in_range) {
      w = {};
      compare(plain_a, fast.instance(2), matched(plain_mask, second_zero, fast.instance(2)), w);
      if (w.excess > 1) mismatch(target, "Crowd, instance of the second clip", t, w);
    }
    compared_here += compared;
    node_frames_here += node_count * (several_files ? 3 : 2);
  }
  tally.node_frames += node_frames_here;
  tally.node_frames_compared += compared_here;
  if (compared_here > 0) ++tally.compared;
  if (verbose())
    std::fprintf(stderr, "%s: %zu files, %zu nodes: %zu of %zu node-frames compared\n", target,
                 files.size(), node_count, compared_here, node_frames_here);
}

}  // namespace niff2::fuzz
