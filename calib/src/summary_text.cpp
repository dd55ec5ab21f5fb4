#include "pa10/calib/summary_text.hpp"

#include "pa10/calib/drift.hpp"
#include "pa10/compensator/text.hpp"

#include <algorithm>
#include <cstdio>

namespace pa10::calib {

std::string format_selection_tables(const io::Calibration& c) {
  std::string s;
  auto table = [&s](const io::CrossValidation& cv, bool ships) {
    if (cv.fold_kind == "blocked") {
      s += format_text("%d-fold blocked cross-validation over %d poses (contiguous runs of the acquisition order, each predicted at no "
                       "time in a tracker frame of its own: the next campaign), errors of the left-out poses in mm:\n",
                       cv.folds, cv.poses);
    } else {
      s += format_text("%d-fold cross-validation over %d poses (seed %u), errors of the left-out poses in mm:\n", cv.folds, cv.poses, cv.seed);
    }
    s += format_text("%-16s %8s %8s %8s %8s %8s %18s\n", "method", "mean", "+-se", "median", "p95", "max", "vs geometric");
    for (const auto& r : cv.rows) {
      if (!r.error.empty()) {
        s += format_text("%-16s left out (%s)\n", r.method.c_str(), r.error.c_str());
        continue;
      }
      s += format_text("%-16s %8.3f %8.3f %8.3f %8.3f %8.3f %9.3f +- %5.3f\n", r.method.c_str(), r.mean_mm, r.se_mm, r.median_mm, r.p95_mm, r.max_mm,
          r.paired_diff_mm, r.paired_se_mm);
    }
    if (cv.wall_seconds > 0) {
      s += format_text("(%.1f s on %d thread%s, peak memory %.0f MiB)\n", cv.wall_seconds, cv.threads, cv.threads == 1 ? "" : "s",
                       cv.peak_memory_mib);
    }
    if (ships) s += format_text("shipped: %s (%s)\n", cv.shipped.c_str(), cv.reason.c_str());
    else s += format_text("random folds: %s\n", cv.reason.c_str());
  };
  if (c.fit.cross_validation) table(*c.fit.cross_validation, true);
  if (c.fit.cross_validation_random) table(*c.fit.cross_validation_random, false);
  if (c.fit.drift_selection) {
    const auto& dv = *c.fit.drift_selection;
    s += format_text("drift: the geometric model's %d-fold cross-validation with each drift model, mm:\n", dv.folds);
    s += format_text("%-10s %8s %8s %8s %18s\n", "drift", "mean", "+-se", "median", "vs none");
    for (const auto& r : dv.rows) {
      s += format_text("%-10s %8.3f %8.3f %8.3f %9.3f +- %5.3f\n", r.method.c_str(), r.mean_mm, r.se_mm, r.median_mm, r.paired_diff_mm, r.paired_se_mm);
    }
    s += format_text("drift: %s (%s)\n", dv.shipped.c_str(), dv.reason.c_str());
  }
  if (c.fit.wobble_selection) {
    const auto& wv = *c.fit.wobble_selection;
    s += format_text("wobble: Method I's %d-fold cross-validation with each joint's orders, mm:\n", wv.folds);
    s += format_text("%-14s %8s %8s %8s %26s\n", "orders", "mean", "+-se", "median", "vs the orders before");
    for (const auto& r : wv.rows) {
      if (!r.error.empty()) {
        s += format_text("%-14s left out (%s)\n", r.method.c_str(), r.error.c_str());
        continue;
      }
      s += format_text("%-14s %8.3f %8.3f %8.3f %17.3f +- %5.3f\n", r.method.c_str(), r.mean_mm, r.se_mm, r.median_mm, r.paired_diff_mm, r.paired_se_mm);
    }
    s += format_text("wobble: %s (%s)\n", wv.shipped.c_str(), wv.reason.c_str());
  }
  return s;
}

std::string format_drift(const io::Drift& d, const std::vector<Measurement>& m) {
  std::string s;
  if (!d.active()) return "drift: none (one rigid registration)\n";
  const DriftExtent e = drift_extent(d, m);
  s += format_text("drift: %s, %s; against the reference time (%s %.6g): up to %.3f mm (RMS %.3f mm) at the centre, %.3f mrad, %.1f ppm\n",
      io::to_string(d.kind).c_str(), d.source.c_str(), d.time_column.c_str(), d.reference_time, e.max_translation_m * 1e3,
      e.rms_translation_m * 1e3, e.max_rotation_rad * 1e3, e.max_scale * 1e6);
  s += format_text("  %-22s %9s %9s %9s %9s %9s %9s %9s %9s\n", d.kind == io::Drift::Kind::kSessions ? "session from" : "knot at", "dx_mm", "dy_mm",
      "dz_mm", "+-mm", "w_mrad", "+-mrad", "s_ppm", "+-ppm");
  for (std::size_t k = 0; k < d.values.size(); ++k) {
    const io::DriftVector& v = d.values[k];
    const io::DriftVector sd = k < d.stds.size() ? d.stds[k] : io::DriftVector::Zero();
    char when[40];
    if (d.kind == io::Drift::Kind::kSessions) {
      if (k == 0) std::snprintf(when, sizeof when, "start");
      else std::snprintf(when, sizeof when, "%s %.6g", d.time_column.c_str(), d.times[k - 1]);
    } else {
      std::snprintf(when, sizeof when, "%s %.6g", d.time_column.c_str(), d.times[k]);
    }
    s += format_text("  %-22s %9.4f %9.4f %9.4f %9.4f %9.4f %9.4f %9.2f %9.2f%s\n", when, v[0] * 1e3, v[1] * 1e3, v[2] * 1e3, sd.head<3>().norm() * 1e3,
        v.segment<3>(3).norm() * 1e3, sd.segment<3>(3).norm() * 1e3, v[6] * 1e6, sd[6] * 1e6, k + 1 == d.values.size() ? "  (reference)" : "");
  }
  return s;
}

std::string format_fit(const io::Calibration& c) {
  std::string s;
  const io::FitSummary& g = *c.fit.geometric;
  s += format_text("identifiability (geometric, scaled Jacobian, threshold %.0e x sigma_max): rank %d of %d\n", g.relative_threshold, g.effective_rank,
      g.candidates);
  s += "fixed at nominal (unidentifiable):";
  for (const auto& n : g.unidentifiable) s += " " + n;
  s += "\nsingular values:";
  for (double v : g.singular_values_scaled) s += format_text(" %.3g", v);
  s += "\n";
  if (c.fit.method1) {
    s += format_text("method1: rank %d of %d; fixed:", c.fit.method1->effective_rank, c.fit.method1->candidates);
    for (const auto& n : c.fit.method1->unidentifiable) s += " " + n;
    s += "\n";
  }
  const io::FitSummary& last = *c.fit.last();
  s += format_text("mean error on the measurements: %.4f mm before, %.4f mm after (%s)\n", last.mean_before_mm, last.mean_after_mm, c.method.c_str());
  if (c.fit.residual) {
    s += format_text("with the residual model: %.4f mm on the measurements (optimistic: see the cross-validation)\n", c.fit.residual->train_mean_mm);
  }
  return s;
}

std::string format_outliers(const OutlierReport& rep, Loss loss) {
  std::string s;
  s += format_text("robust loss (%s, on the %s residuals): %d of %d measurements down-weighted, %d flagged as gross errors\n", to_string(loss).c_str(),
      rep.model.c_str(), rep.downweighted, rep.measurements, rep.gross);
  for (std::size_t k = 0; k < std::min<std::size_t>(5, rep.rows.size()); ++k) {
    const auto& r = rep.rows[k];
    s += format_text("  line %d: %.3f mm, weight %.3f, %s%s\n", r.line, r.residual_m.norm() * 1e3, r.weight, to_string(r.cause).c_str(),
        r.cause == OutlierCause::kRunOffset ? (" of " + std::to_string(r.run_length) + " poses").c_str() : "");
  }
  return s;
}

}  // namespace pa10::calib
