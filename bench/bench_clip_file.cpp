// Loading clips (docs/compiled-files.md): a compiled-clip file against the whole pipeline.
//
//   clip_compile/<form>/<clip>  read_file + Scene + compile of the clip's NIFF bytes (in memory)
//   clip_load/<form>/<clip>     load_compiled of its compiled-clip file's bytes (in memory)
//
// <form>: cubic, keys, quantised (CompileOptions::records); <clip>: every file of
// $NIFF2_SHARED_DIR/samples (left out when absent) and the benchmark rigs of crowd_rigs.hpp
// (plain_rig: the 64-node rig of crowd_distinct, constrained_rig: crowd_rig's). The bar:
// clip_load at least 20 times faster than clip_compile of the same clip and form. Both keep
// their clips alive in batches of 256 (a level's load), freed with the timer stopped.
//
// Counters: file_bytes    the compiled-clip file's bytes
//           memory_bytes  the clip's compiled_bytes() (ClipStats): segments, tracks, layout
//           niff_bytes    the NIFF input's bytes
#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "crowd_rigs.hpp"
#include "niff2/engine.hpp"
#include "niff2/io.hpp"
#include "niff2/scene.hpp"
#include "samples.hpp"

namespace {

using namespace niff2;

struct Input {
  std::string name;
  std::vector<std::uint8_t> niff;
};

std::shared_ptr<const CompiledClip> compile_bytes(const std::vector<std::uint8_t>& niff,
                                                  RecordForm form) {
  auto file = read_file(niff);
  if (!file) throw std::runtime_error("bench_clip_file: unreadable input");
  const Scene scene(*file, "clip.niff");
  return compile(scene, CompileOptions{form});
}

void set_counters(benchmark::State& state, const Input& in, const std::vector<std::uint8_t>& file,
                  const CompiledClip& clip) {
  state.counters["file_bytes"] = static_cast<double>(file.size());
  state.counters["memory_bytes"] = static_cast<double>(clip.stats().compiled_bytes());
  state.counters["niff_bytes"] = static_cast<double>(in.niff.size());
}

// A level's load: the clips stay alive, kBatch at a time, as an engine keeps what it loads (a
// clip freed at once would hand its huge pages back and the next one would fault them in again:
// kernel page zeroing, not loading). The batch is freed with the timer stopped.
constexpr std::size_t kBatch = 256;

void keep(benchmark::State& state, std::vector<std::shared_ptr<const CompiledClip>>& kept,
          std::shared_ptr<const CompiledClip> clip) {
  kept.push_back(std::move(clip));
  if (kept.size() < kBatch) return;
  state.PauseTiming();
  kept.clear();
  state.ResumeTiming();
}

void bm_compile(benchmark::State& state, const Input* in, RecordForm form) {
  std::vector<std::shared_ptr<const CompiledClip>> kept;
  kept.reserve(kBatch);
  for (auto _ : state) keep(state, kept, compile_bytes(in->niff, form));
  const auto clip = compile_bytes(in->niff, form);
  set_counters(state, *in, save_compiled(*clip), *clip);
}

void bm_load(benchmark::State& state, const Input* in, RecordForm form) {
  const auto compiled = compile_bytes(in->niff, form);
  const std::vector<std::uint8_t> bytes = save_compiled(*compiled);
  std::vector<std::shared_ptr<const CompiledClip>> kept;
  kept.reserve(kBatch);
  for (auto _ : state) {
    auto loaded = load_compiled(std::span<const std::uint8_t>(bytes));
    if (!loaded) {
      state.SkipWithError(std::string("load_compiled: ").append(loaded.error().code).c_str());
      break;
    }
    keep(state, kept, std::move(*loaded));
  }
  set_counters(state, *in, bytes, *compiled);
}

const std::vector<Input>& inputs() {
  static const std::vector<Input> all = [] {
    std::vector<Input> v;
    for (const auto& path : testlib::shared_files("samples")) {
      auto bytes = read_bytes(path);
      if (bytes && read_file(*bytes)) v.push_back({path.filename().string(), std::move(*bytes)});
    }
    v.push_back({"plain_rig", write_file(crowd_rigs::make_plain_rig(1))});
    v.push_back({"constrained_rig", write_file(crowd_rigs::make_constrained_rig(1))});
    return v;
  }();
  return all;
}

int register_all() {
  const std::pair<const char*, RecordForm> forms[] = {{"cubic", RecordForm::kCubic},
                                                      {"keys", RecordForm::kKeys},
                                                      {"quantised", RecordForm::kQuantisedKeys}};
  for (const auto& [form_name, form_value] : forms) {
    const RecordForm form = form_value;  // (clang 14: no captured bindings)
    for (const Input& in : inputs()) {
      const Input* p = &in;
      const std::string suffix = std::string(form_name) + "/" + in.name;
      benchmark::RegisterBenchmark(std::string("clip_compile/").append(suffix).c_str(),
                                   [=](benchmark::State& s) { bm_compile(s, p, form); })
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(std::string("clip_load/").append(suffix).c_str(),
                                   [=](benchmark::State& s) { bm_load(s, p, form); })
          ->Unit(benchmark::kMicrosecond);
    }
  }
  return 0;
}

[[maybe_unused]] const int kRegistered = register_all();

}  // namespace
