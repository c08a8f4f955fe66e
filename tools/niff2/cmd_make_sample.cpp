// `niff2 make-sample OUT`: write the project's own generated NIFF2 sample (testlib/generate.hpp:
// a small Obj hierarchy with HERMITE Translation, RotateX/Y/Z and UniqueScale channels and an
// OrientationConstraint), so the main job has a file to work on without any external data.

#include <iostream>

#include "commands.hpp"
#include "generate.hpp"
#include "load.hpp"
#include "options.hpp"
#include "samples.hpp"

namespace {

void run_make_sample(const std::string& out, std::size_t objs, std::size_t keys, int& exit_code) {
  const auto bytes = niff2::write_file(niff2::testlib::make_demo_file(objs, keys));
  if (!niff2::testlib::write_bytes(out, bytes)) {
    std::cerr << "error unwritable " << out << ":0x0 : cannot write the file\n";
    exit_code = 2;
    return;
  }
  std::cout << "wrote " << out << " (" << bytes.size() << " bytes, " << objs << " Objs, " << keys
            << " keys per channel)\n";
  exit_code = 0;
}

}  // namespace

void register_make_sample_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("make-sample", "Write the project's generated NIFF2 sample");
  auto out = std::make_shared<std::string>();
  auto objs = std::make_shared<std::size_t>(8);
  auto keys = std::make_shared<std::size_t>(9);
  cmd->add_option("OUT", *out, "output file")->required();
  niff2::cli::add_count_option(*cmd, "--objs", *objs, "number of Objs (at least 1)", {1, 100000});
  niff2::cli::add_count_option(*cmd, "--keys", *keys, "keys per channel (at least 1)", {1, 100000});
  cmd->callback([=, &exit_code] { run_make_sample(*out, *objs, *keys, exit_code); });
}
