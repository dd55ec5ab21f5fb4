#pragma once
/// @file bench_stats.hpp
/// Order statistics of timing samples for the benchmark programs.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace pa10 {

struct TimingStats {
  double median = 0, p99 = 0, max = 0, mean = 0;
  std::size_t n = 0;
};

inline TimingStats timing_stats(std::vector<double> v) {
  TimingStats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.n = v.size();
  s.median = v[v.size() / 2];
  s.p99 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(v.size())))];
  s.max = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

}  // namespace pa10
