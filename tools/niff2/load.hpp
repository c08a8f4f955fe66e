// Loading files for the subcommands, with the error form of CLI.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "niff2/file.hpp"
#include "niff2/io.hpp"

namespace niff2::cli {

struct LoadedFile {
  std::string path;
  std::vector<std::uint8_t> bytes;
  File file;
};

// Read and decode a file; on failure print `error <code> <file>:<0xoffset> <path>: <message>`
// to stderr and return nullopt.
std::optional<LoadedFile> load(const std::string& path);

std::string hex(std::size_t offset);  // "0x1a2c"

}  // namespace niff2::cli
