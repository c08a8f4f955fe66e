#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdio>

#include "bench_budget.hpp"

namespace niff2_bench {
namespace {
std::atomic<bool> budget_failed{false};
}

void report_budget_failure(benchmark::State& state, const std::string& message) {
  budget_failed = true;
  state.SkipWithError(message.c_str());
}
bool any_budget_failed() {
  return budget_failed;
}

}  // namespace niff2_bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (niff2_bench::any_budget_failed()) {
    std::fprintf(stderr, "niff2_bench: a benchmark went over its time budget\n");
    return 1;
  }
  return 0;
}
