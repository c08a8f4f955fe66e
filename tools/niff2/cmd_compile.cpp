// `niff2 compile IN.niff... OUT`: the files as one scene, compiled (niff2::compile), written as a
// compiled-clip file (niff2::save_compiled) that niff2::load_compiled loads without reading,
// building or compiling again (docs/compiled-files.md). The file is loaded back before the tool
// says it is done: what it wrote is a clip.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "load.hpp"
#include "niff2/engine.hpp"
#include "niff2/scene.hpp"

namespace niff2 {
namespace {

struct CompileCommandOptions {
  std::vector<std::string> paths;  // IN... OUT
  std::string records = "cubic";
};

RecordForm record_form(const std::string& name) {
  if (name == "keys") return RecordForm::kKeys;
  if (name == "quantised") return RecordForm::kQuantisedKeys;
  return RecordForm::kCubic;
}

void run_compile(const CompileCommandOptions& options, int& exit_code) {
  if (options.paths.size() < 2) {
    std::cerr << "error usage: niff2 compile IN.niff... OUT needs at least one input and an "
                 "output\n";
    exit_code = 2;
    return;
  }
  const std::string& out = options.paths.back();
  const auto loaded =
      cli::load_all(std::span<const std::string>(options.paths).first(options.paths.size() - 1));
  if (!loaded) {
    exit_code = 2;
    return;
  }
  std::vector<SceneFile> scene_files;
  for (const cli::LoadedFile& l : *loaded) scene_files.push_back({&l.file, l.path});
  const Scene scene(std::move(scene_files));
  const auto clip = compile(scene, CompileOptions{record_form(options.records)});
  const std::vector<std::uint8_t> bytes = save_compiled(*clip);
  if (!cli::write_bytes(out, bytes)) {
    std::cerr << "error unwritable " << out << ":0x0 : cannot write the file\n";
    exit_code = 2;
    return;
  }
  auto check = load_compiled(std::span<const std::uint8_t>(bytes));
  if (!check) {  // a bug of save_compiled or load_compiled, never expected
    std::cerr << to_text(check.error(), out) << '\n';
    exit_code = 1;
    return;
  }
  const ClipStats& s = clip->stats();
  std::cout << out << ": " << loaded->size() << (loaded->size() == 1 ? " file, " : " files, ")
            << s.nodes << " nodes, " << s.tracks << " tracks (" << s.key_tracks << " key, "
            << s.quantised_tracks << " quantised), " << bytes.size() << " bytes ("
            << s.compiled_bytes() << " in memory)\n";
  exit_code = 0;
  // As `niff2 sample`: a cycle is broken to evaluate the scene (§5), but the input is invalid.
  for (const Diagnostic& d : scene.diagnostics()) {
    if (d.code != "hierarchy-cycle") continue;
    std::cerr << "error " << d.code << ' ' << options.paths[d.file] << ':' << cli::hex(d.offset)
              << ' ' << d.path << ": " << d.message << '\n';
    exit_code = 1;
  }
}

}  // namespace
}  // namespace niff2

void register_compile_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "compile", "Compile IN... (one scene) into the compiled-clip file OUT (load_compiled)");
  auto options = std::make_shared<niff2::CompileCommandOptions>();
  cmd->add_option("IN... OUT", options->paths, "NIFF files forming one scene, then the output")
      ->required();
  cmd->add_option("--records", options->records,
                  "segment records: cubic (default), keys or quantised (CompileOptions::records)")
      ->check(CLI::IsMember({"cubic", "keys", "quantised"}));
  cmd->callback([options, &exit_code] { niff2::run_compile(*options, exit_code); });
}
