// `niff2 demo [FILE...]`: the main job. Crowd playback of many instances of the bundled walking
// biped (data/biped.niff, testlib/biped.hpp) or of FILE..., each at its own phase and speed,
// looped, with niff2::Crowd::advance (TBB); prints the ISA, per-step wall cost, throughput and
// memory, and writes a picture of (a subset of) the crowd at the last step.

#include <time.h>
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
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "biped.hpp"
#include "commands.hpp"
#include "demo_image.hpp"
#include "generate.hpp"
#include "load.hpp"
#include "niff2/engine.hpp"
#include "niff2/isa.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"
#include "options.hpp"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

namespace {

namespace fs = std::filesystem;
using niff2::demo::Canvas;
using niff2::demo::Rgb;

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
};

std::string human_bytes(double b) {
  char buf[64];
  if (b < 1024)
    std::snprintf(buf, sizeof buf, "%.0f B", b);
  else if (b < 1024.0 * 1024)
    std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024);
  else if (b < 1024.0 * 1024 * 1024)
    std::snprintf(buf, sizeof buf, "%.2f MiB", b / (1024.0 * 1024));
  else
    std::snprintf(buf, sizeof buf, "%.2f GiB", b / (1024.0 * 1024 * 1024));
  return buf;
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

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

// CPU time of every thread of the process (the TBB workers included).
double process_cpu_seconds() {
  timespec ts{};
  if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts) != 0) return 0;
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

class Progress {
 public:
  Progress(std::size_t total, bool enabled) : total_(total), enabled_(enabled && total > 0) {}
  void update(std::size_t done) {
    if (!enabled_) return;
    const int pct = static_cast<int>(100 * done / total_);
    if (pct == last_) return;
    last_ = pct;
    const int width = 40;
    const int fill = pct * width / 100;
    std::string bar(static_cast<std::size_t>(fill), '#');
    bar.resize(width, '.');
    std::printf("\r  [%s] %3d%%  step %zu/%zu", bar.c_str(), pct, done, total_);
    std::fflush(stdout);
  }
  void finish() {
    if (!enabled_) return;
    std::printf("\r%*s\r", 72, "");
    std::fflush(stdout);
  }

 private:
  std::size_t total_;
  bool enabled_;
  int last_ = -1;
};

// Step wall times in logarithmic buckets 0.25 % wide: fixed memory however many steps run (the
// soak test, scripts/soak.sh, plays for hours of simulated time and watches RSS stay flat), and
// quantiles within 0.25 % (the bucket's geometric middle, never above the largest time).
class StepTimes {
 public:
  void add(double ns) {
    ++count_;
    total_ += ns;
    max_ = std::max(max_, ns);
    ++buckets_[bucket(ns)];
  }
  double total() const { return total_; }
  double max() const { return max_; }
  // The smallest time with at least q · count times at or below it.
  double quantile(double q) const {
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(count_)));
    std::size_t seen = 0;
    for (std::size_t b = 0; b < buckets_.size(); ++b) {
      seen += buckets_[b];
      if (seen >= std::max<std::size_t>(rank, 1))
        return std::min(max_, std::pow(kRatio, static_cast<double>(b) + 0.5));
    }
    return max_;
  }

 private:
  static constexpr double kRatio = 1.0025;
  static constexpr std::size_t kBuckets = 10240;  // 1 ns up to 1.0025^10240 ns ≈ 130 s
  static std::size_t bucket(double ns) {
    if (!(ns >= 1)) return 0;
    const double b = std::floor(std::log(ns) / std::log(kRatio));
    return std::min(kBuckets - 1, static_cast<std::size_t>(b));
  }
  std::vector<std::size_t> buckets_ = std::vector<std::size_t>(kBuckets, 0);
  std::size_t count_ = 0;
  double total_ = 0, max_ = 0;
};

// ---- the picture ------------------------------------------------------------------------------

// "L_Arm", "LeftArm", "Arm_L_1", "LLeg" (an L or R before a capital: a side prefix).
bool side_prefix(const std::string& n, char side) {
  return n.size() >= 2 && n[0] == side && n[1] >= 'A' && n[1] <= 'Z';
}
bool is_left(const std::string& n) {
  return side_prefix(n, 'L') || n.rfind("L_", 0) == 0 || n.rfind("l_", 0) == 0 ||
         n.rfind("Left", 0) == 0 || n.rfind("left", 0) == 0 || n.find("_L_") != std::string::npos;
}
bool is_right(const std::string& n) {
  return side_prefix(n, 'R') || n.rfind("R_", 0) == 0 || n.rfind("r_", 0) == 0 ||
         n.rfind("Right", 0) == 0 || n.rfind("right", 0) == 0 || n.find("_R_") != std::string::npos;
}

Rgb mix(Rgb a, Rgb b, double t) {  // a + t (b − a)
  auto m = [t](std::uint8_t x, std::uint8_t y) {
    return static_cast<std::uint8_t>(std::lround(x + t * (y - x)));
  };
  return {m(a.r, b.r), m(a.g, b.g), m(a.b, b.b)};
}

struct PictureInfo {
  std::size_t drawn = 0;
  int columns = 0, rows = 0;
  int width = 0, height = 0;
};
struct Picture {
  PictureInfo info;
  Canvas canvas;
};

// Draws `subset` instances on a grid: bones (parent → child) as lines, joints as dots, helper
// nodes (no parent, no children: constraint and IK targets) as small grey dots, the ground
// under each figure, and a label with the instance and its clip frame.
Picture draw_crowd(const niff2::Scene& scene, const niff2::Crowd& crowd,
                   const std::vector<float>& worlds, const std::vector<std::size_t>& subset,
                   niff2::ClipRange range, const DemoOptions& o, const std::string& title) {
  const std::size_t nodes = scene.nodes().size();
  std::vector<char> has_child(nodes, 0);
  for (const auto& n : scene.nodes())
    if (n.parent != niff2::kNoNode) has_child[n.parent] = 1;
  auto skeletal = [&](std::size_t n) {
    return scene.nodes()[n].parent != niff2::kNoNode || has_child[n];
  };
  auto pos = [&](std::size_t inst, std::size_t n) {
    const std::size_t at = crowd.world_offset(inst) + n * 16 + 12;
    return niff2::demo::Vec3{worlds[at], worlds[at + 1], worlds[at + 2]};
  };
  const niff2::demo::Camera cam = niff2::demo::Camera::from_angles(o.yaw, o.pitch);

  // Bounds of every drawn figure (they share one origin: the crowd is laid out by the grid),
  // robust to a few far nodes.
  std::vector<double> xs, ys, ds, heights;
  for (std::size_t inst : subset)
    for (std::size_t n = 0; n < nodes; ++n) {
      if (!skeletal(n)) continue;
      const auto p = pos(inst, n);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
      const auto q = cam.project(p);
      xs.push_back(q.x);
      ys.push_back(q.y);
      ds.push_back(q.depth);
      heights.push_back(p[1]);
    }
  const niff2::demo::Extent ex = niff2::demo::robust_extent(xs),
                            ey = niff2::demo::robust_extent(ys),
                            ed = niff2::demo::robust_extent(ds);
  const double x0 = ex.lo, x1 = ex.hi, y0 = ey.lo, y1 = ey.hi, d0 = ed.lo, d1 = ed.hi;
  const double ground = niff2::demo::robust_extent(heights).lo;

  PictureInfo info;
  info.drawn = subset.size();
  info.columns = niff2::demo::Grid::columns_for(subset.size());
  info.rows = static_cast<int>((subset.size() + static_cast<std::size_t>(info.columns) - 1) /
                               static_cast<std::size_t>(info.columns));
  // Cells: small for a big grid, larger when few figures are drawn.
  const int cell_h = subset.size() <= 4 ? 420 : subset.size() <= 16 ? 280 : 190;
  const int cell_w = cell_h * 15 / 19;
  const int header = 44, footer = 22, label = 14;
  info.width = std::max(info.columns * cell_w, 720);
  info.height = header + info.rows * cell_h + footer;
  const niff2::demo::Grid grid{info.columns, cell_w, cell_h,
                               (info.width - info.columns * cell_w) / 2, header};
  const double span_x = std::max(x1 - x0, 1e-6), span_y = std::max(y1 - y0, 1e-6);
  const double scale = std::min((cell_w - 16) / span_x, (cell_h - 16 - label) / span_y);
  const double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;

  const Rgb bg{246, 244, 238}, ink{40, 40, 48}, left{38, 92, 204}, right{206, 58, 44},
      helper{150, 150, 150}, ground_c{205, 200, 188}, cell_line{228, 225, 216};
  Picture pic{info, Canvas(info.width, info.height, bg)};
  Canvas& c = pic.canvas;

  // Head outline: a circle through Head and HeadTop when the rig has both (the biped).
  niff2::NodeId head = niff2::kNoNode, head_top = niff2::kNoNode;
  for (std::size_t n = 0; n < nodes; ++n) {
    if (scene.nodes()[n].name == "Head") head = static_cast<niff2::NodeId>(n);
    if (scene.nodes()[n].name == "HeadTop") head_top = static_cast<niff2::NodeId>(n);
  }

  struct Segment {
    double depth;
    double ax, ay, bx, by;
    Rgb color;
    double width;
  };
  std::vector<Segment> segs;
  for (std::size_t k = 0; k < subset.size(); ++k) {
    const std::size_t inst = subset[k];
    const int ox = grid.x(k), oy = grid.y(k);
    const double mx = ox + cell_w / 2.0, my = oy + label + (cell_h - label) / 2.0;
    auto to_px = [&](const niff2::demo::Projected& q) {
      return std::pair<double, double>{mx + (q.x - cx) * scale, my - (q.y - cy) * scale};
    };
    c.clear_clip();
    c.line(ox + 0.5, oy + 0.5, ox + cell_w - 0.5, oy + 0.5, cell_line, 1);
    c.line(ox + 0.5, oy + 0.5, ox + 0.5, oy + cell_h - 0.5, cell_line, 1);

    // The ground under the figure: a 0.8 m × 1 m rectangle at the lowest joint's height.
    const auto root = pos(inst, 0);
    const double gx = std::isfinite(root[0]) ? root[0] : 0,
                 gz = std::isfinite(root[2]) ? root[2] : 0;
    const niff2::demo::Vec3 corners[4] = {{gx - 0.4, ground, gz - 0.5},
                                          {gx + 0.4, ground, gz - 0.5},
                                          {gx + 0.4, ground, gz + 0.5},
                                          {gx - 0.4, ground, gz + 0.5}};
    for (int i = 0; i < 4; ++i) {
      const auto [ax, ay] = to_px(cam.project(corners[i]));
      const auto [bx, by] = to_px(cam.project(corners[(i + 1) % 4]));
      c.line(ax, ay, bx, by, ground_c, 1.2);
    }

    c.set_clip(ox + 1, oy + label, ox + cell_w, oy + cell_h);  // a figure stays in its cell
    segs.clear();
    for (std::size_t n = 0; n < nodes; ++n) {
      const auto& node = scene.nodes()[n];
      if (node.parent == niff2::kNoNode) continue;
      const auto qa = cam.project(pos(inst, node.parent)), qb = cam.project(pos(inst, n));
      const auto [ax, ay] = to_px(qa);
      const auto [bx, by] = to_px(qb);
      Rgb col = is_left(node.name) ? left : is_right(node.name) ? right : ink;
      const double depth = (qa.depth + qb.depth) / 2;
      const double near = d1 > d0 ? (depth - d0) / (d1 - d0) : 1;
      col = mix(col, bg, 0.45 * (1 - std::clamp(near, 0.0, 1.0)));  // far side paler
      const bool centre = !is_left(node.name) && !is_right(node.name);
      segs.push_back({depth, ax, ay, bx, by, col, centre ? 3.0 : 2.2});
    }
    std::sort(segs.begin(), segs.end(),
              [](const Segment& a, const Segment& b) { return a.depth < b.depth; });
    for (const Segment& s : segs) {
      c.line(s.ax, s.ay, s.bx, s.by, s.color, s.width);
      c.disc(s.bx, s.by, 1.6, s.color);
    }
    if (head != niff2::kNoNode && head_top != niff2::kNoNode) {
      const auto [hx, hy] = to_px(cam.project(pos(inst, head)));
      const auto [tx, ty] = to_px(cam.project(pos(inst, head_top)));
      const double r = std::hypot(tx - hx, ty - hy) / 2;
      const double ccx = (hx + tx) / 2, ccy = (hy + ty) / 2;
      const int steps = 24;
      for (int i = 0; i < steps; ++i) {
        const double a0 = 2 * 3.14159265358979 * i / steps,
                     a1 = 2 * 3.14159265358979 * (i + 1) / steps;
        c.line(ccx + r * std::cos(a0), ccy + r * std::sin(a0), ccx + r * std::cos(a1),
               ccy + r * std::sin(a1), ink, 1.6);
      }
    }
    for (std::size_t n = 0; n < nodes; ++n) {
      if (skeletal(n)) continue;
      const auto [hx, hy] = to_px(cam.project(pos(inst, n)));
      if (hx >= ox && hx < ox + cell_w && hy >= oy + label && hy < oy + cell_h)
        c.disc(hx, hy, 1.4, helper);
    }
    c.clear_clip();
    char buf[64];
    std::snprintf(buf, sizeof buf, "#%zu  frame %.1f", inst,
                  niff2::wrap_time(crowd.time(inst), range));
    c.text(ox + 4, oy + 4, buf, {110, 110, 110}, 1);
  }

  c.text(8, 6, title, ink, 2);
  std::ostringstream sub;
  sub << subset.size() << " of " << crowd.size() << " instances drawn"
      << (subset.size() < crowd.size() ? " (evenly spread)" : "") << "; orthographic view, yaw "
      << o.yaw << ", pitch " << o.pitch;
  c.text(8, 26, sub.str(), {100, 100, 100}, 1);
  const int fy = info.height - footer + 6;
  int fx = 8;
  fx += c.text(fx, fy, "bones: ", ink, 1);
  fx += c.text(fx, fy, "left ", left, 1);
  fx += c.text(fx, fy, "right ", right, 1);
  fx += c.text(fx, fy, "centre; ", ink, 1);
  c.text(fx, fy, "grey dots: constraint and IK targets; far-side bones paler", helper, 1);
  return pic;
}

// ---- the command ------------------------------------------------------------------------------

void run_demo(const DemoOptions& o, int& exit_code) {
  exit_code = 2;
  const double planned_steps = std::round(o.seconds * o.rate);
  if (planned_steps < 1 || planned_steps > 1e7) {
    std::cerr << "error: --seconds x --rate gives " << planned_steps
              << " steps; between 1 and 10000000 are allowed\n";
    return;
  }
  // Load the files (or the bundled biped).
  std::string source_note;
  auto files = niff2::cli::load_files_or_biped(o.files, source_note);
  if (!files) return;
  const std::vector<niff2::cli::LoadedFile> loaded = std::move(*files);
  std::vector<niff2::SceneFile> scene_files;
  for (const auto& f : loaded) scene_files.push_back({&f.file, f.path});
  const niff2::Scene scene(std::move(scene_files));
  if (scene.nodes().empty()) {
    std::cerr << "error: the scene has no nodes to play (niff2 validate tells why)\n";
    exit_code = 1;
    return;
  }
  std::size_t errors = 0;
  for (const auto& d : scene.diagnostics())
    if (d.severity == niff2::Diagnostic::Severity::kError) ++errors;
  if (errors > 0)
    std::cerr << "warning: the scene has " << errors
              << " errors (niff2 validate lists them); playing it as SEMANTICS.md says\n";

  const std::size_t nodes = scene.nodes().size();
  const double world_bytes =
      static_cast<double>(o.instances) * static_cast<double>(nodes) * 16 * sizeof(float);
  if (world_bytes > 8.0 * 1024 * 1024 * 1024) {
    std::cerr << "error: " << o.instances << " instances of " << nodes << " nodes need "
              << human_bytes(world_bytes) << " of world matrices (over 8 GiB)\n";
    return;
  }

  const auto clip = niff2::compile(scene);
  const niff2::ClipRange range = clip->range(0);
  const double file_fps = file_frame_rate(scene);
  const double fps = o.fps > 0 ? o.fps : file_fps > 0 ? file_fps : 30;
  const double dt = fps / o.rate;  // frames of clip time per step
  const auto steps = static_cast<std::size_t>(std::round(o.seconds * o.rate));

  niff2::EngineOptions eo;
  eo.max_threads = o.threads;
  niff2::Crowd crowd(eo);
  niff2::testlib::SplitMix64 rng(o.seed);
  auto uniform = [&rng] { return static_cast<double>(rng.next() >> 11) * 0x1.0p-53; };
  const double length = range.end - range.start;
  double min_speed = 1e300, max_speed = -1e300;
  for (std::size_t i = 0; i < o.instances; ++i) {
    const double start = range.start + uniform() * length;
    const double speed = 0.8 + 0.45 * uniform();
    min_speed = std::min(min_speed, speed);
    max_speed = std::max(max_speed, speed);
    crowd.add({clip, start, speed, niff2::LoopMode::kLoop});
  }
  std::vector<float> worlds(crowd.world_floats());

  // Print what is about to run.
  std::cout << "niff2 demo: " << (o.files.empty() ? source_note : "");
  for (std::size_t f = 0; f < scene.file_count(); ++f)
    std::cout << (o.files.empty() ? " ("
                  : f             ? ", "
                                  : "")
              << scene.file_name(f) << (o.files.empty() ? ")" : "");
  std::cout << "\n  " << nodes << " nodes (" << clip->stats().batched_nodes << " batched, "
            << clip->stats().special_nodes << " special: constraints, IK), clip frames "
            << range.start << ".." << range.end << ", " << fps << " frames/s"
            << (o.fps > 0      ? " (--fps)"
                : file_fps > 0 ? " (the file's frame_rate)"
                               : " (assumed)")
            << '\n';
  const std::string isa(niff2::active_isa_name());
  std::cout << "  isa " << isa << ", threads "
            << (o.threads > 0
                    ? std::to_string(o.threads)
                    : "TBB default (" + std::to_string(std::thread::hardware_concurrency()) +
                          " hardware)")
            << '\n';
  std::cout << "  " << o.instances << " instances, looped, phases spread over the clip, speeds "
            << fmt("%.2f", min_speed) << ".." << fmt("%.2f", max_speed) << '\n';
  std::cout << "  " << o.seconds << " s simulated at " << o.rate << " steps/s: " << steps
            << " steps of " << fmt("%.4g", dt) << " frames\n";
  std::cout.flush();

  // Play.
  crowd.advance(0, worlds);  // warm-up: TBB workers and per-thread scratch; time does not move
  StepTimes step_ns;
  Progress progress(steps, isatty(fileno(stdout)) != 0);
  using clock = std::chrono::steady_clock;
  const auto wall0 = clock::now();
  const double cpu0 = process_cpu_seconds();
  for (std::size_t s = 0; s < steps; ++s) {
    const auto t0 = clock::now();
    crowd.advance(dt, worlds);
    const auto t1 = clock::now();
    step_ns.add(
        static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()));
    progress.update(s + 1);
  }
  const double wall_s =
      std::chrono::duration_cast<std::chrono::duration<double>>(clock::now() - wall0).count();
  const double cpu_s = process_cpu_seconds() - cpu0;
  progress.finish();

  // Numbers.
  std::size_t bad = 0;
  for (float v : worlds)
    if (!std::isfinite(v)) ++bad;
  const double median = step_ns.quantile(0.5);
  const double p99 = step_ns.quantile(0.99);
  const double total_ns = step_ns.total();
  const double node_steps = static_cast<double>(o.instances) * static_cast<double>(nodes);
  const double nodes_per_s = node_steps * static_cast<double>(steps) / (total_ns * 1e-9);
  const auto& st = clip->stats();

  std::cout << "step wall time: median " << fmt("%.3f", median / 1e6) << " ms, p99 "
            << fmt("%.3f", p99 / 1e6) << " ms, max " << fmt("%.3f", step_ns.max() / 1e6)
            << " ms (budget at " << o.rate << " Hz: " << fmt("%.2f", 1e3 / o.rate) << " ms)\n";
  std::cout << "throughput: " << fmt("%.1f", nodes_per_s / 1e6) << " M nodes/s, "
            << fmt("%.2f", median / node_steps) << " ns per node per step (median step / "
            << o.instances << " x " << nodes << " nodes, wall), " << steps << " steps in "
            << fmt("%.3g", wall_s) << " s\n";
  std::cout << "cpu: " << fmt("%.2f", cpu_s * 1e9 / (node_steps * static_cast<double>(steps)))
            << " ns per node per step (process CPU time of all threads: " << fmt("%.3g", cpu_s)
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
  if (bad > 0) {
    std::cerr << "error: " << bad << " world matrix entries are not finite\n";
    exit_code = 1;
    return;
  }

  if (!o.no_image) {
    const auto subset = niff2::demo::spread_subset(crowd.size(), o.figures);
    std::ostringstream title;
    title << "niff2 demo: "
          << (loaded.size() == 1 ? fs::path(loaded[0].path).filename().string()
                                 : std::to_string(loaded.size()) + " files")
          << ", " << o.instances << " instances, t = " << fmt("%.2f", o.seconds) << " s, " << isa;
    const Picture pic = draw_crowd(scene, crowd, worlds, subset, range, o, title.str());
    const PictureInfo& info = pic.info;
    if (stbi_write_png(o.out.c_str(), pic.canvas.width(), pic.canvas.height(), 3,
                       pic.canvas.pixels().data(), pic.canvas.width() * 3) == 0) {
      std::cerr << "error unwritable " << o.out << ":0x0 : cannot write the picture\n";
      return;
    }
    std::cout << "picture: " << o.out << " (" << info.width << " x " << info.height << ", "
              << info.drawn << " of " << crowd.size() << " instances"
              << (info.drawn < crowd.size() ? ", an evenly spread subset" : "") << ", "
              << info.columns << " x " << info.rows << " grid, last step)\n";
  }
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
  cmd->callback([o, &exit_code] { run_demo(*o, exit_code); });
}
