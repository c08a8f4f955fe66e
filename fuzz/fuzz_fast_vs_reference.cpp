// read → Scene → compile → fast engine against reference::evaluate, on arbitrary bytes. For
// every input the reader accepts:
//   1. the Scene's diagnostics are well formed (diagnostic_check.hpp); compile() and every
//      evaluation run without a crash, an exception or a sanitizer report;
//   2. the Evaluator on the process's ISA and on "scalar" give bitwise identical matrices
//      (engine.hpp: identical whichever ISA runs them; two NaNs count as equal), at every frame;
//   3. on an input in range (below), at frames before the first key, on and between keys
//      (fractional) and after the last, plain and looped, in a non-monotonic order (so the
//      Evaluator's cursors move both ways): the Evaluator and a Crowd (three instances in one
//      block: the clip clamped, the clip looped, and a second clip of the same rig) agree with
//      reference::evaluate to SEMANTICS §7's 1e-4·max(1, |ref|) per matrix entry. The rule is
//      that of tests/engine_test_util.hpp compare(), copied here because that header needs gtest.
// A mismatch aborts with the worst entry on stderr.
//
// "In range" (SEMANTICS §7: "on well-conditioned inputs"), all four must hold:
//   a. every float the evaluator reads (Anim record transforms, key values and differentials,
//      Joint length and resplane axis) is finite with |x| <= 1e4, as in fuzz_scene_eval.cpp;
//   b. every key frame (NIFF 2.0 keys, NIFF 1.0 KEY records, FULL frames) is <= 2^20, so it and
//      the probe frames (multiples of 1/8) are exact in float; and compile() kept no piece
//      longer than a frame whole that its rounding check failed (ClipStats::unsplit_segments
//      == 0: budget, RotateAxis, docs/data-layout.md "Long segments"). A segment is a float cubic
//      in u = t − k (clip_data.hpp) whose rounding grows with its terms, not with the reference's
//      sensitivity to its inputs; before compile split such segments, a 196852-frame one with
//      |v| = 0.4 missed by 5× (corpus regress_long_hermite_segment.niff);
//   c. the reference itself is stable: with every nonzero input float x moved by
//      ±2^-22·max(1, |x|) (two sign patterns), every reference entry moves by at most half the
//      tolerance (kPerturbation, kStableExcess), and every reference entry is finite. This is what
//      rules out the inputs where float and double legitimately part (cancellation between large
//      translations, IK at full extension, aim vectors of nearly coincident nodes, scales near
//      0): the fast engine rounds its inputs and intermediates by a few float ulps, 2^-22 is 2
//      ulps, so a reference that moves by under half the tolerance there leaves the fast engine
//      inside it.
//   d. every nonzero reference world entry is at least 2^-102 in magnitude. Below float's normal
//      range (2^-126) a float has fewer than 24 significant bits, too few for §7's relative
//      tolerance once a later division (a ClassicalScaleConstraint's κ_T ⊘ κ_p) carries the
//      rounding into values of order 1 (tests/engine_subnormal_test.cpp shows this is the whole
//      error). The 2^24 margin above 2^-126 covers the products such an entry goes through
//      (a rotation, a scale below 1) before the engine stores it.
// Checks 1 and 2 run on every input, in range or not. With NIFF2_FUZZ_VERBOSE set, each input
// prints which checks it got (to see how much of a corpus is in range).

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
#include <variant>
#include <vector>

#include "diagnostic_check.hpp"
#include "niff2/engine.hpp"
#include "niff2/io.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"
#include "tolerance.hpp"

namespace {

using niff2::reference::NodePose;

constexpr float kMaxValue = 1e4f;
constexpr niff2::u32 kMaxFrame = 1u << 20;
constexpr double kPerturbation = 0x1p-22;
constexpr double kStableExcess = 0.5;

void note(const char* what, double value = 0) {
  static const bool verbose = std::getenv("NIFF2_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "fuzz_fast_vs_reference: %s %g\n", what, value);
}

// ---- in range: a and b ----------------------------------------------------------------------

bool moderate(float x) {
  return std::isfinite(x) && std::fabs(x) <= kMaxValue;
}

template <class Channels, class F>  // Channels: [const] niff2::ChannelBlock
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

// Calls f(Float32&) on every float the evaluator reads.
template <class File, class F>
void for_each_float(File& file, F&& f) {
  auto transform = [&](auto& t) {
    for (auto* v : {&t.translate, &t.rotate, &t.scale})
      for (auto& x : *v) f(x);
  };
  for (auto& list : file.lists) {
    if (auto* anims = std::get_if<niff2::AnimList>(&list)) {
      for (auto& g : anims->elements) {
        for (auto& r : g.records) {
          if (auto* t = std::get_if<niff2::AnimTransform>(&r.body)) transform(*t);
          if (auto* k = std::get_if<niff2::AnimKeyBody>(&r.body)) transform(k->transform);
        }
        if (!g.channels) continue;
        for_each_key_array(*g.channels, [&](auto& keys) {
          for (auto& k : keys) {
            for (auto& v : k.value) f(v);
            for (auto& d : k.differential) f(d);
          }
        });
      }
    } else if (auto* joints = std::get_if<niff2::JointList>(&list)) {
      for (auto& j : joints->elements) {
        f(j.length);
        for (auto& x : j.resplane_axis) f(x);
      }
    }
  }
}

bool frames_in_range(const niff2::File& file) {
  const auto* anims = file.anims();
  if (!anims) return true;
  for (const auto& g : anims->elements) {
    if (g.anim_type == static_cast<niff2::u32>(niff2::AnimType::kFull) &&
        g.records.size() > kMaxFrame)
      return false;
    for (const auto& r : g.records)
      if (const auto* k = std::get_if<niff2::AnimKeyBody>(&r.body); k && k->key > kMaxFrame)
        return false;
    if (!g.channels) continue;
    bool ok = true;
    for_each_key_array(*g.channels, [&](const auto& keys) {
      for (const auto& k : keys) ok = ok && k.key <= kMaxFrame;
    });
    if (!ok) return false;
  }
  return true;
}

bool values_in_range(const niff2::File& file) {
  bool ok = true;
  for_each_float(file, [&](const niff2::Float32& x) { ok = ok && moderate(x); });
  return ok;
}

// ---- in range: c ----------------------------------------------------------------------------

// Every nonzero float moved by ±kPerturbation·max(1, |x|), the sign from a hash of its position.
niff2::File perturbed(const niff2::File& file, std::uint64_t pattern) {
  niff2::File out = file;
  std::uint64_t i = 0;
  for_each_float(out, [&](niff2::Float32& x) {
    std::uint64_t h = (++i + pattern * 0x9e3779b97f4a7c15ull) * 0xbf58476d1ce4e5b9ull;
    h ^= h >> 31;
    const double sign = (h & 1) ? 1.0 : -1.0;
    const double v = static_cast<float>(x);
    if (v == 0) return;
    x = niff2::Float32(static_cast<float>(v + sign * kPerturbation * std::max(1.0, std::fabs(v))));
  });
  return out;
}

// ---- the comparison of tests/engine_test_util.hpp -------------------------------------------

struct Worst {
  double excess = 0;  // |fast − ref| / (1e-4·max(1, |ref|)); <= 1 passes
  std::size_t node = 0, entry = 0;
  double fast = 0, ref = 0;
};

void compare(const std::vector<NodePose>& ref, std::span<const float> fast, Worst& worst) {
  for (std::size_t n = 0; n < ref.size(); ++n) {
    for (std::size_t k = 0; k < 16; ++k) {
      const double r = ref[n].world[k];
      const double f = fast[n * 16 + k];
      const double e = niff2::testlib::tolerance_excess(f, r);
      if (e > worst.excess) worst = {e, n, k, f, r};
    }
  }
}

// The same rule between two reference results (condition c).
double reference_excess(const std::vector<NodePose>& a, const std::vector<NodePose>& b) {
  double worst = 0;
  for (std::size_t n = 0; n < a.size(); ++n) {
    for (std::size_t k = 0; k < 16; ++k) {
      const double r = a[n].world[k];
      const double p = b[n].world[k];
      if (!std::isfinite(r) || !std::isfinite(p)) return 1e30;
      worst = std::max(worst, std::abs(p - r) / (1e-4 * std::max(1.0, std::abs(r))));
    }
  }
  return worst;
}

// Condition d: a nonzero world entry under 2^-102 (float's smallest normal 2^-126, with a margin
// of 2^24 for the products it goes through) may have come from float values with fewer than 24
// significant bits, so whatever the fast engine derives from them is only that precise (corpus
// regress_denormal_world.niff: a classical scale key of −164·2^-149 gives obj0 entries of
// −56.87 and 153.82 steps of 2^-149, which float holds as −57 and 154; the chain root's
// ClassicalScaleConstraint divides by that scale, so its column is 1.0022 and 1.0011 times the
// reference's).
bool below_float_range(const std::vector<NodePose>& poses) {
  for (const NodePose& p : poses)
    for (double x : p.world)
      if (x != 0 && std::fabs(x) < 0x1p-102) return true;
  return false;
}

[[noreturn]] void mismatch(const char* what, double frame, const Worst& w) {
  std::fprintf(stderr,
               "fuzz_fast_vs_reference: %s at frame %.17g: node %zu entry %zu: fast %.9g "
               "reference %.17g (%.3g times the tolerance)\n",
               what, frame, w.node, w.entry, w.fast, w.ref, w.excess);
  std::abort();
}

void check_same_bits(std::span<const float> a, std::span<const float> b, double frame) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) && std::isnan(b[i])) continue;
    if (std::bit_cast<std::uint32_t>(a[i]) != std::bit_cast<std::uint32_t>(b[i])) {
      std::fprintf(stderr,
                   "fuzz_fast_vs_reference: ISAs differ at frame %.17g, float %zu: %.9g vs "
                   "scalar %.9g\n",
                   frame, i, static_cast<double>(a[i]), static_cast<double>(b[i]));
      std::abort();
    }
  }
}

// Probe frames (engine_test_util.hpp probe_frames, on multiples of 1/8 so that they are exact
// in float), deliberately out of order.
std::vector<double> probe_frames(const niff2::ClipRange& r) {
  std::vector<double> out = {-7.5, 0.5, -1, 0, 0.25, 1, 1.5, 3, 12.125, 10.5, 7.75};
  const double len = r.end - r.start;
  for (double x : {1.0, 0.375, 0.0, 0.125, 0.5, 0.875})
    out.push_back(r.start + std::floor(x * len * 8) / 8);
  out.push_back(r.end + 0.5);
  out.push_back(r.end + 100);
  out.push_back(r.start + 0.25);
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = niff2::read_file(std::span<const std::uint8_t>(data, size));
  if (!file) return 0;
  const niff2::Scene scene(*file, "fuzz.niff");
  niff2::fuzz::check_diagnostics("fuzz_fast_vs_reference", scene.diagnostics(), 0, size,
                                 /*validator=*/false);
  const auto clip = niff2::compile(scene);
  if (clip->node_count() != scene.nodes().size()) {
    std::fprintf(stderr, "fuzz_fast_vs_reference: %zu compiled nodes for %zu scene nodes\n",
                 clip->node_count(), scene.nodes().size());
    std::abort();
  }
  niff2::Evaluator fast(clip);
  niff2::Evaluator scalar(clip, niff2::EngineOptions{"scalar"});
  std::vector<float> world(fast.world_floats()), world_scalar(fast.world_floats());
  const std::vector<double> frames = probe_frames(niff2::clip_range(*file));

  auto isa_check_only = [&] {  // checks 1 and 2
    for (double t : frames) {
      fast.evaluate(t, world);
      scalar.evaluate(t, world_scalar);
      check_same_bits(world, world_scalar, t);
      fast.evaluate_looped(t, world);
      scalar.evaluate_looped(t, world_scalar);
      check_same_bits(world, world_scalar, t);
    }
    return 0;
  };
  if (!frames_in_range(*file) || !values_in_range(*file) || clip->stats().unsplit_segments > 0) {
    note("out of range (a, b): ISA check only");
    return isa_check_only();
  }

  // A second file of the same rig (its floats moved as in condition c) for the Crowd's third
  // instance, and one more for condition c.
  const niff2::File file_a = perturbed(*file, 1);
  const niff2::File file_b = perturbed(*file, 2);
  const niff2::Scene scene_a(file_a, "fuzz.niff");
  const niff2::Scene scene_b(file_b, "fuzz.niff");
  const auto clip_a = niff2::compile(scene_a);
  if (clip_a->stats().unsplit_segments > 0) {
    note("second clip out of range (b): ISA check only");
    return isa_check_only();
  }

  niff2::Crowd crowd;
  crowd.add({clip, 0, 1, niff2::LoopMode::kClamp});
  crowd.add({clip, 0, 1, niff2::LoopMode::kLoop});
  crowd.add({clip_a, 0, 1, niff2::LoopMode::kClamp});
  std::vector<float> worlds(crowd.world_floats());
  niff2::CrowdScratch scratch = crowd.make_scratch();
  const std::size_t nf = world.size();
  auto instance = [&](std::size_t i) {
    return std::span<const float>(worlds).subspan(crowd.world_offset(i), nf);
  };

  // Reference results first: the checks run only when every frame is stable (condition c).
  struct Expected {
    std::vector<NodePose> plain, looped, plain_a;
  };
  std::vector<Expected> expected;
  expected.reserve(frames.size());
  for (double t : frames) {
    Expected e{niff2::reference::evaluate(scene, t),
               niff2::reference::evaluate(scene, niff2::reference::looped_frames(scene, t)),
               niff2::reference::evaluate(scene_a, t)};
    const auto looped_a =
        niff2::reference::evaluate(scene_a, niff2::reference::looped_frames(scene_a, t));
    const auto plain_b = niff2::reference::evaluate(scene_b, t);
    const auto looped_b =
        niff2::reference::evaluate(scene_b, niff2::reference::looped_frames(scene_b, t));
    const double unstable =
        std::max({reference_excess(e.plain, e.plain_a), reference_excess(e.plain, plain_b),
                  reference_excess(e.looped, looped_a), reference_excess(e.looped, looped_b)});
    if (!(unstable <= kStableExcess)) {
      note("unstable reference (c): ISA check only; excess", unstable);
      return isa_check_only();
    }
    if (below_float_range(e.plain) || below_float_range(e.looped) || below_float_range(e.plain_a)) {
      note("reference below float's normal range (d): ISA check only");
      return isa_check_only();
    }
    expected.push_back(std::move(e));
  }

  for (std::size_t i = 0; i < frames.size(); ++i) {
    const double t = frames[i];
    const Expected& e = expected[i];
    Worst w;
    fast.evaluate(t, world);
    scalar.evaluate(t, world_scalar);
    check_same_bits(world, world_scalar, t);
    compare(e.plain, world, w);
    if (w.excess > 1) mismatch("Evaluator::evaluate", t, w);

    fast.evaluate_looped(t, world);
    scalar.evaluate_looped(t, world_scalar);
    check_same_bits(world, world_scalar, t);
    w = {};
    compare(e.looped, world, w);
    if (w.excess > 1) mismatch("Evaluator::evaluate_looped", t, w);

    for (std::size_t k = 0; k < crowd.size(); ++k) crowd.seek(k, t);
    crowd.advance_range(0, 0, crowd.size(), worlds, scratch);
    w = {};
    compare(e.plain, instance(0), w);
    if (w.excess > 1) mismatch("Crowd, clamped instance", t, w);
    w = {};
    compare(e.looped, instance(1), w);
    if (w.excess > 1) mismatch("Crowd, looped instance", t, w);
    w = {};
    compare(e.plain_a, instance(2), w);
    if (w.excess > 1) mismatch("Crowd, instance of the second clip", t, w);
  }
  note("compared with the reference; nodes", static_cast<double>(scene.nodes().size()));
  return 0;
}
