// The Crowd's calls beyond add/seek/advance (include/niff2/engine.hpp: layers, crossfades,
// weights, per-layer time, speed and seek, remove and add, level of detail, update intervals,
// skinning palettes, the 3×4 layout) driven by one input file, for fuzz_crowd_api.cpp. The input
// is read, built into a Scene and compiled as in fast_vs_reference_check.hpp (the record form by
// the input's size in words), together with a variant: the same file with every channel key's
// value and differential moved by up to ±0.2 (key frames kept), the same rig with other keys.
// Every choice below (layer counts, clips, starts, speeds, loop modes, weights, masks, the calls
// and their order, time steps, camera distances, intervals, the rest frame) comes from a hash of
// the input bytes, so an input always runs the same script and a mutation runs another. Every
// ISA the CPU runs plays the same script (each ISA with its own segment-cache mode, so that the
// bitwise comparison also spans the modes), and for every input:
//
//   A. Blends and the calls on layers. A Crowd of four instances of 2, 3, 4 and 1 layers
//      (set_layers; clip, start, speed, loop, weight and mask a layer: no mask, a subtree_mask, or
//      a weight a node), then six steps, each after at most one call: crossfade (duration 0 too),
//      set_weight, seek and set_speed of one layer, set_layers with new layers, set_layers onto
//      another rig and back (the room moves when the rig is larger), remove and a later add (it
//      must take the lowest removed index whose room fits, at that room's offset), and calls the
//      API must refuse with std::invalid_argument, a layer of another rig (set_layers and
//      crossfade), a negative or NaN weight, a mask of the wrong size, which must leave the
//      crowd as it was (layer count, times, weights, offsets, sizes; and the next step is held
//      to the model, which never saw the call). At every step: the whole world span is bitwise
//      the same on every ISA (testlib/float_bits.hpp), a removed instance's room keeps its
//      bits, and the crowd's layer_count, time(i, k), weight(i, k), world_offset and
//      world_floats are those of a model of the documented rules kept here (times exact: every
//      start, seek, speed and step is a multiple of 1/8 or 1/4, so every time is a multiple of
//      1/8, exact in float and double).
//      And every instance of the input's rig is compared, node by node, with
//      reference::evaluate_blend at the model's layers, times and weights, to §7's tolerance,
//      where the node is in range (below).
//   B. Level of detail. Four instances (clamped, looped, a two-layer blend with a subtree mask,
//      looped backwards) in two Crowds of every ISA, one without LOD and one given camera
//      distances (each of lod_distances, just below it and half way to the one before, 0, 1e9,
//      infinity, NaN), clear_camera_distance and update intervals 1 to 4 before each of six
//      steps, in the 4×4 or 3×4 layout, cached or streamed stores (a 64-byte aligned span). At
//      every step, per instance: active_node_count is the count of lod_active_nodes(scene, d);
//      on a step its interval makes due (the documented phases) every active node's matrix is
//      bitwise the one the crowd without LOD wrote and every other node's keeps its bits (a NaN
//      sentinel before the first step); on a skipped step all its bits stay; its time is the
//      other crowd's. Both crowds are bitwise the same on every ISA.
//   C. Palettes and the 3×4 layout. Four Crowds of every ISA, world matrices and palettes
//      (palette_rest_frame r from the hash) each in the 4×4 and the 3×4 layout, of the clip
//      clamped and looped, at five frames (r among them): every ISA bitwise the same; each 3×4
//      output bitwise the first three rows of its 4×4 one; the world matrices against
//      reference::evaluate and the palettes against the reference's P = W(t)·W(r)⁻¹ (the inverse
//      by Gauss–Jordan elimination in double, as tests/crowd/palette_test.cpp) to §7's tolerance
//      where in range. A rest pose the engine refuses (std::invalid_argument from add(), which
//      then adds nothing) must have a node out of range or conditioned worse than 1e-3 at r.
//
// "In range" is fast_vs_reference_check.hpp's, conditions a to e, with each blend layer's
// scene at its own frames, and for blends and palettes:
//   c. stability: the blend's reference with every layer's file floats moved as there (±2^-22
//      relative, two sign patterns) and each layer's weight moved by ±2^-22 relative (the
//      engine rounds weights to float, and the weighted quaternion sum of nearly cancelling
//      layers is sensitive to them) moves by at most half the tolerance; a palette's
//      W(t)·W(r)⁻¹ moves by at most half the tolerance when both W come from the moved floats
//      (this covers an inverse that magnifies W(r)'s rounding, and translations that cancel);
//   f. a blended node's counting layers (W_k = w_k·m_k > 0) are not near a hemisphere flip: the
//      quaternion (Shepperd's, reference::quaternion_of) of each after the first has
//      |q_k · q_first| >= 2^-10 (docs/blending.md "Conditioning": rotations 180° apart choose a
//      hemisphere by the sign of that dot product, a discontinuity; float local rotations off by
//      the few ulps condition c admits, under 1e-4 an entry, move the dot product by under
//      4e-4, and within that of 0 the engine may take the other side, which perturbing the
//      inputs may not reveal); passed to dependents like a, b, d and e;
//   g. a palette's rest matrix W_ref(r) is conditioned better than 1e-3 at the node
//      (|det| / (|c0||c1||c2|), tests/crowd/palette_test.cpp) and the node is in range at r
//      (a to e at the rest frame, clamped) as well as at t;
//   h. no palette entry is much smaller than the float products it sums
//      (keep_palette_resolvable: a limit of float W(t) and W(r)⁻¹, like condition e);
//   i. no counting additive layer of the node weighs more than 1 (kAdditiveWeightCompared:
//      docs/blending.md's known exception, float error exaggerated with the motion); passed to
//      dependents like f.
// Checks other than the comparisons with the reference run on every input, in range or not.
// With NIFF2_FUZZ_VERBOSE set, part A prints its calls and the model after every step.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "fast_vs_reference_check.hpp"
#include "generate.hpp"
#include "niff2/engine.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"
#include "reference/rules.hpp"  // sample_local, quaternion_of: condition f

namespace niff2::fuzz::crowd_api {

using reference::NodePose;

inline constexpr double kHemisphereMargin = 0x1p-10;
inline constexpr double kAdditiveWeightCompared = 1;  // condition i
inline constexpr double kRestConditioning = 1e-3;
inline constexpr int kBlendSteps = 6;
inline constexpr int kLodSteps = 6;

// How much reached each check, over a corpus (print_api_tally).
struct ApiTally {
  std::size_t inputs = 0, read = 0;
  std::size_t compared = 0;  // inputs with at least one blended node-step compared
  std::size_t blend_node_steps = 0, blend_node_steps_compared = 0;
  std::size_t blended_instance_steps = 0;   // of those compared, instances of 2 or more layers
  std::size_t additive_instance_steps = 0;  // of those, with an additive layer
  std::size_t palette_node_frames = 0, palette_node_frames_compared = 0;
  std::size_t palettes_refused = 0;  // rest poses the engine refused (and the check accepted)
  std::size_t lod_instance_steps = 0, lod_partial_steps = 0, lod_skipped_steps = 0;
  std::size_t refused_calls = 0;  // calls that threw std::invalid_argument as they should
};
inline ApiTally api_tally;

inline void print_api_tally(const char* target) {
  const auto percent = [](std::size_t a, std::size_t b) {
    return b ? 100.0 * static_cast<double>(a) / static_cast<double>(b) : 0.0;
  };
  const ApiTally& t = api_tally;
  std::printf(
      "%s: %zu inputs, %zu read, %zu with blends compared with the reference (%.1f %% of the "
      "inputs); blend node-steps compared %zu of %zu (%.1f %%), %zu instance-steps of 2+ "
      "layers (%zu with an additive layer); palette node-frames compared %zu of %zu (%.1f %%), %zu "
      "rest poses refused; LOD "
      "instance-steps %zu (%zu with inactive nodes, %zu skipped by an interval); %zu calls "
      "refused as documented\n",
      target, t.inputs, t.read, t.compared, percent(t.compared, t.inputs),
      t.blend_node_steps_compared, t.blend_node_steps,
      percent(t.blend_node_steps_compared, t.blend_node_steps), t.blended_instance_steps,
      t.additive_instance_steps, t.palette_node_frames_compared, t.palette_node_frames,
      percent(t.palette_node_frames_compared, t.palette_node_frames), t.palettes_refused,
      t.lod_instance_steps, t.lod_partial_steps, t.lod_skipped_steps, t.refused_calls);
  // NIFF2_FUZZ_MIN_COMPARED=P (the corpus ctest): fail when under P % of the inputs, of the
  // blend node-steps or of the palette node-frames were compared, or when no LOD step had
  // inactive nodes or skipped an instance.
  if (const char* min = std::getenv("NIFF2_FUZZ_MIN_COMPARED")) {
    const double p = std::atof(min);
    if (percent(t.compared, t.inputs) < p ||
        percent(t.blend_node_steps_compared, t.blend_node_steps) < p ||
        percent(t.palette_node_frames_compared, t.palette_node_frames) < p ||
        t.lod_partial_steps == 0 || t.lod_skipped_steps == 0) {
      std::printf("%s: under NIFF2_FUZZ_MIN_COMPARED=%s %% compared\n", target, min);
      std::exit(1);
    }
  }
}

[[noreturn]] inline void fail(const char* target, const std::string& what) {
  std::fprintf(stderr, "%s: %s\n", target, what.c_str());
  std::abort();
}

// ---- the input's choices ------------------------------------------------------------------

// SplitMix64 from an FNV-1a hash of the input.
class Choices {
 public:
  explicit Choices(std::span<const std::uint8_t> bytes) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (std::uint8_t b : bytes) h = (h ^ b) * 0x100000001b3ull;
    state_ = h;
  }
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }
  bool chance(std::size_t num, std::size_t den) { return below(den) < num; }
  // Another stream from this one's state, which stays where it is: draws added to a script later
  // come from there, so that the committed inputs keep replaying the scripts they were found by.
  Choices fork(std::uint64_t salt) const {
    Choices other = *this;
    other.state_ ^= salt;
    return other;
  }
  template <class T, std::size_t N>
  T pick(const T (&options)[N]) {
    return options[below(N)];
  }

 private:
  std::uint64_t state_ = 0;
};

// ---- the rigs -----------------------------------------------------------------------------

// The input's file with every channel key's value and differential moved by up to ±0.2 where it
// is finite (key frames, interpolations and everything else kept): the same rig, other keys.
inline File moved_keys(const File& file, Choices& choices) {
  File out = file;
  for (auto& list : out.lists) {
    auto* anims = std::get_if<AnimList>(&list);
    if (anims == nullptr) continue;
    for (AnimGroup& g : anims->elements) {
      if (!g.channels) continue;
      for_each_key_array(*g.channels, [&](auto& keys) {
        for (auto& k : keys) {
          for (auto* values : {&k.value, &k.differential})
            for (Float32& v : *values) {
              const float x = v;
              const double d = (static_cast<double>(choices.below(1601)) - 800) / 4000;
              if (std::isfinite(x)) v = Float32(static_cast<float>(x + d));
            }
        }
      });
    }
  }
  return out;
}

// One clip with what its reference checks need: its Scene, and two Scenes of its floats moved
// (condition c, perturbed() of fast_vs_reference_check.hpp).
struct Rig {
  File file, file_a, file_b;
  std::unique_ptr<Scene> scene, scene_a, scene_b;
  std::shared_ptr<const CompiledClip> clip;
  bool conditioned = false;  // ClipStats: no unsplit segment, no coarse piece (condition b)
};

inline std::unique_ptr<Rig> make_rig(File file, const CompileOptions& options) {
  auto r = std::make_unique<Rig>();
  r->file = std::move(file);
  r->file_a = perturbed(r->file, 1);
  r->file_b = perturbed(r->file, 2);
  r->scene = std::make_unique<Scene>(r->file, "fuzz.niff");
  r->scene_a = std::make_unique<Scene>(r->file_a, "fuzz.niff");
  r->scene_b = std::make_unique<Scene>(r->file_b, "fuzz.niff");
  r->clip = compile(*r->scene, options);
  r->conditioned = r->clip->stats().unsplit_segments == 0 && r->clip->stats().coarse_pieces == 0;
  return r;
}

// Clip 0 is the input's, 1 its variant, 2 another rig (a generated demo scene of another node
// count: a Layout that differs).
enum ClipId : int { kInput = 0, kVariant = 1, kOther = 2 };

inline std::shared_ptr<const CompiledClip> other_rig(std::size_t input_nodes) {
  static const std::shared_ptr<const CompiledClip> candidates[2] = {
      [] {
        static const File f = content::make_demo_file(2, 3);
        return compile(Scene(f, "other.niff"));
      }(),
      [] {
        static const File f = content::make_demo_file(5, 3);
        return compile(Scene(f, "other.niff"));
      }()};
  return candidates[0]->node_count() != input_nodes ? candidates[0] : candidates[1];
}

struct Rigs {
  std::unique_ptr<Rig> input, variant;
  std::shared_ptr<const CompiledClip> other;
  std::unique_ptr<Spreader> spreader;  // of the input's scene (the variant has its structure)
  std::size_t nodes = 0;

  const std::shared_ptr<const CompiledClip>& clip(int id) const {
    return id == kInput ? input->clip : id == kVariant ? variant->clip : other;
  }
  const Rig& rig(int id) const { return id == kVariant ? *variant : *input; }
  std::size_t node_count(int id) const { return clip(id)->node_count(); }
};

// ---- the engines of every ISA -------------------------------------------------------------

inline std::vector<std::string> isas() {
  std::vector<std::string> out = {"scalar"};
  for (std::string_view isa : supported_isa_names())
    if (isa != "scalar") out.emplace_back(isa);
  return out;
}

inline CrowdOptions::SegmentCache cache_mode(std::size_t i) {
  static constexpr CrowdOptions::SegmentCache kModes[3] = {CrowdOptions::SegmentCache::kOff,
                                                           CrowdOptions::SegmentCache::kOn,
                                                           CrowdOptions::SegmentCache::kAuto};
  return kModes[i % 3];
}

inline std::string engine_name(const std::string& isa, CrowdOptions::SegmentCache c) {
  return isa + (c == CrowdOptions::SegmentCache::kOn    ? " (segment cache on)"
                : c == CrowdOptions::SegmentCache::kOff ? " (segment cache off)"
                                                        : " (segment cache auto)");
}

// Bitwise as check_same_bits (every NaN one value), with a message naming the call.
inline void same_bits(const char* target, const std::string& what, std::span<const float> a,
                      std::span<const float> b) {
  if (a.size() != b.size())
    fail(target,
         what + ": " + std::to_string(a.size()) + " floats against " + std::to_string(b.size()));
  for (std::size_t i = 0; i < a.size(); ++i)
    if (testlib::canonical_bits(a[i]) != testlib::canonical_bits(b[i])) {
      char buf[160];
      std::snprintf(buf, sizeof buf, ": float %zu: %.9g (0x%08x) against %.9g (0x%08x)", i,
                    static_cast<double>(a[i]), std::bit_cast<std::uint32_t>(a[i]),
                    static_cast<double>(b[i]), std::bit_cast<std::uint32_t>(b[i]));
      fail(target, what + buf);
    }
}

// The exact bits (memory the engine must not have written).
inline void kept_bits(const char* target, const std::string& what, std::span<const float> now,
                      std::span<const float> before) {
  for (std::size_t i = 0; i < now.size(); ++i)
    if (std::bit_cast<std::uint32_t>(now[i]) != std::bit_cast<std::uint32_t>(before[i]))
      fail(target, what + ": float " + std::to_string(i) + " was written");
}

// ---- the model of an instance's layers (engine.hpp, docs/blending.md) ---------------------

struct ModelLayer {
  int clip = kInput;
  double time = 0, speed = 1;
  LoopMode loop = LoopMode::kClamp;
  double weight = 1;
  std::vector<float> mask;
  bool additive = false;  // docs/blending.md rule 7, from reference_frame
  double reference_frame = 0;
};

struct ModelInstance {
  bool removed = false;
  std::vector<ModelLayer> layers;
  int fade_to = -1;  // the crossfade's new layer, or -1
  double fade_duration = 0, fade_elapsed = 0;
  std::vector<double> fade_from;
  std::size_t offset = 0, room = 0;  // world_offset and the floats of room there
  int rig() const { return layers.front().clip == kOther ? kOther : kInput; }
};

struct Model {
  std::vector<ModelInstance> instances;
  std::size_t world_floats = 0;

  static CrowdLayer to_layer(const Rigs& rigs, const ModelLayer& l) {
    return {rigs.clip(l.clip), l.time, l.speed,    l.loop,
            l.weight,          l.mask, l.additive, l.reference_frame};
  }
  // add(): the lowest removed index whose room fits, else a new one.
  std::size_t add(const Rigs& rigs, int clip, double start, double speed, LoopMode loop) {
    const std::size_t floats = rigs.node_count(clip) * 16;
    std::size_t index = instances.size();
    for (std::size_t i = 0; i < instances.size(); ++i)
      if (instances[i].removed && instances[i].room >= floats) {
        index = i;
        break;
      }
    if (index == instances.size()) {
      instances.emplace_back();
      instances.back().offset = world_floats;
      instances.back().room = floats;
      world_floats += floats;
    }
    ModelInstance& in = instances[index];
    in.removed = false;
    in.layers = {ModelLayer{clip, start, speed, loop, 1, {}}};
    in.fade_to = -1;
    return index;
  }
  void set_layers(const Rigs& rigs, std::size_t i, std::vector<ModelLayer> layers) {
    ModelInstance& in = instances[i];
    const std::size_t floats = rigs.node_count(layers.front().clip) * 16;
    if (floats > in.room) {
      in.offset = world_floats;
      in.room = floats;
      world_floats += floats;
    }
    in.layers = std::move(layers);
    in.fade_to = -1;
  }
  void crossfade(const Rigs& rigs, std::size_t i, ModelLayer to, double duration) {
    if (!(duration > 0)) {
      to.weight = 1;
      set_layers(rigs, i, {std::move(to)});
      return;
    }
    ModelInstance& in = instances[i];
    if (in.layers.size() == kMaxCrowdLayers) {
      // The layer of least weight (the last on a tie) goes; the last layer takes its place
      // (crowd.cpp's swap; the order is not documented, the reference blend depends on it).
      std::size_t least = 0;
      for (std::size_t k = 1; k < in.layers.size(); ++k)
        if (in.layers[k].weight <= in.layers[least].weight) least = k;
      std::swap(in.layers[least], in.layers.back());
      in.layers.pop_back();
    }
    in.fade_from.clear();
    for (const ModelLayer& l : in.layers) in.fade_from.push_back(l.weight);
    to.weight = 0;
    in.fade_from.push_back(0);
    in.layers.push_back(std::move(to));
    in.fade_to = static_cast<int>(in.layers.size()) - 1;
    if (in.layers.front()
            .additive) {  // the drop left an additive layer first: the target goes there
      std::swap(in.layers.front(), in.layers.back());
      std::swap(in.fade_from.front(), in.fade_from.back());
      in.fade_to = 0;
    }
    in.fade_duration = duration;
    in.fade_elapsed = 0;
  }
  void set_weight(std::size_t i, std::size_t k, double w) {
    instances[i].layers[k].weight = w;
    instances[i].fade_to = -1;
  }
  // One step: the crossfade's weights (after |dt| is added), then every layer's time.
  void step(double dt) {
    for (ModelInstance& in : instances) {
      if (in.removed) continue;
      if (in.fade_to >= 0) {
        in.fade_elapsed += std::abs(dt);
        const double a = std::min(1.0, in.fade_elapsed / in.fade_duration);
        if (a >= 1.0) {
          ModelLayer alone = std::move(in.layers[static_cast<std::size_t>(in.fade_to)]);
          alone.weight = 1;
          alone.mask.clear();
          in.layers = {std::move(alone)};
          in.fade_to = -1;
        } else {
          for (std::size_t k = 0; k < in.layers.size(); ++k) {
            const double f = in.fade_from[k];
            in.layers[k].weight = static_cast<int>(k) == in.fade_to ? f + (1 - f) * a : f * (1 - a);
          }
        }
      }
      for (ModelLayer& l : in.layers) l.time += dt * l.speed;
    }
  }
};

// What the crowd says of instance i, to compare with the model and with itself before a refused
// call.
struct Observed {
  std::size_t layers = 0, offset = 0, nodes = 0;
  std::vector<double> times, weights;
  bool operator==(const Observed&) const = default;
};
inline Observed observe(const Crowd& crowd, std::size_t i) {
  Observed o;
  o.layers = crowd.layer_count(i);
  o.offset = crowd.world_offset(i);
  o.nodes = crowd.node_count(i);
  for (std::size_t k = 0; k < o.layers; ++k) {
    o.times.push_back(crowd.time(i, k));
    o.weights.push_back(crowd.weight(i, k));
  }
  return o;
}

inline void check_model(const char* target, const std::string& engine, const Crowd& crowd,
                        const Model& model, const Rigs& rigs, int step) {
  const std::string at = engine + ", step " + std::to_string(step);
  if (crowd.size() != model.instances.size() || crowd.world_floats() != model.world_floats)
    fail(target, at + ": " + std::to_string(crowd.size()) + " instances, " +
                     std::to_string(crowd.world_floats()) + " floats; the model has " +
                     std::to_string(model.instances.size()) + ", " +
                     std::to_string(model.world_floats));
  for (std::size_t i = 0; i < model.instances.size(); ++i) {
    const ModelInstance& m = model.instances[i];
    const std::string inst = at + ", instance " + std::to_string(i);
    if (crowd.removed(i) != m.removed) fail(target, inst + ": removed() is wrong");
    if (m.removed) {
      bool threw = false;
      try {
        (void)crowd.time(i);
      } catch (const std::out_of_range&) {
        threw = true;
      }
      if (!threw) fail(target, inst + ": time() of a removed instance did not throw out_of_range");
      continue;
    }
    const Observed o = observe(crowd, i);
    if (o.layers != m.layers.size() || o.offset != m.offset ||
        o.nodes != rigs.node_count(m.layers.front().clip))
      fail(target, inst + ": " + std::to_string(o.layers) + " layers at offset " +
                       std::to_string(o.offset) + " (" + std::to_string(o.nodes) +
                       " nodes); the model has " + std::to_string(m.layers.size()) + " at " +
                       std::to_string(m.offset));
    for (std::size_t k = 0; k < o.layers; ++k) {
      const ModelLayer& l = m.layers[k];
      if (o.times[k] != l.time)
        fail(target, inst + ": layer " + std::to_string(k) + " time " + std::to_string(o.times[k]) +
                         ", the model's " + std::to_string(l.time));
      if (!(std::abs(o.weights[k] - l.weight) <= 1e-12 * std::max(1.0, l.weight)))
        fail(target, inst + ": layer " + std::to_string(k) + " weight " +
                         std::to_string(o.weights[k]) + ", the model's " +
                         std::to_string(l.weight));
    }
  }
}

// ---- reference blends and their range -----------------------------------------------------

inline std::vector<double> frames_of(const Scene& scene, double t, LoopMode loop) {
  return loop == LoopMode::kLoop ? reference::looped_frames(scene, t)
                                 : std::vector<double>(scene.file_count(), t);
}

// reference::evaluate_blend of model layers; `which` 0: the rigs' scenes, 1 and 2: their
// perturbed scenes with each layer's weight moved by ±2^-22 (the sign by layer and pattern).
// An additive layer's reference frames (empty for a blended layer).
inline std::vector<std::vector<double>> reference_frames_of(const Rigs& rigs,
                                                            const std::vector<ModelLayer>& ls) {
  std::vector<std::vector<double>> out(ls.size());
  for (std::size_t k = 0; k < ls.size(); ++k)
    if (ls[k].additive)
      out[k] = frames_of(*rigs.rig(ls[k].clip).scene, ls[k].reference_frame, ls[k].loop);
  return out;
}

inline std::vector<NodePose> blend_reference(const Rigs& rigs, const std::vector<ModelLayer>& ls,
                                             const std::vector<std::vector<double>>& frames,
                                             int which) {
  const std::vector<std::vector<double>> refs = reference_frames_of(rigs, ls);
  std::vector<reference::BlendLayer> layers;
  for (std::size_t k = 0; k < ls.size(); ++k) {
    const Rig& r = rigs.rig(ls[k].clip);
    const Scene* s = which == 0 ? r.scene.get() : which == 1 ? r.scene_a.get() : r.scene_b.get();
    double w = ls[k].weight;
    if (which != 0) w *= 1 + ((k + static_cast<std::size_t>(which)) % 2 ? 1 : -1) * kPerturbation;
    layers.push_back({s, frames[k], w, ls[k].mask, refs[k]});
  }
  return reference::evaluate_blend(layers);
}

// Condition f: clears ok[n] where a counting layer after the first has a quaternion within
// kHemisphereMargin of orthogonal to the first's, or a counting additive layer's difference from
// its reference is within it of a half turn (d_w near 0: which way is short flips).
inline void keep_hemispheres_clear(const Rigs& rigs, const std::vector<ModelLayer>& ls,
                                   const std::vector<std::vector<double>>& frames,
                                   std::vector<char>& ok) {
  if (ls.size() < 2) return;
  const std::vector<std::vector<double>> refs = reference_frames_of(rigs, ls);
  for (std::size_t n = 0; n < ok.size(); ++n) {
    bool first = true;
    reference::Quat r{};
    for (std::size_t k = 0; k < ls.size(); ++k) {
      const double w =
          ls[k].weight * (ls[k].mask.empty() ? 1.0 : static_cast<double>(ls[k].mask[n]));
      if (!(w > 0)) continue;
      const SceneNode& node = rigs.rig(ls[k].clip).scene->nodes()[n];
      const reference::Mat3 R = reference::sample_local(node.group, frames[k][node.ref.file]).R;
      if (ls[k].additive) {
        // i: an additive layer of weight above 1 exaggerates the float error of the values it
        // combines with the motion (docs/blending.md: the open exception; the inputs
        // regress_additive_weight3.niff and regress_additive_weight2.niff, 7.7 and 5.0 times the
        // tolerance, each layer alone within 0.09): its nodes are not compared.
        if (w > kAdditiveWeightCompared) ok[n] = 0;
        const reference::Mat3 R0 = reference::sample_local(node.group, refs[k][node.ref.file]).R;
        if (!(std::abs(reference::quaternion_of(R0.transposed() * R)[0]) >= kHemisphereMargin))
          ok[n] = 0;
        continue;
      }
      const reference::Quat q = reference::quaternion_of(R);
      if (first) {
        r = q;
        first = false;
        continue;
      }
      const double d = q[0] * r[0] + q[1] * r[1] + q[2] * r[2] + q[3] * r[3];
      if (!(std::abs(d) >= kHemisphereMargin)) ok[n] = 0;
    }
  }
}

// The nodes of a blended instance in range (conditions a to f) at its layers' frames; `fast`, the
// instance's world floats, for condition e's aims of length 0.
inline std::vector<char> blend_in_range(const Rigs& rigs, const std::vector<ModelLayer>& ls,
                                        const std::vector<std::vector<double>>& frames,
                                        const std::vector<NodePose>& ref,
                                        std::span<const float> fast) {
  const Scene& scene = *rigs.input->scene;
  std::vector<char> ok(rigs.nodes, 1);
  const std::vector<std::vector<double>> refs = reference_frames_of(rigs, ls);
  for (std::size_t k = 0; k < ls.size(); ++k) {
    if (!rigs.rig(ls[k].clip).conditioned) return std::vector<char>(rigs.nodes, 0);
    for (const auto* at : {&frames[k], &refs[k]}) {  // an additive layer's reference too
      if (at->empty()) continue;
      const std::vector<char> in = nodes_in_range(*rigs.rig(ls[k].clip).scene, *rigs.spreader, *at);
      for (std::size_t n = 0; n < ok.size(); ++n) ok[n] = ok[n] && in[n];
    }
  }
  keep_stable(ref, blend_reference(rigs, ls, frames, 1), ok);
  keep_stable(ref, blend_reference(rigs, ls, frames, 2), ok);
  std::vector<char> normal(rigs.nodes, 1);
  keep_in_float_range(ref, normal);
  keep_zero_aims_coincident(keep_aims_resolvable(scene, ref, normal), fast, normal);
  keep_hemispheres_clear(rigs, ls, frames, normal);
  rigs.spreader->spread(normal);
  for (std::size_t n = 0; n < ok.size(); ++n) ok[n] = ok[n] && normal[n];
  return ok;
}

// ---- A: blends and the calls on layers ----------------------------------------------------

struct BlendEngine {
  std::string name;
  Crowd crowd;
  CrowdScratch scratch;
  std::vector<float> world;
  BlendEngine(const std::string& isa, CrowdOptions::SegmentCache cache)
      : name(engine_name(isa, cache)), crowd([&] {
          CrowdOptions o{isa};
          o.segment_cache = cache;
          return o;
        }()) {}
};

inline double pick_start(Choices& c, const ClipRange& r) {
  const double len = std::min(r.end - r.start, 65536.0);
  return r.start - 2 + static_cast<double>(c.below(static_cast<std::size_t>((len + 4) * 8))) / 8;
}

// `additive`: for a layer other than layer 0 and a crossfade's target, the stream that decides
// whether it is additive (rule 7) and from which frame; nullptr: not additive.
inline ModelLayer random_layer(Choices& c, const Rigs& rigs, bool variant_ok,
                               Choices* additive = nullptr) {
  static constexpr double kSpeeds[] = {1, 1, 0.5, 2, -0.5, -1, 1.5, 0};
  static constexpr double kWeights[] = {0, 0.25, 0.5, 1, 1, 2, 3};
  static constexpr float kMaskValues[] = {0, 0.25f, 0.5f, 0.75f, 1};
  ModelLayer l;
  l.clip = variant_ok && c.chance(1, 2) ? kVariant : kInput;
  l.time = pick_start(c, rigs.clip(l.clip)->range(0));
  l.speed = c.pick(kSpeeds);
  l.loop = c.chance(1, 2) ? LoopMode::kLoop : LoopMode::kClamp;
  l.weight = c.pick(kWeights);
  const std::size_t mask = c.below(4);  // 0, 1: none; 2: a subtree; 3: a weight a node
  if (mask == 2 && rigs.nodes > 0) {
    l.mask = subtree_mask(*rigs.input->scene, static_cast<NodeId>(c.below(rigs.nodes)),
                          c.pick(kMaskValues), c.pick(kMaskValues));
  } else if (mask == 3) {
    l.mask.resize(rigs.nodes);
    for (float& m : l.mask) m = c.pick(kMaskValues);
  }
  if (additive != nullptr && additive->chance(1, 4)) {
    l.additive = true;
    l.reference_frame = pick_start(*additive, rigs.clip(l.clip)->range(0));
  }
  return l;
}

inline void check_blends(const char* target, const Rigs& rigs, Choices& c) {
  static constexpr double kDurations[] = {0, 1, 2.5, 4, 6};
  Choices side = c.fork(0xadd1715e);  // additive layers
  const std::vector<std::string> names = isas();
  std::vector<BlendEngine> engines;
  engines.reserve(names.size());
  const std::size_t cache_phase = c.below(3);
  for (std::size_t e = 0; e < names.size(); ++e)
    engines.emplace_back(names[e], cache_mode(e + cache_phase));
  Model model;

  // Runs f on every engine: every engine must throw std::invalid_argument or none, and one that
  // throws must leave the crowd as it was (instance i, the sizes). Returns whether they threw.
  auto attempt = [&](const std::string& what, std::size_t i, auto&& f) {
    bool first = false;
    for (BlendEngine& e : engines) {
      const Observed before = observe(e.crowd, i);
      const std::size_t floats = e.crowd.world_floats(), size = e.crowd.size();
      bool threw = false;
      try {
        f(e.crowd);
      } catch (const std::invalid_argument&) {
        threw = true;
      }
      if (&e == &engines.front()) first = threw;
      if (threw != first) fail(target, e.name + ": " + what + " decided otherwise than scalar");
      if (threw && (!(observe(e.crowd, i) == before) || e.crowd.world_floats() != floats ||
                    e.crowd.size() != size))
        fail(target, e.name + ": " + what + " threw but changed the crowd");
    }
    if (first) ++api_tally.refused_calls;
    return first;
  };
  // The same, where the documentation says whether the call is refused.
  auto call = [&](const std::string& what, std::size_t i, bool refused, auto&& f) {
    if (attempt(what, i, f) != refused)
      fail(target, what + (refused ? " did not throw std::invalid_argument"
                                   : " threw std::invalid_argument"));
  };
  auto live = [&]() {
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < model.instances.size(); ++i)
      if (!model.instances[i].removed) out.push_back(i);
    return out;
  };

  // Four instances of 2, 3, 4 and 1 layers. The variant may be another rig to the engine under
  // the key record forms (docs/blending.md "Limits"): then set_layers refuses the two together
  // (asked first, on instance 0), and only the input's clip is blended. The answer is the same on
  // every ISA, and always yes when neither clip has key records (one rig with other keys
  // compiles to one Layout).
  bool variant_ok = true;
  for (std::size_t layers : {2u, 3u, 4u, 1u}) {
    const double start = pick_start(c, rigs.clip(kInput)->range(0));
    const std::size_t i = model.add(rigs, kInput, start, 1, LoopMode::kClamp);
    for (BlendEngine& e : engines)
      if (e.crowd.add({rigs.clip(kInput), start, 1, LoopMode::kClamp}) != i)
        fail(target, e.name + ": add() returned another index than the model's");
    if (i == 0) {
      const CrowdLayer both[2] = {{rigs.clip(kInput), start, 1, LoopMode::kClamp, 1, {}},
                                  {rigs.clip(kVariant), start, 1, LoopMode::kClamp, 1, {}}};
      if (attempt("set_layers of the input and its variant", i,
                  [&](Crowd& crowd) { crowd.set_layers(i, both); })) {
        if (rigs.clip(kInput)->stats().key_tracks == 0 &&
            rigs.clip(kVariant)->stats().key_tracks == 0)
          fail(target, "set_layers refused the variant of a clip without key records");
        variant_ok = false;
      }
    }
    std::vector<ModelLayer> ls;
    for (std::size_t k = 0; k < layers; ++k)
      ls.push_back(random_layer(c, rigs, variant_ok, k > 0 ? &side : nullptr));
    std::vector<CrowdLayer> cl;
    for (const ModelLayer& l : ls) cl.push_back(Model::to_layer(rigs, l));
    call("set_layers", i, false, [&](Crowd& crowd) { crowd.set_layers(i, cl); });
    model.set_layers(rigs, i, std::move(ls));
  }

  std::vector<float> before;
  std::size_t compared_here = 0;
  bool remake_scratch = true;
  for (int step = 0; step < kBlendSteps; ++step) {
    // At most one call before the step.
    const std::vector<std::size_t> alive = live();
    const std::size_t i = alive.empty() ? 0 : alive[c.below(alive.size())];
    const ModelInstance* m = alive.empty() ? nullptr : &model.instances[i];
    const std::size_t k = m ? c.below(m->layers.size()) : 0;
    const bool on_input = m && m->rig() == kInput;
    const std::size_t op = alive.empty() ? 99 : c.below(12);
    if (verbose())
      std::fprintf(stderr, "blend step %d: call %zu on instance %zu layer %zu\n", step, op, i, k);
    remake_scratch = remake_scratch || op <= 1 || op == 5 || op == 6 || op == 10;
    switch (op) {
      case 0:
      case 1: {  // crossfade to a clip of the instance's rig
        ModelLayer to = on_input ? random_layer(c, rigs, variant_ok)
                                 : ModelLayer{kOther, 0, 1, LoopMode::kLoop, 1, {}};
        if (!on_input) to.time = pick_start(c, rigs.other->range(0));
        const double d = c.pick(kDurations);
        const CrowdLayer cl = Model::to_layer(rigs, to);
        call("crossfade", i, false, [&](Crowd& crowd) { crowd.crossfade(i, cl, d); });
        model.crossfade(rigs, i, std::move(to), d);
        break;
      }
      case 2: {
        static constexpr double kWeights[] = {0, 0.5, 1, 2};
        const double w = c.pick(kWeights);
        call("set_weight", i, false, [&](Crowd& crowd) { crowd.set_weight(i, k, w); });
        model.set_weight(i, k, w);
        break;
      }
      case 3: {
        const double t = pick_start(c, rigs.clip(m->layers[k].clip)->range(0));
        call("seek", i, false, [&](Crowd& crowd) { crowd.seek(i, k, t); });
        model.instances[i].layers[k].time = t;
        break;
      }
      case 4: {
        static constexpr double kSpeeds[] = {1, -1, 0.5, 2, 0};
        const double s = c.pick(kSpeeds);
        call("set_speed", i, false, [&](Crowd& crowd) { crowd.set_speed(i, k, s); });
        model.instances[i].layers[k].speed = s;
        break;
      }
      case 5: {  // new layers (of the input's rig: back from the other rig too)
        std::vector<ModelLayer> ls;
        const std::size_t n = 1 + c.below(kMaxCrowdLayers);
        for (std::size_t j = 0; j < n; ++j)
          ls.push_back(random_layer(c, rigs, variant_ok, j > 0 ? &side : nullptr));
        std::vector<CrowdLayer> cl;
        for (const ModelLayer& l : ls) cl.push_back(Model::to_layer(rigs, l));
        call("set_layers", i, false, [&](Crowd& crowd) { crowd.set_layers(i, cl); });
        model.set_layers(rigs, i, std::move(ls));
        break;
      }
      case 6: {  // onto the other rig (and its room, when it is larger)
        ModelLayer l{kOther, pick_start(c, rigs.other->range(0)), 1, LoopMode::kLoop, 1, {}};
        const CrowdLayer cl = Model::to_layer(rigs, l);
        call("set_layers onto another rig", i, false, [&](Crowd& crowd) {
          crowd.set_layers(i, {&cl, 1});
        });
        model.set_layers(rigs, i, {l});
        break;
      }
      case 7: {  // refused: a layer of another rig than the others, or than the instance
        const int foreign = on_input ? kOther : kInput;
        const ModelLayer own = m->layers.front();
        const CrowdLayer mixed[2] = {
            Model::to_layer(rigs, own),
            Model::to_layer(rigs, ModelLayer{foreign, 0, 1, LoopMode::kLoop, 1, {}})};
        call("set_layers with a layer of another rig", i, true,
             [&](Crowd& crowd) { crowd.set_layers(i, mixed); });
        call("crossfade to another rig", i, true,
             [&](Crowd& crowd) { crowd.crossfade(i, mixed[1], 2); });
        break;
      }
      case 8: {  // refused: a bad weight or mask
        CrowdLayer bad = Model::to_layer(rigs, m->layers.front());
        bad.mask.assign(rigs.node_count(m->layers.front().clip) + 1, 1.0f);
        const double w = c.chance(1, 2) ? -1.0 : std::numeric_limits<double>::quiet_NaN();
        call("set_weight of a bad weight", i, true,
             [&](Crowd& crowd) { crowd.set_weight(i, k, w); });
        call("set_layers with a mask of the wrong size", i, true, [&](Crowd& crowd) {
          crowd.set_layers(i, {&bad, 1});
        });
        call("crossfade with a mask of the wrong size", i, true,
             [&](Crowd& crowd) { crowd.crossfade(i, bad, 3); });
        CrowdLayer additive = Model::to_layer(rigs, m->layers.front());
        additive.additive = true;
        call("set_layers with an additive layer 0", i, true, [&](Crowd& crowd) {
          crowd.set_layers(i, {&additive, 1});
        });
        call("crossfade to an additive layer", i, true,
             [&](Crowd& crowd) { crowd.crossfade(i, additive, 3); });
        break;
      }
      case 9: {  // remove
        if (alive.size() < 2) break;
        for (BlendEngine& e : engines) e.crowd.remove(i);
        model.instances[i].removed = true;
        break;
      }
      case 10: {  // add (into the lowest removed index whose room fits)
        const double start = pick_start(c, rigs.clip(kInput)->range(0));
        const LoopMode loop = c.chance(1, 2) ? LoopMode::kLoop : LoopMode::kClamp;
        const std::size_t index = model.add(rigs, kInput, start, 1, loop);
        for (BlendEngine& e : engines)
          if (const std::size_t got = e.crowd.add({rigs.clip(kInput), start, 1, loop});
              got != index)
            fail(target, e.name + ": add() returned index " + std::to_string(got) +
                             ", not the lowest removed one whose room fits, " +
                             std::to_string(index));
        break;
      }
      default:
        break;
    }

    // The step.
    static constexpr double kDts[] = {1, 0.5, 2.5, 0, -1, 0.25, 4};
    const double dt = c.pick(kDts);
    const bool threads = c.chance(1, 3);
    for (BlendEngine& e : engines) {
      e.world.resize(e.crowd.world_floats(), -3.0f);
      if (&e == &engines.front()) before = e.world;
      if (threads) {
        e.crowd.advance(dt, e.world);
      } else {
        if (remake_scratch) e.scratch = e.crowd.make_scratch();  // after an add or new layers
        e.crowd.advance_range(dt, 0, e.crowd.size(), e.world, e.scratch);
      }
    }
    if (!threads) remake_scratch = false;
    model.step(dt);
    if (verbose()) {
      std::fprintf(stderr, "  dt %g%s\n", dt, threads ? " (advance)" : "");
      for (std::size_t j = 0; j < model.instances.size(); ++j) {
        const ModelInstance& mi = model.instances[j];
        std::fprintf(stderr, "  instance %zu%s at %zu:", j, mi.removed ? " (removed)" : "",
                     mi.offset);
        for (const ModelLayer& l : mi.layers)
          std::fprintf(stderr, " [clip %d t %g speed %g %s w %g%s%s]", l.clip, l.time, l.speed,
                       l.loop == LoopMode::kLoop ? "loop" : "clamp", l.weight,
                       l.mask.empty() ? "" : " mask", l.additive ? " additive" : "");
        std::fprintf(stderr, mi.fade_to >= 0 ? " fading to %d\n" : "\n", mi.fade_to);
      }
    }
    const std::string at = "step " + std::to_string(step) + " (dt " + std::to_string(dt) + ")";
    for (BlendEngine& e : engines) check_model(target, e.name, e.crowd, model, rigs, step);
    for (std::size_t e = 1; e < engines.size(); ++e)
      same_bits(target, engines[e].name + " against " + engines[0].name + ", " + at,
                engines[e].world, engines[0].world);
    for (std::size_t j = 0; j < model.instances.size(); ++j) {
      const ModelInstance& mi = model.instances[j];
      if (!mi.removed) continue;
      const auto room = std::span<const float>(engines[0].world).subspan(mi.offset, mi.room);
      kept_bits(target, at + ": removed instance " + std::to_string(j), room,
                std::span<const float>(before).subspan(mi.offset, mi.room));
    }

    // The reference, for the instances of the input's rig.
    const BlendEngine& fast = engines.back();
    for (std::size_t j = 0; j < model.instances.size(); ++j) {
      const ModelInstance& mi = model.instances[j];
      if (mi.removed || mi.rig() != kInput) continue;
      std::vector<std::vector<double>> frames;
      for (const ModelLayer& l : mi.layers)
        frames.push_back(frames_of(*rigs.rig(l.clip).scene, l.time, l.loop));
      const std::vector<NodePose> ref = blend_reference(rigs, mi.layers, frames, 0);
      const auto world = std::span<const float>(fast.world).subspan(mi.offset, rigs.nodes * 16);
      const std::vector<char> mask = blend_in_range(rigs, mi.layers, frames, ref, world);
      Worst w;
      const std::size_t compared = compare(ref, world, mask, w);
      api_tally.blend_node_steps += rigs.nodes;
      api_tally.blend_node_steps_compared += compared;
      if (compared > 0 && mi.layers.size() > 1) ++api_tally.blended_instance_steps;
      if (compared > 0 && std::any_of(mi.layers.begin(), mi.layers.end(),
                                      [](const ModelLayer& l) { return l.additive; }))
        ++api_tally.additive_instance_steps;
      compared_here += compared;
      if (w.excess > 1) {
        std::string layers;
        for (const ModelLayer& l : mi.layers) {
          char buf[200];
          std::snprintf(buf, sizeof buf, " [clip %d time %.17g %s weight %.17g%s%s%.17g]", l.clip,
                        l.time, l.loop == LoopMode::kLoop ? "looped" : "clamped", l.weight,
                        l.mask.empty() ? "" : " masked", l.additive ? " additive from " : "",
                        l.additive ? l.reference_frame : 0.0);
          layers += buf;
        }
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "%s, %s: instance %zu: node %zu entry %zu: fast %.9g reference %.17g (%.3g "
                      "times the tolerance); layers",
                      fast.name.c_str(), at.c_str(), j, w.node, w.entry, w.fast, w.ref, w.excess);
        fail(target, buf + layers);
      }
    }
  }
  if (compared_here > 0) ++api_tally.compared;
}

// ---- B: level of detail -------------------------------------------------------------------

// A float span 64-byte aligned (streaming stores need it).
struct AlignedWorld {
  std::vector<float> storage;
  std::span<float> span;
  void resize(std::size_t n, float fill) {
    storage.assign(n + 16, fill);
    auto at = reinterpret_cast<std::uintptr_t>(storage.data());
    const std::size_t skip = ((64 - at % 64) % 64) / sizeof(float);
    span = std::span<float>(storage).subspan(skip, n);
  }
};

struct LodEngine {
  std::string name;
  Crowd full, lod;
  CrowdScratch full_scratch, lod_scratch;
  AlignedWorld full_world, lod_world;
  LodEngine(const std::string& isa, const CrowdOptions& base, CrowdOptions::SegmentCache cache)
      : name(engine_name(isa, cache)), full(with(isa, base, cache)), lod(with(isa, base, cache)) {}
  static CrowdOptions with(const std::string& isa, CrowdOptions o,
                           CrowdOptions::SegmentCache cache) {
    o.isa = isa;
    o.segment_cache = cache;
    return o;
  }
};

struct ModelLod {
  std::optional<double> distance;
  std::uint32_t interval = 1, countdown = 0;
};

inline void check_lod(const char* target, const Rigs& rigs, Choices& c) {
  CrowdOptions base;
  base.world_layout = c.chance(1, 2) ? WorldLayout::kRowMajor3x4 : WorldLayout::kColumnMajor4x4;
  base.world_stores =
      c.chance(1, 2) ? CrowdOptions::WorldStores::kStreaming : CrowdOptions::WorldStores::kCached;
  const std::size_t per_node = world_floats_per_node(base.world_layout);
  const std::vector<std::string> names = isas();
  std::vector<LodEngine> engines;
  engines.reserve(names.size());
  const std::size_t cache_phase = c.below(3);
  for (std::size_t e = 0; e < names.size(); ++e)
    engines.emplace_back(names[e], base, cache_mode(e + cache_phase));

  // Four instances: clamped, looped, a blend of two layers, looped backwards.
  const ClipRange range = rigs.clip(kInput)->range(0);
  const double s0 = pick_start(c, range), s1 = pick_start(c, range), s3 = pick_start(c, range);
  std::vector<float> mask;
  if (rigs.nodes > 0)
    mask = subtree_mask(*rigs.input->scene, static_cast<NodeId>(c.below(rigs.nodes)), 1, 0.25f);
  const CrowdLayer blend[2] = {
      {rigs.clip(kInput), pick_start(c, range), 1, LoopMode::kLoop, 1, {}},
      {rigs.clip(kInput), pick_start(c, range), 0.5, LoopMode::kClamp, 2, mask}};
  for (LodEngine& e : engines)
    for (Crowd* crowd : {&e.full, &e.lod}) {
      crowd->add({rigs.clip(kInput), s0, 1, LoopMode::kClamp});
      crowd->add({rigs.clip(kInput), s1, 1, LoopMode::kLoop});
      crowd->set_layers(crowd->add({rigs.clip(kInput), 0, 1, LoopMode::kClamp}), blend);
      crowd->add({rigs.clip(kInput), s3, -0.5, LoopMode::kLoop});
    }
  constexpr std::size_t kInstances = 4;
  const std::size_t floats = engines[0].full.world_floats();
  for (LodEngine& e : engines) {
    e.full_scratch = e.full.make_scratch();
    e.lod_scratch = e.lod.make_scratch();
    e.full_world.resize(floats, 0.0f);
    // A sentinel (a NaN) in the LOD crowd's span: nodes never written keep it.
    e.lod_world.resize(floats, std::bit_cast<float>(0x7fa5a5a5u));
  }

  // The distances to choose from: each of lod_distances, just below and half way to the one
  // before, 0, 1e9, infinity, NaN.
  std::vector<double> distances = {0, 1e9, std::numeric_limits<double>::infinity(),
                                   std::numeric_limits<double>::quiet_NaN()};
  double previous = 0;
  for (double d : lod_distances(*rigs.input->scene)) {
    distances.push_back(d);
    distances.push_back(std::nextafter(d, -std::numeric_limits<double>::infinity()));
    distances.push_back(0.5 * (previous + d));
    previous = d;
  }
  std::vector<ModelLod> model(kInstances);
  std::size_t given[5] = {};  // calls of set_update_interval by interval (the phases)
  static constexpr double kDts[] = {1, 0.5, 2.5, 0, -1, 0.25};
  for (int step = 0; step < kLodSteps; ++step) {
    // A few calls before each step (more before the first).
    for (std::size_t n = step == 0 ? 4 : c.below(3); n > 0; --n) {
      const std::size_t i = c.below(kInstances);
      switch (c.below(4)) {
        case 0:
        case 1: {
          const double d = distances[c.below(distances.size())];
          for (LodEngine& e : engines) e.lod.set_camera_distance(i, d);
          model[i].distance = d;
          break;
        }
        case 2:
          for (LodEngine& e : engines) e.lod.clear_camera_distance(i);
          model[i].distance.reset();
          break;
        default: {
          const auto k = static_cast<std::uint32_t>(1 + c.below(4));
          for (LodEngine& e : engines) e.lod.set_update_interval(i, k);
          model[i].interval = k;
          model[i].countdown = static_cast<std::uint32_t>((given[k]++ / 16) % k);
          break;
        }
      }
    }
    const double dt = c.pick(kDts);
    const bool threads = c.chance(1, 2);
    const std::string at = "LOD step " + std::to_string(step) + " (dt " + std::to_string(dt) + ")";
    std::vector<bool> due(kInstances);
    for (std::size_t i = 0; i < kInstances; ++i) {
      due[i] = model[i].countdown == 0;
      model[i].countdown = due[i] ? model[i].interval - 1 : model[i].countdown - 1;
    }
    for (LodEngine& e : engines) {
      const std::vector<float> before(e.lod_world.span.begin(), e.lod_world.span.end());
      e.full.advance_range(dt, 0, kInstances, e.full_world.span, e.full_scratch);
      if (threads) {
        e.lod.advance(dt, e.lod_world.span);
      } else {
        e.lod.advance_range(dt, 0, kInstances, e.lod_world.span, e.lod_scratch);
      }
      for (std::size_t i = 0; i < kInstances; ++i) {
        const std::string inst = e.name + ", " + at + ", instance " + std::to_string(i);
        if (e.lod.time(i) != e.full.time(i) || e.lod.update_interval(i) != model[i].interval)
          fail(target, inst + ": its time or interval differs");
        std::vector<bool> active(rigs.nodes, true);
        if (model[i].distance) active = lod_active_nodes(*rigs.input->scene, *model[i].distance);
        const auto count = static_cast<std::size_t>(std::count(active.begin(), active.end(), true));
        if (e.lod.active_node_count(i) != count)
          fail(target, inst + ": active_node_count " + std::to_string(e.lod.active_node_count(i)) +
                           ", lod_active_nodes " + std::to_string(count));
        const std::size_t offset = e.lod.world_offset(i);
        if (offset != e.full.world_offset(i)) fail(target, inst + ": another world_offset");
        if (&e == &engines.front()) {
          ++api_tally.lod_instance_steps;
          if (!due[i]) ++api_tally.lod_skipped_steps;
          if (due[i] && count < rigs.nodes) ++api_tally.lod_partial_steps;
        }
        for (std::size_t n = 0; n < rigs.nodes; ++n) {
          const std::size_t from = offset + n * per_node;
          const auto now = e.lod_world.span.subspan(from, per_node);
          const auto was = std::span<const float>(before).subspan(from, per_node);
          const std::string node = inst + (due[i] ? "" : " (skipped)") + ", node " +
                                   std::to_string(n) + (active[n] ? "" : " (inactive)");
          if (due[i] && active[n])
            same_bits(target, node + " against the crowd without LOD", now,
                      e.full_world.span.subspan(from, per_node));
          else
            kept_bits(target, node, now, was);
        }
      }
    }
    for (std::size_t e = 1; e < engines.size(); ++e) {
      same_bits(target,
                engines[e].name + " against " + engines[0].name + ", crowd without LOD, " + at,
                engines[e].full_world.span, engines[0].full_world.span);
      same_bits(target, engines[e].name + " against " + engines[0].name + ", crowd with LOD, " + at,
                engines[e].lod_world.span, engines[0].lod_world.span);
    }
  }
}

// ---- C: palettes and the 3×4 layout -------------------------------------------------------

using Mat4 = std::array<double, 16>;  // column-major

// Gauss–Jordan with partial pivoting (tests/crowd/palette_test.cpp), nothing when singular.
inline std::optional<Mat4> inverse(const Mat4& m) {
  double a[4][8];
  for (int r = 0; r < 4; ++r)
    for (int col = 0; col < 4; ++col) {
      a[r][col] = m[static_cast<std::size_t>(col * 4 + r)];
      a[r][4 + col] = r == col ? 1.0 : 0.0;
    }
  for (int col = 0; col < 4; ++col) {
    int pivot = col;
    for (int r = col + 1; r < 4; ++r)
      if (std::abs(a[r][col]) > std::abs(a[pivot][col])) pivot = r;
    if (a[pivot][col] == 0.0) return std::nullopt;
    for (int k = 0; k < 8; ++k) std::swap(a[col][k], a[pivot][k]);
    const double p = a[col][col];
    for (int k = 0; k < 8; ++k) a[col][k] /= p;
    for (int r = 0; r < 4; ++r) {
      if (r == col) continue;
      const double f = a[r][col];
      for (int k = 0; k < 8; ++k) a[r][k] -= f * a[col][k];
    }
  }
  Mat4 out{};
  for (int r = 0; r < 4; ++r)
    for (int col = 0; col < 4; ++col) out[static_cast<std::size_t>(col * 4 + r)] = a[r][4 + col];
  return out;
}

inline Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 out{};
  for (std::size_t col = 0; col < 4; ++col)
    for (std::size_t r = 0; r < 4; ++r) {
      double s = 0;
      for (std::size_t k = 0; k < 4; ++k) s += a[k * 4 + r] * b[col * 4 + k];
      out[col * 4 + r] = s;
    }
  return out;
}

// |det| / (|c0| |c1| |c2|) of the 3×3 part (tests/crowd/palette_test.cpp).
inline double conditioning(const Mat4& w) {
  const auto at = [&](std::size_t r, std::size_t col) { return w[col * 4 + r]; };
  const double det = at(0, 0) * (at(1, 1) * at(2, 2) - at(1, 2) * at(2, 1)) -
                     at(0, 1) * (at(1, 0) * at(2, 2) - at(1, 2) * at(2, 0)) +
                     at(0, 2) * (at(1, 0) * at(2, 1) - at(1, 1) * at(2, 0));
  double columns = 1;
  for (std::size_t col = 0; col < 3; ++col)
    columns *=
        std::sqrt(at(0, col) * at(0, col) + at(1, col) * at(1, col) + at(2, col) * at(2, col));
  return columns > 0 ? std::abs(det) / columns : 0.0;
}

// W(t)·W(r)⁻¹ of every node as poses (world only), and whether each inverse exists.
inline std::vector<NodePose> palettes(const std::vector<NodePose>& now,
                                      const std::vector<NodePose>& rest, std::vector<char>& ok) {
  std::vector<NodePose> out(now.size());
  for (std::size_t n = 0; n < now.size(); ++n) {
    const auto inv = inverse(rest[n].world);
    if (!inv) {
      ok[n] = 0;
      continue;
    }
    out[n].world = multiply(now[n].world, *inv);
  }
  return out;
}

// Condition h: clears ok[n] where an entry of P = W(t)·W(r)⁻¹ (rows 0 to 2) is much smaller than
// the products it sums: the engine holds W(t) and W(r)⁻¹ in float, each entry rounded by up to
// half an ulp, so P[r][c] carries about 2^-24·Σ_k |W(t)[r][k]|·|W(r)⁻¹[k][c]| of rounding whatever
// the double rules do; it is compared only where kPerturbation (4 ulps) of that sum is at most
// half the tolerance. Perturbing the file's floats cannot show this: W(t) and W(r) come from the
// same floats and move together (a node far from the origin, |p| ≈ 4,000, whose palette
// translation is 0 at the rest pose: its float inverse's translation −A⁻¹p rounds by 2^-12).
inline void keep_palette_resolvable(const std::vector<NodePose>& now,
                                    const std::vector<NodePose>& rest,
                                    const std::vector<NodePose>& p, std::vector<char>& ok) {
  for (std::size_t n = 0; n < ok.size(); ++n) {
    if (!ok[n]) continue;
    const auto inv = inverse(rest[n].world);
    if (!inv) {
      ok[n] = 0;
      continue;
    }
    for (std::size_t r = 0; r < 3 && ok[n]; ++r)
      for (std::size_t col = 0; col < 4; ++col) {
        double sum = 0;
        for (std::size_t k = 0; k < 4; ++k)
          sum += std::abs(now[n].world[k * 4 + r]) * std::abs((*inv)[col * 4 + k]);
        const double tol = 1e-4 * std::max(1.0, std::abs(p[n].world[col * 4 + r]));
        if (!(kPerturbation * sum <= kStableExcess * tol)) ok[n] = 0;
      }
  }
}

struct PaletteEngine {
  std::string name;
  // World matrices 4×4, 3×4; palettes 4×4, 3×4.
  std::array<std::optional<Crowd>, 4> crowds;
  std::array<CrowdScratch, 4> scratch;
  std::array<std::vector<float>, 4> worlds;
  bool palettes_refused = false;
};

// The first three rows of each 4×4 matrix are the 3×4 one's, bit for bit.
inline void rows_match(const char* target, const std::string& what, std::span<const float> m4,
                       std::span<const float> m3, std::size_t nodes) {
  for (std::size_t n = 0; n < nodes; ++n)
    for (std::size_t r = 0; r < 3; ++r)
      for (std::size_t col = 0; col < 4; ++col) {
        const float a = m4[n * 16 + col * 4 + r], b = m3[n * 12 + r * 4 + col];
        if (testlib::canonical_bits(a) != testlib::canonical_bits(b))
          fail(target, what + ": node " + std::to_string(n) + " row " + std::to_string(r) +
                           " col " + std::to_string(col) + " differs between 4x4 and 3x4");
      }
}

inline void check_palettes(const char* target, const Rigs& rigs, Choices& c) {
  const Rig& rig = *rigs.input;
  const Scene& scene = *rig.scene;
  const ClipRange range = rig.clip->range(0);
  const double rest =
      range.start +
      static_cast<double>(
          c.below(static_cast<std::size_t>(std::min(range.end - range.start, 65536.0) * 8) + 1)) /
          8;
  const std::vector<std::string> names = isas();
  std::vector<PaletteEngine> engines(names.size());
  const std::size_t cache_phase = c.below(3);
  for (std::size_t e = 0; e < names.size(); ++e) {
    PaletteEngine& pe = engines[e];
    pe.name = engine_name(names[e], cache_mode(e + cache_phase));
    for (std::size_t k = 0; k < 4; ++k) {
      CrowdOptions o{names[e]};
      o.segment_cache = cache_mode(e + cache_phase);
      o.world_layout = k % 2 ? WorldLayout::kRowMajor3x4 : WorldLayout::kColumnMajor4x4;
      if (k >= 2) o.palette_rest_frame = rest;
      pe.crowds[k].emplace(o);
      bool refused = false;
      for (LoopMode loop : {LoopMode::kClamp, LoopMode::kLoop}) {
        try {
          pe.crowds[k]->add({rig.clip, 0, 1, loop});
        } catch (const std::invalid_argument&) {
          refused = true;
        }
      }
      if (refused && (k < 2 || pe.crowds[k]->size() != 0))
        fail(target, pe.name +
                         ": add() refused the clip but added an instance, or refused it "
                         "without a palette");
      if (k >= 2) {
        if (k == 3 && refused != pe.palettes_refused)
          fail(target, pe.name + ": the 4x4 and 3x4 palette crowds decided otherwise");
        pe.palettes_refused = refused;
      }
      pe.worlds[k].assign(pe.crowds[k]->world_floats(), 0.0f);
      pe.scratch[k] = pe.crowds[k]->make_scratch();
    }
    if (pe.palettes_refused != engines[0].palettes_refused)
      fail(target, pe.name + ": refused the rest pose where " + engines[0].name +
                       " did not, or "
                       "the reverse");
  }
  const bool refused = engines[0].palettes_refused;

  // The rest pose: in range (a to e at r, clamped) and conditioned (g). Condition e's aims of
  // length 0 on the world floats of W(r) as the engine makes it (EvaluatorOptions::
  // palette_rest_frame: as Evaluator::evaluate(r)), of the ISA compared.
  const std::vector<double> rest_frames(scene.file_count(), rest);
  const auto rest_ref = reference::evaluate(scene, rest_frames);
  const auto rest_a = reference::evaluate(*rig.scene_a, rest_frames);
  const auto rest_b = reference::evaluate(*rig.scene_b, rest_frames);
  std::vector<char> rest_ok(rigs.nodes, 0);
  if (rig.conditioned) {
    rest_ok = nodes_in_range(scene, *rigs.spreader, rest_frames);
    keep_stable(rest_ref, rest_a, rest_ok);
    keep_stable(rest_ref, rest_b, rest_ok);
    std::vector<char> normal(rigs.nodes, 1);
    keep_in_float_range(rest_ref, normal);
    Evaluator evaluator(rig.clip, EvaluatorOptions{names.back()});
    std::vector<float> rest_world(evaluator.world_floats());
    evaluator.evaluate(rest, rest_world);
    keep_zero_aims_coincident(keep_aims_resolvable(scene, rest_ref, normal), rest_world, normal);
    rigs.spreader->spread(normal);
    for (std::size_t n = 0; n < rigs.nodes; ++n)
      rest_ok[n] = rest_ok[n] && normal[n] && conditioning(rest_ref[n].world) > kRestConditioning;
  }
  if (refused) {
    if (std::all_of(rest_ok.begin(), rest_ok.end(), [](char x) { return x != 0; }))
      fail(target, "add() refused a rest pose at frame " + std::to_string(rest) +
                       " whose every node is in range and conditioned better than 1e-3");
    ++api_tally.palettes_refused;
  }

  std::vector<double> frames = probe_frames(std::span<const File>(&rig.file, 1));
  std::vector<double> chosen = {rest};
  for (int f = 0; f < 4; ++f) chosen.push_back(frames[c.below(frames.size())]);
  for (double t : chosen) {
    const std::string at =
        "palette check at frame " + std::to_string(t) + " (rest " + std::to_string(rest) + ")";
    for (PaletteEngine& e : engines)
      for (std::size_t k = 0; k < 4; ++k) {
        Crowd& crowd = *e.crowds[k];
        for (std::size_t i = 0; i < crowd.size(); ++i) crowd.seek(i, t);
        crowd.advance_range(0, 0, crowd.size(), e.worlds[k], e.scratch[k]);
      }
    for (PaletteEngine& e : engines) {
      for (std::size_t i = 0; i < e.crowds[0]->size(); ++i) {
        const std::string what = e.name + ", " + at + ", instance " + std::to_string(i);
        rows_match(target, what + ", world",
                   std::span<const float>(e.worlds[0]).subspan(e.crowds[0]->world_offset(i)),
                   std::span<const float>(e.worlds[1]).subspan(e.crowds[1]->world_offset(i)),
                   rigs.nodes);
        if (!refused)
          rows_match(target, what + ", palette",
                     std::span<const float>(e.worlds[2]).subspan(e.crowds[2]->world_offset(i)),
                     std::span<const float>(e.worlds[3]).subspan(e.crowds[3]->world_offset(i)),
                     rigs.nodes);
      }
      if (&e == &engines.front()) continue;
      for (std::size_t k = 0; k < 4; ++k)
        same_bits(
            target,
            e.name + " against " + engines[0].name + ", " + at + ", crowd " + std::to_string(k),
            e.worlds[k], engines[0].worlds[k]);
    }
    if (!rig.conditioned) continue;

    // Against the reference: world matrices and palettes, clamped and looped.
    const PaletteEngine& fast = engines.back();
    for (LoopMode loop : {LoopMode::kClamp, LoopMode::kLoop}) {
      const std::size_t i = loop == LoopMode::kLoop ? 1 : 0;
      const std::vector<double> ft = frames_of(scene, t, loop);
      const auto now = reference::evaluate(scene, ft);
      const auto now_a = reference::evaluate(*rig.scene_a, ft);
      const auto now_b = reference::evaluate(*rig.scene_b, ft);
      // Condition e's aims of length 0 on the world matrices' floats (those the palettes are
      // made of: the same evaluation, another store).
      const auto world =
          std::span<const float>(fast.worlds[0]).subspan(fast.crowds[0]->world_offset(i));
      std::vector<char> ok = nodes_in_range(scene, *rigs.spreader, ft);
      std::vector<char> normal(rigs.nodes, 1);
      keep_in_float_range(now, normal);
      keep_zero_aims_coincident(keep_aims_resolvable(scene, now, normal), world, normal);
      rigs.spreader->spread(normal);
      for (std::size_t n = 0; n < rigs.nodes; ++n) ok[n] = ok[n] && normal[n];
      std::vector<char> world_ok = ok;
      keep_stable(now, now_a, world_ok);
      keep_stable(now, now_b, world_ok);
      Worst w;
      compare(now, world, world_ok, w);
      if (w.excess > 1) mismatch(target, "Crowd world matrices (palette check)", t, w);
      if (refused) continue;
      std::vector<char> p_ok = ok;
      for (std::size_t n = 0; n < rigs.nodes; ++n) p_ok[n] = p_ok[n] && rest_ok[n];
      const auto p = palettes(now, rest_ref, p_ok);
      keep_palette_resolvable(now, rest_ref, p, p_ok);
      keep_stable(p, palettes(now_a, rest_a, p_ok), p_ok);
      keep_stable(p, palettes(now_b, rest_b, p_ok), p_ok);
      w = {};
      const std::size_t compared = compare(
          p, std::span<const float>(fast.worlds[2]).subspan(fast.crowds[2]->world_offset(i)), p_ok,
          w);
      api_tally.palette_node_frames += rigs.nodes;
      api_tally.palette_node_frames_compared += compared;
      if (w.excess > 1)
        mismatch(target, loop == LoopMode::kLoop ? "Crowd palette, looped" : "Crowd palette", t, w);
    }
  }
}

// ---- the whole check ----------------------------------------------------------------------

inline void check_crowd_api(const char* target, const File& file,
                            std::span<const std::uint8_t> bytes) {
  ++api_tally.read;
  Choices c(bytes);
  const std::size_t words = bytes.size() / 4;
  const CompileOptions options{words % 2 == 0   ? RecordForm::kCubic
                               : words % 4 == 1 ? RecordForm::kKeys
                                                : RecordForm::kQuantisedKeys};
  Rigs rigs;
  rigs.input = make_rig(file, options);
  rigs.variant = make_rig(moved_keys(file, c), options);
  rigs.nodes = rigs.input->clip->node_count();
  rigs.other = other_rig(rigs.nodes);
  rigs.spreader = std::make_unique<Spreader>(*rigs.input->scene);
  if (rigs.nodes != rigs.input->scene->nodes().size() || rigs.other->node_count() == rigs.nodes)
    fail(target, "unexpected node counts");
  check_blends(target, rigs, c);
  check_lod(target, rigs, c);
  check_palettes(target, rigs, c);
}

}  // namespace niff2::fuzz::crowd_api
