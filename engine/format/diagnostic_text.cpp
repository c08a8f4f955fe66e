// The text form of a Diagnostic (include/niff2/diagnostic.hpp).

#include <cstdio>

#include "niff2/diagnostic.hpp"

namespace niff2 {

std::string_view severity_name(Diagnostic::Severity severity) {
  switch (severity) {
    case Diagnostic::Severity::kError:
      return "error";
    case Diagnostic::Severity::kWarning:
      return "warning";
    case Diagnostic::Severity::kInfo:
      return "info";
  }
  return "error";
}

std::string hex_word(std::uint32_t word) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", static_cast<unsigned>(word));
  return buf;
}

std::string hex_offset(std::size_t offset) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%zx", offset);
  return buf;
}

std::size_t field_offset(std::size_t block, std::size_t delta) {
  return block == 0 ? 0 : block + delta;
}

std::string to_text(const Diagnostic& d, std::string_view file_name) {
  std::string s(severity_name(d.severity));
  s += ' ';
  s += d.code;
  s += ' ';
  s += file_name;
  s += ':';
  s += hex_offset(d.offset);
  s += ' ';
  s += d.path;
  s += ": ";
  s += d.message;
  return s;
}

std::string to_text(const Diagnostic& d) {
  std::string s(severity_name(d.severity));
  s += ' ';
  s += d.code;
  s += ' ';
  s += d.path.empty() ? std::string("-") : d.path;
  s += ": ";
  s += d.message;
  return s;
}

}  // namespace niff2
