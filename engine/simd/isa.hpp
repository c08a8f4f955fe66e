// ISA detection and selection (docs/isa-dispatch.md).
//
// The choice is made once per process (active_isa()) from the CPU and NIFF2_FORCE_ISA. Tests
// and benchmarks use supported_isas() and implementation_for() (implementation.hpp) to call one
// ISA directly.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace niff2::simd {

// Ordered from the plainest to the widest; the order is used for "best supported".
enum class Isa : int { kScalar = 0, kSse2 = 1, kAvx2 = 2, kAvx512 = 3 };
inline constexpr int kIsaCount = 4;

// "scalar", "sse2", "avx2", "avx512".
std::string_view isa_name(Isa isa);
// Inverse of isa_name (exact, lower case); nullopt for anything else.
std::optional<Isa> parse_isa_name(std::string_view name);

// Bit (1 << int(isa)) set for each ISA this build has an implementation of and this CPU and OS
// can run: scalar always; sse2 on x86-64; avx2 when __builtin_cpu_supports("avx2") and ("fma");
// avx512 when ("avx512f") and ("avx512dq"). (__builtin_cpu_supports checks OS support via
// XGETBV, unlike xsimd 8.1's detection.)
unsigned supported_isa_mask();
bool cpu_supports(Isa isa);
// The ISAs of supported_isa_mask(), plainest first.
std::vector<Isa> supported_isas();
// The widest ISA in the mask (scalar for an empty mask).
Isa best_isa(unsigned supported_mask);

// The outcome of applying a NIFF2_FORCE_ISA value to a set of supported ISAs.
struct IsaChoice {
  Isa isa = Isa::kScalar;
  bool forced = false;  // true when the forced value was valid and honoured
  std::string message;  // non-empty when the value was refused (unknown name or unsupported)
};
// Pure function behind active_isa(): `forced` is the value of NIFF2_FORCE_ISA, or nullptr when
// the variable is unset; an empty value counts as unset.
IsaChoice choose_isa(const char* forced, unsigned supported_mask);
// choose_isa(getenv("NIFF2_FORCE_ISA"), supported_isa_mask()), evaluated anew on every call.
IsaChoice choose_isa_from_environment();

// The ISA of this process: choose_isa_from_environment() on the first call (printing its
// message, if any, to stderr), then the same value forever. Thread-safe.
Isa active_isa();

}  // namespace niff2::simd
