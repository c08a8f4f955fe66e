// Writes a seed corpus for fuzz_read_roundtrip:
//
//   niff2_gen_corpus <out_dir> [count=20] [first_seed=1]
//
// Valid files from testlib/generate.hpp (minimal NIFF2 and NIFF1, two demo scenes, `count`
// random files for seeds first_seed, first_seed+1, ...) and malformed variants of the demo file
// that each stop the reader at a different check: truncations, bad and huge size words, huge
// counts in a file whose file_size is right (so the reader gets as far as the count).

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "generate.hpp"
#include "niff2/io.hpp"
#include "samples.hpp"

namespace {

namespace fs = std::filesystem;
using niff2::u32;
using Bytes = std::vector<std::uint8_t>;

Bytes patched(Bytes b, std::size_t at, u32 v) {
  niff2::testlib::store_be32(b, at, v);
  return b;
}

// The first n bytes, with file_size saying n (so the reader walks into the cut).
Bytes cut(const Bytes& b, std::size_t n) {
  Bytes c(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));
  niff2::testlib::store_be32(c, 4, static_cast<u32>(n));
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 4) {
    std::fprintf(stderr, "usage: %s <out_dir> [count=20] [first_seed=1]\n", argv[0]);
    return 2;
  }
  const fs::path dir(argv[1]);
  const unsigned long count = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 20;
  const std::uint64_t first_seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1;
  std::error_code ec;
  fs::create_directories(dir, ec);

  std::size_t written = 0, total = 0;
  bool ok = true;
  auto emit = [&](const std::string& name, const Bytes& bytes) {
    if (!niff2::testlib::write_bytes(dir / name, bytes)) {
      std::fprintf(stderr, "gen_corpus: cannot write %s\n", (dir / name).c_str());
      ok = false;
      return;
    }
    ++written;
    total += bytes.size();
  };

  using namespace niff2::testlib;
  emit("minimal_niff2.niff", niff2::write_file(make_minimal_niff2()));
  emit("minimal_niff1.nif", niff2::write_file(make_minimal_niff1()));
  emit("demo_1obj_1key.niff", niff2::write_file(make_demo_file(1, 1)));
  const Bytes demo = niff2::write_file(make_demo_file());
  emit("demo.niff", demo);
  for (unsigned long i = 0; i < count; ++i) {
    const std::uint64_t seed = first_seed + i;
    emit("random_" + std::to_string(seed) + ".niff", niff2::write_file(make_random_file(seed)));
  }

  // Locate the structures of the demo file through the reader's offsets.
  const auto model = niff2::read_file(demo);
  if (!model) {
    std::fprintf(stderr, "gen_corpus: the demo file does not read: %s\n",
                 model.error().message.c_str());
    return 1;
  }
  const niff2::File& f = *model;
  const std::size_t obj_list = f.objs()->frame.offset;
  const std::size_t obj0 = f.objs()->elements[0].offset;
  const std::size_t anim_list = f.anims()->frame.offset;
  const std::size_t group0 = f.anims()->elements[0].offset;
  const std::size_t channels0 = f.anims()->elements[0].channels->offset;
  const std::size_t name_list = f.names()->frame.offset;

  emit("bad_truncated_in_header.niff", cut(demo, 60));
  emit("bad_truncated_in_anim_group.niff", cut(demo, group0 + 100));
  emit("bad_truncated_file_size_kept.niff", Bytes(demo.begin(), demo.end() - 4));
  emit("bad_not_niff_header_tag.niff", patched(demo, 8, 1));
  emit("bad_header_size_99.niff", patched(demo, 12, 99));
  emit("bad_obj_list_size_unaligned.niff", patched(demo, obj_list + 8, 26));
  emit("bad_obj_list_size_huge.niff", patched(demo, obj_list + 8, 0x7ffffffc));
  emit("bad_obj_list_count_huge.niff", patched(demo, obj_list + 12, 0x40000000));
  emit("bad_obj_child_num_huge.niff", patched(demo, obj0 + 0x38, 0xffffffff));
  emit("bad_anim_element_size_unaligned.niff", patched(demo, anim_list + 24, 0x102));
  emit("bad_anim_num_huge.niff", patched(demo, group0 + 0x1c, 0xffffffff));
  emit("bad_rotate_x_num_huge.niff", patched(demo, channels0 + 8, 0xffffffff));
  emit("bad_name_size_huge.niff", patched(demo, name_list + 24, 0x7ffffffc));
  // Accepted quirk: a 196-byte anim_group_header_size word (SEMANTICS §8.25).
  emit("quirk_anim_group_header_196.niff", patched(demo, group0 + 8, 196));

  std::printf("wrote %zu files, %zu bytes, to %s\n", written, total, dir.c_str());
  return ok ? 0 : 1;
}
