// Step 2 of compile: whether one float record can hold a piece of a key segment's cubic.
//
// Invariant: a piece is well_conditioned when the rounding bound of its float Horner cubic stays
// within 1e-4 times each component's scale everywhere on the piece (Measure), so that a record
// meets §7's tolerance wherever the reference does; the record writer halves the pieces that are
// not.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace niff2::compiler {

// c0 + u(c1 + u(c2 + u c3)), u from the segment's key.
using Polynomial = std::array<double, 4>;

// The cubic about a new origin: p(at + w) as c0 + w(c1 + w(c2 + w c3)).
Polynomial shifted(const Polynomial& p, double at);

// How a component's rounding is judged (well_conditioned).
enum class Measure : std::uint8_t {
  kValue,      // translations, scales: against §7's max(1, |p|)
  kAngle,      // radians: a rotation's entries move by its absolute error, its descendants'
               // positions by that times their distance, so against 1/2, or for a large angle
               // against |θ|/60 (splitting cannot beat its own rounding)
  kDirection,  // x, y, z (three in a row) of a vector §2 normalises: against its length
};

// Whether each component's cubic on the piece [a, b] of its segment, re-expanded about a, keeps
// its rounding bound within the tolerance everywhere on the piece. The bound is largest where a
// cubic's terms are large against its value: near the ends of a long segment with large
// tangents, on a cubic from a large value to near 0, and on a vector §2 normalises whose length
// shrinks (its rounding must be small against its length however short). Components past the
// end of measures are kValue.
bool well_conditioned(const std::vector<Polynomial>& polys, std::span<const Measure> measures,
                      double a, double b);

// Whether a segment of length d stored as its keys (a key record, clip_data.hpp) keeps the
// rounding of the cubic built from them in float within each component's tolerance everywhere
// on it: key_terms[c] = |p_i| + |p_{i+1}| + d(|v_i| + |v_{i+1}|) of component c, polys the
// segment's cubics (for the scales, as in well_conditioned). A stricter test than
// well_conditioned's, so such a segment never needs splitting. share: the part of the tolerance
// the rounding may take (a quantised key record leaves the rest to its quantisation).
bool keys_conditioned(const std::vector<Polynomial>& polys, std::span<const double> key_terms,
                      std::span<const Measure> measures, double d, double share = 1.0);

// Whether a segment of length d whose keys are moved (quantised keys, quantise.hpp) moves by at
// most `share` of each component's tolerance (1e-4 times its scale, as in well_conditioned):
// key_errors[c] = max(|δp_i|, |δp_{i+1}|) + 4/27 · d · (|δv_i| + |δv_{i+1}|) of component c,
// the most a Hermite cubic moves for those key errors (h00 + h01 = 1, |h10|, |h11| <= 4/27).
bool quantisation_within(const std::vector<Polynomial>& polys, std::span<const double> key_errors,
                         std::span<const Measure> measures, double d, double share);

}  // namespace niff2::compiler
