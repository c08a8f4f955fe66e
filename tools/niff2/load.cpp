#include "load.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "biped.hpp"
#include "niff2/diagnostic.hpp"
#include "samples.hpp"

namespace niff2::cli {

std::string hex(std::size_t offset) {
  return hex_offset(offset);
}

std::optional<LoadedFile> load(const std::string& path) {
  auto bytes = testlib::read_bytes(path);
  if (!bytes) {
    std::cerr << "error unreadable " << path << ":0x0 : cannot open the file\n";
    return std::nullopt;
  }
  auto result = read_file(*bytes);
  if (!result) {
    const ReadError& e = result.error();
    std::cerr << "error " << e.code << ' ' << path << ':' << hex(e.offset) << ' ' << e.path << ": "
              << e.message << '\n';
    return std::nullopt;
  }
  return LoadedFile{path, std::move(*bytes), std::move(*result)};
}

namespace {

namespace fs = std::filesystem;

// The bundled biped: next to the executable, in its install prefix, in the source tree above a
// build tree, or where the build put it (NIFF2_BIPED_NIFF, tools/niff2/CMakeLists.txt).
std::optional<fs::path> find_bundled() {
  std::vector<fs::path> candidates;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path dir = exe.parent_path();
    candidates.push_back(dir / "biped.niff");
    candidates.push_back(dir / "../share/niff2/biped.niff");    // an installed tool
    candidates.push_back(dir / "../../../data/biped.niff");     // build/tools/niff2/niff2
    candidates.push_back(dir / "../../../../data/biped.niff");  // build/<tree>/tools/niff2/niff2
    candidates.push_back(dir / "../../data/biped.niff");
  }
#ifdef NIFF2_BIPED_NIFF
  candidates.emplace_back(NIFF2_BIPED_NIFF);
#endif
  for (const fs::path& p : candidates)
    if (fs::is_regular_file(p, ec)) return p.lexically_normal();
  return std::nullopt;
}

}  // namespace

std::optional<std::vector<LoadedFile>> load_files_or_biped(const std::vector<std::string>& files,
                                                           std::string& note) {
  std::vector<LoadedFile> loaded;
  if (!files.empty()) {
    for (const std::string& path : files) {
      auto f = load(path);
      if (!f) return std::nullopt;
      loaded.push_back(std::move(*f));
    }
    return loaded;
  }
  if (auto p = find_bundled()) {
    auto f = load(p->string());
    if (!f) return std::nullopt;
    loaded.push_back(std::move(*f));
    note = "the bundled biped";
  } else {
    LoadedFile f;
    f.path = "biped.niff";
    f.file = testlib::make_biped();
    loaded.push_back(std::move(f));
    note = "the bundled biped, generated in memory (data/biped.niff not found)";
  }
  return loaded;
}

}  // namespace niff2::cli
