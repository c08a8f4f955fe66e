// load_compiled on arbitrary bytes (niff2/engine.hpp, engine/compile/clip_file.cpp): never a
// crash, an out-of-bounds read or a runaway allocation (ASan, UBSan, -rss_limit_mb), for the
// input as given and for a copy whose checksum is made good (XXH3-64 of bytes 32 onwards),
// so that mutations reach the checks behind the checksum. An error is well formed (a known
// code, an offset within the input, a path and a message). A clip that loads saves back to the
// same bytes, and is evaluated by an Evaluator on every ISA the CPU runs (plain and looped, at
// frames before, inside and after its keys) and by a small Crowd (segment cache on and off,
// forward, backward and a seek).
#include <xxhash.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "niff2/engine.hpp"
#include "niff2/io.hpp"
#include "niff2/isa.hpp"

namespace {

std::size_t g_inputs = 0, g_loaded = 0, g_sealed_loaded = 0;  // for the replay's summary

[[noreturn]] void fail(const char* what, const niff2::ReadError* e = nullptr) {
  std::fprintf(stderr, "fuzz_load_compiled: %s\n", what);
  if (e != nullptr) std::fprintf(stderr, "  %s\n", niff2::to_text(*e, "input").c_str());
  std::abort();
}

bool known_code(std::string_view code) {
  namespace ce = niff2::clip_error;
  namespace re = niff2::read_error;
  for (std::string_view c :
       {re::kTruncated, re::kFileSizeMismatch, re::kBadSize, ce::kNotCompiledClip, ce::kBadVersion,
        ce::kBadEndianness, ce::kBadChecksum, ce::kBadLayout, ce::kBadIndex, ce::kBadSpan,
        ce::kBadValue})
    if (code == c) return true;
  return false;
}

void evaluate(const std::shared_ptr<const niff2::CompiledClip>& clip) {
  const double frames[] = {-5.0, 0.0, 0.5, 3.25, 1e3, -1e300, 1e300};
  for (std::string_view isa : niff2::supported_isa_names()) {
    niff2::Evaluator ev(clip, niff2::EvaluatorOptions{std::string(isa)});
    std::vector<float> world(ev.world_floats());
    for (double t : frames) {
      ev.evaluate(t, world);
      ev.evaluate_looped(t, world);
    }
    std::vector<double> per_file(clip->file_count(), 2.0);
    ev.evaluate(per_file, world);
  }
  for (auto cache :
       {niff2::CrowdOptions::SegmentCache::kOn, niff2::CrowdOptions::SegmentCache::kOff}) {
    niff2::CrowdOptions options;
    options.segment_cache = cache;
    niff2::Crowd crowd(options);
    crowd.add({clip, -2.0, 1.0, niff2::LoopMode::kLoop});
    crowd.add({clip, 1.5, -0.5, niff2::LoopMode::kClamp});
    crowd.add({clip, 7.0, 2.0, niff2::LoopMode::kLoop});
    std::vector<float> world(crowd.world_floats());
    niff2::CrowdScratch scratch = crowd.make_scratch();
    for (int step = 0; step < 4; ++step) {
      if (step == 2) crowd.seek(1, 1e6);
      crowd.advance_range(0.75, 0, crowd.size(), world, scratch);
    }
  }
}

void load(std::span<const std::uint8_t> bytes) {
  auto r = niff2::load_compiled(bytes);
  if (!r) {
    const niff2::ReadError& e = r.error();
    if (!known_code(e.code)) fail("unknown error code", &e);
    if (e.offset > bytes.size()) fail("error offset past the input", &e);
    if (e.path.empty() || e.message.empty()) fail("error without path or message", &e);
    if (e.severity != niff2::Diagnostic::Severity::kError) fail("error of another severity", &e);
    return;
  }
  const std::vector<std::uint8_t> again = niff2::save_compiled(**r);
  if (again.size() != bytes.size() || std::memcmp(again.data(), bytes.data(), bytes.size()) != 0)
    fail("save_compiled(load_compiled(b)) != b");
  evaluate(*r);
  ++g_loaded;
}

}  // namespace

// The replay prints how many inputs loaded as given (the committed seeds all should) and with
// the checksum made good.
extern "C" void niff2_fuzz_replay_summary() {
  std::printf("fuzz_load_compiled: %zu of %zu inputs loaded as given, %zu resealed\n", g_loaded,
              g_inputs, g_sealed_loaded);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ++g_inputs;
  load(std::span<const std::uint8_t>(data, size));
  const std::size_t loaded_as_given = g_loaded;
  if (size >= 32) {  // the same bytes with a good checksum
    std::vector<std::uint8_t> sealed(data, data + size);
    const auto sum = static_cast<std::uint64_t>(XXH3_64bits(sealed.data() + 32, size - 32));
    std::memcpy(sealed.data() + 24, &sum, sizeof sum);
    load(sealed);
  }
  g_sealed_loaded += g_loaded - loaded_as_given;
  g_loaded = loaded_as_given;
  return 0;
}
