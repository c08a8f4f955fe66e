// `niff2 sample FILE... --frame F [--frame F...] [--engine fast|reference] [--loop]`: evaluate
// the scene the files form at each frame and print the JSON of shared/spec/CLI.md. The default
// engine is `fast` (niff2/engine.hpp: float, SIMD); `reference` is the double-precision oracle.
// Nodes come in Scene order (file, then obj, chain_root, joint, effector, then index); a file with
// a hierarchy-cycle is listed with no nodes (SEMANTICS.md §8.11) and the exit code is 1; so is
// a world matrix with an entry that is not finite (each such node and frame is named on stderr).

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "json_text.hpp"
#include "load.hpp"
#include "niff2/engine.hpp"
#include "niff2/reference.hpp"
#include "niff2/scene.hpp"
#include "niff2/validate.hpp"
#include "options.hpp"

namespace niff2 {
namespace {

using json = nlohmann::ordered_json;  // keys in the order of CLI.md

struct SampleOptions {
  std::vector<std::string> files;
  std::vector<double> frames;
  std::string engine = "fast";
  bool loop = false;
};

const char* list_key(NodeList list) {
  switch (list) {
    case NodeList::kObj:
      return "obj";
    case NodeList::kChainRoot:
      return "chain_root";
    case NodeList::kJoint:
      return "joint";
    case NodeList::kEffector:
      return "effector";
  }
  return "?";
}

void run_sample(const SampleOptions& options, int& exit_code) {
  const auto loaded = cli::load_all(options.files);
  if (!loaded) {
    exit_code = 2;
    return;
  }
  std::vector<SceneFile> scene_files;
  for (const cli::LoadedFile& l : *loaded) scene_files.push_back({&l.file, l.path});
  const Scene scene(std::move(scene_files));

  const bool fast = options.engine == "fast";
  if (fast)  // it keeps frames in float: say where, and that the reference engine is to be trusted
    for (const cli::LoadedFile& l : *loaded)
      if (has_keys_beyond_float_precision(l.file))
        for (const Diagnostic& d : validate_file(l.file))
          if (d.code == "key-beyond-float-precision") std::cerr << to_text(d, l.path) << '\n';
  std::optional<Evaluator> evaluator;
  std::vector<float> fast_world;
  if (fast) {
    evaluator.emplace(compile(scene));
    fast_world.resize(evaluator->world_floats());
  }
  // A world entry that is not finite would print as null where CLI.md promises numbers.
  struct NonFinite {
    double frame;
    NodeId node;
  };
  std::vector<NonFinite> non_finite;
  json frames = json::array();
  for (const double frame : options.frames) {
    const std::vector<double> file_frames = options.loop
                                                ? reference::looped_frames(scene, frame)
                                                : std::vector<double>(scene.file_count(), frame);
    std::vector<reference::NodePose> pose;
    if (fast)
      evaluator->evaluate(file_frames, fast_world);
    else
      pose = reference::evaluate(scene, file_frames);
    json nodes = json::array();
    for (NodeId id = 0; id < scene.nodes().size(); ++id) {
      const SceneNode& n = scene.node(id);
      std::array<double, 16> world{};
      for (std::size_t k = 0; k < 16; ++k)
        world[k] = fast ? static_cast<double>(fast_world[id * 16 + k]) : pose[id].world[k];
      if (!std::all_of(world.begin(), world.end(), [](double v) { return std::isfinite(v); }))
        non_finite.push_back({frame, id});
      json node = {{"file", n.ref.file}, {"list", list_key(n.ref.list)}, {"index", n.ref.index}};
      cli::put_text(node, "name", n.name);
      node["world"] = world;
      nodes.push_back(std::move(node));
    }
    frames.push_back({{"frame", frame}, {"nodes", std::move(nodes)}});
  }
  // Names and paths are bytes: what is not UTF-8 is escaped, reversibly (docs/cli.md).
  json out = json::object();
  cli::put_texts(out, "files", options.files);
  out["frames"] = std::move(frames);
  std::cout << out.dump() << '\n';

  exit_code = 0;
  for (const Diagnostic& d : scene.diagnostics()) {
    if (d.code != "hierarchy-cycle") continue;
    std::cerr << "error " << d.code << ' ' << options.files[d.file] << ':' << cli::hex(d.offset)
              << ' ' << d.path << ": " << d.message << '\n';
    exit_code = 1;  // the input was read but a file cannot be evaluated
  }
  constexpr std::size_t kShown = 10;
  for (std::size_t i = 0; i < std::min(non_finite.size(), kShown); ++i) {
    const SceneNode& n = scene.node(non_finite[i].node);
    std::cerr << "error non-finite-world " << options.files[n.ref.file] << ":0x0 "
              << list_key(n.ref.list) << '[' << n.ref.index << "] \"" << n.name
              << "\": the world matrix at frame " << non_finite[i].frame
              << " has entries that are not finite (printed as null)\n";
  }
  if (non_finite.size() > kShown)
    std::cerr << "error non-finite-world: " << non_finite.size() - kShown
              << " more (node, frame) pairs\n";
  if (!non_finite.empty()) exit_code = 1;
}

}  // namespace
}  // namespace niff2

void register_sample_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("sample", "Evaluate FILE... at each --frame and print JSON");
  auto options = std::make_shared<niff2::SampleOptions>();
  cmd->add_option("FILE", options->files, "NIFF files forming one scene")->required();
  niff2::cli::add_real_option(*cmd, "--frame", options->frames, "a frame to evaluate (repeatable)")
      ->required()
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("--engine", options->engine, "evaluation engine (default: fast)")
      ->check(CLI::IsMember({"reference", "fast"}));
  cmd->add_flag("--loop", options->loop, "wrap each frame into the file's clip range");
  cmd->callback([options, &exit_code] { niff2::run_sample(*options, exit_code); });
}
