// `niff2 import-gltf IN.gltf|IN.glb OUT.niff [--fps 30] [--rotation orientation-xy|euler]
//  [--scale classical|unique] [--animation N] [--tolerance T] [--max-error E]
//  [--allow-external-paths] [--json]`: glTF node hierarchy and
// TRS animation to NIFF 2.0 (niff2::gltf::import_file, docs/gltf-import.md), then the import
// report: per channel the keys written and the largest resampling error, the world-matrix check
// against a direct glTF evaluation, and every unsupported part of the input.
//
// Exit: 2 when IN cannot be read as glTF 2.0 (or a buffer file is refused), an option is out of
// range or OUT cannot be written; 1 when IN was read but has errors (a bad hierarchy: nothing
// written; a bad sampler: OUT is written without that channel; a non-finite error; --max-error
// not met: OUT is the import with the smallest error); 0 otherwise (unsupported parts are
// warnings).

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "load.hpp"
#include "niff2/gltf_import.hpp"
#include "niff2/io.hpp"
#include "options.hpp"

namespace {

using niff2::gltf::Issue;
using json = nlohmann::ordered_json;

struct ImportCliOptions {
  std::string in, out;
  std::string rotation = "orientation-xy";
  std::string scale = "classical";
  niff2::gltf::ImportOptions import;
  bool json = false;
};

json report_json(const ImportCliOptions& o, const niff2::gltf::ImportReport& r, std::size_t bytes) {
  json channels = json::array();
  for (const auto& c : r.channels)
    channels.push_back({{"node", c.node},
                        {"node_name", c.node_name},
                        {"path", c.path},
                        {"interpolation", c.interpolation},
                        {"channel", c.channel},
                        {"gltf_channel", c.gltf_channel},
                        {"source_keys", c.source_keys},
                        {"keys", c.keys},
                        {"refined_keys", c.refined_keys},
                        {"rounded_keys", c.rounded_keys},
                        {"max_time_shift", c.max_time_shift},
                        {"tangent_splits", c.tangent_splits},
                        {"unit", c.angular ? "rad" : "units"},
                        {"max_error", c.max_error},
                        {"max_error_frame", c.max_error_frame},
                        {"max_error_at_frames", c.max_error_at_frames}});
  json issues = json::array();
  for (const auto& i : r.issues)
    issues.push_back({{"severity", std::string(niff2::severity_name(i.severity))},
                      {"code", i.code},
                      {"path", i.path},
                      {"message", i.message}});
  return {{"input", o.in},
          {"output", bytes ? json(o.out) : json(nullptr)},
          {"bytes", bytes},
          {"fps", r.fps},
          {"max_error", r.max_error ? json{{"bound", *r.max_error},
                                           {"met", r.max_error_met},
                                           {"fps_multiple", r.fps_multiple},
                                           {"base_fps", r.base_fps}}
                                    : json(nullptr)},
          {"nodes", r.nodes},
          {"animated_nodes", r.animated_nodes},
          {"animation", r.animation ? json(*r.animation) : json(nullptr)},
          {"animation_name", r.animation_name},
          {"frames", {r.first_frame, r.last_frame}},
          {"channels", std::move(channels)},
          {"world",
           {{"max_error", r.max_world_error},
            {"frame", r.world_error_frame},
            {"node", r.world_error_node},
            {"samples", r.world_samples}}},
          {"issues", std::move(issues)}};
}

bool has_code(const niff2::gltf::ImportReport& r, std::string_view code) {
  for (const auto& i : r.issues)
    if (i.code == code) return true;
  return false;
}

void run_import(ImportCliOptions& o, int& exit_code) {
  using niff2::gltf::RotationMode;
  using niff2::gltf::ScaleMode;
  o.import.rotation = o.rotation == "euler" ? RotationMode::kEuler : RotationMode::kOrientationXY;
  o.import.scale = o.scale == "unique" ? ScaleMode::kUnique : ScaleMode::kClassical;
  const niff2::gltf::ImportResult result = niff2::gltf::import_file(o.in, o.import);
  const auto& report = result.report;
  const bool usage = has_code(report, "bad-option");
  std::size_t written = 0;
  if (result.file && !usage) {
    const auto bytes = niff2::write_file(*result.file);
    if (!niff2::cli::write_bytes(o.out, bytes)) {
      std::cerr << "error unwritable " << o.out << ":0x0 : cannot write the file\n";
      exit_code = 2;
      return;
    }
    written = bytes.size();
  }
  if (o.json) {
    std::cout
        << report_json(o, report, written).dump(-1, ' ', false, json::error_handler_t::replace)
        << '\n';
  } else {
    if (written) std::cout << "wrote " << o.out << " (" << written << " bytes)\n";
    std::cout << niff2::gltf::to_text(report);
  }
  if (usage || has_code(report, "unreadable") || has_code(report, "too-large") ||
      has_code(report, "gltf-parse") || has_code(report, "unsupported-version") ||
      has_code(report, "external-path"))
    exit_code = 2;
  else
    exit_code = report.has_errors() ? 1 : 0;
}

}  // namespace

void register_import_gltf_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "import-gltf", "Import a glTF 2.0 node hierarchy and its TRS animation as a NIFF 2.0 file");
  auto o = std::make_shared<ImportCliOptions>();
  cmd->add_option("IN", o->in, ".gltf or .glb file")->required();
  cmd->add_option("OUT", o->out, "NIFF file to write")->required();
  niff2::cli::add_real_option(*cmd, "--fps", o->import.fps,
                              "frames per glTF second (key = time * fps)", {1e-3, 1e6})
      ->capture_default_str();
  cmd->add_option("--rotation", o->rotation, "rotation channel: OrientationXY or RotateX/Y/Z")
      ->capture_default_str()
      ->check(CLI::IsMember({"orientation-xy", "euler"}));
  cmd->add_option("--scale", o->scale,
                  "scale channel: ClassicalScale (exact for glTF) or UniqueScale")
      ->capture_default_str()
      ->check(CLI::IsMember({"classical", "unique"}));
  niff2::cli::add_count_option(*cmd, "--animation", o->import.animation,
                               "index of the glTF animation to import")
      ->capture_default_str();
  niff2::cli::add_real_option(
      *cmd, "--tolerance", o->import.tolerance,
      "resampling target (radians; units of max(1, |value|) for translation, scale)",
      niff2::cli::RealRange::above(0))
      ->capture_default_str();
  niff2::cli::add_real_option(
      *cmd, "--max-error", o->import.max_error,
      "largest error to accept (radians for rotations, units otherwise): the import rate is the "
      "smallest multiple of --fps (up to 16) that meets it; exit 1 when none does",
      niff2::cli::RealRange::above(0));
  cmd->add_flag("--allow-external-paths", o->import.allow_external_paths,
                "read buffer files outside the glTF's directory (absolute paths, ..)");
  cmd->add_flag("--json", o->json, "print the import report as JSON");
  cmd->callback([o, &exit_code] { run_import(*o, exit_code); });
}
