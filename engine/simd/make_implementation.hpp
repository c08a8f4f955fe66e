// The table of one implementation: every kernel body the engine calls, instantiated on a lane
// policy of floats (L) and one of doubles (LD). Included only by the per-ISA TUs
// (engine/simd/<isa>/implementation.cpp); a template on the policies, like the bodies themselves
// (the ODR rule of docs/isa-dispatch.md).
#pragma once

#include "crowd/crowd_bodies.hpp"
#include "kernels/kernel_bodies.hpp"
#include "simd/implementation.hpp"

namespace niff2::simd {

template <class L, class LD>
constexpr Implementation make_implementation(Isa isa) {
  using engine::TrackClass;
  return Implementation{isa,
                        {&engine::bodies::section<L, TrackClass::kScalar>,
                         &engine::bodies::section<L, TrackClass::kVec3>,
                         &engine::bodies::section<L, TrackClass::kAxis>,
                         &engine::bodies::section<L, TrackClass::kVec6>,
                         &engine::bodies::section<L, TrackClass::kVec9>,
                         &engine::bodies::section<L, TrackClass::kHold9>},
                        {&engine::bodies::cached_section<L, TrackClass::kScalar>,
                         &engine::bodies::cached_section<L, TrackClass::kVec3>,
                         &engine::bodies::cached_section<L, TrackClass::kAxis>,
                         &engine::bodies::cached_section<L, TrackClass::kVec6>,
                         &engine::bodies::cached_section<L, TrackClass::kVec9>,
                         &engine::bodies::cached_section<L, TrackClass::kHold9>},
                        &engine::bodies::hierarchy<L>,
                        &engine::special::node<LD>,
                        &kernels::bodies::euler<L>,
                        &kernels::bodies::rotate_axis<L>,
                        &kernels::bodies::orthonormalize_xy<L>};
}

}  // namespace niff2::simd
