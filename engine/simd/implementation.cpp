// The list of implementations and the active choice. Baseline TU.
#include "simd/implementation.hpp"

#include <array>
#include <stdexcept>
#include <string>

namespace niff2::simd {

namespace {

// Every implementation of this build, indexed by Isa (nullptr: not built for this architecture).
constexpr std::array<const Implementation*, kIsaCount> kImplementations = {
    &kScalarImplementation,
#if defined(NIFF2_SIMD_X86)
    &kSse2Implementation,
    &kAvx2Implementation,
    &kAvx512Implementation,
#else
    nullptr,
    nullptr,
    nullptr,
#endif
};

}  // namespace

const Implementation* implementation_for(Isa isa) {
  const int i = static_cast<int>(isa);
  if (i < 0 || i >= kIsaCount || !cpu_supports(isa)) return nullptr;
  return kImplementations[static_cast<std::size_t>(i)];
}

const Implementation& active_implementation() {
  static const Implementation* const active = [] {
    const Implementation* chosen = implementation_for(active_isa());
    return chosen != nullptr ? chosen : &kScalarImplementation;
  }();
  return *active;
}

const Implementation& select_implementation(std::string_view isa) {
  if (isa.empty()) return active_implementation();
  const auto parsed = parse_isa_name(isa);
  if (!parsed) throw std::invalid_argument("unknown ISA '" + std::string(isa) + "'");
  const Implementation* chosen = implementation_for(*parsed);
  if (chosen == nullptr)
    throw std::invalid_argument("this CPU cannot run ISA '" + std::string(isa) + "'");
  return *chosen;
}

}  // namespace niff2::simd
