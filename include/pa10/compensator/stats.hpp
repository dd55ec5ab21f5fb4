#pragma once
/// @file stats.hpp
/// The one summary of samples (n, mean, RMS, min, p10, median, p90, p95, p99, max) the project prints: timings (benchmarks, the real-time loop) and
/// errors (calibration, experiments, cross-validation). The unit is the samples'.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace pa10 {

struct Summary {
  std::size_t n = 0;
  double mean = 0, rms = 0, min = 0, p10 = 0, median = 0, p90 = 0, p95 = 0, p99 = 0, max = 0;
};

/// The p-quantile (0 <= p <= 1) of sorted samples, nearest rank from below: the sample at
/// index floor(p n), the last for p = 1. The one convention of every percentile the project prints.
inline double percentile_sorted(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0;
  return sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(p * static_cast<double>(sorted.size())))];
}

/// Summary of `v` (all zero for no samples).
inline Summary summarize(std::vector<double> v) {
  Summary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.n = v.size();
  double sum = 0, sq = 0;
  for (double x : v) {
    sum += x;
    sq += x * x;
  }
  s.mean = sum / static_cast<double>(v.size());
  s.rms = std::sqrt(sq / static_cast<double>(v.size()));
  s.min = v.front();
  s.p10 = percentile_sorted(v, 0.1);
  s.median = percentile_sorted(v, 0.5);
  s.p90 = percentile_sorted(v, 0.9);
  s.p95 = percentile_sorted(v, 0.95);
  s.p99 = percentile_sorted(v, 0.99);
  s.max = v.back();
  return s;
}

}  // namespace pa10
