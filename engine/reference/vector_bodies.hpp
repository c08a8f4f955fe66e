// The vector algebra of the rule bodies (rule_bodies.hpp), written once on a number policy N:
// 3-vectors and column-major 3x3 matrices of N::D, with the operations in the order the
// reference's Vec3/Mat3 (rules.hpp) perform them, and the rules' shared helpers (Gram-Schmidt
// with its validity, the least aligned world axis) with every data-dependent choice a select.
//
// A number policy N supplies
//   D, M             the number (double or a vector of doubles) and its comparison mask;
//   sqrt, abs        correctly rounded;
//   select(m, a, b)  a where m, else b;
//   mask_or, mask_andnot (a and not b), mask_not;
//   max(lo, v)       std::max(lo, v) exactly (lo < v ? v : lo); clamp1(v): std::clamp(v, -1, 1);
//   kAngles          how the §6 angles are taken (Angles in rule_bodies.hpp);
//   kept(v)          v as the evaluator keeps a node's state between nodes: v itself in the
//                    reference, v rounded to float in the engine (its state is float).
// The reference instantiates it with ReferenceDoubles (reference_doubles.hpp), the engine with
// its double lanes (DoubleLanes<Arch> in simd/lanes.hpp, ScalarDoubles in
// simd/scalar/implementation.cpp).
//
// ODR rule (docs/isa-dispatch.md): the engine includes this header in TUs compiled with
// different -m flags, so everything here is a template on N; no non-template inline functions,
// no std:: function templates instantiated on plain types.
#pragma once

namespace niff2::reference::detail {

template <class N>
struct Vec {
  typename N::D v[3];
};
template <class N>
struct Mat {
  typename N::D m[9];  // column-major, m[col * 3 + row]
};

template <class N>
Vec<N> add(const Vec<N>& a, const Vec<N>& b) {
  return {{a.v[0] + b.v[0], a.v[1] + b.v[1], a.v[2] + b.v[2]}};
}
template <class N>
Vec<N> sub(const Vec<N>& a, const Vec<N>& b) {
  return {{a.v[0] - b.v[0], a.v[1] - b.v[1], a.v[2] - b.v[2]}};
}
template <class N>
Vec<N> scale(const typename N::D& s, const Vec<N>& a) {
  return {{s * a.v[0], s * a.v[1], s * a.v[2]}};
}
template <class N>
Vec<N> hadamard(const Vec<N>& a, const Vec<N>& b) {
  return {{a.v[0] * b.v[0], a.v[1] * b.v[1], a.v[2] * b.v[2]}};
}
template <class N>
typename N::D dot(const Vec<N>& a, const Vec<N>& b) {
  return a.v[0] * b.v[0] + a.v[1] * b.v[1] + a.v[2] * b.v[2];
}
template <class N>
Vec<N> cross(const Vec<N>& a, const Vec<N>& b) {
  return {{a.v[1] * b.v[2] - a.v[2] * b.v[1], a.v[2] * b.v[0] - a.v[0] * b.v[2],
           a.v[0] * b.v[1] - a.v[1] * b.v[0]}};
}
template <class N>
typename N::D length(const Vec<N>& a) {
  return N::sqrt(dot(a, a));
}
template <class N>
Vec<N> mul(const Mat<N>& m, const Vec<N>& v) {
  Vec<N> r;
  for (int row = 0; row < 3; ++row)
    r.v[row] = m.m[row] * v.v[0] + m.m[3 + row] * v.v[1] + m.m[6 + row] * v.v[2];
  return r;
}
template <class N>
Mat<N> mul(const Mat<N>& a, const Mat<N>& b) {
  Mat<N> r;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col)
      r.m[col * 3 + row] = a.m[row] * b.m[col * 3] + a.m[3 + row] * b.m[col * 3 + 1] +
                           a.m[6 + row] * b.m[col * 3 + 2];
  return r;
}
// a · diag(d), computed as the full product with the diagonal matrix (Mat3 * Mat3::diagonal).
template <class N>
Mat<N> mul_diagonal(const Mat<N>& a, const Vec<N>& d) {
  const typename N::D zero(0.0);
  Mat<N> r;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) {
      const typename N::D d0 = col == 0 ? d.v[0] : zero, d1 = col == 1 ? d.v[1] : zero,
                          d2 = col == 2 ? d.v[2] : zero;
      r.m[col * 3 + row] = a.m[row] * d0 + a.m[3 + row] * d1 + a.m[6 + row] * d2;
    }
  return r;
}
template <class N>
Vec<N> column(const Mat<N>& m, int c) {
  return {{m.m[c * 3], m.m[c * 3 + 1], m.m[c * 3 + 2]}};
}
template <class N>
Mat<N> from_columns(const Vec<N>& x, const Vec<N>& y, const Vec<N>& z) {
  Mat<N> r;
  for (int k = 0; k < 3; ++k) {
    r.m[k] = x.v[k];
    r.m[3 + k] = y.v[k];
    r.m[6 + k] = z.v[k];
  }
  return r;
}
template <class N>
Vec<N> select(const typename N::M& m, const Vec<N>& a, const Vec<N>& b) {
  return {
      {N::select(m, a.v[0], b.v[0]), N::select(m, a.v[1], b.v[1]), N::select(m, a.v[2], b.v[2])}};
}
template <class N>
Mat<N> select(const typename N::M& m, const Mat<N>& a, const Mat<N>& b) {
  Mat<N> r;
  for (int k = 0; k < 9; ++k) r.m[k] = N::select(m, a.m[k], b.m[k]);
  return r;
}
// The unit axis x̂ (0), ŷ (1) or ẑ (2).
template <class N>
Vec<N> unit(int i) {
  const typename N::D zero(0.0), one(1.0);
  return {{i == 0 ? one : zero, i == 1 ? one : zero, i == 2 ? one : zero}};
}

// A unit vector where `valid`; elsewhere a value no rule may use.
template <class N>
struct OptionalUnit {
  Vec<N> v;
  typename N::M valid;
};

// GS(v, a) = n(v − (v·a)a) for a unit a, invalid where the residual |v − (v·a)a| is shorter
// than min_residual (strictly) or exactly zero.
template <class N>
OptionalUnit<N> gram_schmidt(const Vec<N>& v, const Vec<N>& a, const typename N::D& min_residual) {
  const Vec<N> r = sub(v, scale(dot(v, a), a));
  const typename N::D len = length(r);
  const typename N::D zero(0.0), one(1.0);
  const auto valid = N::mask_not(N::mask_or(len < min_residual, len == zero));
  return {scale(one / N::select(valid, len, one), r), valid};
}

// `a` where it is valid, else `b`.
template <class N>
OptionalUnit<N> first_valid(const OptionalUnit<N>& a, const OptionalUnit<N>& b) {
  return {select(a.valid, a.v, b.v), N::mask_or(a.valid, b.valid)};
}

// The world axis among x̂, ŷ, ẑ with the smallest |e·a|, the first of them on a tie.
template <class N>
Vec<N> least_aligned_axis(const Vec<N>& a) {
  const typename N::D a0 = N::abs(a.v[0]), a1 = N::abs(a.v[1]), a2 = N::abs(a.v[2]);
  const auto pick1 = a1 < a0;
  const typename N::D best = N::select(pick1, a1, a0);
  const auto pick2 = a2 < best;
  const typename N::D zero(0.0), one(1.0);
  return {{N::select(N::mask_or(pick1, pick2), zero, one),
           N::select(N::mask_andnot(pick1, pick2), one, zero), N::select(pick2, one, zero)}};
}

}  // namespace niff2::reference::detail
