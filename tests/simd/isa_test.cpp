// engine/simd/isa.cpp: ISA names, detection, NIFF2_FORCE_ISA and the process-wide choice, also
// at the first dispatch of a fresh process (docs/isa-dispatch.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#include "niff2/isa.hpp"
#include "simd/implementation.hpp"
#include "simd/isa.hpp"

namespace niff2::simd {
namespace {

constexpr unsigned bit(Isa isa) {
  return 1u << static_cast<int>(isa);
}
constexpr unsigned kAll = 0xfu;

TEST(SimdIsa, NamesRoundTrip) {
  for (int i = 0; i < kIsaCount; ++i) {
    const auto isa = static_cast<Isa>(i);
    EXPECT_EQ(parse_isa_name(isa_name(isa)), isa);
  }
  EXPECT_EQ(isa_name(Isa::kAvx512), "avx512");
  EXPECT_EQ(parse_isa_name("AVX2"), std::nullopt);  // exact, lower case
  EXPECT_EQ(parse_isa_name("avx512f"), std::nullopt);
  EXPECT_EQ(parse_isa_name(""), std::nullopt);
}

TEST(SimdIsa, ChooseWithoutForcingPicksTheWidest) {
  EXPECT_EQ(choose_isa(nullptr, kAll).isa, Isa::kAvx512);
  EXPECT_EQ(choose_isa("", kAll).isa, Isa::kAvx512);
  EXPECT_EQ(choose_isa(nullptr, bit(Isa::kSse2) | bit(Isa::kAvx2)).isa, Isa::kAvx2);
  EXPECT_EQ(choose_isa(nullptr, bit(Isa::kSse2)).isa, Isa::kSse2);
  EXPECT_EQ(choose_isa(nullptr, 0).isa, Isa::kScalar);
  EXPECT_FALSE(choose_isa(nullptr, kAll).forced);
  EXPECT_TRUE(choose_isa(nullptr, kAll).message.empty());
}

TEST(SimdIsa, ForcingASupportedIsaIsHonoured) {
  for (const char* name : {"scalar", "sse2", "avx2", "avx512"}) {
    const IsaChoice c = choose_isa(name, kAll);
    EXPECT_EQ(isa_name(c.isa), name);
    EXPECT_TRUE(c.forced);
    EXPECT_TRUE(c.message.empty()) << c.message;
  }
  // scalar needs no CPU feature at all.
  EXPECT_EQ(choose_isa("scalar", bit(Isa::kSse2)).isa, Isa::kScalar);
}

TEST(SimdIsa, ForcingAnUnsupportedIsaIsRefused) {
  const unsigned haswell = bit(Isa::kScalar) | bit(Isa::kSse2) | bit(Isa::kAvx2);
  const IsaChoice c = choose_isa("avx512", haswell);
  EXPECT_EQ(c.isa, Isa::kAvx2);  // best supported instead
  EXPECT_FALSE(c.forced);
  EXPECT_NE(c.message.find("NIFF2_FORCE_ISA=avx512"), std::string::npos) << c.message;
  EXPECT_NE(c.message.find("refused"), std::string::npos) << c.message;
  EXPECT_NE(c.message.find("avx2"), std::string::npos) << c.message;
}

TEST(SimdIsa, ForcingAnUnknownNameIsRefused) {
  const IsaChoice c = choose_isa("neon", kAll);
  EXPECT_EQ(c.isa, Isa::kAvx512);
  EXPECT_FALSE(c.forced);
  EXPECT_NE(c.message.find("neon"), std::string::npos) << c.message;
}

TEST(SimdIsa, EnvironmentVariableIsRead) {
  const char* saved = std::getenv("NIFF2_FORCE_ISA");
  const std::string saved_value = saved ? saved : "";
  ASSERT_EQ(setenv("NIFF2_FORCE_ISA", "scalar", 1), 0);
  EXPECT_EQ(choose_isa_from_environment().isa, Isa::kScalar);
  EXPECT_TRUE(choose_isa_from_environment().forced);
  ASSERT_EQ(setenv("NIFF2_FORCE_ISA", "sse2", 1), 0);
  EXPECT_EQ(choose_isa_from_environment().isa,
            cpu_supports(Isa::kSse2) ? Isa::kSse2 : best_isa(supported_isa_mask()));
  ASSERT_EQ(setenv("NIFF2_FORCE_ISA", "bogus", 1), 0);
  EXPECT_EQ(choose_isa_from_environment().isa, best_isa(supported_isa_mask()));
  EXPECT_FALSE(choose_isa_from_environment().message.empty());
  ASSERT_EQ(unsetenv("NIFF2_FORCE_ISA"), 0);
  EXPECT_EQ(choose_isa_from_environment().isa, best_isa(supported_isa_mask()));
  if (saved) setenv("NIFF2_FORCE_ISA", saved_value.c_str(), 1);
}

// The process-wide choice. Run the suite with NIFF2_FORCE_ISA=sse2 (or any supported name) to
// see it honoured: active_isa() agrees with the environment the process started with, because
// the first dispatch happened with that environment (EnvironmentVariableIsRead restores it).
TEST(SimdIsa, ActiveIsaFollowsTheStartupEnvironment) {
  const Isa active = active_isa();
  EXPECT_EQ(active, choose_isa_from_environment().isa);
  EXPECT_EQ(active_implementation().isa, active);
  EXPECT_EQ(&select_implementation(""), &active_implementation());
  EXPECT_TRUE(cpu_supports(active));
  EXPECT_EQ(niff2::active_isa_name(), isa_name(active));
}

// The real first dispatch, in a fresh process: the death-test child re-executes this binary
// ("threadsafe" style), sets the variable before anything dispatched, and reports what the
// process-wide choice was. (Under qemu-user the re-executed child runs natively.)
TEST(SimdIsaDeathTest, ForcedIsaIsHonouredAtFirstDispatch) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        setenv("NIFF2_FORCE_ISA", "scalar", 1);
        std::exit(active_isa() == Isa::kScalar && active_implementation().isa == Isa::kScalar ? 0
                                                                                              : 1);
      },
      ::testing::ExitedWithCode(0), "");
#if defined(__x86_64__)
  EXPECT_EXIT(
      {
        setenv("NIFF2_FORCE_ISA", "sse2", 1);
        std::exit(active_isa_name() == "sse2" && active_implementation().isa == Isa::kSse2 ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "");
#endif
}

// A forced ISA the CPU lacks: refused with a message on stderr, best supported used. The child
// is forked ("fast" style) so it runs on the same (possibly emulated) CPU; gtest runs
// *DeathTest suites before all others, so nothing has dispatched in the parent yet.
TEST(SimdIsaDeathTest, UnsupportedForcedIsaIsRefusedAtFirstDispatch) {
  GTEST_FLAG_SET(death_test_style, "fast");
  int checked = 0;
  for (Isa isa : {Isa::kAvx2, Isa::kAvx512}) {
    if (cpu_supports(isa)) continue;
    const std::string name(isa_name(isa));
    EXPECT_EXIT(
        {
          setenv("NIFF2_FORCE_ISA", name.c_str(), 1);
          std::exit(active_isa() == best_isa(supported_isa_mask()) ? 0 : 1);
        },
        ::testing::ExitedWithCode(0), "NIFF2_FORCE_ISA=" + name + " refused");
    ++checked;
  }
  if (checked == 0) GTEST_SKIP() << "this CPU runs every ISA; run under qemu -cpu Nehalem";
}

}  // namespace
}  // namespace niff2::simd
