// One implementation per ISA (docs/isa-dispatch.md): a table of every kernel the engine calls,
// one table a folder (engine/simd/scalar/, sse2/, avx2/, avx512/), one list of them and one
// active choice. Every implementation performs the same IEEE operations in the same order, without
// fused multiply-add or approximate reciprocals, so all of them return bitwise identical results.
#pragma once

#include <string_view>

#include "compile/clip_data.hpp"
#include "crowd/crowd_kernels.hpp"
#include "kernels/kernels.hpp"
#include "simd/isa.hpp"

namespace niff2::simd {

struct Implementation {
  Isa isa;
  // Block playback (crowd/crowd_bodies.hpp, special_nodes.hpp): a track section of each class,
  // read through the lanes' cursors from the records, or from the block's segment cache
  // (refreshed from the records only for the lanes whose segment no longer covers their time);
  // a run of batched hierarchy steps; one special node.
  void (*section[compiler::kTrackClassCount])(const crowd::SectionArgs&);
  void (*cached_section[compiler::kTrackClassCount])(const crowd::SectionArgs&);
  void (*hierarchy)(const crowd::HierarchyArgs&);
  void (*special)(const crowd::SpecialArgs&);
  // One lane's skinning palettes from its staged matrices (crowd/palette_bodies.hpp).
  void (*palette)(const crowd::PaletteArgs&);
  // The rotation kernels over SoA planes (kernels/kernel_bodies.hpp).
  void (*euler)(const kernels::EulerArgs&);
  void (*rotate_axis)(const kernels::RotateAxisArgs&);
  void (*orthonormalize_xy)(const kernels::OrthonormalizeArgs&);
  // Layer blending over SoA planes (kernels/kernel_bodies.hpp, docs/blending.md).
  void (*blend)(const kernels::BlendArgs&);
};

// The implementation of one ISA, or nullptr when this build lacks it or this CPU cannot run it
// (supported_isas()).
const Implementation* implementation_for(Isa isa);
// The implementation of active_isa().
const Implementation& active_implementation();
// EvaluatorOptions::isa → implementation: "" is the process's active one. Throws
// std::invalid_argument for an unknown name or an ISA this CPU cannot run.
const Implementation& select_implementation(std::string_view isa);

// The entries of the list, one in each engine/simd/<isa>/implementation.cpp (the SIMD ones only
// in x86-64 builds, NIFF2_SIMD_X86). Reach them through implementation_for(), which checks the CPU.
extern const Implementation kScalarImplementation;
extern const Implementation kSse2Implementation;
extern const Implementation kAvx2Implementation;
extern const Implementation kAvx512Implementation;

}  // namespace niff2::simd
