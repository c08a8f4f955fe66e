#include "demo_stats.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace niff2::demo {

void StepTimes::add(double ns) {
  ++count_;
  total_ += ns;
  max_ = std::max(max_, ns);
  ++buckets_[bucket(ns)];
}

double StepTimes::quantile(double q) const {
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(count_)));
  std::size_t seen = 0;
  for (std::size_t b = 0; b < buckets_.size(); ++b) {
    seen += buckets_[b];
    if (seen >= std::max<std::size_t>(rank, 1))
      return std::min(max_, std::pow(kRatio, static_cast<double>(b) + 0.5));
  }
  return max_;
}

std::size_t StepTimes::bucket(double ns) {
  if (!(ns >= 1)) return 0;
  const double b = std::floor(std::log(ns) / std::log(kRatio));
  return std::min(kBuckets - 1, static_cast<std::size_t>(b));
}

void Progress::update(std::size_t done) {
  if (!enabled_) return;
  const int pct = static_cast<int>(100 * done / total_);
  if (pct == last_) return;
  last_ = pct;
  const int width = 40;
  const int fill = pct * width / 100;
  std::string bar(static_cast<std::size_t>(fill), '#');
  bar.resize(width, '.');
  std::printf("\r  [%s] %3d%%  step %zu/%zu", bar.c_str(), pct, done, total_);
  std::fflush(stdout);
}

void Progress::finish() {
  if (!enabled_) return;
  std::printf("\r%*s\r", 72, "");
  std::fflush(stdout);
}

double process_cpu_seconds() {
  timespec ts{};
  if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts) != 0) return 0;
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

std::string human_bytes(double b) {
  char buf[64];
  if (b < 1024)
    std::snprintf(buf, sizeof buf, "%.0f B", b);
  else if (b < 1024.0 * 1024)
    std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024);
  else if (b < 1024.0 * 1024 * 1024)
    std::snprintf(buf, sizeof buf, "%.2f MiB", b / (1024.0 * 1024));
  else
    std::snprintf(buf, sizeof buf, "%.2f GiB", b / (1024.0 * 1024 * 1024));
  return buf;
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace niff2::demo
