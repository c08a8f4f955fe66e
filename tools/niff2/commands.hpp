// The subcommands of the `niff2` tool (shared/spec/CLI.md). Each registers itself on the app
// and writes its exit code (0 ok, 1 invalid input or failed comparison, 2 unreadable input or
// usage error) into exit_code when it runs.
#pragma once

#include <CLI/CLI.hpp>

void register_info_command(CLI::App& app, int& exit_code);
void register_dump_command(CLI::App& app, int& exit_code);
void register_roundtrip_command(CLI::App& app, int& exit_code);
void register_make_sample_command(CLI::App& app, int& exit_code);
void register_validate_command(CLI::App& app, int& exit_code);
void register_sample_command(CLI::App& app, int& exit_code);
void register_import_gltf_command(CLI::App& app, int& exit_code);
void register_plot_command(CLI::App& app, int& exit_code);
void register_make_biped_command(CLI::App& app, int& exit_code);
void register_demo_command(CLI::App& app, int& exit_code);
void register_bench_command(CLI::App& app, int& exit_code);
void register_compile_command(CLI::App& app, int& exit_code);
