// Compiled-clip files (engine/compile/clip_file.cpp; niff2/engine.hpp save_compiled,
// load_compiled): the bytes round-trip, a loaded clip evaluates bit for bit like the compiled one
// on every ISA (Evaluator and Crowd, every record form), and corrupt files (every truncation,
// bit flips, targeted field changes with the checksum made good again) are errors with the
// expected code, never a crash.
#include <gtest/gtest.h>
#include <unistd.h>
#include <xxhash.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "compile/clip_data.hpp"
#include "compile/clip_file.hpp"
#include "crowd_rigs.hpp"
#include "crowd_test_util.hpp"
#include "engine_test_util.hpp"
#include "generate.hpp"
#include "niff2/engine.hpp"

namespace niff2 {
namespace {

using Bytes = std::vector<std::uint8_t>;
using compiler::ClipAccess;

Bytes save(const std::shared_ptr<const CompiledClip>& clip) {
  return save_compiled(*clip);
}
std::shared_ptr<const CompiledClip> load_ok(const Bytes& bytes) {
  auto r = load_compiled(std::span<const std::uint8_t>(bytes));
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : to_text(r.error(), "clip"));
  return r.ok() ? *r : nullptr;
}

// The round trip and the matrices of one scene's clip in one record form on every ISA.
void expect_same_clip(const Scene& scene, const std::string& what, RecordForm form) {
  const auto frames = engine_test::probe_frames(scene);
  {
    const std::string name = what + engine_test::form_suffix(form);
    const auto clip = compile(scene, CompileOptions{form});
    const Bytes bytes = save(clip);
    const auto loaded = load_ok(bytes);
    ASSERT_TRUE(loaded) << name;
    EXPECT_EQ(save(loaded), bytes) << name << ": save → load → save changed the bytes";
    EXPECT_EQ(loaded->node_count(), clip->node_count()) << name;
    ASSERT_EQ(loaded->file_count(), clip->file_count()) << name;
    for (std::size_t f = 0; f < clip->file_count(); ++f)
      EXPECT_EQ(loaded->range(f), clip->range(f)) << name;
    EXPECT_EQ(loaded->stats().segment_bytes, clip->stats().segment_bytes) << name;
    EXPECT_EQ(loaded->stats().quantised_tracks, clip->stats().quantised_tracks) << name;
    EXPECT_TRUE(*ClipAccess::data(*loaded).layout == *ClipAccess::data(*clip).layout) << name;
    for (const std::string& isa : engine_test::isas()) {
      const long at = crowd_test::first_difference(
          engine_test::evaluate_all(clip, EvaluatorOptions{isa}, frames),
          engine_test::evaluate_all(loaded, EvaluatorOptions{isa}, frames));
      EXPECT_EQ(at, -1) << name << " " << isa << ": the loaded clip differs at float " << at;
    }
  }
}

// One record form a test, named records_cubic, records_keys, records_quantised (the qemu runs
// leave out *_quantised: tests/CMakeLists.txt).
class CompileClipFileForm : public ::testing::TestWithParam<RecordForm> {};
std::string form_name(const ::testing::TestParamInfo<RecordForm>& p) {
  return p.param == RecordForm::kKeys            ? "records_keys"
         : p.param == RecordForm::kQuantisedKeys ? "records_quantised"
                                                 : "records_cubic";
}
INSTANTIATE_TEST_SUITE_P(, CompileClipFileForm, ::testing::ValuesIn(engine_test::kRecordForms),
                         form_name);

TEST_P(CompileClipFileForm, GeneratedFilesRoundTripBitwise) {
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    const File file = content::make_random_file(seed);
    expect_same_clip(Scene(file, "random.niff"), "seed " + std::to_string(seed), GetParam());
  }
  const File demo = content::make_demo_file(33, 6);
  expect_same_clip(Scene(demo, "demo.niff"), "demo", GetParam());
  const File plain = crowd_rigs::make_plain_rig(5);
  expect_same_clip(Scene(plain, "plain.niff"), "plain rig", GetParam());
  const File rig = crowd_rigs::make_constrained_rig(9);
  expect_same_clip(Scene(rig, "rig.niff"), "constrained rig", GetParam());
}

TEST_P(CompileClipFileForm, SamplesRoundTripBitwise) {
  const auto files = testlib::shared_files("samples");
  NIFF2_SAMPLES_OR_SKIP(files);
  for (const auto& path : files) {
    const auto file = engine_test::load_file(path);
    ASSERT_TRUE(file.has_value()) << path;
    expect_same_clip(Scene(*file, path.string()), path.filename().string(), GetParam());
  }
}

// A crowd of loaded clips (both segment-cache modes, partial blocks, mixed rigs) writes the same
// bits as one of the compiled clips, on every ISA.
// The directory (docs/compiled-files.md): after the 64-byte header, one 16-byte entry
// {offset, bytes} per array whose bit is set in the header's two words at byte 40, in order.
constexpr std::size_t kAbsent = ~std::size_t{0};
std::uint64_t present_word(const Bytes& b, std::size_t w) {
  std::uint64_t v;
  std::memcpy(&v, b.data() + 40 + 8 * w, 8);
  return v;
}
std::size_t entry_count(const Bytes& b) {
  return static_cast<std::size_t>(std::popcount(present_word(b, 0)) +
                                  std::popcount(present_word(b, 1)));
}
// Array a's entry, or kAbsent for an array without bytes.
std::size_t array_entry(const Bytes& b, int a) {
  const auto w = static_cast<std::size_t>(a) / 64;
  const std::uint64_t bit = std::uint64_t{1} << (a % 64);
  if ((present_word(b, w) & bit) == 0) return kAbsent;
  std::size_t before = static_cast<std::size_t>(std::popcount(present_word(b, w) & (bit - 1)));
  if (w == 1) before += static_cast<std::size_t>(std::popcount(present_word(b, 0)));
  return 64 + 16 * before;
}
// Array a's offset and byte size (0 for an absent one, which a test must not need the offset of).
std::size_t array_at(const Bytes& b, int a) {
  const std::size_t e = array_entry(b, a);
  EXPECT_NE(e, kAbsent) << "array " << a << " is empty";
  if (e == kAbsent) return 0;
  std::uint64_t v;
  std::memcpy(&v, b.data() + e, 8);
  return static_cast<std::size_t>(v);
}
std::size_t array_bytes(const Bytes& b, int a) {
  const std::size_t e = array_entry(b, a);
  if (e == kAbsent) return 0;
  std::uint64_t v;
  std::memcpy(&v, b.data() + e + 8, 8);
  return static_cast<std::size_t>(v);
}

TEST(CompileClipFile, CrowdOfLoadedClipsBitwise) {
  const crowd_test::CrowdFixture fixture;
  crowd_test::CrowdFixture loaded_fixture;
  for (auto& clip : loaded_fixture.clips) clip = load_ok(save(clip));
  for (const std::string& isa : engine_test::isas())
    for (auto cache : crowd_test::kCacheModes) {
      CrowdOptions options = crowd_test::with_cache(cache);
      options.isa = isa;
      Crowd a(options), b(options);
      fixture.fill(a);
      loaded_fixture.fill(b);
      std::vector<float> wa(a.world_floats()), wb(b.world_floats());
      ASSERT_EQ(wa.size(), wb.size());
      for (int step = 0; step < 12; ++step) {
        a.advance(step == 5 ? -3.5 : 0.75, wa);
        b.advance(step == 5 ? -3.5 : 0.75, wb);
        ASSERT_EQ(crowd_test::first_difference(wa, wb), -1) << isa << " step " << step;
      }
    }
}

TEST(CompileClipFile, BytesOnDiskCloseToMemory) {
  const File rig = crowd_rigs::make_plain_rig(3);
  const auto clip = compile(Scene(rig, "rig.niff"));
  const Bytes bytes = save(clip);
  const std::size_t memory = clip->stats().compiled_bytes();
  // The arrays themselves, a 64-byte header, and for each array with bytes a 16-byte directory
  // entry and up to 63 bytes of alignment (none for the empty ones).
  std::size_t present = 0;
  for (int a = 0; a < compiler::kArrayCount; ++a)
    present += array_entry(bytes, a) != kAbsent ? 1 : 0;
  EXPECT_LT(present, static_cast<std::size_t>(compiler::kArrayCount));
  EXPECT_LE(bytes.size(), memory + 64 + present * (16 + 63)) << memory;
  EXPECT_GE(bytes.size() + 4096, clip->stats().segment_bytes);
}

TEST(CompileClipFile, LoadFromPath) {
  const File demo = content::make_demo_file(4, 5);
  const auto clip = compile(Scene(demo, "demo.niff"));
  const auto path = std::filesystem::temp_directory_path() /
                    ("niff2_clip_file_test_" + std::to_string(::getpid()) + ".niffc");
  ASSERT_TRUE(testlib::write_bytes(path, save(clip)));
  auto loaded = load_compiled(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(loaded.ok());
  EXPECT_EQ(save(*loaded), save(clip));
  auto missing = load_compiled(path);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, read_error::kUnreadable);
}

// ---- corrupt files ---------------------------------------------------------------------------

// A small clip with special nodes, IK, key and quantised records: every kind of array filled.
Bytes small_file(RecordForm form = RecordForm::kKeys) {
  const File rig = crowd_rigs::make_constrained_rig(2, 4, 24);
  return save(compile(Scene(rig, "rig.niff"), CompileOptions{form}));
}

std::uint32_t read_u32(const Bytes& b, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}
template <class T>
void write(Bytes& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof v);
}
// The checksum made good again (XXH3-64 of bytes 32 onwards, docs/compiled-files.md).
void reseal(Bytes& b) {
  write<std::uint64_t>(b, 24,
                       static_cast<std::uint64_t>(XXH3_64bits(b.data() + 32, b.size() - 32)));
}
int track_array(compiler::TrackClass c, int k) {
  return compiler::kArrayTracks + static_cast<int>(c) * compiler::kTrackArrays + k;
}

// The error of loading `b`; "" when it loads (then its clip is evaluated, which must not crash).
std::string load_error(const Bytes& b, std::string* path = nullptr) {
  auto r = load_compiled(std::span<const std::uint8_t>(b));
  if (r.ok()) {
    Evaluator ev(*r);
    std::vector<float> world(ev.world_floats());
    for (double t : {-3.0, 0.0, 2.5, 11.0, 1e9}) ev.evaluate(t, world);
    return "";
  }
  if (path != nullptr) *path = r.error().path;
  return r.error().code;
}

TEST(CompileClipFile, EveryTruncationIsAnError) {
  const Bytes full = small_file();
  ASSERT_EQ(load_error(full), "");
  for (std::size_t n = 0; n < full.size(); ++n) {
    const Bytes cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    const std::string code = load_error(cut);
    const std::string expected = n == 0   ? std::string(clip_error::kNotCompiledClip)
                                 : n < 64 ? std::string(read_error::kTruncated)
                                          : std::string(read_error::kFileSizeMismatch);
    ASSERT_EQ(code, expected) << "truncated to " << n << " of " << full.size();
  }
  Bytes longer = full;
  longer.push_back(0);
  EXPECT_EQ(load_error(longer), read_error::kFileSizeMismatch);
}

TEST(CompileClipFile, EveryBitFlipIsAnError) {
  const Bytes full = small_file();
  std::size_t checksum_errors = 0;
  for (std::size_t i = 0; i < full.size(); ++i) {
    Bytes b = full;
    b[i] ^= static_cast<std::uint8_t>(1u << (i % 8));
    const std::string code = load_error(b);
    ASSERT_NE(code, "") << "a flip of bit " << i % 8 << " of byte " << i << " loaded";
    checksum_errors += code == clip_error::kBadChecksum ? 1 : 0;
  }
  // Every byte from the array count onwards is under the checksum, and the checksum's own 8.
  EXPECT_EQ(checksum_errors, full.size() - 32 + 8);
}

// Every byte outside the header's fields, the directory and the arrays (the header's reserved
// bytes, the gaps that put each array on its 64-byte boundary, the tail) must be zero: each one
// set, the file resealed, is a bad-layout error. Gaps of every length from 1 to 63 at every
// position the clips' arrays leave.
TEST(CompileClipFile, EveryPaddingByteIsChecked) {
  const File lod = crowd_rigs::make_lod_rig(2, 2, 8);
  const File rig = crowd_rigs::make_constrained_rig(2, 4, 24);
  std::vector<Bytes> files = {small_file(), save(compile(Scene(lod, "lod.niff")))};
  for (const RecordForm form : {RecordForm::kKeys, RecordForm::kQuantisedKeys})
    files.push_back(save(compile(Scene(rig, "rig.niff"), CompileOptions{form})));
  for (std::uint64_t seed = 0; seed < 24; ++seed) {
    const File random = content::make_random_file(seed);
    files.push_back(save(compile(Scene(random, "random.niff"))));
  }
  std::vector<bool> gap_lengths(64, false);
  for (const Bytes& full : files) {
    ASSERT_EQ(load_error(full), "");
    std::vector<bool> used(full.size(), false);
    const std::size_t fields_end = compiler::kAtPresent + 8 * compiler::kPresentWords;
    const std::size_t directory_end =
        compiler::kHeaderBytes + entry_count(full) * compiler::kDirectoryEntryBytes;
    for (std::size_t i = 0; i < fields_end; ++i) used[i] = true;
    for (std::size_t i = compiler::kHeaderBytes; i < directory_end; ++i) used[i] = true;
    for (int a = 0; a < compiler::kArrayCount; ++a) {
      if (array_entry(full, a) == kAbsent) continue;
      for (std::size_t i = array_at(full, a); i < array_at(full, a) + array_bytes(full, a); ++i)
        used[i] = true;
    }
    std::size_t padding = 0, run = 0;
    for (std::size_t i = 0; i <= full.size(); ++i) {
      if (i < full.size() && !used[i]) {
        ++run;
        Bytes b = full;
        b[i] = static_cast<std::uint8_t>(1u << (i % 8));
        reseal(b);
        ASSERT_EQ(load_error(b), clip_error::kBadLayout) << "byte " << i << " of " << full.size();
        ++padding;
        continue;
      }
      if (run > 0 && run < gap_lengths.size()) gap_lengths[run] = true;
      run = 0;
    }
    EXPECT_GT(padding, 0u);
  }
  std::size_t lengths = 0;
  for (bool seen : gap_lengths) lengths += seen ? 1 : 0;
  std::string seen;
  for (std::size_t n = 1; n < gap_lengths.size(); ++n)
    if (gap_lengths[n]) seen.append(" ").append(std::to_string(n));
  // Measured: 19 lengths, 4 to 62 (the check's word loop and its loop over fewer than 8 bytes).
  EXPECT_GE(lengths, 16u) << "the clips leave gaps of too few different lengths:" << seen;
  EXPECT_TRUE(std::find(gap_lengths.begin(), gap_lengths.begin() + 8, true) !=
              gap_lengths.begin() + 8)
      << "no gap shorter than 8 bytes:" << seen;
}

TEST(CompileClipFile, HeaderFields) {
  const Bytes full = small_file();
  auto empty = load_compiled(std::span<const std::uint8_t>());  // no bytes, no pointer
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().code, clip_error::kNotCompiledClip);
  Bytes b = full;
  b[0] = 'X';
  EXPECT_EQ(load_error(b), clip_error::kNotCompiledClip);
  b = full;
  write<std::uint32_t>(b, 8, kCompiledClipVersion + 1);  // version
  EXPECT_EQ(load_error(b), clip_error::kBadVersion);
  b = full;
  write<std::uint32_t>(b, 12, 0x04030201u);  // the mark in the other byte order
  EXPECT_EQ(load_error(b), clip_error::kBadEndianness);
  b = full;
  write<std::uint64_t>(b, 16, full.size() + 64);
  EXPECT_EQ(load_error(b), read_error::kFileSizeMismatch);
  b = full;
  b[full.size() / 2] ^= 0x10;
  EXPECT_EQ(load_error(b), clip_error::kBadChecksum);
  b = full;
  write<std::uint32_t>(b, 28, read_u32(b, 28) + 1);
  EXPECT_EQ(load_error(b), clip_error::kBadChecksum);
  b = full;
  write<std::uint64_t>(b, array_entry(b, 3), array_at(b, 3) + 64);  // an array moved
  reseal(b);
  EXPECT_EQ(load_error(b), clip_error::kBadLayout);
  b = full;
  write<std::uint64_t>(b, array_entry(b, 1) + 8, array_bytes(b, 1) + 3);  // 16-byte elements
  reseal(b);
  EXPECT_EQ(load_error(b), read_error::kBadSize);
  b = full;
  const std::size_t last_entry = 64 + 16 * (entry_count(full) - 1);
  write<std::uint64_t>(b, last_entry, full.size() + 64);  // past the end
  reseal(b);
  EXPECT_EQ(load_error(b), read_error::kTruncated);
}

// The header's bits say which arrays have an entry: each way of getting them wrong is an error
// at the place it shows, never a misread directory.
TEST(CompileClipFile, PresentBits) {
  const Bytes full = small_file();
  const std::size_t entries = entry_count(full);
  ASSERT_GT(entries, 10u);
  ASSERT_LT(entries, static_cast<std::size_t>(compiler::kArrayCount));
  auto with_bits = [&](std::uint64_t w0, std::uint64_t w1) {
    Bytes b = full;
    write<std::uint64_t>(b, 40, w0);
    write<std::uint64_t>(b, 48, w1);
    reseal(b);
    return b;
  };
  std::string path;
  // A bit beyond the last array.
  EXPECT_EQ(
      load_error(with_bits(present_word(full, 0), present_word(full, 1) | std::uint64_t{1} << 63),
                 &path),
      clip_error::kBadLayout);
  EXPECT_EQ(path, "Header");
  // Every array's bit flipped, one at a time: a present array dropped (its entry read as the
  // next array's), an empty one added (an entry read from the arrays' bytes).
  for (int a = 0; a < compiler::kArrayCount; ++a) {
    const std::uint64_t bit = std::uint64_t{1} << (a % 64);
    const Bytes b = a < 64 ? with_bits(present_word(full, 0) ^ bit, present_word(full, 1))
                           : with_bits(present_word(full, 0), present_word(full, 1) ^ bit);
    const std::string code = load_error(b, &path);
    EXPECT_NE(code, "") << "array " << a << "'s bit flipped loaded";
  }
  // A present array's entry of 0 bytes: the empty array would have no entry.
  Bytes b = full;
  write<std::uint64_t>(b, array_entry(b, compiler::kArrayLevels) + 8, 0);
  reseal(b);
  EXPECT_EQ(load_error(b, &path), clip_error::kBadLayout);
  EXPECT_EQ(path, "Directory[6] (Layout/levels)");
}

// `full` laid out again without array `drop` (its bit cleared, the arrays after it moved up, as
// the writer would place them), resealed: a well-formed file that lacks the array.
Bytes without_array(const Bytes& full, int drop) {
  Bytes out(64, 0);
  std::copy(full.begin(), full.begin() + 64, out.begin());
  std::vector<int> kept;
  for (int a = 0; a < compiler::kArrayCount; ++a)
    if (a != drop && array_entry(full, a) != kAbsent) kept.push_back(a);
  out.resize(64 + 16 * kept.size(), 0);
  std::uint64_t words[2] = {0, 0};
  std::size_t at = (out.size() + 63) / 64 * 64;
  for (std::size_t e = 0; e < kept.size(); ++e) {
    const int a = kept[e];
    words[a / 64] |= std::uint64_t{1} << (a % 64);
    const std::size_t bytes = array_bytes(full, a);
    write<std::uint64_t>(out, 64 + 16 * e, at);
    write<std::uint64_t>(out, 64 + 16 * e + 8, bytes);
    out.resize(at + bytes, 0);
    std::copy(full.begin() + static_cast<std::ptrdiff_t>(array_at(full, a)),
              full.begin() + static_cast<std::ptrdiff_t>(array_at(full, a) + bytes),
              out.begin() + static_cast<std::ptrdiff_t>(at));
    at = (at + bytes + 63) / 64 * 64;
  }
  out.resize(at, 0);
  write<std::uint64_t>(out, 40, words[0]);
  write<std::uint64_t>(out, 48, words[1]);
  write<std::uint64_t>(out, 16, out.size());
  reseal(out);
  return out;
}

// An array the clip needs, left out of a well-formed file: an error at the header byte that holds
// its (clear) bit, named by the array's path, unless a check of another array that needed it
// comes first (then in that array's bytes).
TEST(CompileClipFile, AMissingArrayIsAnErrorAtItsBit) {
  const Bytes full = small_file();
  ASSERT_EQ(load_error(without_array(full, -1)), "");  // the re-layout itself is the writer's
  EXPECT_EQ(without_array(full, -1), full);
  int at_bit = 0;
  for (int a = 0; a < compiler::kArrayCount; ++a) {
    if (array_entry(full, a) == kAbsent) continue;
    const Bytes b = without_array(full, a);
    auto r = load_compiled(std::span<const std::uint8_t>(b));
    ASSERT_FALSE(r.ok()) << "array " << a << " dropped loaded";
    // Either the dropped array's own check, at its bit, or a check of a present array that
    // needed it, in that array's bytes.
    const std::size_t bit_byte = compiler::kAtPresent + static_cast<std::size_t>(a) / 8;
    const std::size_t directory_end = 64 + 16 * entry_count(b);
    EXPECT_TRUE(r.error().offset == bit_byte || r.error().offset >= directory_end)
        << "array " << a << ": " << r.error().path << " at " << r.error().offset << ": "
        << r.error().message;
    at_bit += r.error().offset == bit_byte ? 1 : 0;
  }
  // Measured: 15 of the 22 arrays' own checks are the first to fail.
  EXPECT_GE(at_bit, 12);
  const Bytes no_levels = without_array(full, compiler::kArrayLevels);
  auto r = load_compiled(std::span<const std::uint8_t>(no_levels));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().path, "Layout/levels") << r.error().message;
  EXPECT_EQ(r.error().offset, compiler::kAtPresent);
}

// One field changed, the checksum made good: the loader's own checks catch it.
struct Corruption {
  const char* what;
  std::string code;
  std::string path;  // expected prefix of the error's path
};

TEST(CompileClipFile, TargetedCorruptionsAreErrors) {
  using compiler::TrackClass;
  const Bytes full = small_file(RecordForm::kKeys);
  std::string path;
  auto expect = [&](Bytes b, const std::string& code, const std::string& path_prefix,
                    const char* what) {
    reseal(b);
    path.clear();
    EXPECT_EQ(load_error(b, &path), code) << what;
    EXPECT_EQ(path.rfind(path_prefix, 0), 0u) << what << ": path " << path;
  };
  const std::size_t scalars = array_at(full, compiler::kArrayScalars);
  const std::size_t sections = array_at(full, compiler::kArraySections);
  const std::size_t batched = array_at(full, compiler::kArrayBatched);
  const std::size_t special = array_at(full, compiler::kArraySpecial);
  ASSERT_GT(array_bytes(full, compiler::kArraySections), 0u);
  ASSERT_GT(array_bytes(full, compiler::kArrayBatched), 0u);
  ASSERT_GT(array_bytes(full, compiler::kArraySpecial), 0u);
  const std::uint32_t nodes = read_u32(full, scalars);
  {
    Bytes b = full;  // a section's slots past slot_count
    write<std::uint32_t>(b, sections + 12, nodes);
    expect(b, std::string(clip_error::kBadIndex), "Layout/sections[0]", "section slot");
  }
  {
    Bytes b = full;  // a section's file past file_count
    write<std::uint16_t>(b, sections + 2, 7);
    expect(b, std::string(clip_error::kBadIndex), "Layout/sections[0]", "section file");
  }
  {
    Bytes b = full;  // a section's class out of the enum
    b[sections] = 13;
    expect(b, std::string(clip_error::kBadValue), "Layout/sections[0]", "section class");
  }
  {
    Bytes b = full;  // a section's planes past the 16 input planes
    b[sections + 1] = 14;
    expect(b, std::string(clip_error::kBadIndex), "Layout/sections[0]", "section plane");
  }
  {
    Bytes b = full;  // a batched node's world matrix past node_count
    write<std::uint32_t>(b, batched, nodes);
    expect(b, std::string(clip_error::kBadIndex), "Layout/batched[0]", "batched node");
  }
  {
    Bytes b = full;  // a batched node whose parent is evaluated after it (or never)
    write<std::uint32_t>(b, batched + 8, nodes - 1);
    expect(b, std::string(clip_error::kBadIndex), "Layout/batched[0]", "batched parent");
  }
  {
    Bytes b = full;  // a special node's kind out of the enum
    b[special] = 6;
    expect(b, std::string(clip_error::kBadValue), "Layout/special[0]", "special kind");
  }
  {
    Bytes b = full;  // a bool that is not 0 or 1
    b[special + 2] = 2;
    expect(b, std::string(clip_error::kBadValue), "Layout/special[0]", "billboard bool");
  }
  {
    Bytes b = full;  // node_count no longer matches the slots
    write<std::uint32_t>(b, scalars, nodes + 1);
    expect(b, std::string(clip_error::kBadValue), "Layout", "node count");
  }
  {
    Bytes b = full;  // a track count that disagrees with its spans
    write<std::uint32_t>(b, scalars + 16 + 4 * 1, read_u32(b, scalars + 16 + 4) + 1);
    expect(b, std::string(read_error::kBadSize), "tracks/", "track count");
  }
  {
    // A translation section moved to other planes: the nodes' translation planes would be read
    // unwritten (left over from another clip).
    Bytes b = full;
    const std::size_t n = array_bytes(full, compiler::kArraySections) / 16;
    std::size_t moved = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t at = sections + 16 * i;
      const int m = compiler::class_components(static_cast<TrackClass>(b[at]));
      if (b[at + 1] == compiler::kPlaneT && m <= 6) {
        b[at + 1] = compiler::kPlaneAux;
        ++moved;
      }
    }
    ASSERT_GT(moved, 0u);
    expect(b, std::string(clip_error::kBadIndex), "Layout/", "unwritten translation planes");
  }
  // The track tables of the classes the rig uses.
  int spans_checked = 0;
  for (int c = 0; c < compiler::kTrackClassCount; ++c) {
    const auto cls = static_cast<TrackClass>(c);
    const int spans_array = track_array(cls, compiler::kTrackSpans);
    if (array_bytes(full, spans_array) == 0) continue;
    ++spans_checked;
    const std::size_t spans = array_at(full, spans_array);
    const std::string name = std::string("tracks/");
    const std::size_t records = array_bytes(full, track_array(cls, compiler::kTrackRecords)) / 4;
    {
      Bytes b = full;  // a span past the records
      write<std::int32_t>(b, spans + 12, static_cast<std::int32_t>(records));  // count
      expect(b, std::string(clip_error::kBadSpan), name, "span count");
    }
    {
      Bytes b = full;  // a first record outside the table
      write<std::int32_t>(b, spans, static_cast<std::int32_t>(records));
      expect(b, std::string(clip_error::kBadSpan), name, "span first");
    }
    {
      Bytes b = full;  // a negative step
      write<std::int32_t>(b, spans + 4, -compiler::class_stride(cls));
      expect(b, std::string(clip_error::kBadSpan), name, "span step");
    }
    {
      Bytes b = full;  // starts past the start array
      const std::size_t starts = array_bytes(full, track_array(cls, compiler::kTrackStart)) / 4;
      write<std::int32_t>(b, spans + 8, static_cast<std::int32_t>(starts));
      expect(b, std::string(clip_error::kBadSpan), name, "span times");
    }
    {
      Bytes b = full;  // the first start not -kBigTime (a key class: its bounds' lo too)
      const std::size_t start = array_at(full, track_array(cls, compiler::kTrackStart));
      write<float>(b, start, -1.0f);
      expect(b, std::string(clip_error::kBadValue), name, "first start");
    }
    {
      Bytes b = full;  // the padding after the last record not zero
      const std::size_t rec = array_at(full, track_array(cls, compiler::kTrackRecords));
      write<float>(b, rec + records * 4 - 4, 1.0f);
      expect(b, std::string(clip_error::kBadValue), name, "record padding");
    }
    if (compiler::class_keys(cls)) {
      Bytes b = full;  // the last record's w not 0: the kernels would read the record after it
      const std::size_t kb = array_at(full, track_array(cls, compiler::kTrackKeyBounds));
      const std::size_t n = array_bytes(full, track_array(cls, compiler::kTrackKeyBounds)) / 4;
      write<float>(b, kb + (n - 1) * 4, 0.5f);
      expect(b, std::string(clip_error::kBadValue), name, "last w");
    } else {
      Bytes b = full;  // a cubic record's hi not its group's next start
      const std::size_t rec = array_at(full, track_array(cls, compiler::kTrackRecords));
      write<float>(b, rec + 4, 1e30f);
      expect(b, std::string(clip_error::kBadValue), name, "record hi");
    }
  }
  EXPECT_GT(spans_checked, 1);
}

// Random changes of a few bytes with the checksum made good: an error, or a clip that evaluates
// (under ASan in the fuzz and sanitizer builds; fuzz/fuzz_load_compiled.cpp goes further).
TEST_P(CompileClipFileForm, RandomResealedCorruptionsNeverCrash) {
  {
    const Bytes full = small_file(GetParam());
    std::mt19937_64 rng(42);
    std::size_t errors = 0;
    for (int trial = 0; trial < 3000; ++trial) {
      Bytes b = full;
      const int changes = 1 + static_cast<int>(rng() % 3);
      for (int k = 0; k < changes; ++k) {
        const std::size_t i = 32 + rng() % (b.size() - 32);
        b[i] = static_cast<std::uint8_t>(rng());
      }
      reseal(b);
      errors += load_error(b).empty() ? 0 : 1;
    }
    EXPECT_GT(errors, 0u);
  }
}

// Level of detail (Layout::lod, docs/lod.md): the bands round-trip, a crowd with distances plays
// the loaded clip as the compiled one, and a table the engine could not run is refused. The LOD
// rig (crowd_rigs::make_lod_rig): bounds 20, 60, 150; nodes 0..85 the Objs (LOD 0 = Objs 1..64,
// the head Obj 6, its face bones 53..64), 86..89 the chain.
TEST(CompileClipFile, LodBands) {
  const File rig = crowd_rigs::make_lod_rig(4, 4, 20);
  const auto clip = compile(Scene(rig, "lod.niff"));
  const Bytes full = save(clip);
  const auto loaded = load_ok(full);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(ClipAccess::data(*loaded).layout->lod, ClipAccess::data(*clip).layout->lod);
  ASSERT_EQ(array_bytes(full, compiler::kArrayLodBounds), 3u * 8u);
  ASSERT_EQ(array_bytes(full, compiler::kArrayLodActive), 4u * 90u);
  Crowd a, b;
  a.add({clip});
  b.add({loaded});
  std::vector<float> wa(a.world_floats()), wb(b.world_floats());
  for (double d : {1.0, 30.0, 100.0, 1000.0}) {
    a.set_camera_distance(0, d);
    b.set_camera_distance(0, d);
    EXPECT_EQ(b.active_node_count(0), a.active_node_count(0)) << d;
    a.advance(0.5, wa);
    b.advance(0.5, wb);
    EXPECT_TRUE(crowd_test::same_bits(wa, wb)) << d;
  }
  const std::size_t bounds = array_at(full, compiler::kArrayLodBounds);
  const std::size_t active = array_at(full, compiler::kArrayLodActive);
  const std::size_t flags = array_at(full, compiler::kArrayLodFull);
  std::string path;
  auto corrupt = [&](auto change) {
    Bytes x = full;
    change(x);
    reseal(x);
    return load_error(x, &path);
  };
  const std::string bad_value(clip_error::kBadValue), bad_index(clip_error::kBadIndex);
  EXPECT_EQ(corrupt([&](Bytes& x) { write<double>(x, bounds, 100.0); }), bad_value);  // > 60
  EXPECT_EQ(corrupt([&](Bytes& x) { write<double>(x, bounds + 8, std::nan("")); }), bad_value);
  EXPECT_EQ(corrupt([&](Bytes& x) { x[active + 3] = 2; }), bad_value);  // a flag is 0 or 1
  EXPECT_EQ(corrupt([&](Bytes& x) { x[flags] = 1; }), bad_value);       // band 0 is not full
  // A band of every node but its first or its last, marked full: not full.
  for (const std::size_t off : {std::size_t{0}, std::size_t{89}})
    EXPECT_EQ(corrupt([&](Bytes& x) {
                std::fill_n(x.begin() + static_cast<std::ptrdiff_t>(active), 90, std::uint8_t{1});
                x[active + off] = 0;
                x[flags] = 1;
              }),
              bad_value)
        << "node " << off << " off";
  // Band 1 (20 <= d < 60) keeps LOD 0's hand path but not the head: a face bone on reads it.
  EXPECT_EQ(corrupt([&](Bytes& x) { x[active + 90 + 64] = 1; }), bad_index);
  EXPECT_EQ(path, "Layout/lod/active[90]");  // the band's first flag
  // The same in band 2 (60 <= d < 150) only: the error names that band.
  EXPECT_EQ(corrupt([&](Bytes& x) { x[active + 2 * 90 + 64] = 1; }), bad_index);
  EXPECT_EQ(path, "Layout/lod/active[180]");
}

}  // namespace
}  // namespace niff2
