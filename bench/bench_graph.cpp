// Deep and wide graphs (issue 6, resource limits). Every stage a file goes through, on graphs a
// crafted file can ask for:
//
//   graph_<stage>/<shape>/<nodes>   stage: read, scene, reference, compile, fast
//     chain     Obj[i] is the child of Obj[i-1]: one hierarchy chain, <nodes> deep
//     children  <nodes> Objs that are all children of Obj[0]
//     star      <nodes> Objs, each position- and orientation-constrained to Obj[0]
//     ring      Obj[i] position-constrained to Obj[i+1 mod n]: one constraint cycle to break
//     ladder    Obj[i] position-constrained to Obj[i+1] and orientation-constrained to Obj[i-1]:
//               one strongly connected component that takes n-1 breaks (§5)
//
// The claim held here is that no stage grows faster than about n log n: the CPU time per node
// at 100,000 nodes may be at most kMaxPerNodeGrowth times that at 10,000 nodes. A quadratic
// step makes it 10 times (the ladder's scene build once took 3.8 s at 10,000 nodes and grew
// with n²: about an hour at 100,000). CPU time of the process, not wall time, and a ratio, not
// an absolute budget, so a loaded machine (another build beside the test) cannot make it fail;
// the absolute times are reported as the benchmark's times and counters only. Each measurement
// runs the stage often enough to cover 100,000 nodes (10 times at 10,000), the best of three
// counts. A ratio over the limit is reported as an error and makes niff2_bench exit non-zero,
// which is how the ctest niff2_graph_budget (bench/CMakeLists.txt) fails.
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench_budget.hpp"
#include "model_builder.hpp"
#include "niff2/engine.hpp"
#include "niff2/io.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"

namespace {

using namespace niff2;
// n log n from 10,000 to 100,000 nodes is 1.25 times per node; the rest is room for caches
// (10,000 nodes' data fits in L2, 100,000 nodes' does not) and allocator effects.
constexpr double kMaxPerNodeGrowth = 4;
constexpr double kNodesPerMeasurement = 100000;

// CPU time of the whole process (every thread's work, none of the other processes').
double cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e9 + static_cast<double>(ts.tv_nsec);
}

// Best CPU ns per node of each benchmark (by stage and shape name) at each size, so that the
// 100,000-node run can be held against the 10,000-node one (benchmarks run in registration
// order, sizes ascending).
std::map<std::string, std::map<u32, double>>& per_node_ns() {
  static std::map<std::string, std::map<u32, double>> table;
  return table;
}

enum class Shape { kChain, kChildren, kStar, kRing, kLadder };

const char* shape_name(Shape s) {
  switch (s) {
    case Shape::kChain:
      return "chain";
    case Shape::kChildren:
      return "children";
    case Shape::kStar:
      return "star";
    case Shape::kRing:
      return "ring";
    case Shape::kLadder:
      return "ladder";
  }
  return "?";
}

// Every Obj has one AnimGroup with two keyed channels, so every stage has real work per node.
std::vector<std::uint8_t> make_graph_file(Shape shape, u32 n) {
  content::ModelBuilder b;
  for (u32 i = 0; i < n; ++i) {
    auto g = b.group();
    g.translation_key(0, {1, 0, 0}).translation_key(10, {1, 0.5f, 0});
    g.rotate_z_key(0, 0.0f).rotate_z_key(10, 0.01f);
    auto obj = b.obj();
    obj.anim(g);
    switch (shape) {
      case Shape::kChain:
        if (i > 0) obj.parent(i - 1);
        break;
      case Shape::kChildren:
        if (i > 0) obj.parent(0);
        break;
      case Shape::kStar:
        if (i > 0)
          g.constraint(Constraint::kPosition, NodeList::kObj, 0)
              .constraint(Constraint::kOrientation, NodeList::kObj, 0);
        break;
      case Shape::kRing:
        g.constraint(Constraint::kPosition, NodeList::kObj, (i + 1) % n);
        break;
      case Shape::kLadder:
        if (i + 1 < n) g.constraint(Constraint::kPosition, NodeList::kObj, i + 1);
        if (i > 0) g.constraint(Constraint::kOrientation, NodeList::kObj, i - 1);
        break;
    }
  }
  if (shape == Shape::kChildren)
    for (u32 i = 1; i < n; ++i) b.obj_at(0).child(i);
  File file = b.build();
  finalize_sizes(file);
  return write_file(file);
}

// The file, its model and Scene, built once per (shape, n) and kept for the later stages.
struct Graph {
  std::vector<std::uint8_t> bytes;
  File file;
  std::unique_ptr<Scene> scene;
  std::shared_ptr<const CompiledClip> clip;
};

Graph& graph(Shape shape, u32 n) {
  static std::vector<std::pair<std::pair<Shape, u32>, std::unique_ptr<Graph>>> cache;
  for (auto& [key, g] : cache)
    if (key == std::pair{shape, n}) return *g;
  auto g = std::make_unique<Graph>();
  g->bytes = make_graph_file(shape, n);
  g->file = std::move(read_file(g->bytes).value());
  g->scene = std::make_unique<Scene>(g->file, "graph.niff");
  g->clip = compile(*g->scene);
  cache.emplace_back(std::pair{shape, n}, std::move(g));
  return *cache.back().second;
}

enum class Stage { kRead, kScene, kReference, kCompile, kFast };

void bm_graph(benchmark::State& state, Stage stage, Shape shape, const std::string& name) {
  const u32 n = static_cast<u32>(state.range(0));
  Graph& g = graph(shape, n);
  std::vector<float> world;
  std::unique_ptr<Evaluator> evaluator;
  if (stage == Stage::kFast) {
    evaluator = std::make_unique<Evaluator>(g.clip);
    world.resize(evaluator->world_floats());
  }
  const auto run_stage = [&] {
    switch (stage) {
      case Stage::kRead:
        benchmark::DoNotOptimize(read_file(g.bytes).ok());
        break;
      case Stage::kScene: {
        const Scene scene(g.file, "graph.niff");
        benchmark::DoNotOptimize(scene.order().data());
        break;
      }
      case Stage::kReference:
        benchmark::DoNotOptimize(reference::evaluate(*g.scene, 5.5).data());
        break;
      case Stage::kCompile:
        benchmark::DoNotOptimize(compile(*g.scene).get());
        break;
      case Stage::kFast:
        evaluator->evaluate(5.5, world);
        benchmark::DoNotOptimize(world.data());
        break;
    }
  };
  const int repeats = std::max(1, static_cast<int>(kNodesPerMeasurement / n));
  double best_cpu_ns = 1e300;
  for (auto _ : state) {
    const double t0 = cpu_ns();
    for (int r = 0; r < repeats; ++r) run_stage();
    best_cpu_ns = std::min(best_cpu_ns, (cpu_ns() - t0) / repeats);
  }
  const double ns_per_node = best_cpu_ns / n;
  state.counters["cpu_ns_per_node"] = ns_per_node;
  state.counters["nodes"] = n;
  state.counters["repeats"] = repeats;
  per_node_ns()[name][n] = ns_per_node;
  if (n != 100000) return;
  const auto& sizes = per_node_ns()[name];
  const auto smaller = sizes.find(10000);
  if (smaller == sizes.end()) return;  // run alone (--benchmark_filter): nothing to hold it to
  const double growth = ns_per_node / smaller->second;
  state.counters["per_node_growth"] = growth;
  if (growth > kMaxPerNodeGrowth) {
    const std::string message =
        "CPU time per node grew " + std::to_string(growth) + " times from 10,000 to 100,000 " +
        "nodes (" + std::to_string(smaller->second) + " to " + std::to_string(ns_per_node) +
        " ns; limit " + std::to_string(kMaxPerNodeGrowth) + ", a quadratic step gives 10)";
    niff2_bench::report_budget_failure(state, message);
  }
}

void register_graph_benchmarks() {
  struct StageName {
    Stage stage;
    const char* name;
  };
  const StageName stages[] = {{Stage::kRead, "read"},
                              {Stage::kScene, "scene"},
                              {Stage::kReference, "reference"},
                              {Stage::kCompile, "compile"},
                              {Stage::kFast, "fast"}};
  for (const Shape shape :
       {Shape::kChain, Shape::kChildren, Shape::kStar, Shape::kRing, Shape::kLadder})
    for (const StageName& s : stages) {
      const std::string name = std::string("graph_") + s.name + "/" + shape_name(shape);
      benchmark::RegisterBenchmark(name.c_str(), bm_graph, s.stage, shape, name)
          ->Arg(1000)
          ->Arg(10000)
          ->Arg(100000)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(3);
    }
}

const bool registered = (register_graph_benchmarks(), true);

}  // namespace
