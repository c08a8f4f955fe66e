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
  using compiler::TrackClass;
  return Implementation{
      isa,
      {&crowd::detail::section<L, TrackClass::kScalar>,
       &crowd::detail::section<L, TrackClass::kVec3>, &crowd::detail::section<L, TrackClass::kAxis>,
       &crowd::detail::section<L, TrackClass::kVec6>, &crowd::detail::section<L, TrackClass::kVec9>,
       &crowd::detail::section<L, TrackClass::kHold9>},
      {&crowd::detail::cached_section<L, TrackClass::kScalar>,
       &crowd::detail::cached_section<L, TrackClass::kVec3>,
       &crowd::detail::cached_section<L, TrackClass::kAxis>,
       &crowd::detail::cached_section<L, TrackClass::kVec6>,
       &crowd::detail::cached_section<L, TrackClass::kVec9>,
       &crowd::detail::cached_section<L, TrackClass::kHold9>},
      &crowd::detail::hierarchy<L>,
      &crowd::detail::node<LD>,
      &kernels::detail::euler<L>,
      &kernels::detail::rotate_axis<L>,
      &kernels::detail::orthonormalize_xy<L>};
}

}  // namespace niff2::simd
