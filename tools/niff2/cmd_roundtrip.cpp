// `niff2 roundtrip IN OUT`: read and write again; OUT equals IN for every file the reader accepts.

#include <iostream>

#include "commands.hpp"
#include "load.hpp"

namespace {

void run_roundtrip(const std::string& in, const std::string& out, int& exit_code) {
  auto loaded = niff2::cli::load(in);
  if (!loaded) {
    exit_code = 2;
    return;
  }
  const auto bytes = niff2::write_file(loaded->file);
  if (!niff2::cli::write_bytes(out, bytes)) {
    std::cerr << "error unwritable " << out << ":0x0 : cannot write the file\n";
    exit_code = 2;
    return;
  }
  if (bytes != loaded->bytes) {
    // A reader/writer bug, never expected: say where the first difference is.
    std::size_t i = 0;
    while (i < bytes.size() && i < loaded->bytes.size() && bytes[i] == loaded->bytes[i]) ++i;
    std::cerr << "error roundtrip-differs " << in << ':' << niff2::cli::hex(i)
              << " : the written file differs from the input\n";
    exit_code = 1;
    return;
  }
  exit_code = 0;
}

}  // namespace

void register_roundtrip_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("roundtrip", "Read IN and write it to OUT (byte-identical)");
  auto in = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("IN", *in, "input NIFF file")->required();
  cmd->add_option("OUT", *out, "output file")->required();
  cmd->callback([in, out, &exit_code] { run_roundtrip(*in, *out, exit_code); });
}
