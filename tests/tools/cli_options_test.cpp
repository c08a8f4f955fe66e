// The numeric option checks of the `niff2` subcommands (tools/niff2/options.hpp): finiteness and
// range of reals, and whole numbers that are neither text, fractions nor wrapped negatives.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "tools/niff2/options.hpp"

namespace niff2::cli {
namespace {

bool accepted(const std::string& text, const RealRange& range) {
  return check_real(text, range).empty();
}

TEST(CliRealOption, NonFiniteIsRefusedWhateverTheRange) {
  for (const RealRange& range : {RealRange{}, RealRange{0, 1e6}, RealRange::above(0)})
    for (const char* text : {"nan", "NaN", "-nan", "nan(1)", "inf", "-inf", "infinity", "1e400",
                             "-1e400", "", " ", "abc", "1.5x", "0x"})
      EXPECT_FALSE(accepted(text, range)) << '"' << text << '"';
}

TEST(CliRealOption, FiniteValuesInRangeAreAccepted) {
  EXPECT_TRUE(accepted("0", {0, 1e6}));
  EXPECT_TRUE(accepted("1e6", {0, 1e6}));
  EXPECT_TRUE(accepted("-360", {-360, 360}));
  EXPECT_TRUE(accepted("+12.5", {}));
  EXPECT_TRUE(accepted("1e-400", {}));  // rounds to 0, a finite double
  EXPECT_TRUE(accepted("1e-300", RealRange::above(0)));
  EXPECT_FALSE(accepted("0", RealRange::above(0)));
  EXPECT_FALSE(accepted("-0.001", {0, 1e6}));
  EXPECT_FALSE(accepted("1000001", {0, 1e6}));
}

TEST(CliRealOption, MessagesSayWhatIsNeededInShortNumbers) {
  EXPECT_EQ(check_real("nan", {0.001, 1e6}),
            "nan is not finite; a number from 0.001 to 1e+06 is needed");
  EXPECT_EQ(check_real("1e400", {}), "1e400 is too large for a double; a finite number is needed");
  EXPECT_EQ(check_real("0", RealRange::above(0)),
            "0 is out of range: a finite number above 0 is needed");
  EXPECT_EQ(check_real("", {}), "an empty value is not a number; a finite number is needed");
}

TEST(CliCountOption, TextFractionsAndSignsAreNamed) {
  EXPECT_EQ(check_count<std::size_t>("abc", {1, 10}),
            "\"abc\" is not a whole number; a whole number from 1 to 10 is needed");
  EXPECT_EQ(check_count<std::size_t>("-1", {}),
            "-1 is negative; a whole number from 0 to 18446744073709551615 is needed");
  EXPECT_EQ(check_count<std::size_t>("11", {1, 10}),
            "11 is out of range: a whole number from 1 to 10 is needed");
  for (const char* text : {"", "2.5", "1e3", " 1", "+1", "0x10", "18446744073709551616"})
    EXPECT_FALSE(check_count<std::uint64_t>(text, {}).empty()) << '"' << text << '"';
  EXPECT_TRUE(check_count<std::uint64_t>("18446744073709551615", {}).empty());
  EXPECT_TRUE(check_count<int>("0", {0, 4096}).empty());
  EXPECT_FALSE(check_count<int>("-1", {0, 4096}).empty());
  EXPECT_FALSE(check_count<int>("4097", {0, 4096}).empty());
  EXPECT_FALSE(check_count<int>("2147483648", {}).empty());  // does not fit an int
}

}  // namespace
}  // namespace niff2::cli
