// Kernel throughput per ISA, on the same SoA data for every ISA (docs/data-layout.md):
//
//   kernel_hermite/<isa>/<n>        vec3 segment-cubic (Hermite) evaluation, Cubic3Args
//   kernel_orthonormalize/<isa>/<n> OrientationXY, OrthonormalizeArgs
//   kernel_euler/<isa>/<n>          Euler XYZ rotation incl. 3 sincos, EulerArgs
//
// <isa> is every ISA this CPU runs, "scalar" being the plain C++ loop; <n> is 256, 4096, 65536.
// Counters:
//   ns_per_node    nanoseconds of thread CPU time per stream per call
//   bytes_per_node bytes read + written per stream (the kernel's planes)
//
//   niff2_bench --benchmark_filter=kernel_ --benchmark_repetitions=5
//               --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <ctime>
#include <random>
#include <string>

#include "kernels/isa.hpp"
#include "kernels/kernels.hpp"

namespace {

using namespace niff2::kernels;

// Thread CPU time in nanoseconds (the machine is shared: wall time includes other processes).
double thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e9 + static_cast<double>(ts.tv_nsec);
}

// Runs `call` for the benchmark's iterations and sets the counters; `planes` is the number of
// float planes the kernel reads or writes.
template <class Call>
void run(benchmark::State& state, std::size_t n, std::size_t planes, Call call) {
  const double start = thread_cpu_ns();
  for (auto _ : state) {
    call();
    benchmark::ClobberMemory();
  }
  const double elapsed = thread_cpu_ns() - start;
  const double streams = static_cast<double>(state.iterations()) * static_cast<double>(n);
  state.counters["ns_per_node"] = benchmark::Counter(elapsed / streams);
  state.counters["bytes_per_node"] = benchmark::Counter(static_cast<double>(planes * 4));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(n));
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
  run(state, n, 14 + 3, [&] { k->cubic3(a); });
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
  run(state, n, 6 + 9, [&] { k->orthonormalize_xy(a); });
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
  run(state, n, 3 + 9, [&] { k->euler(a); });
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
    // 256 streams fit in L1 with all their planes; 4096 in L2; 65536 in L3.
    for (std::size_t n : {std::size_t{256}, std::size_t{4096}, std::size_t{65536}}) {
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
