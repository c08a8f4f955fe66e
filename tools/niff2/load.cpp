#include "load.hpp"

#include <cstdio>
#include <iostream>

#include "samples.hpp"

namespace niff2::cli {

std::string hex(std::size_t offset) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%zx", offset);
  return buf;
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
    std::cerr << "error " << read_error_code_name(e.code) << ' ' << path << ':' << hex(e.offset)
              << ' ' << e.path << ": " << e.message << '\n';
    return std::nullopt;
  }
  return LoadedFile{path, std::move(*bytes), std::move(*result)};
}

}  // namespace niff2::cli
