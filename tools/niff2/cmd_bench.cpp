// `niff2 bench [FILE...]`: crowd playback cost against instance count, per ISA. For every ISA
// this CPU runs (or those named) and every instance count, a Crowd of that many instances of the
// bundled biped (or of FILE...) at spread phases and speeds is advanced by 0.5 frame a step;
// each point is the median over repetitions of the mean wall time per step, per node. Prints a
// table; --json writes the points for scripts, --plot an SVG chart (ns per node per step against
// instances, a line per ISA). The Google Benchmark harness (bench/, docs/performance.md) is the
// reference for claims; this is the quick look on a user's machine and files.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "generate.hpp"
#include "load.hpp"
#include "niff2/engine.hpp"
#include "niff2/isa.hpp"
#include "niff2/scene.hpp"
#include "options.hpp"
#include "plot.hpp"

namespace {

struct BenchOptions {
  std::vector<std::string> files;
  std::vector<std::size_t> instances{16, 64, 256, 1024, 4096};
  std::vector<std::string> isas;  // empty: every ISA this CPU runs
  int threads = 1;
  int repetitions = 5;
  double min_time = 0.1;  // seconds of stepping per repetition, at least
  std::string plot, json;
  std::uint64_t seed = 1;
};

struct Point {
  std::string isa;
  std::size_t instances = 0;
  std::size_t steps = 0;                         // per repetition
  double median_ns = 0, min_ns = 0, max_ns = 0;  // per node per step
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

Point measure(const std::shared_ptr<const niff2::CompiledClip>& clip, const std::string& isa,
              std::size_t instances, const BenchOptions& o) {
  niff2::CrowdOptions eo;
  eo.isa = isa;
  eo.max_threads = o.threads;
  niff2::Crowd crowd(eo);
  niff2::content::SplitMix64 rng(o.seed);
  auto uniform = [&rng] { return static_cast<double>(rng.next() >> 11) * 0x1.0p-53; };
  const niff2::ClipRange range = clip->range(0);
  for (std::size_t i = 0; i < instances; ++i)
    crowd.add({clip, range.start + uniform() * (range.end - range.start), 0.8 + 0.45 * uniform(),
               niff2::LoopMode::kLoop});
  std::vector<float> world(crowd.world_floats());
  const double nodes = static_cast<double>(instances * clip->node_count());

  using clock = std::chrono::steady_clock;
  auto seconds_of = [](clock::duration d) { return std::chrono::duration<double>(d).count(); };
  // Warm up, and find how many steps fill min_time.
  std::size_t steps = 1;
  for (;;) {
    const auto t0 = clock::now();
    for (std::size_t s = 0; s < steps; ++s) crowd.advance(0.5, world);
    const double took = seconds_of(clock::now() - t0);
    if (took >= o.min_time || steps >= (std::size_t{1} << 24)) break;
    steps = took > 0
                ? std::max(steps * 2,
                           static_cast<std::size_t>(static_cast<double>(steps) * o.min_time / took))
                : steps * 16;
  }
  std::vector<double> per_node;
  for (int r = 0; r < o.repetitions; ++r) {
    const auto t0 = clock::now();
    for (std::size_t s = 0; s < steps; ++s) crowd.advance(0.5, world);
    per_node.push_back(seconds_of(clock::now() - t0) * 1e9 / static_cast<double>(steps) / nodes);
  }
  Point p;
  p.isa = isa;
  p.instances = instances;
  p.steps = steps;
  p.median_ns = median(per_node);
  p.min_ns = *std::min_element(per_node.begin(), per_node.end());
  p.max_ns = *std::max_element(per_node.begin(), per_node.end());
  return p;
}

bool write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) std::cerr << "error: cannot write " << path << '\n';
  return static_cast<bool>(out);
}

void run_bench(const BenchOptions& o, int& exit_code) {
  exit_code = 2;
  const auto supported = niff2::supported_isa_names();
  std::vector<std::string> isas;
  if (o.isas.empty()) {
    for (auto s : supported) isas.emplace_back(s);
  } else {
    for (const std::string& isa : o.isas) {
      if (std::find(supported.begin(), supported.end(), isa) == supported.end()) {
        std::cerr << "error: ISA \"" << isa << "\" is not one this CPU runs (";
        for (std::size_t i = 0; i < supported.size(); ++i)
          std::cerr << (i ? ", " : "") << supported[i];
        std::cerr << ")\n";
        return;
      }
      isas.push_back(isa);
    }
  }

  std::string note;
  auto loaded = niff2::cli::load_files_or_biped(o.files, note);
  if (!loaded) return;
  std::vector<niff2::SceneFile> scene_files;
  for (const auto& f : *loaded) scene_files.push_back({&f.file, f.path});
  const niff2::Scene scene(std::move(scene_files));
  if (scene.nodes().empty()) {
    std::cerr << "error: the scene has no nodes to play (niff2 validate tells why)\n";
    exit_code = 1;
    return;
  }
  const auto clip = niff2::compile(scene);
  const std::size_t nodes = clip->node_count();
  for (std::size_t n : o.instances)
    if (static_cast<double>(n) * static_cast<double>(nodes) * 64 > 8.0 * 1024 * 1024 * 1024) {
      std::cerr << "error: " << n << " instances of " << nodes
                << " nodes need over 8 GiB of world matrices\n";
      return;
    }

  std::string what = o.files.empty() ? note : "";
  for (std::size_t f = 0; f < scene.file_count(); ++f)
    what += (o.files.empty() ? " ("
             : f             ? ", "
                             : "") +
            scene.file_name(f) + (o.files.empty() ? ")" : "");
  const std::string threads = o.threads > 0 ? std::to_string(o.threads) : "TBB default";
  std::cout << "niff2 bench: " << what << ", " << nodes << " nodes\n"
            << "  Crowd::advance, 0.5 frame a step, threads " << threads << ", " << o.repetitions
            << " repetitions of at least " << o.min_time
            << " s per point; ns per node per step (median, min..max)\n\n";
  std::printf("  %-8s %10s %10s %12s %22s %14s\n", "isa", "instances", "steps", "ns/node",
              "min..max", "nodes/s");
  std::vector<Point> points;
  for (const std::string& isa : isas)
    for (std::size_t n : o.instances) {
      const Point p = measure(clip, isa, n, o);
      points.push_back(p);
      char range[48];
      std::snprintf(range, sizeof range, "%.2f..%.2f", p.min_ns, p.max_ns);
      std::printf("  %-8s %10zu %10zu %12.2f %22s %14.3g\n", isa.c_str(), n, p.steps, p.median_ns,
                  range, 1e9 / p.median_ns);
      std::fflush(stdout);
    }

  if (!o.json.empty()) {
    nlohmann::json j;
    j["file"] = what;
    j["nodes"] = nodes;
    j["threads"] = o.threads;
    j["repetitions"] = o.repetitions;
    j["active_isa"] = std::string(niff2::active_isa_name());
    for (const Point& p : points)
      j["points"].push_back({{"isa", p.isa},
                             {"instances", p.instances},
                             {"steps", p.steps},
                             {"ns_per_node", p.median_ns},
                             {"ns_per_node_min", p.min_ns},
                             {"ns_per_node_max", p.max_ns}});
    if (!write_text(o.json, j.dump(2) + "\n")) return;
    std::cout << "\n  wrote " << o.json << '\n';
  }
  if (!o.plot.empty()) {
    std::vector<niff2::plot::Series> series;
    for (const std::string& isa : isas) {
      niff2::plot::Series s;
      s.name = isa;
      for (const Point& p : points)
        if (p.isa == isa) {
          s.x.push_back(static_cast<double>(p.instances));
          s.y.push_back(p.median_ns);
        }
      series.push_back(std::move(s));
    }
    niff2::plot::ChartOptions co;
    std::string names;  // file names without their directories
    for (std::size_t f = 0; f < scene.file_count(); ++f)
      names += (f ? ", " : "") + std::filesystem::path(scene.file_name(f)).filename().string();
    co.title = "niff2 crowd playback: " + names + ", " + std::to_string(nodes) + " nodes, " +
               (o.threads == 1 ? "1 thread" : "threads " + threads) + ", " +
               std::to_string(o.repetitions) + " repetitions";
    co.x_label = "instances";
    co.y_label = "ns per node per step (median)";
    co.log2_x = true;
    const niff2::plot::Plot chart = niff2::plot::plot_series(series, co);
    if (chart.svg.empty()) {
      std::cerr << "error: " << chart.error << '\n';
      return;
    }
    if (!write_text(o.plot, chart.svg)) return;
    std::cout << (o.json.empty() ? "\n" : "") << "  wrote " << o.plot << '\n';
  }
  exit_code = 0;
}

}  // namespace

void register_bench_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<BenchOptions>();
  auto* cmd = app.add_subcommand(
      "bench", "crowd playback cost against instance count, per ISA (table, --json, --plot SVG)");
  cmd->add_option("FILE", o->files, "NIFF files played as one scene (default: the bundled biped)")
      ->check(CLI::ExistingFile);
  niff2::cli::add_count_option(*cmd, "--instances,-n", o->instances,
                               "instance counts, e.g. 16,64,256 (default 16,64,256,1024,4096)",
                               {1, 1'000'000})
      ->delimiter(',');
  cmd->add_option("--isa", o->isas,
                  "ISAs to measure, e.g. sse2,avx512 (default: every one this CPU runs)")
      ->delimiter(',');
  niff2::cli::add_count_option(*cmd, "--threads,-t", o->threads,
                               "TBB worker threads, 0: TBB's choice (default 1)", {0, 4096});
  niff2::cli::add_count_option(*cmd, "--repetitions,-r", o->repetitions,
                               "repetitions per point (default 5)", {1, 1000});
  niff2::cli::add_real_option(*cmd, "--min-time", o->min_time,
                              "seconds of stepping per repetition, at least (default 0.1)",
                              {0, 600, true});
  cmd->add_option("--plot", o->plot, "write an SVG chart: ns per node against instances, per ISA");
  cmd->add_option("--json", o->json, "write the points as JSON");
  niff2::cli::add_count_option(*cmd, "--seed", o->seed,
                               "seed of the phases and speeds (default 1)");
  cmd->callback([o, &exit_code] { run_bench(*o, exit_code); });
}
