#pragma once
// The one way the experiments draw a figure: a gnuplot script written beside its data, then
// gnuplot run on it. Without gnuplot installed no figure is drawn and the data stays.
#include <string>

namespace pa10::experiments {

/// Whether gnuplot is on the PATH.
bool gnuplot_available();

/// Write `script` to `gp_path` and run gnuplot on it (its messages discarded). Returns true when
/// gnuplot ran and succeeded; false when it is missing or failed (the script stays, to run by hand).
bool run_gnuplot(const std::string& gp_path, const std::string& script);

}  // namespace pa10::experiments
