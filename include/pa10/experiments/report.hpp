#pragma once
// The report page (index.html, one self-contained folder with relative links): the headline
// first, then real HTML tables (methods x trials, the shipped calibration's parameters with
// value, unit, sigma and identified flag, the cross-validation table, the real-time loop's
// statistics, the point-selection table) and the figures with captions. Written by `pa10cal
// demo` and `pa10cal experiment`.
#include "pa10/experiments/experiment.hpp"
#include "pa10/calib/iso9283.hpp"
#include "pa10/runtime/rt_loop.hpp"

#include <string>
#include <vector>

namespace pa10::experiments {

/// One run of the real-time loop: which trial, which method's compensation, what it measured.
struct ReportRtRun {
  int trial = 0;
  std::string method;
  runtime::RtResult r;
};

struct ReportFigure {
  std::string file;     ///< relative to the report folder
  std::string caption;
};

/// A robot program for the arm's own controller, before and after `filter`, each target executed
/// by the nominal controller on the arm and measured (the demo's program step).
struct ReportProgramTarget {
  int line = 0;
  std::string command, status;
  double before_mm = 0, after_mm = 0, correction_mm = 0;
  bool measured = false;  ///< both programs reached it
};
struct ReportProgram {
  std::string note;                      ///< what the program is, which calibration filtered it
  std::string program, filtered;         ///< the files (relative)
  std::vector<ReportProgramTarget> targets;
};

struct ReportInput {
  std::string title;             ///< e.g. "pa10cal demo: PA10-7C digital twin"
  std::string setup;             ///< one paragraph: what was measured, how
  const ExperimentResult* experiment = nullptr;  ///< methods x trials (labels, calibrations)
  std::string shipped_label;     ///< the row the headline reports ("auto", or a method)
  std::vector<ReportRtRun> rt;   ///< optional
  std::string rt_note;           ///< what the real-time numbers mean here
  const SelectionExperimentResult* selection = nullptr;  ///< optional
  /// ISO 9283 of the uncompensated and the compensated arm (optional; both or neither).
  const calib::iso9283::Result* iso_before = nullptr;
  const calib::iso9283::Result* iso_after = nullptr;
  std::string iso_note;          ///< which calibration compensated, how many cycles
  const ReportProgram* program = nullptr;  ///< optional
  std::vector<ReportFigure> figures;
  std::vector<std::string> data_files;  ///< listed at the end (relative)
};

/// The ISO 9283 table as text (the `iso9283 report` output): per pose AP_P, AP_x/y/z, RP_l,
/// then AD/RD; with `after`, the compensated run beside it and the ratios. `frame` says which
/// registration maps the tracker into the base frame.
std::string format_iso9283(const calib::iso9283::Result& before, const calib::iso9283::Result* after, const std::string& frame);

/// The page as HTML text.
std::string report_html(const ReportInput& in);
/// Write `dir/index.html`; returns its path.
std::string write_report(const ReportInput& in, const std::string& dir);

}  // namespace pa10::experiments
