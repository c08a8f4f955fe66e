// The plain C++ implementation: every kernel body on one value at a time. Baseline TU; bitwise
// identical to the SIMD implementations because both perform the same IEEE operations in the
// same order (and the engine builds with -ffp-contract=off, so the compiler fuses nothing).
#include <cstddef>
#include <cstdint>

#include "simd/make_implementation.hpp"

namespace niff2::simd {

namespace {

// Compiler builtins rather than std::sqrt / std::fabs / std::bit_cast: those are inline function
// templates or overloads that a Debug build emits as weak symbols, and a copy emitted by some
// other TU compiled with -mavx512f could be the one the linker keeps for this baseline path.
struct ScalarLanes {
  using V = float;
  using M = bool;
  static constexpr std::size_t width = 1;

  static float load(const float* p) { return *p; }
  static void store(float* p, float v) { *p = v; }

  // ---- arithmetic (kernels/kernel_bodies.hpp) ----

  static float sqrt(float v) { return __builtin_sqrtf(v); }
  static float abs(float v) { return __builtin_fabsf(v); }
  static float neg(float v) { return -v; }
  // A plain conditional: the compiler may branch, which measured faster here than a bit-mask
  // blend (the branches predict well and cut the dependency chains). Same bits either way.
  static float select(bool m, float a, float b) { return m ? a : b; }
  static bool mask_and(bool a, bool b) { return a && b; }
  static bool mask_or(bool a, bool b) { return a || b; }
  static bool mask_andnot(bool a, bool b) { return a && !b; }

  static void quadrant(float y, float sin_r, float cos_r, float& s, float& c) {
    const std::uint32_t q = __builtin_bit_cast(std::uint32_t, y);
    const bool swap = (q & 1u) != 0;
    const std::uint32_t sin_sign = (q & 2u) << 30;
    const std::uint32_t cos_sign = ((q + 1u) & 2u) << 30;
    s = __builtin_bit_cast(float,
                           __builtin_bit_cast(std::uint32_t, swap ? cos_r : sin_r) ^ sin_sign);
    c = __builtin_bit_cast(float,
                           __builtin_bit_cast(std::uint32_t, swap ? sin_r : cos_r) ^ cos_sign);
  }

  // ---- track sections and the hierarchy (crowd/crowd_bodies.hpp) ----

  static float positive(float u) { return u > 0.0f ? u : 0.0f; }
  static bool all_within(float t, float lo, float hi, std::size_t lane, std::uint32_t lanes) {
    return (t >= lo && t < hi) || lane >= lanes;
  }

  template <int K>
  static void transpose_rows(const float* rows, std::size_t row_stride, float* dst,
                             std::size_t plane_stride) {
    for (std::size_t l = 0; l < compiler::kBlockLanes; ++l)
      for (int q = 0; q < K; ++q)
        dst[static_cast<std::size_t>(q) * plane_stride + l] = rows[l * row_stride + q];
  }
  template <int M, bool Cubic>
  static void horner(const float* c, float u, float* dst) {
    for (int i = 0; i < M; ++i) {
      float v = c[i];
      if constexpr (Cubic) v = v + u * (c[M + i] + u * (c[2 * M + i] + u * c[3 * M + i]));
      dst[i] = v;
    }
  }
  template <int M, bool Cubic>
  static float horner_vector(const float* c, float u) {  // unused: width 1 < compiler::kBlockLanes
    float v = c[0];
    if constexpr (Cubic) v = v + u * (c[M] + u * (c[2 * M] + u * c[3 * M]));
    return v;
  }
  static void transpose(float*) {}
  template <int K>
  static void load_lanes(const float* const* src, float* out) {
    for (int q = 0; q < K; ++q) out[q] = src[0][q];
  }
  static void store_first(float* p, float v, int) { *p = v; }

  template <int N>
  static void copy(const float* src, float* dst) {
    for (int i = 0; i < N; ++i) dst[i] = src[i];
  }
  static void store_fence() {}
  static void write_matrices(const float* w, float* const* world, std::size_t offset, bool) {
    float* out = world[0] + offset;
    for (std::size_t k = 0; k < 16; ++k) out[k] = w[k];
  }
  static void write_rows(const float* w, float* const* world, std::size_t offset) {
    float* out = world[0] + offset;
    for (std::size_t r = 0; r < 3; ++r)
      for (std::size_t c = 0; c < 4; ++c) out[r * 4 + c] = w[c * 4 + r];
  }
};

struct ScalarDoubles {
  using D = double;
  using M = bool;
  static constexpr std::size_t width = 1;
  static constexpr reference::detail::Angles kAngles = reference::detail::Angles::kFromCosine;
  static double load(const double* p) { return *p; }
  static void store(double* p, double v) { *p = v; }
  static double loadf(const float* p) { return static_cast<double>(*p); }
  static void storef(float* p, double v) { *p = static_cast<float>(v); }
  static void storef_pair(float* p, double lo, double hi) {
    p[0] = static_cast<float>(lo);
    p[1] = static_cast<float>(hi);
  }
  static double sqrt(double v) { return __builtin_sqrt(v); }
  static double abs(double v) { return __builtin_fabs(v); }
  static double select(bool m, double a, double b) { return m ? a : b; }
  static bool mask_or(bool a, bool b) { return a || b; }
  static bool mask_andnot(bool a, bool b) { return a && !b; }
  static bool mask_not(bool a) { return !a; }
  static double max0(double v) { return 0.0 < v ? v : 0.0; }
  static double max(double lo, double v) { return lo < v ? v : lo; }
  static double clamp1(double v) { return v < -1.0 ? -1.0 : (1.0 < v ? 1.0 : v); }
  // v rounded to float and back. Through a volatile float: GCC 12.2 at -O2 and -O3 folds the
  // round trip of an SLP-vectorised pair (p.x and p.y of rule_bodies.hpp) to nothing.
  static double kept(double v) {
    const volatile float f = static_cast<float>(v);
    return static_cast<double>(f);
  }
};

}  // namespace

extern constinit const Implementation kScalarImplementation =
    make_implementation<ScalarLanes, ScalarDoubles>(Isa::kScalar);

}  // namespace niff2::simd
