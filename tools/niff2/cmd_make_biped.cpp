// `niff2 make-biped OUT`: write the bundled character, the walking biped of testlib/biped.hpp
// (data/biped.niff is this command's output; tests/content/biped_test.cpp checks they stay equal).

#include <iostream>
#include <memory>
#include <string>

#include "biped.hpp"
#include "commands.hpp"
#include "load.hpp"
#include "niff2/io.hpp"

namespace {

void run_make_biped(const std::string& out, int& exit_code) {
  const niff2::File file = niff2::content::make_biped();
  const auto bytes = niff2::write_file(file);
  if (!niff2::cli::write_bytes(out, bytes)) {
    std::cerr << "error unwritable " << out << ":0x0 : cannot write the file\n";
    exit_code = 2;
    return;
  }
  std::cout << "wrote " << out << " (" << bytes.size() << " bytes, " << niff2::count(file.objs())
            << " Objs, " << niff2::count(file.chain_roots()) << " ChainRoots, "
            << niff2::count(file.joints()) << " Joints, " << niff2::count(file.effectors())
            << " Effectors, " << niff2::count(file.anims()) << " AnimGroups; a "
            << niff2::content::kBipedCycleFrames << "-frame walk cycle at "
            << niff2::content::kBipedFrameRate << " frames per second)\n";
  exit_code = 0;
}

}  // namespace

void register_make_biped_command(CLI::App& app, int& exit_code) {
  auto* cmd =
      app.add_subcommand("make-biped", "Write the bundled walking biped (data/biped.niff) to OUT");
  auto out = std::make_shared<std::string>();
  cmd->add_option("OUT", *out, "output file")->required();
  cmd->callback([=, &exit_code] { run_make_biped(*out, exit_code); });
}
