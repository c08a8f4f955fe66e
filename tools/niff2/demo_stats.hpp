// Measuring `niff2 demo`: step wall times and their quantiles in fixed memory, process CPU time,
// a progress bar, and the number formats of its report.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace niff2::demo {

// Step wall times in logarithmic buckets 0.25 % wide: fixed memory however many steps run (the
// soak test, scripts/soak.sh, plays for hours of simulated time and watches RSS stay flat), and
// quantiles within 0.25 % (the bucket's geometric middle, never above the largest time).
class StepTimes {
 public:
  void add(double ns);
  double total() const { return total_; }
  double max() const { return max_; }
  // The smallest time with at least q · count times at or below it.
  double quantile(double q) const;

 private:
  static constexpr double kRatio = 1.0025;
  static constexpr std::size_t kBuckets = 10240;  // 1 ns up to 1.0025^10240 ns ≈ 130 s
  static std::size_t bucket(double ns);
  std::vector<std::size_t> buckets_ = std::vector<std::size_t>(kBuckets, 0);
  std::size_t count_ = 0;
  double total_ = 0, max_ = 0;
};

// A progress bar on stdout, redrawn when the percentage changes; nothing when disabled (stdout
// is not a terminal).
class Progress {
 public:
  Progress(std::size_t total, bool enabled) : total_(total), enabled_(enabled && total > 0) {}
  void update(std::size_t done);
  void finish();

 private:
  std::size_t total_;
  bool enabled_;
  int last_ = -1;
};

// CPU time of every thread of the process (the TBB workers included).
double process_cpu_seconds();

std::string human_bytes(double bytes);          // "512 B", "1.5 KiB", "2.25 MiB", "1.00 GiB"
std::string fmt(const char* format, double v);  // one number through printf's `format`

}  // namespace niff2::demo
