// Loading and saving files for the subcommands, with the error form of CLI.md.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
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

// Read and decode a file (niff2::read_file: the size is checked before reading); on failure
// print `error <code> <file>:<0xoffset> <path>: <message>` to stderr and return nullopt.
std::optional<LoadedFile> load(const std::string& path);
// Every path loaded, in order, or nullopt after the first that cannot be (load() printed why).
std::optional<std::vector<LoadedFile>> load_all(std::span<const std::string> paths);

// Write the bytes; false when the file cannot be written or closed.
bool write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes);

// The files named, each loaded as above; or, when none is named, the bundled biped
// (data/biped.niff next to the tool, in the install prefix or the source tree; generated in
// memory when not found). `note` says which for the bundled one. nullopt: an error was printed.
std::optional<std::vector<LoadedFile>> load_files_or_biped(const std::vector<std::string>& files,
                                                           std::string& note);

std::string hex(std::size_t offset);  // "0x1a2c"

}  // namespace niff2::cli
