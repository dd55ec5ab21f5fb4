#pragma once
// Helpers the calibration methods share (calib/src/methods/*.cpp and the pipeline); internal.
#include "pa10/calib/identification.hpp"
#include "pa10/calib/io_types.hpp"
#include "pa10/calib/method.hpp"

#include <chrono>
#include <cstdio>
#include <string>

namespace pa10::calib {

/// The calibration the method `name` made already from the same stage and data (the
/// cross-validation's fold, MethodContext::done), or null.
inline const Calibration* done_in_fold(const MethodContext& ctx, const std::string& name) {
  if (!ctx.done) return nullptr;
  const auto it = ctx.done->find(name);
  return it == ctx.done->end() ? nullptr : &it->second;
}

/// The file's summary of a fit (names of the unidentifiable parameters, errors in mm, ...).
inline FitSummary summary_of(const FitResult& f) {
  FitSummary s;
  const auto t = f.structure.parameter_table();
  const auto tool_names = f.tool.parameter_names();
  for (int i : f.identifiability.unidentifiable) {
    // The chain's parameters, then the tool's (identification.hpp, Tool).
    s.unidentifiable.push_back(i < static_cast<int>(t.size()) ? t[static_cast<std::size_t>(i)].name
                                                               : tool_names[static_cast<std::size_t>(i) - t.size()]);
  }
  s.loss = f.loss;
  s.noise_source = f.noise.source;
  s.noise_mm = f.noise.position_m * 1e3;
  s.noise_mrad = f.noise.rotation_rad * 1e3;
  s.tracker_share = f.noise.tracker_share;
  s.robust_scale = f.noise.scale;
  s.downweighted = f.downweighted();
  s.gross = f.gross();
  s.iterations = f.iterations;
  s.termination = f.termination;
  s.seconds = f.seconds;
  s.rms_before_mm = f.before.rms * 1e3;
  s.mean_before_mm = f.before.mean * 1e3;
  s.rms_after_mm = f.after.rms * 1e3;
  s.mean_after_mm = f.after.mean * 1e3;
  s.max_after_mm = f.after.max * 1e3;
  s.candidates = static_cast<int>(f.identifiability.candidates.size());
  s.effective_rank = f.identifiability.effective_rank;
  s.relative_threshold = f.identifiability.relative_threshold;
  const auto& sv = f.identifiability.singular_values;
  s.singular_values_scaled.assign(sv.data(), sv.data() + sv.size());
  return s;
}

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

inline std::string mm(double v_m) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f mm", v_m * 1e3);
  return b;
}

}  // namespace pa10::calib
