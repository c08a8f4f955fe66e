// `niff2 make-sample OUT`: write the project's own generated NIFF2 sample (testlib/generate.hpp:
// a small Obj hierarchy with HERMITE Translation, RotateX/Y/Z and UniqueScale channels and an
// OrientationConstraint), so the main job has a file to work on without any external data.

#include <algorithm>
#include <cstdint>
#include <iostream>
#include <string>

#include "commands.hpp"
#include "generate.hpp"
#include "load.hpp"
#include "niff2/io.hpp"
#include "options.hpp"

namespace {

// The sample's size grows by the same number of bytes with each key per channel (every key
// record of a channel has one size), so two small files give the size for any key count exactly.
struct SizeLine {
  std::size_t one_key = 0, per_key = 0;
  double bytes(std::size_t keys) const {
    return static_cast<double>(one_key) +
           static_cast<double>(per_key) * (static_cast<double>(keys) - 1);
  }
};

SizeLine sample_size_line(std::size_t objs) {
  const std::size_t one = niff2::write_file(niff2::content::make_demo_file(objs, 1)).size();
  const std::size_t two = niff2::write_file(niff2::content::make_demo_file(objs, 2)).size();
  return {one, two - one};
}

std::string plural(std::size_t n, const char* noun) {
  return std::to_string(n) + ' ' + noun + (n == 1 ? "" : "s");
}

void run_make_sample(const std::string& out, std::size_t objs, std::size_t keys, int& exit_code) {
  // Refuse before building what niff2 could not read back (and what may not fit in memory).
  const std::size_t limit = niff2::ReadOptions{}.max_input_bytes;
  const SizeLine size = sample_size_line(objs);
  if (size.bytes(keys) > static_cast<double>(limit)) {
    const std::size_t most_keys =
        size.one_key > limit ? 0
                             : (limit - size.one_key) / std::max<std::size_t>(size.per_key, 1) + 1;
    std::cerr << "error usage: " << plural(objs, "Obj") << " with " << plural(keys, "key")
              << " per channel would write " << static_cast<std::uint64_t>(size.bytes(keys))
              << " bytes, over the " << limit << " bytes niff2 reads; at most " << most_keys
              << " keys with " << plural(objs, "Obj") << '\n';
    exit_code = 2;
    return;
  }
  const auto bytes = niff2::write_file(niff2::content::make_demo_file(objs, keys));
  if (!niff2::cli::write_bytes(out, bytes)) {
    std::cerr << "error unwritable " << out << ":0x0 : cannot write the file\n";
    exit_code = 2;
    return;
  }
  std::cout << "wrote " << out << " (" << bytes.size() << " bytes, " << plural(objs, "Obj") << ", "
            << plural(keys, "key") << " per channel)\n";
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
