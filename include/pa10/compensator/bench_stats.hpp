#pragma once
/// @file bench_stats.hpp
/// Order statistics of samples: timing (benchmarks, the real-time loop) and errors (experiments).
#include <algorithm>
#include <cstddef>
#include <vector>

namespace pa10 {

struct TimingStats {
  double median = 0, p99 = 0, max = 0, mean = 0;
  std::size_t n = 0;
};

/// The p-quantile (0 <= p <= 1) of sorted samples, nearest rank from below: the sample at
/// index floor(p n), the last for p = 1. The one convention of every percentile the project prints.
inline double percentile_sorted(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0;
  return sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(p * static_cast<double>(sorted.size())))];
}

inline TimingStats timing_stats(std::vector<double> v) {
  TimingStats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.n = v.size();
  s.median = percentile_sorted(v, 0.5);
  s.p99 = percentile_sorted(v, 0.99);
  s.max = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

}  // namespace pa10
