// The crowd kernels of crowd_bodies.hpp on one float at a time. Baseline TU; bitwise identical to
// the SIMD tables (same IEEE operations in the same order, -ffp-contract=off).
#include <cstddef>
#include <cstdint>

#include "crowd/crowd_bodies.hpp"
#include "crowd/crowd_kernels.hpp"

namespace niff2::engine {

namespace {

struct ScalarLanes {
  using V = float;
  using I = std::int32_t;
  static constexpr std::size_t width = 1;

  static float load(const float* p) { return *p; }
  static void store(float* p, float v) { *p = v; }
  static std::int32_t loadi(const std::int32_t* p) { return *p; }
  static float gather(const float* base, std::int32_t index) { return base[index]; }
  static bool fmask(bool m) { return m; }
  static bool mask_or(bool a, bool b) { return a || b; }
  static bool mask_and(bool a, bool b) { return a && b; }
  static std::uint32_t bits(bool m) { return m ? 1u : 0u; }
  static float select(bool m, float a, float b) { return m ? a : b; }

  static void transpose_tile(const float* const* lanes, std::size_t src, float* dst,
                             std::size_t dst_stride) {
    constexpr std::size_t L = kBlockLanes;
    for (std::size_t i = 0; i < L; ++i)
      for (std::size_t l = 0; l < L; ++l) dst[i * dst_stride + l] = lanes[l][src + i];
  }
  template <int M, bool Cubic>
  static void horner(const float* c, float u, float* dst) {
    for (int i = 0; i < M; ++i) {
      float v = c[i];
      if constexpr (Cubic) v = v + u * (c[M + i] + u * (c[2 * M + i] + u * c[3 * M + i]));
      dst[i] = v;
    }
  }
  template <int N>
  static void copy(const float* src, float* dst) {
    for (int i = 0; i < N; ++i) dst[i] = src[i];
  }
  static void store_fence() {}
  static void write_matrices(const float* w, float* const* world, std::size_t offset, bool) {
    float* out = world[0] + offset;
    for (std::size_t k = 0; k < 16; ++k) out[k] = w[k];
  }
};

}  // namespace

extern constinit const CrowdKernelTable kScalarCrowdKernels =
    bodies::make_table<ScalarLanes>(kernels::Isa::kScalar);

}  // namespace niff2::engine
