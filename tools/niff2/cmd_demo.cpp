// `niff2 demo [FILE...]`: the main job. Crowd playback of many instances of the bundled walking
// biped (data/biped.niff, testlib/biped.hpp) or of FILE..., each at its own phase and speed,
// looped, with niff2::Crowd::advance (TBB); prints the ISA, per-step wall cost, throughput and
// memory, and writes a picture of (a subset of) the crowd at the last step (demo_draw.hpp,
// demo_png.hpp).

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "demo_draw.hpp"
#include "demo_png.hpp"
#include "demo_stats.hpp"
#include "generate.hpp"
#include "load.hpp"
#include "niff2/engine.hpp"
#include "niff2/isa.hpp"
#include "niff2/scene.hpp"
#include "options.hpp"

namespace {

namespace fs = std::filesystem;
using niff2::demo::fmt;
using niff2::demo::human_bytes;

struct DemoOptions {
  std::vector<std::string> files;
  std::size_t instances = 4096;
  double seconds = 10;
  double rate = 60;
  int threads = 0;
  double fps = 0;  // 0: from the file (frame_rate), else 30
  std::string out = "crowd.png";
  bool no_image = false;
  std::size_t figures = 64;
  double yaw = -55, pitch = 15;
  std::uint64_t seed = 1;
  bool blend = false;  // walkers that turn into runners and back, some waving (docs/blending.md)
};

// The files' common AnimGroup frame_rate, when they agree on one above 1 (Nintendo's exporter
// writes 1 everywhere, which is not a playback rate); 0 otherwise.
double file_frame_rate(const niff2::Scene& scene) {
  std::map<niff2::u32, std::size_t> rates;
  for (std::size_t f = 0; f < scene.file_count(); ++f)
    if (const auto* anims = scene.file(f).anims())
      for (const auto& g : anims->elements) ++rates[g.frame_rate];
  if (rates.size() != 1 || rates.begin()->first <= 1) return 0;
  return rates.begin()->first;
}

// The files (or the bundled biped) read and formed into a scene; the scene holds pointers into
// `files`, which must outlive it.
struct DemoScene {
  std::vector<niff2::cli::LoadedFile> files;
  std::unique_ptr<niff2::Scene> scene;
  std::string source_note;  // which bundled biped, when no file is named
};

// nullopt after printing why (exit_code set).
std::optional<DemoScene> load_scene(const DemoOptions& o, int& exit_code) {
  DemoScene d;
  auto files = niff2::cli::load_files_or_biped(o.files, d.source_note);
  if (!files) return std::nullopt;
  d.files = std::move(*files);
  std::vector<niff2::SceneFile> scene_files;
  for (const auto& f : d.files) scene_files.push_back({&f.file, f.path});
  d.scene = std::make_unique<niff2::Scene>(std::move(scene_files));
  if (d.scene->nodes().empty()) {
    std::cerr << "error: the scene has no nodes to play (niff2 validate tells why)\n";
    exit_code = 1;
    return std::nullopt;
  }
  std::size_t errors = 0;
  for (const auto& diag : d.scene->diagnostics())
    if (diag.severity == niff2::Diagnostic::Severity::kError) ++errors;
  if (errors > 0)
    std::cerr << "warning: the scene has " << errors
              << " errors (niff2 validate lists them); playing it as SEMANTICS.md says\n";
  return d;
}

// What one run plays: the clip, its timing and the crowd of instances.
struct Playback {
  std::shared_ptr<const niff2::CompiledClip> clip;
  niff2::ClipRange range;
  double file_fps = 0, fps = 0;
  double dt = 0;  // frames of clip time per step
  std::size_t steps = 0;
  double min_speed = 1e300, max_speed = -1e300;
};

// Each instance starts at its own phase of the clip, at its own speed, looped.
void add_instances(const DemoOptions& o, Playback& p, niff2::Crowd& crowd) {
  niff2::content::SplitMix64 rng(o.seed);
  auto uniform = [&rng] { return static_cast<double>(rng.next() >> 11) * 0x1.0p-53; };
  const double length = p.range.end - p.range.start;
  for (std::size_t i = 0; i < o.instances; ++i) {
    const double start = p.range.start + uniform() * length;
    const double speed = 0.8 + 0.45 * uniform();
    p.min_speed = std::min(p.min_speed, speed);
    p.max_speed = std::max(p.max_speed, speed);
    crowd.add({p.clip, start, speed, niff2::LoopMode::kLoop});
  }
}

void print_setup(const DemoOptions& o, const DemoScene& d, const Playback& p) {
  const niff2::Scene& scene = *d.scene;
  std::cout << "niff2 demo: " << (o.files.empty() ? d.source_note : "");
  for (std::size_t f = 0; f < scene.file_count(); ++f)
    std::cout << (o.files.empty() ? " ("
                  : f             ? ", "
                                  : "")
              << scene.file_name(f) << (o.files.empty() ? ")" : "");
  std::cout << "\n  " << scene.nodes().size() << " nodes (" << p.clip->stats().batched_nodes
            << " batched, " << p.clip->stats().special_nodes
            << " special: constraints, IK), clip frames " << p.range.start << ".." << p.range.end
            << ", " << p.fps << " frames/s"
            << (o.fps > 0        ? " (--fps)"
                : p.file_fps > 0 ? " (the file's frame_rate)"
                                 : " (assumed)")
            << '\n';
  std::cout << "  isa " << niff2::active_isa_name() << ", threads "
            << (o.threads > 0
                    ? std::to_string(o.threads)
                    : "TBB default (" + std::to_string(std::thread::hardware_concurrency()) +
                          " hardware)")
            << '\n';
  std::cout << "  " << o.instances << " instances, looped, phases spread over the clip, speeds "
            << fmt("%.2f", p.min_speed) << ".." << fmt("%.2f", p.max_speed) << '\n';
  std::cout << "  " << o.seconds << " s simulated at " << o.rate << " steps/s: " << p.steps
            << " steps of " << fmt("%.4g", p.dt) << " frames\n";
  std::cout.flush();
}

struct Timing {
  niff2::demo::StepTimes step_ns;
  double wall_s = 0, cpu_s = 0;
};

// --blend: what changes the crowd between steps (crossfades); nothing without --blend.
struct Director {
  virtual ~Director() = default;
  virtual void before_step(std::size_t step, niff2::Crowd& crowd) = 0;
};

Timing play(const Playback& p, niff2::Crowd& crowd, std::vector<float>& worlds,
            Director* director = nullptr) {
  crowd.advance(0, worlds);  // warm-up: TBB workers and per-thread scratch; time does not move
  Timing t;
  niff2::demo::Progress progress(p.steps, isatty(fileno(stdout)) != 0);
  using clock = std::chrono::steady_clock;
  const auto wall0 = clock::now();
  const double cpu0 = niff2::demo::process_cpu_seconds();
  for (std::size_t s = 0; s < p.steps; ++s) {
    if (director != nullptr) director->before_step(s, crowd);  // not timed: it is the caller's
    const auto t0 = clock::now();
    crowd.advance(p.dt, worlds);
    const auto t1 = clock::now();
    t.step_ns.add(
        static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()));
    progress.update(s + 1);
  }
  t.wall_s =
      std::chrono::duration_cast<std::chrono::duration<double>>(clock::now() - wall0).count();
  t.cpu_s = niff2::demo::process_cpu_seconds() - cpu0;
  progress.finish();
  return t;
}

void print_numbers(const DemoOptions& o, const Playback& p, const niff2::Crowd& crowd,
                   std::size_t nodes, const Timing& t) {
  const double median = t.step_ns.quantile(0.5);
  const double p99 = t.step_ns.quantile(0.99);
  const double node_steps = static_cast<double>(o.instances) * static_cast<double>(nodes);
  const double all_node_steps = node_steps * static_cast<double>(p.steps);
  const double nodes_per_s = all_node_steps / (t.step_ns.total() * 1e-9);
  const double world_bytes = node_steps * 16 * sizeof(float);
  const auto& st = p.clip->stats();

  std::cout << "step wall time: median " << fmt("%.3f", median / 1e6) << " ms, p99 "
            << fmt("%.3f", p99 / 1e6) << " ms, max " << fmt("%.3f", t.step_ns.max() / 1e6)
            << " ms (budget at " << o.rate << " Hz: " << fmt("%.2f", 1e3 / o.rate) << " ms)\n";
  std::cout << "throughput: " << fmt("%.1f", nodes_per_s / 1e6) << " M nodes/s, "
            << fmt("%.2f", median / node_steps) << " ns per node per step (median step / "
            << o.instances << " x " << nodes << " nodes, wall), " << p.steps << " steps in "
            << fmt("%.3g", t.wall_s) << " s\n";
  std::cout << "cpu: " << fmt("%.2f", t.cpu_s * 1e9 / all_node_steps)
            << " ns per node per step (process CPU time of all threads: " << fmt("%.3g", t.cpu_s)
            << " s, TBB spin-waits included; unlike wall time, not inflated by other load on the "
               "machine)\n";
  std::cout << "memory: clip " << human_bytes(static_cast<double>(st.compiled_bytes()))
            << " compiled (segments " << human_bytes(static_cast<double>(st.segment_bytes))
            << ", from " << human_bytes(static_cast<double>(st.key_record_bytes))
            << " of key records), shared by every instance\n"
            << "        per-instance state "
            << human_bytes(static_cast<double>(crowd.state_bytes()) /
                           static_cast<double>(o.instances))
            << " (clip cursors " << st.instance_state_bytes << " B; crowd total "
            << human_bytes(static_cast<double>(crowd.state_bytes())) << ")\n"
            << "        world matrices " << human_bytes(world_bytes) << " (" << o.instances << " x "
            << nodes << " x 64 B)\n";
}

// The picture of the last step; false after printing why it could not be written.
bool write_picture(const DemoOptions& o, const DemoScene& d, const Playback& p,
                   const niff2::Crowd& crowd, const std::vector<float>& worlds) {
  const auto subset = niff2::demo::spread_subset(crowd.size(), o.figures);
  std::ostringstream title;
  title << "niff2 demo: "
        << (d.files.size() == 1 ? fs::path(d.files[0].path).filename().string()
                                : std::to_string(d.files.size()) + " files")
        << ", " << o.instances << " instances, t = " << fmt("%.2f", o.seconds) << " s, "
        << niff2::active_isa_name();
  const niff2::demo::Picture pic = niff2::demo::draw_crowd(*d.scene, crowd, worlds, subset, p.range,
                                                           o.yaw, o.pitch, title.str());
  std::string why;
  if (!niff2::demo::write_png(o.out, pic.canvas, why)) {
    std::cerr << "error unwritable " << o.out << ":0x0 : " << why << '\n';
    return false;
  }
  const niff2::demo::PictureInfo& info = pic.info;
  std::cout << "picture: " << o.out << " (" << info.width << " x " << info.height << ", "
            << info.drawn << " of " << crowd.size() << " instances"
            << (info.drawn < crowd.size() ? ", an evenly spread subset" : "") << ", "
            << info.columns << " x " << info.rows << " grid, last step)\n";
  return true;
}

// ---- --blend ----------------------------------------------------------------------------------

// The walk made a run: every Euler angle key (value and differential) 1.6 times wider and the
// strides (translation z) 1.5 times longer; the same rig, so it blends with the walk.
niff2::File run_variant(const niff2::File& walk) {
  niff2::File run = walk;
  if (auto* anims = run.find<niff2::AnimList>())
    for (auto& g : anims->elements) {
      if (!g.channels) continue;
      for (auto* keys : {&g.channels->rotate_x, &g.channels->rotate_y, &g.channels->rotate_z})
        for (auto& k : *keys) {
          k.value[0] = 1.6f * k.value[0];
          k.differential[0] = 1.6f * k.differential[0];
        }
      for (auto& k : g.channels->translation) {
        k.value[2] = 1.5f * k.value[2];
        k.differential[2] = 1.5f * k.differential[2];
      }
    }
  return run;
}

// The walk with every RotateZ key of the AnimGroups of Objs named `arm` turned by `raise` and its
// RotateX keys swinging `swing` times wider: a raised, waving arm (blended over a masked subtree).
niff2::File wave_variant(const niff2::File& walk, const niff2::Scene& scene, const char* arm,
                         float raise, float swing) {
  niff2::File wave = walk;
  auto* anims = wave.find<niff2::AnimList>();
  if (anims == nullptr) return wave;
  for (const niff2::SceneNode& n : scene.nodes()) {
    if (n.name != arm || n.group == nullptr || n.ref.file != 0) continue;
    const auto g = static_cast<std::size_t>(n.group - walk.anims()->elements.data());
    auto& channels = anims->elements[g].channels;
    if (!channels) continue;
    for (auto& k : channels->rotate_z) k.value[0] = k.value[0] + raise;
    for (auto& k : channels->rotate_x) {
      k.value[0] = swing * k.value[0];
      k.differential[0] = swing * k.differential[0];
    }
  }
  return wave;
}

// Every instance walks, turns into a runner over `fade` frames at its own moment of each period
// and back half a period later, but one in kWaveEvery, which waves instead (a second layer,
// weight 3, masked to the right arm's subtree). 12: every third figure of the picture's subset.
constexpr std::size_t kWaveEvery = 12;
class Blender : public Director {
 public:
  Blender(std::shared_ptr<const niff2::CompiledClip> walk,
          std::shared_ptr<const niff2::CompiledClip> run, std::size_t instances,
          std::size_t period_steps, double fade)
      : walk_(std::move(walk)), run_(std::move(run)), period_(period_steps), fade_(fade) {
    for (std::size_t i = 0; i < instances; ++i) switch_at_.push_back(i * period_ / instances);
  }
  void before_step(std::size_t step, niff2::Crowd& crowd) override {
    for (std::size_t i = 0; i < switch_at_.size(); ++i) {
      if (i % kWaveEvery == 0) continue;  // wavers keep walking (a crossfade fades the wave out)
      if (step % (period_ / 2) != switch_at_[i] % (period_ / 2)) continue;
      const bool to_run =
          step % period_ < period_ / 2 ? switch_at_[i] < period_ / 2 : switch_at_[i] >= period_ / 2;
      if (crowd.layer_count(i) >= niff2::kMaxCrowdLayers) continue;
      crowd.crossfade(i, {to_run ? run_ : walk_, crowd.time(i), 1, niff2::LoopMode::kLoop, 1, {}},
                      fade_);
      ++crossfades_;
    }
  }
  std::size_t crossfades() const { return crossfades_; }

 private:
  std::shared_ptr<const niff2::CompiledClip> walk_, run_;
  std::size_t period_;
  double fade_;
  std::vector<std::size_t> switch_at_;
  std::size_t crossfades_ = 0;
};

// The same crowd twice, plain and blended, the step costs side by side; the picture shows the
// blended one. false after printing why it failed.
bool run_blend(const DemoOptions& o, const DemoScene& d, Playback& p, int& exit_code) {
  if (d.scene->file_count() != 1) {
    std::cerr << "error: --blend plays one file (the walk it turns into a run)\n";
    return false;
  }
  const niff2::File run_file = run_variant(d.files[0].file);
  const niff2::Scene run_scene(run_file, d.files[0].path);
  const auto run = niff2::compile(run_scene);
  niff2::NodeId arm = niff2::kNoNode;
  for (niff2::NodeId v = 0; v < d.scene->nodes().size(); ++v)
    if (d.scene->node(v).name == "R_Clavicle") arm = v;
  const niff2::File wave_file = wave_variant(d.files[0].file, *d.scene, "R_Shoulder", -2.2f, 3);
  const niff2::Scene wave_scene(wave_file, d.files[0].path);
  const auto wave = niff2::compile(wave_scene);

  niff2::CrowdOptions eo;
  eo.max_threads = o.threads;
  niff2::Crowd plain(eo), blended(eo);
  add_instances(o, p, plain);
  add_instances(o, p, blended);
  std::size_t waving = 0;
  for (std::size_t i = 0; i < blended.size(); i += kWaveEvery) {
    if (arm == niff2::kNoNode) break;
    const niff2::CrowdLayer layers[2] = {
        {p.clip, blended.time(i), 1, niff2::LoopMode::kLoop, 1, {}},
        {wave, blended.time(i), 1, niff2::LoopMode::kLoop, 3, niff2::subtree_mask(*d.scene, arm)}};
    blended.set_layers(i, layers);
    ++waving;
  }
  std::vector<float> worlds(plain.world_floats());
  print_setup(o, d, p);
  const std::size_t period = std::max<std::size_t>(4, static_cast<std::size_t>(4 * o.rate));
  Blender director(p.clip, run, blended.size(), period, 0.25 * p.fps);
  std::cout << "  --blend: every instance turns from walk to run over 0.25 s once every "
            << fmt("%.3g", static_cast<double>(period) / o.rate) << " s and back half way; "
            << waving
            << " walk waving their right arm (a second layer over R_Clavicle's subtree)\n";
  std::cout << "without blending:\n";
  const Timing t_plain = play(p, plain, worlds);
  print_numbers(o, p, plain, d.scene->nodes().size(), t_plain);
  std::cout << "with blending (" << director.crossfades() << " crossfades so far):\n";
  const Timing t_blend = play(p, blended, worlds, &director);
  print_numbers(o, p, blended, d.scene->nodes().size(), t_blend);
  std::cout << "blending: " << director.crossfades() << " crossfades; median step "
            << fmt("%.3f", t_blend.step_ns.quantile(0.5) / 1e6) << " ms against "
            << fmt("%.3f", t_plain.step_ns.quantile(0.5) / 1e6) << " ms without ("
            << fmt("%.2f", t_blend.step_ns.quantile(0.5) / t_plain.step_ns.quantile(0.5)) << "x)\n";
  const auto bad =
      std::count_if(worlds.begin(), worlds.end(), [](float v) { return !std::isfinite(v); });
  if (bad > 0) {
    std::cerr << "error: " << bad << " world matrix entries are not finite\n";
    exit_code = 1;
    return false;
  }
  return o.no_image || write_picture(o, d, p, blended, worlds);
}

void run_demo(const DemoOptions& o, int& exit_code) {
  exit_code = 2;
  const double planned_steps = std::round(o.seconds * o.rate);
  if (planned_steps < 1 || planned_steps > 1e7) {
    std::cerr << "error: --seconds x --rate gives " << planned_steps
              << " steps; between 1 and 10000000 are allowed\n";
    return;
  }
  auto demo_scene = load_scene(o, exit_code);
  if (!demo_scene) return;
  const DemoScene& d = *demo_scene;
  const std::size_t nodes = d.scene->nodes().size();
  const double world_bytes =
      static_cast<double>(o.instances) * static_cast<double>(nodes) * 16 * sizeof(float);
  if (world_bytes > 8.0 * 1024 * 1024 * 1024) {
    std::cerr << "error: " << o.instances << " instances of " << nodes << " nodes need "
              << human_bytes(world_bytes) << " of world matrices (over 8 GiB)\n";
    return;
  }

  Playback p;
  p.clip = niff2::compile(*d.scene);
  p.range = p.clip->range(0);
  p.file_fps = file_frame_rate(*d.scene);
  p.fps = o.fps > 0 ? o.fps : p.file_fps > 0 ? p.file_fps : 30;
  p.dt = p.fps / o.rate;
  p.steps = static_cast<std::size_t>(planned_steps);
  if (o.blend) {
    if (run_blend(o, d, p, exit_code)) exit_code = 0;
    return;
  }
  niff2::CrowdOptions eo;
  eo.max_threads = o.threads;
  niff2::Crowd crowd(eo);
  add_instances(o, p, crowd);
  std::vector<float> worlds(crowd.world_floats());

  print_setup(o, d, p);
  const Timing timing = play(p, crowd, worlds);
  print_numbers(o, p, crowd, nodes, timing);
  const auto bad =
      std::count_if(worlds.begin(), worlds.end(), [](float v) { return !std::isfinite(v); });
  if (bad > 0) {
    std::cerr << "error: " << bad << " world matrix entries are not finite\n";
    exit_code = 1;
    return;
  }
  if (!o.no_image && !write_picture(o, d, p, crowd, worlds)) return;
  exit_code = 0;
}

}  // namespace

void register_demo_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "demo",
      "Crowd playback of the bundled walking biped (or FILE...): cost, throughput, memory "
      "and a picture of the crowd");
  auto o = std::make_shared<DemoOptions>();
  cmd->add_option("FILE", o->files,
                  "NIFF files forming one scene (default: the bundled data/biped.niff)");
  using niff2::cli::add_count_option;
  using niff2::cli::add_real_option;
  add_count_option(*cmd, "--instances,-n", o->instances, "number of instances (default 4096)",
                   {1, 10000000});
  add_real_option(*cmd, "--seconds,-s", o->seconds, "simulated seconds (default 10)", {0, 1e6});
  add_real_option(*cmd, "--rate", o->rate, "steps per simulated second (default 60)", {1e-3, 1e6});
  add_count_option(*cmd, "--threads,-t", o->threads,
                   "most TBB worker threads (default: TBB's choice)", {0, 4096});
  add_real_option(*cmd, "--fps", o->fps,
                  "clip frames per second (default: the file's frame_rate when above 1, else 30)",
                  {0, 1e6});
  cmd->add_option("--out,-o", o->out, "picture of the crowd at the last step (default crowd.png)");
  cmd->add_flag("--no-image", o->no_image, "do not write the picture");
  add_count_option(*cmd, "--figures", o->figures,
                   "most instances drawn in the picture (default 64)", {1, 256});
  add_real_option(*cmd, "--yaw", o->yaw, "view yaw in degrees (0 front, -90 side; default -55)",
                  {-360, 360});
  add_real_option(*cmd, "--pitch", o->pitch, "view pitch in degrees (default 15)", {-89, 89});
  add_count_option(*cmd, "--seed", o->seed, "seed of the phases and speeds (default 1)");
  cmd->add_flag("--blend", o->blend,
                "walkers that turn into runners and back (crossfades), one in twelve waving its "
                "right arm; prints the step cost without and with blending");
  cmd->callback([o, &exit_code] { run_demo(*o, exit_code); });
}
