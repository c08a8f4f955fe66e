// Replays fuzz inputs without libFuzzer, so every build tree (g++ included) runs the corpus as a
// ctest. Arguments are files and directories; every regular file directly inside a directory is
// an input (sorted by name, not recursive). Each input goes through LLVMFuzzerTestOneInput from
// an exact-size heap copy, so ASan trees catch reads past the end as libFuzzer would.
//
// Exit status: 0 when every input ran; 1 when an argument is missing or unreadable, or a directory
// holds no input (a CI run that replays nothing must be red); 2 without arguments. A crash in
// the target aborts the process, as under libFuzzer.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "niff2/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
// A target may define this to print what it counted over the replay (how many inputs reached
// which check); a weak reference, so the other targets need not.
extern "C" void niff2_fuzz_replay_summary() __attribute__((weak));

namespace {

namespace fs = std::filesystem;

bool replay(const fs::path& path) {
  const auto bytes = niff2::read_bytes(path);
  if (!bytes) {
    std::fprintf(stderr, "replay: cannot read %s: %s\n", path.c_str(),
                 bytes.error().message.c_str());
    return false;
  }
  const auto copy = std::make_unique<std::uint8_t[]>(std::max<std::size_t>(bytes->size(), 1));
  std::copy(bytes->begin(), bytes->end(), copy.get());
  LLVMFuzzerTestOneInput(copy.get(), bytes->size());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s <file or directory>...\n", argv[0]);
    return 2;
  }
  std::size_t ran = 0;
  bool ok = true;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg(argv[i]);
    std::error_code ec;
    if (fs::is_directory(arg, ec)) {
      std::vector<fs::path> files;
      for (const auto& entry : fs::directory_iterator(arg, ec))
        if (entry.is_regular_file(ec)) files.push_back(entry.path());
      if (ec) {
        std::fprintf(stderr, "replay: cannot list %s: %s\n", arg.c_str(), ec.message().c_str());
        ok = false;
      }
      if (files.empty()) {
        std::fprintf(stderr, "replay: no inputs in directory %s\n", arg.c_str());
        ok = false;
      }
      std::sort(files.begin(), files.end());
      for (const auto& f : files) {
        if (replay(f)) {
          ++ran;
        } else {
          ok = false;
        }
      }
    } else if (fs::is_regular_file(arg, ec)) {
      if (replay(arg)) {
        ++ran;
      } else {
        ok = false;
      }
    } else {
      std::fprintf(stderr, "replay: no such file or directory: %s\n", arg.c_str());
      ok = false;
    }
  }
  std::printf("replayed %zu input%s\n", ran, ran == 1 ? "" : "s");
  if (niff2_fuzz_replay_summary) niff2_fuzz_replay_summary();
  return ok ? 0 : 1;
}
