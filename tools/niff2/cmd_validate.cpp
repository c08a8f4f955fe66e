// `niff2 validate FILE... [--json] [--strict]` (shared/spec/CLI.md): every format-level
// diagnostic of each file (niff2::validate_file) and the scene-level diagnostics of all the files
// read together as one scene (niff2::Scene), one line each on stdout, or one JSON document.
//
// Exit: 2 when a file cannot be read (its ReadError is printed as a diagnostic and the other
// files are still checked), else 1 when there is an error (or, with --strict, a warning), else 0.

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "commands.hpp"
#include "json_text.hpp"
#include "niff2/io.hpp"
#include "niff2/scene.hpp"
#include "niff2/validate.hpp"

namespace {

using niff2::Diagnostic;

struct Options {
  std::vector<std::string> files;
  bool json = false;
  bool strict = false;
};

void run_validate(const Options& options, int& exit_code) {
  const std::size_t n = options.files.size();
  std::vector<niff2::File> models(n);
  std::vector<char> read_ok(n, 0);
  std::vector<Diagnostic> all;
  bool unreadable = false;

  for (std::size_t i = 0; i < n; ++i) {
    const std::string& path = options.files[i];
    auto result = niff2::read_file(std::filesystem::path(path));
    if (!result) {
      all.push_back(result.error());
      all.back().file = i;
      unreadable = true;
      continue;
    }
    models[i] = std::move(*result);
    read_ok[i] = 1;
    auto diagnostics = niff2::validate_file(models[i], i);
    all.insert(all.end(), std::make_move_iterator(diagnostics.begin()),
               std::make_move_iterator(diagnostics.end()));
  }

  // Several files form one scene (external constraint targets resolve across them).
  std::vector<niff2::SceneFile> scene_files;
  std::vector<std::size_t> scene_to_arg;
  for (std::size_t i = 0; i < n; ++i)
    if (read_ok[i]) {
      scene_files.push_back({&models[i], options.files[i]});
      scene_to_arg.push_back(i);
    }
  if (!scene_files.empty()) {
    const niff2::Scene scene(std::move(scene_files));
    for (const Diagnostic& d : scene.diagnostics()) {
      if (!niff2::is_scene_only_code(d.code) || d.file >= scene_to_arg.size()) continue;
      Diagnostic copy = d;
      copy.file = scene_to_arg[d.file];
      all.push_back(std::move(copy));
    }
  }
  std::stable_sort(all.begin(), all.end(), [](const Diagnostic& a, const Diagnostic& b) {
    return a.file != b.file ? a.file < b.file : a.offset < b.offset;
  });

  bool failed = false;
  for (const Diagnostic& d : all)
    if (d.severity == Diagnostic::Severity::kError || options.strict) failed = true;

  if (options.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const Diagnostic& d : all) {
      nlohmann::json entry = {{"severity", std::string(niff2::severity_name(d.severity))},
                              {"code", d.code},
                              {"offset", d.offset}};
      // File paths and names quoted in paths and messages may be any bytes (docs/cli.md).
      niff2::cli::put_text(entry, "file", options.files[d.file]);
      niff2::cli::put_text(entry, "path", d.path);
      niff2::cli::put_text(entry, "message", d.message);
      list.push_back(std::move(entry));
    }
    std::cout << nlohmann::json{{"diagnostics", std::move(list)}}.dump(1) << '\n';
  } else {
    for (const Diagnostic& d : all) std::cout << niff2::to_text(d, options.files[d.file]) << '\n';
  }
  exit_code = unreadable ? 2 : failed ? 1 : 0;
}

}  // namespace

void register_validate_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "validate", "Check files against the format and SEMANTICS.md; several files form one scene");
  cmd->add_option("FILE", options->files, "NIFF files")->required();
  cmd->add_flag("--json", options->json, "print {\"diagnostics\":[...]} instead of text lines");
  cmd->add_flag("--strict", options->strict, "count warnings as errors for the exit code");
  cmd->callback([options, &exit_code] { run_validate(*options, exit_code); });
}
