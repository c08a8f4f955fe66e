// Numeric options of the `niff2` subcommands. Every real-valued option is declared through
// add_real_option and every whole-number option through add_count_option, so each one refuses
// what its type cannot mean before the command runs: NaN, ±inf and values that overflow a double
// (1e400) for reals, signs and fractions for unsigned counts, text for either; and values outside
// the option's range. CLI11 reports a refusal as `--name: <message>` and main exits 2.
//
//   niff2::cli::add_real_option(*cmd, "--rate", o->rate, "steps per second", {1e-3, 1e6});
//   niff2::cli::add_count_option(*cmd, "--instances,-n", o->instances, "instances", {1, 10000000});
//
// Header-only: tests/tools/cli_options_test.cpp checks the validators directly.
#pragma once

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <system_error>
#include <type_traits>
#include <vector>

namespace niff2::cli {

// The values a real option accepts: finite, lo ≤ v ≤ hi (lo < v when lo_open).
struct RealRange {
  double lo = -std::numeric_limits<double>::max();
  double hi = std::numeric_limits<double>::max();
  bool lo_open = false;

  static RealRange above(double lo) { return {lo, std::numeric_limits<double>::max(), true}; }
};

// The values a whole-number option accepts, both ends included.
struct CountRange {
  unsigned long long lo = 0;
  unsigned long long hi = std::numeric_limits<unsigned long long>::max();
};

namespace detail {

inline std::string short_number(double v) {  // "1e+06", "0.001": bounds for messages
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

inline std::string describe(const RealRange& r) {
  constexpr double kMax = std::numeric_limits<double>::max();
  const bool low = r.lo > -kMax, high = r.hi < kMax;
  if (!low && !high) return "a finite number";
  if (!high)
    return std::string("a finite number ") + (r.lo_open ? "above " : "of at least ") +
           short_number(r.lo);
  if (!low) return "a finite number of at most " + short_number(r.hi);
  return std::string("a number from ") + short_number(r.lo) + (r.lo_open ? " (excluded)" : "") +
         " to " + short_number(r.hi);
}

}  // namespace detail

// "" when `text` is a real number in `range`, else why not.
inline std::string check_real(const std::string& text, const RealRange& range) {
  const std::string want = detail::describe(range);
  if (text.empty()) return "an empty value is not a number; " + want + " is needed";
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size())
    return "\"" + text + "\" is not a number; " + want + " is needed";
  if (std::isinf(v) && errno == ERANGE)
    return text + " is too large for a double; " + want + " is needed";
  if (!std::isfinite(v)) return text + " is not finite; " + want + " is needed";
  const bool low = range.lo_open ? !(v > range.lo) : !(v >= range.lo);
  if (low || !(v <= range.hi)) return text + " is out of range: " + want + " is needed";
  return "";
}

// "" when `text` is a whole number (decimal digits, no sign for an unsigned T) that fits T and
// lies in `range`, else why not.
template <class T>
std::string check_count(const std::string& text, const CountRange& range) {
  static_assert(std::is_integral_v<T>);
  const unsigned long long hi = std::min<unsigned long long>(
      range.hi, static_cast<unsigned long long>(std::numeric_limits<T>::max()));
  const std::string want =
      "a whole number from " + std::to_string(range.lo) + " to " + std::to_string(hi);
  T v{};
  const char* first = text.data();
  const char* last = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (std::is_unsigned_v<T> && !text.empty() && text[0] == '-')
    return text + " is negative; " + want + " is needed";
  if (text.empty() || ec == std::errc::invalid_argument || ptr != last)
    return "\"" + text + "\" is not a whole number; " + want + " is needed";
  bool negative = false;
  if constexpr (std::is_signed_v<T>) negative = v < 0;
  if (ec == std::errc::result_out_of_range || negative ||
      static_cast<unsigned long long>(v) < range.lo || static_cast<unsigned long long>(v) > hi)
    return text + " is out of range: " + want + " is needed";
  return "";
}

inline CLI::Validator real_validator(const RealRange& range) {
  return CLI::Validator([range](std::string& s) { return check_real(s, range); },
                        detail::describe(range), "REAL");
}

template <class T>
CLI::Validator count_validator(const CountRange& range) {
  const bool bounded =
      range.lo > 0 || range.hi < static_cast<unsigned long long>(std::numeric_limits<T>::max());
  return CLI::Validator([range](std::string& s) { return check_count<T>(s, range); },
                        bounded ? std::to_string(range.lo) + ".." + std::to_string(range.hi) : "",
                        "COUNT");
}

namespace detail {
template <class V>
struct element {
  using type = V;
};
template <class V>
struct element<std::optional<V>> {
  using type = V;
};
template <class V>
struct element<std::vector<V>> {
  using type = V;
};
}  // namespace detail

// A real-valued option (double, std::optional<double> or std::vector<double>).
template <class V>
CLI::Option* add_real_option(CLI::App& cmd, const std::string& name, V& value,
                             const std::string& description, const RealRange& range = {}) {
  static_assert(std::is_floating_point_v<typename detail::element<V>::type>);
  return cmd.add_option(name, value, description)->check(real_validator(range));
}

// A whole-number option (an integer type, or a std::vector of one).
template <class V>
CLI::Option* add_count_option(CLI::App& cmd, const std::string& name, V& value,
                              const std::string& description, const CountRange& range = {}) {
  using T = typename detail::element<V>::type;
  static_assert(std::is_integral_v<T>);
  return cmd.add_option(name, value, description)->check(count_validator<T>(range));
}

}  // namespace niff2::cli
