// Kernel throughput per ISA, on the same SoA data for every ISA (docs/data-layout.md):
//
//   kernel_hermite/<isa>/<n>        vec3 segment-cubic (Hermite) evaluation, Cubic3Args
//   kernel_orthonormalize/<isa>/<n> OrientationXY, OrthonormalizeArgs
//   kernel_euler/<isa>/<n>          Euler XYZ rotation incl. 3 sincos, EulerArgs
//
// <isa> is every ISA this CPU runs, "scalar" being the plain C++ loop. Counters:
//   ns_per_node    nanoseconds per stream per call (CPU time)
//   bytes_per_node bytes read + written per stream
//
//   niff2_bench --benchmark_filter=kernel_ --benchmark_repetitions=5
//               --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstddef>
#include <random>
#include <string>

#include "kernels/isa.hpp"
#include "kernels/kernels.hpp"

namespace {

using namespace niff2::kernels;

void set_counters(benchmark::State& state, std::size_t n, std::size_t planes) {
  // Rate counter scaled by 1e-9 and inverted: CPU seconds / (iterations · n · 1e-9) = ns/stream.
  state.counters["ns_per_node"] = benchmark::Counter(
      static_cast<double>(n) * 1e-9,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["bytes_per_node"] = benchmark::Counter(static_cast<double>(planes * 4));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}

void bm_hermite(benchmark::State& state, const KernelTable* k, std::size_t n) {
  // Random Hermite / linear / constant segments in the compile layout.
  PlaneSet in(14, n);
  PlaneSet out(3, n);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> value(-10, 10);
  std::uniform_real_distribution<float> frac(0, 1);
  std::uniform_int_distribution<int> gap(1, 20);
  std::uniform_int_distribution<std::uint32_t> type(0, 3);
  for (std::size_t j = 0; j < n; ++j) {
    const float k0 = static_cast<float>(gap(rng) * 3);
    const float k1 = k0 + static_cast<float>(gap(rng));
    const std::uint32_t ty = type(rng);
    in[0][j] = k0 + frac(rng) * (k1 - k0);
    in[1][j] = k0;
    for (int comp = 0; comp < 3; ++comp) {
      const SegmentCubic c = make_segment_cubic(ty, k0, k1, value(rng), value(rng),
                                                0.1 * value(rng), 0.1 * value(rng));
      for (int p = 0; p < 4; ++p) in[2 + 4 * comp + p][j] = c.c[p];
    }
  }
  Cubic3Args a;
  a.n = n;
  a.t = in[0];
  a.k = in[1];
  for (int comp = 0; comp < 3; ++comp) {
    for (int p = 0; p < 4; ++p) a.c[p][comp] = in[2 + 4 * comp + p];
    a.out[comp] = out[comp];
  }
  for (auto _ : state) {
    k->cubic3(a);
    benchmark::DoNotOptimize(out[0]);
    benchmark::ClobberMemory();
  }
  set_counters(state, n, 14 + 3);
}

void bm_orthonormalize(benchmark::State& state, const KernelTable* k, std::size_t n) {
  PlaneSet in(6, n);
  PlaneSet out(9, n);
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> d(-2, 2);
  for (std::size_t p = 0; p < 6; ++p) {
    for (std::size_t j = 0; j < n; ++j) in[p][j] = d(rng);
  }
  const OrthonormalizeArgs a{
      n,
      {in[0], in[1], in[2]},
      {in[3], in[4], in[5]},
      {out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7], out[8]}};
  for (auto _ : state) {
    k->orthonormalize_xy(a);
    benchmark::DoNotOptimize(out[0]);
    benchmark::ClobberMemory();
  }
  set_counters(state, n, 6 + 9);
}

void bm_euler(benchmark::State& state, const KernelTable* k, std::size_t n) {
  PlaneSet in(3, n);
  PlaneSet out(9, n);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> d(-3.5f, 3.5f);
  for (std::size_t p = 0; p < 3; ++p) {
    for (std::size_t j = 0; j < n; ++j) in[p][j] = d(rng);
  }
  const EulerArgs a{n,
                    EulerOrder::kXYZ,
                    {in[0], in[1], in[2]},
                    {out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7], out[8]}};
  for (auto _ : state) {
    k->euler(a);
    benchmark::DoNotOptimize(out[0]);
    benchmark::ClobberMemory();
  }
  set_counters(state, n, 3 + 9);
}

using BenchFn = void (*)(benchmark::State&, const KernelTable*, std::size_t);

const bool registered = [] {
  const struct {
    const char* name;
    BenchFn fn;
  } kinds[] = {{"kernel_hermite", bm_hermite},
               {"kernel_orthonormalize", bm_orthonormalize},
               {"kernel_euler", bm_euler}};
  for (const auto& kind : kinds) {
    for (std::size_t n : {std::size_t{4096}, std::size_t{65536}}) {
      for (Isa isa : supported_isas()) {
        const KernelTable* table = kernels_for(isa);
        const std::string name =
            std::string(kind.name) + "/" + std::string(isa_name(isa)) + "/" + std::to_string(n);
        benchmark::RegisterBenchmark(name.c_str(), kind.fn, table, n);
      }
    }
  }
  return true;
}();

}  // namespace
