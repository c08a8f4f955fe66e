// Benchmarks with a time budget: one over its budget reports an error and niff2_bench exits 1,
// so a ctest can hold a budget without a timed unit test.
#pragma once

#include <benchmark/benchmark.h>

#include <string>

namespace niff2_bench {

void report_budget_failure(benchmark::State& state, const std::string& message);
bool any_budget_failed();

}  // namespace niff2_bench
