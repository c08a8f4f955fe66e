// Finding and loading files for tests, benchmarks and tools.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace niff2::testlib {

// Writes the whole file; false when it cannot be written. (Reading: niff2::read_bytes, io.hpp.)
bool write_bytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes);

// ../shared next to the project (or $NIFF2_SHARED_DIR); nullopt when the folder is absent.
std::optional<std::filesystem::path> shared_dir();
// Every file in shared/<sub> (e.g. "samples", "thirdparty/blend2niff") whose name ends in
// .nif or .niff, sorted by name; empty when the folder is absent.
std::vector<std::filesystem::path> shared_files(const std::string& sub);

}  // namespace niff2::testlib
