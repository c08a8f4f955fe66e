#include "samples.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>

namespace niff2::testlib {

bool write_bytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  return static_cast<bool>(out);
}

std::optional<std::filesystem::path> shared_dir() {
  std::error_code ec;
  if (const char* env = std::getenv("NIFF2_SHARED_DIR"); env && *env) {
    if (std::filesystem::is_directory(env, ec)) return std::filesystem::path(env);
  }
#ifdef NIFF2_SHARED_DIR
  if (std::filesystem::is_directory(NIFF2_SHARED_DIR, ec)) {
    return std::filesystem::path(NIFF2_SHARED_DIR);
  }
#endif
  return std::nullopt;
}

std::vector<std::filesystem::path> shared_files(const std::string& sub) {
  std::vector<std::filesystem::path> files;
  const auto dir = shared_dir();
  if (!dir) return files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(*dir / sub, ec)) {
    const auto ext = entry.path().extension();
    if (entry.is_regular_file() && (ext == ".nif" || ext == ".niff")) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace niff2::testlib
