#pragma once
/// @file outliers.hpp
/// What the robust loss did with each measurement, as a report (`calibrate --outliers FILE`):
/// every measurement it down-weighted, with its residual, its weight and a likely cause.
/// docs/calibration.md, "Weights and robust loss", defines the columns.
#include "pa10/calib/identification.hpp"

#include <string>
#include <vector>

namespace pa10::calib {

/// A measurement's likely cause, from the flagged measurements in acquisition (file) order:
///  - kRunOffset: one of a run of >= kMinRun flagged poses close in acquisition order (at most
///    kRunGap rows between two) with the same offset (each residual within 35 % of the run's
///    mean residual): a reflector reseated in its nest, the wrong nest, a tracker moved;
///  - kIsolatedJump: flagged alone: a broken beam read as a point, a misread or mistyped row;
///  - kTail: down-weighted but within the gross-error threshold: the tail of the residuals.
enum class OutlierCause { kTail, kIsolatedJump, kRunOffset };
std::string to_string(OutlierCause c);
inline constexpr int kMinRun = 3;
inline constexpr int kRunGap = 3;

struct OutlierRow {
  int index = 0;            ///< into the measurements
  int line = 0;             ///< the row's line in the measurements file
  int smr = 0;
  Vector3d residual_m = Vector3d::Zero();  ///< measured - predicted (the model that weighted it)
  double standardized = 0;  ///< residual / (scale x noise), chi-distributed for clean rows
  double weight = 1;
  bool gross = false;
  OutlierCause cause = OutlierCause::kTail;
  int run_length = 0;       ///< poses in its run (kRunOffset)
};

struct OutlierReport {
  std::string model;        ///< whose residuals ("geometric", "method1", "residual (leave-one-out)")
  std::vector<OutlierRow> rows;  ///< every down-weighted measurement, the least trusted first
  int measurements = 0, downweighted = 0, gross = 0;
};

/// The report of `fit` (one RowFit per measurement of `m`, as FitResult::rows).
OutlierReport outlier_report(const std::vector<RowFit>& fit, const std::vector<Measurement>& m, const std::string& model);

/// CSV: line, smr, residual_mm, dx_mm, dy_mm, dz_mm, standardized, weight, gross, cause,
/// run_length; '-' = stdout.
void write_outliers(const std::string& path, const OutlierReport& r);

}  // namespace pa10::calib
