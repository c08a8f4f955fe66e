#include "simd/isa.hpp"

#include <cstdio>
#include <cstdlib>

#include "niff2/isa.hpp"

namespace niff2::simd {

namespace {

constexpr std::string_view kIsaNames[kIsaCount] = {"scalar", "sse2", "avx2", "avx512"};

constexpr unsigned bit(Isa isa) {
  return 1u << static_cast<int>(isa);
}

unsigned detect_mask() {
  unsigned mask = bit(Isa::kScalar);
#if defined(__x86_64__) && defined(NIFF2_SIMD_X86)
  __builtin_cpu_init();
  mask |= bit(Isa::kSse2);  // part of x86-64
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) mask |= bit(Isa::kAvx2);
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq")) {
    mask |= bit(Isa::kAvx512);
  }
#endif
  return mask;
}

}  // namespace

std::string_view isa_name(Isa isa) {
  const int i = static_cast<int>(isa);
  return i >= 0 && i < kIsaCount ? kIsaNames[i] : std::string_view("unknown");
}

std::optional<Isa> parse_isa_name(std::string_view name) {
  for (int i = 0; i < kIsaCount; ++i) {
    if (name == kIsaNames[i]) return static_cast<Isa>(i);
  }
  return std::nullopt;
}

unsigned supported_isa_mask() {
  static const unsigned mask = detect_mask();
  return mask;
}

bool cpu_supports(Isa isa) {
  return (supported_isa_mask() & bit(isa)) != 0;
}

std::vector<Isa> supported_isas() {
  std::vector<Isa> out;
  const unsigned mask = supported_isa_mask();
  for (int i = 0; i < kIsaCount; ++i) {
    if (mask & (1u << i)) out.push_back(static_cast<Isa>(i));
  }
  return out;
}

Isa best_isa(unsigned supported_mask) {
  for (int i = kIsaCount - 1; i > 0; --i) {
    if (supported_mask & (1u << i)) return static_cast<Isa>(i);
  }
  return Isa::kScalar;
}

IsaChoice choose_isa(const char* forced, unsigned supported_mask) {
  supported_mask |= bit(Isa::kScalar);  // the plain C++ path runs everywhere
  IsaChoice choice;
  choice.isa = best_isa(supported_mask);
  if (forced == nullptr || *forced == '\0') return choice;
  const std::string_view value(forced);
  const std::optional<Isa> wanted = parse_isa_name(value);
  if (!wanted) {
    choice.message = "niff2: NIFF2_FORCE_ISA=" + std::string(value) +
                     " is not one of scalar, sse2, avx2, avx512; using " +
                     std::string(isa_name(choice.isa));
    return choice;
  }
  if ((supported_mask & bit(*wanted)) == 0) {
    choice.message = "niff2: NIFF2_FORCE_ISA=" + std::string(value) +
                     " refused: this CPU (or this build) cannot run it; using " +
                     std::string(isa_name(choice.isa));
    return choice;
  }
  choice.isa = *wanted;
  choice.forced = true;
  return choice;
}

IsaChoice choose_isa_from_environment() {
  return choose_isa(std::getenv("NIFF2_FORCE_ISA"), supported_isa_mask());
}

Isa active_isa() {
  static const Isa isa = [] {
    const IsaChoice choice = choose_isa_from_environment();
    if (!choice.message.empty()) std::fprintf(stderr, "%s\n", choice.message.c_str());
    return choice.isa;
  }();
  return isa;
}

}  // namespace niff2::simd

namespace niff2 {

std::string_view active_isa_name() {
  return simd::isa_name(simd::active_isa());
}

std::vector<std::string_view> supported_isa_names() {
  std::vector<std::string_view> names;
  for (simd::Isa isa : simd::supported_isas()) names.push_back(simd::isa_name(isa));
  return names;
}

}  // namespace niff2
