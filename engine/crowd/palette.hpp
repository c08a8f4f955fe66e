// Skinning palettes (EvaluatorOptions::palette_rest_frame, CrowdOptions::palette_rest_frame):
// every matrix written is P = W(t) · W(rest)⁻¹. Here: the inverse rest matrices of a clip
// (computed once per distinct clip and shared by its instances), the Crowd's table of them, and
// the block's post-pass that turns a lane's staged matrices into palettes (the per-ISA kernel
// simd::Implementation::palette, crowd/palette_bodies.hpp). docs/fast-engine.md, "Skinning
// palettes".
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

#include "crowd/playback.hpp"

namespace niff2::crowd {

// Floats of a clip's inverse rest matrices: 12 a node (3×4 row-major, the fourth row 0 0 0 1 left
// out), in groups of kPaletteGroup nodes stored component by component (component q of node n at
// [(n / 16 · 12 + q) · 16 + n % 16]), the last group padded with zeros.
constexpr std::size_t rest_inverse_floats(std::uint32_t nodes) {
  return (static_cast<std::size_t>(nodes) + kPaletteGroup - 1) / kPaletteGroup * kPaletteGroup * 12;
}

// W(rest)⁻¹ of every node of a clip: W(rest) evaluated by the engine (`kernels`; every ISA gives
// the same bits) with every file at `rest_frame`, clamped; each inverted in double (the affine
// inverse: the 3×3 part's adjugate over its determinant, the translation −A⁻¹·t) and rounded to
// float. Throws std::invalid_argument for a non-finite rest frame or a W(rest) with no inverse:
// a zero or non-finite determinant, |det| <= 1e-6·|c0||c1||c2| (columns c_k of the 3×3 part, so
// a zero scale or columns nearly dependent; the test is scale-free), or an inverse beyond float's
// range. The message names the node by its index (Scene::nodes() order). `what` starts it
// ("Evaluator", "Crowd::add").
kernels::FloatBuffer rest_inverse(const ClipData& clip, double rest_frame,
                                  const simd::Implementation& kernels, const char* what);

// A Crowd's inverse rest matrices: one buffer per distinct clip (which it keeps alive, so that
// no other clip can come to have its address), and each instance's pointer to its clip's
// (LaneJob::rest_inverse).
class CrowdPalettes {
 public:
  // A clip's inverse rest matrices, computed when the clip is new to the crowd (a throw leaves
  // the crowd as it was: call it before any change). Nothing without a rest frame.
  void prepare(const std::shared_ptr<const CompiledClip>& clip, std::optional<double> rest_frame,
               const simd::Implementation& kernels, const char* what);
  // The next instance (add) or instance i (set) plays a prepared clip as its layer 0: its
  // palettes are relative to that clip's rest pose.
  void add(const std::shared_ptr<const CompiledClip>& clip);
  void set(std::size_t instance, const std::shared_ptr<const CompiledClip>& clip);
  // Instance i's (the i-th add), or nullptr without a rest frame.
  const float* of(std::size_t instance) const {
    return instance < instances_.size() ? instances_[instance] : nullptr;
  }
  std::size_t bytes() const;

 private:
  struct Entry {
    std::shared_ptr<const CompiledClip> clip;
    kernels::FloatBuffer inverse;
  };
  const float* inverse_of(const std::shared_ptr<const CompiledClip>& clip) const;
  bool on_ = false;  // a rest frame: palettes
  std::unordered_map<const ClipData*, Entry> clips_;
  std::vector<const float*> instances_;
};

// The block's post-pass (playback.cpp) when its lanes have LaneJob::rest_inverse: lanes [0, n)'s
// palettes of `nodes` nodes from their staged 3×4 matrices `staged[l]`, to the lanes' spans as
// `write` says (4×4 streamed or not; 3×4 with ordinary stores), except streamed 3×4, which is
// left in place in the staging for the block to stream out as it streams its world matrices.
void write_palettes(const LaneJob* lanes, std::uint32_t n, std::uint32_t nodes,
                    float* const* staged, WorldWrite write, const simd::Implementation& kernels);

}  // namespace niff2::crowd
