#pragma once
// What `pa10cal calibrate` prints about the calibration it made, as text: the cross-validation
// tables (methods, drift, wobble), the drift against time, identifiability and singular values,
// the error before and after, and what the robust loss did (nothing is dropped silently).
#include "pa10/calib/identification.hpp"
#include "pa10/calib/outliers.hpp"
#include "pa10/io/calibration_file.hpp"

#include <string>
#include <vector>

namespace pa10::calib {

/// The tables the cross-validations behind `c` made (methods, drift, wobble); "" if none ran.
std::string format_selection_tables(const io::Calibration& c);
/// The drift the calibration found, against time: one line per session or knot (mm, mrad, ppm).
std::string format_drift(const io::Drift& d, const std::vector<Measurement>& m);
/// Identifiability, singular values, the mean error before and after, the residual model's.
std::string format_fit(const io::Calibration& c);
/// The robust loss's report: how many down-weighted, flagged, the five least trusted.
std::string format_outliers(const OutlierReport& rep, Loss loss);

}  // namespace pa10::calib
