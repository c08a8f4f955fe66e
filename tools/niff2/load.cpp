#include "load.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "biped.hpp"
#include "niff2/diagnostic.hpp"

namespace niff2::cli {

std::string hex(std::size_t offset) {
  return hex_offset(offset);
}

std::optional<LoadedFile> load(const std::string& path) {
  auto bytes = read_bytes(path);
  Result<File> result =
      bytes ? read_file(std::span<const std::uint8_t>(*bytes)) : Result<File>(bytes.error());
  if (!result) {
    const ReadError& e = result.error();
    std::cerr << "error " << e.code << ' ' << path << ':' << hex(e.offset) << ' ' << e.path << ": "
              << e.message << '\n';
    return std::nullopt;
  }
  return LoadedFile{path, std::move(*bytes), std::move(*result)};
}

bool write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  out.close();
  return static_cast<bool>(out);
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

std::optional<std::vector<LoadedFile>> load_all(std::span<const std::string> paths) {
  std::vector<LoadedFile> loaded;
  loaded.reserve(paths.size());
  for (const std::string& path : paths) {
    auto f = load(path);
    if (!f) return std::nullopt;
    loaded.push_back(std::move(*f));
  }
  return loaded;
}

std::optional<std::vector<LoadedFile>> load_files_or_biped(const std::vector<std::string>& files,
                                                           std::string& note) {
  if (!files.empty()) return load_all(files);
  std::vector<LoadedFile> loaded;
  if (auto p = find_bundled()) {
    auto f = load(p->string());
    if (!f) return std::nullopt;
    loaded.push_back(std::move(*f));
    note = "the bundled biped";
  } else {
    LoadedFile f;
    f.path = "biped.niff";
    f.file = content::make_biped();
    loaded.push_back(std::move(f));
    note = "the bundled biped, generated in memory (data/biped.niff not found)";
  }
  return loaded;
}

}  // namespace niff2::cli
