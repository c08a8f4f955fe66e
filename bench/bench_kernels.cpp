// Rotation kernel throughput per ISA, on the same SoA data for every ISA (docs/data-layout.md):
//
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

#include "kernels/kernels.hpp"
#include "simd/implementation.hpp"
#include "simd/isa.hpp"

namespace {

using namespace niff2::kernels;
using niff2::simd::Implementation;
using niff2::simd::Isa;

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

void bm_orthonormalize(benchmark::State& state, const Implementation* k, std::size_t n) {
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

void bm_euler(benchmark::State& state, const Implementation* k, std::size_t n) {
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

using BenchFn = void (*)(benchmark::State&, const Implementation*, std::size_t);

const bool registered = [] {
  const struct {
    const char* name;
    BenchFn fn;
  } kinds[] = {{"kernel_orthonormalize", bm_orthonormalize}, {"kernel_euler", bm_euler}};
  for (const auto& kind : kinds) {
    // 256 streams fit in L1 with all their planes; 4096 in L2; 65536 in L3.
    for (std::size_t n : {std::size_t{256}, std::size_t{4096}, std::size_t{65536}}) {
      for (Isa isa : niff2::simd::supported_isas()) {
        const Implementation* implementation = niff2::simd::implementation_for(isa);
        const std::string name = std::string(kind.name) + "/" +
                                 std::string(niff2::simd::isa_name(isa)) + "/" + std::to_string(n);
        benchmark::RegisterBenchmark(name.c_str(), kind.fn, implementation, n);
      }
    }
  }
  return true;
}();

}  // namespace
