// niff2: read, check and evaluate NIFF 2.0 animation files. See shared/spec/CLI.md.

#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"niff2: read, check and evaluate NIFF 2.0 (Nintendo 64) animation files"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "niff2 " NIFF2_VERSION);
  int exit_code = 0;
  register_info_command(app, exit_code);
  register_validate_command(app, exit_code);
  register_dump_command(app, exit_code);
  register_roundtrip_command(app, exit_code);
  register_make_sample_command(app, exit_code);
  register_sample_command(app, exit_code);
  register_compile_command(app, exit_code);
  register_make_biped_command(app, exit_code);
  register_demo_command(app, exit_code);
  register_bench_command(app, exit_code);
  register_import_gltf_command(app, exit_code);
  register_plot_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // A word that names no subcommand is left over, and CLI11 would only say that one is needed.
    const std::vector<std::string> extra = app.remaining();
    if (app.get_subcommands().empty() && !extra.empty() && !extra.front().starts_with('-')) {
      std::cerr << "error usage: unknown subcommand \"" << extra.front()
                << "\" (niff2 --help lists them)\n";
      return 2;
    }
    // --help and --version are "success" parse errors; every real usage error exits 2.
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 2;
  }
  return exit_code;
}
