#pragma once
/// @file robust.hpp
/// Internal (not installed): the robust loss's constants and the median, shared by the
/// estimation engine, the residual model and the drift's change points.
#include <vector>

namespace pa10::calib {
/// sqrt of chi2_d's median (d = 3 or 6): the median of |residual| / sigma for clean rows.
double chi_median(int dof);
/// The median of v (its upper middle element for an even count); 0 for none.
double median_of(std::vector<double> v);
/// sqrt(chi2_d(0.95)), the loss's threshold in units of the scale; d = 3 or 6.
double loss_threshold(int dof);
/// sqrt(chi2_d(0.999)): a measurement beyond this many scales is flagged a gross error.
double gross_error_threshold(int dof);
}  // namespace pa10::calib
