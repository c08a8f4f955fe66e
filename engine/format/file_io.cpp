// Reading a file from disk with the size limit checked before its bytes are (include/niff2/io.hpp).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "niff2/io.hpp"

namespace niff2 {
namespace {

// Every error of a file as a whole: offset 0, no path inside the file.
ReadError file_error(std::string_view code, std::string message) {
  ReadError e;
  e.severity = Diagnostic::Severity::kError;
  e.code = std::string(code);
  e.message = std::move(message);
  return e;
}

ReadError unreadable(const char* what, int error_number) {
  return file_error(read_error::kUnreadable,
                    std::string(what) + ": " + std::strerror(error_number));
}

ReadError too_large(std::uintmax_t size, std::size_t limit) {
  return file_error(read_error::kTooLarge, "the file is " + std::to_string(size) +
                                               " bytes, more than the limit of " +
                                               std::to_string(limit));
}

ReadError stream_too_large(std::size_t limit) {
  return file_error(read_error::kTooLarge,
                    "the input goes on past the limit of " + std::to_string(limit) + " bytes");
}

class OpenFile {
 public:
  explicit OpenFile(const std::filesystem::path& path)
      : fd_(::open(path.c_str(), O_RDONLY | O_CLOEXEC)) {}
  ~OpenFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  OpenFile(const OpenFile&) = delete;
  OpenFile& operator=(const OpenFile&) = delete;
  int fd() const { return fd_; }

 private:
  int fd_;
};

constexpr std::size_t kStreamBlock = std::size_t{1} << 20;

}  // namespace

Result<std::vector<std::uint8_t>> read_bytes(const std::filesystem::path& path,
                                             const ReadOptions& options) {
  const std::size_t limit = options.max_input_bytes;
  const OpenFile file(path);
  if (file.fd() < 0) return unreadable("cannot open the file", errno);
  struct stat status {};
  if (::fstat(file.fd(), &status) != 0) return unreadable("cannot read the file", errno);
  if (S_ISDIR(status.st_mode)) return unreadable("cannot read the file", EISDIR);

  // A regular file says its size: refuse it before reading a byte. The first block then holds
  // the whole file and one byte more, so that a file growing meanwhile is still caught.
  std::size_t block = kStreamBlock;
  if (S_ISREG(status.st_mode)) {
    const auto size = static_cast<std::uintmax_t>(status.st_size);
    if (size > limit) return too_large(size, limit);
    block = static_cast<std::size_t>(size) + 1;
  }
  // Blocks, joined at the end: a stream over the limit never holds more than the limit + 1 byte.
  std::vector<std::vector<std::uint8_t>> blocks;
  std::size_t total = 0;
  for (;;) {
    if (total > limit) return stream_too_large(limit);
    if (blocks.empty() || blocks.back().size() == blocks.back().capacity()) {
      blocks.emplace_back();
      blocks.back().reserve(std::min(block, limit + 1 - total));
      block = kStreamBlock;
    }
    std::vector<std::uint8_t>& last = blocks.back();
    const std::size_t used = last.size();
    const std::size_t room = std::min(last.capacity() - used, limit + 1 - total);
    last.resize(used + room);
    const ssize_t got = ::read(file.fd(), last.data() + used, room);
    if (got < 0) {
      last.resize(used);
      if (errno == EINTR) continue;
      return unreadable("cannot read the file", errno);
    }
    last.resize(used + static_cast<std::size_t>(got));
    total += static_cast<std::size_t>(got);
    if (got == 0) break;
  }
  if (blocks.size() == 1) return std::move(blocks.front());
  std::vector<std::uint8_t> bytes;
  bytes.reserve(total);
  for (const auto& b : blocks) bytes.insert(bytes.end(), b.begin(), b.end());
  return bytes;
}

Result<File> read_file(const std::filesystem::path& path, const ReadOptions& options) {
  auto bytes = read_bytes(path, options);
  if (!bytes) return bytes.error();
  return read_file(std::span<const std::uint8_t>(*bytes), options);
}

}  // namespace niff2
