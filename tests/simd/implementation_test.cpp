// engine/simd/implementation.cpp: one complete kernel table for each ISA this CPU runs, none for
// the others, chosen by exact name, and the public list of names (docs/isa-dispatch.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "niff2/isa.hpp"
#include "simd/implementation.hpp"
#include "simd/isa.hpp"

namespace niff2::simd {
namespace {

TEST(SimdImplementation, SupportedListAndImplementations) {
  const std::vector<Isa> isas = supported_isas();
  ASSERT_FALSE(isas.empty());
  EXPECT_EQ(isas.front(), Isa::kScalar);
  EXPECT_TRUE(std::is_sorted(isas.begin(), isas.end()));
#if defined(__x86_64__)
  EXPECT_TRUE(cpu_supports(Isa::kSse2));
  EXPECT_EQ(__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"),
            cpu_supports(Isa::kAvx2));
  EXPECT_EQ(__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq"),
            cpu_supports(Isa::kAvx512));
#endif
  for (int i = 0; i < kIsaCount; ++i) {
    const auto isa = static_cast<Isa>(i);
    const Implementation* impl = implementation_for(isa);
    EXPECT_EQ(impl != nullptr, cpu_supports(isa)) << isa_name(isa);
    if (impl) {
      EXPECT_EQ(impl->isa, isa);
      for (int c = 0; c < compiler::kTrackClassCount; ++c) {
        EXPECT_NE(impl->section[c], nullptr) << isa_name(isa) << " class " << c;
        EXPECT_NE(impl->cached_section[c], nullptr) << isa_name(isa) << " class " << c;
      }
      EXPECT_NE(impl->hierarchy, nullptr);
      EXPECT_NE(impl->special, nullptr);
      EXPECT_NE(impl->euler, nullptr);
      EXPECT_NE(impl->rotate_axis, nullptr);
      EXPECT_NE(impl->orthonormalize_xy, nullptr);
      EXPECT_EQ(&select_implementation(isa_name(isa)), impl);
    } else {
      EXPECT_THROW(select_implementation(isa_name(isa)), std::invalid_argument);
    }
  }
  EXPECT_EQ(implementation_for(static_cast<Isa>(kIsaCount)), nullptr);
  EXPECT_THROW(select_implementation("avx512f"), std::invalid_argument);  // exact names only
  const std::vector<std::string_view> names = niff2::supported_isa_names();
  ASSERT_EQ(names.size(), isas.size());
  for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(names[i], isa_name(isas[i]));
  EXPECT_NE(std::find(names.begin(), names.end(), niff2::active_isa_name()), names.end());
  RecordProperty("active_isa", std::string(niff2::active_isa_name()));
}

}  // namespace
}  // namespace niff2::simd
