// The table of one implementation: every kernel body the engine calls, instantiated on a lane
// policy of floats (L) and one of doubles (LD). Included only by the per-ISA TUs
// (engine/simd/<isa>/implementation.cpp); a template on the policies, like the bodies themselves
// (the ODR rule of docs/isa-dispatch.md).
#pragma once

#include <utility>

#include "crowd/crowd_bodies.hpp"
#include "crowd/palette_bodies.hpp"
#include "kernels/kernel_bodies.hpp"
#include "simd/implementation.hpp"

namespace niff2::simd {

// The table with one section and one cached_section kernel per track class.
template <class L, class LD, int... C>
constexpr Implementation make_table(Isa isa, std::integer_sequence<int, C...>) {
  using compiler::TrackClass;
  return Implementation{isa,
                        {&crowd::detail::section<L, static_cast<TrackClass>(C)>...},
                        {&crowd::detail::cached_section<L, static_cast<TrackClass>(C)>...},
                        &crowd::detail::hierarchy<L>,
                        &crowd::detail::node<LD>,
                        &crowd::detail::palette<L>,
                        &kernels::detail::euler<L>,
                        &kernels::detail::rotate_axis<L>,
                        &kernels::detail::orthonormalize_xy<L>,
                        &kernels::detail::blend<L>};
}

template <class L, class LD>
constexpr Implementation make_implementation(Isa isa) {
  return make_table<L, LD>(isa, std::make_integer_sequence<int, compiler::kTrackClassCount>{});
}

}  // namespace niff2::simd
