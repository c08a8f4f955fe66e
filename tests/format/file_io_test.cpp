// read_bytes / read_file from a path (engine/format/file_io.cpp): every unreadable input is an
// error value, and the size limit holds before the bytes are read, for regular files (by their
// size) and for pipes and devices (by a read that stops one byte past the limit).

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "generate.hpp"
#include "niff2/io.hpp"

namespace {

namespace fs = std::filesystem;
namespace read_error = niff2::read_error;

class FormatFileIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("niff2_file_io_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_ / "locked.nif", fs::perms::owner_all, ec);
    fs::remove_all(dir_, ec);
  }
  fs::path write(const std::string& name, const std::vector<std::uint8_t>& bytes) {
    const fs::path p = dir_ / name;
    std::ofstream out(p, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    return p;
  }
  // A FIFO fed by a thread with `bytes` (joined by the caller through the returned thread).
  std::thread feed_fifo(const fs::path& p, std::vector<std::uint8_t> bytes) {
    EXPECT_EQ(::mkfifo(p.c_str(), 0600), 0);
    return std::thread([p, bytes = std::move(bytes)] {
      std::ofstream out(p, std::ios::binary);  // blocks until the reader opens the FIFO
      out.write(reinterpret_cast<const char*>(bytes.data()),
                static_cast<std::streamsize>(bytes.size()));
    });
  }
  fs::path dir_;
};

std::vector<std::uint8_t> pattern(std::size_t n) {
  std::vector<std::uint8_t> bytes(n);
  for (std::size_t i = 0; i < n; ++i) bytes[i] = static_cast<std::uint8_t>(i * 7 + i / 251);
  return bytes;
}

TEST_F(FormatFileIo, RegularFileReadsLikeTheBytes) {
  const auto bytes = niff2::write_file(niff2::content::make_demo_file());
  const fs::path p = write("demo.niff", bytes);
  const auto read = niff2::read_bytes(p);
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(*read, bytes);
  const auto file = niff2::read_file(p);
  ASSERT_TRUE(file) << file.error().message;
  EXPECT_EQ(niff2::write_file(*file), bytes);
  // A reader error inside the file is the same as from the bytes: code, offset and path.
  const std::vector<std::uint8_t> cut_bytes(bytes.begin(), bytes.begin() + 100);
  const auto from_path = niff2::read_file(write("cut.niff", cut_bytes));
  const auto from_bytes = niff2::read_file(cut_bytes);
  ASSERT_FALSE(from_path);
  ASSERT_FALSE(from_bytes);
  EXPECT_EQ(from_path.error().code, from_bytes.error().code);
  EXPECT_EQ(from_path.error().offset, from_bytes.error().offset);
  EXPECT_EQ(from_path.error().path, from_bytes.error().path);
  EXPECT_EQ(from_path.error().message, from_bytes.error().message);
}

TEST_F(FormatFileIo, EmptyFileIsReadAsNoBytes) {
  const auto read = niff2::read_bytes(write("empty.nif", {}));
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_TRUE(read->empty());
}

TEST_F(FormatFileIo, MissingFileIsUnreadable) {
  const auto r = niff2::read_file(dir_ / "nope.nif");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, read_error::kUnreadable);
  EXPECT_EQ(r.error().code, "unreadable");
  EXPECT_EQ(r.error().offset, 0u);
  EXPECT_EQ(r.error().path, "");
  EXPECT_EQ(r.error().message, "cannot open the file: No such file or directory");
}

TEST_F(FormatFileIo, DirectoryIsUnreadable) {
  const auto r = niff2::read_file(dir_);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, read_error::kUnreadable);
  EXPECT_EQ(r.error().message, "cannot read the file: Is a directory");
}

bool read_is_permission_denied(const fs::path& p) {
  const auto r = niff2::read_bytes(p);
  return !r && r.error().code == read_error::kUnreadable &&
         r.error().message == "cannot open the file: Permission denied";
}

// Whether a child of this process can become nobody (65534): root with CAP_SETUID and CAP_SETGID.
bool can_drop_to_nobody() {
  const pid_t pid = ::fork();
  if (pid < 0) return false;
  if (pid == 0) std::_Exit(::setgid(65534) == 0 && ::setuid(65534) == 0 ? 0 : 1);
  int status = 0;
  return ::waitpid(pid, &status, 0) == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

TEST_F(FormatFileIo, PermissionDeniedIsUnreadable) {
  const fs::path p = write("locked.nif", pattern(64));
  fs::permissions(p, fs::perms::none);
  if (::geteuid() != 0) {
    EXPECT_TRUE(read_is_permission_denied(p)) << niff2::read_bytes(p).error().message;
    return;
  }
  // Root reads a file without read permission (and CI runs as root): the read runs in a forked
  // child that drops to nobody (65534) first. Exit 2: it could not; 1: the read did not fail so.
  if (!can_drop_to_nobody()) GTEST_SKIP() << "root, but cannot become nobody (no CAP_SETUID)";
  // "fast" (fork only): a re-executed child would make a directory of its own and leave it.
  GTEST_FLAG_SET(death_test_style, "fast");
  EXPECT_EXIT(
      {
        if (::setgid(65534) != 0 || ::setuid(65534) != 0) std::_Exit(2);
        std::_Exit(read_is_permission_denied(p) ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST_F(FormatFileIo, RegularFileAtTheLimitIsReadOneByteOverIsNot) {
  const niff2::ReadOptions options{.max_input_bytes = 1000};
  const auto at = niff2::read_bytes(write("at.bin", pattern(1000)), options);
  ASSERT_TRUE(at) << at.error().message;
  EXPECT_EQ(*at, pattern(1000));
  const auto over = niff2::read_bytes(write("over.bin", pattern(1001)), options);
  ASSERT_FALSE(over);
  EXPECT_EQ(over.error().code, read_error::kTooLarge);
  EXPECT_EQ(over.error().message, "the file is 1001 bytes, more than the limit of 1000");
}

// 64 GiB of holes: refused from its size, without reading (the default limit is 1 GiB).
TEST_F(FormatFileIo, SparseFileOverTheLimitIsRefusedBeforeReading) {
  const fs::path p = write("sparse.nif", {});
  fs::resize_file(p, std::uintmax_t{64} << 30);
  const auto start = std::chrono::steady_clock::now();
  const auto r = niff2::read_file(p);
  const auto took = std::chrono::steady_clock::now() - start;
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, read_error::kTooLarge);
  EXPECT_EQ(r.error().message, "the file is 68719476736 bytes, more than the limit of 1073741824");
  EXPECT_LT(took, std::chrono::seconds(5));  // reading 64 GiB would take minutes
}

TEST_F(FormatFileIo, EndlessDeviceStopsOneBytePastTheLimit) {
  const auto r = niff2::read_bytes("/dev/zero", {.max_input_bytes = 3 << 20});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, read_error::kTooLarge);
  EXPECT_EQ(r.error().message, "the input goes on past the limit of 3145728 bytes");
}

// A pipe has no size: its bytes arrive in several reads and blocks, and are joined in order.
TEST_F(FormatFileIo, FifoIsReadWhole) {
  const auto bytes = pattern((5 << 20) / 2);  // 2.5 MiB: three 1 MiB blocks
  std::thread writer = feed_fifo(dir_ / "pipe", bytes);
  const auto r = niff2::read_bytes(dir_ / "pipe", {.max_input_bytes = 3 << 20});
  writer.join();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(*r, bytes);
}

TEST_F(FormatFileIo, FifoOverTheLimitIsTooLarge) {
  std::thread writer = feed_fifo(dir_ / "pipe", pattern(4097));
  const auto r = niff2::read_bytes(dir_ / "pipe", {.max_input_bytes = 4096});
  writer.join();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, read_error::kTooLarge);
}

}  // namespace
