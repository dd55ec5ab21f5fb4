// pa10cal validate: a calibration checked against a new campaign (docs/validation.md).
#include "commands.hpp"
#include "pa10/io/text_file.hpp"
#include "pa10/calib/validation.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>

namespace pa10::tools {

namespace {

/// --register-on: a number of poses (chosen to pin the station) or a CSV whose rows name them
/// by `row` (0-based, as validate's per-pose CSV writes it) or `pose_id`.
std::vector<int> registration_rows(const std::string& spec, const std::vector<io::Measurement>& m) {
  if (spec.empty()) return {};
  if (spec.find_first_not_of("0123456789") == std::string::npos) {
    const int n = std::stoi(spec);
    if (n < 3 || n >= static_cast<int>(m.size())) {
      throw Error("--register-on " + spec + ": between 3 and " + std::to_string(m.size() - 1) + " poses (the others are evaluated)");
    }
    return calib::spread_rows(m, n);
  }
  const io::CsvTable t = io::read_csv(spec);
  const bool by_row = t.has_column("row");
  if (!by_row && !t.has_column("pose_id")) throw Error(spec + ": needs a 'row' or a 'pose_id' column naming the registration poses");
  const int col = t.column(by_row ? "row" : "pose_id");
  std::vector<int> rows;
  for (std::size_t r = 0; r < t.size(); ++r) {
    const double id = t.number(r, col);
    bool found = false;
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (by_row ? static_cast<double>(i) == id : static_cast<double>(m[i].pose_id) == id) {
        rows.push_back(static_cast<int>(i));
        found = true;
      }
    }
    if (!found) throw Error(spec + ":" + std::to_string(t.lines[r]) + ": no measurement with " + (by_row ? "row " : "pose_id ") + std::to_string(static_cast<long long>(id)));
  }
  return rows;
}

}  // namespace

CLI::App* add_validate(CLI::App& app, Action& run) {
  struct Opts {
    std::string calibration, measurements, register_on, out, out_dir;
    calib::ValidationOptions v;
    double max_mm = 0;
    std::string statistic = "mean";
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand(
      "validate",
      "Check a calibration against a new campaign (a measurements CSV, taken any time later, the tracker set up "
      "anywhere): fits the campaign's tracker station, predicts every pose with a station that did not see it "
      "(leave-one-out) or with one fitted on --register-on poses, and prints the error (mean, median, p95, max), "
      "whether the predicted sigma is honest, AP and RP of poses measured more than once, and which part of the arm "
      "changed if it no longer matches (a joint's zero, a link, the tool). Exits 2 past --max-mm.");
  cmd->add_option("--calibration", o->calibration, "Calibration JSON")->required();
  cmd->add_option("--measurements", o->measurements, "The new campaign's measurements CSV")->required();
  add_enum_option(*cmd, "--register", o->v.registration, calib::registration_names(),
                  "The new campaign's tracker frame: rigid (the tracker's pose), rigid+tool (and the reflector's shift on "
                  "the flange, for a reflector taken off and put back), none (the calibration's own frame)");
  cmd->add_option("--register-on", o->register_on,
                  "Fit the station on N poses chosen to pin it (a number) or on the poses a CSV names (column row or "
                  "pose_id), and evaluate the others; default: each pose left out of its own");
  cmd->add_option("--max-mm", o->max_mm, "Exit 2 when the error's --statistic exceeds this [mm] (0: never)");
  cmd->add_option("--statistic", o->statistic, "What --max-mm bounds")->check(CLI::IsMember({"mean", "median", "p95", "max"}))->capture_default_str();
  cmd->add_option("--change-alpha", o->v.change_alpha,
                  "The change tests' false-alarm rate over all groups (an unchanged arm has a group named this often)")
      ->capture_default_str();
  cmd->add_flag("!--no-changes", o->v.detect_changes, "Skip the change tests");
  cmd->add_option("--out", o->out, "Per-pose CSV (the error and its sigma, mm)");
  cmd->add_option("--out-dir", o->out_dir, "Folder for the report page (validation.html: the summary and the error's map)");
  cmd->callback([o, &run] {
    run = [o] {
      const auto c = io::load_calibration(o->calibration);
      const auto m = io::measurements_from(io::read_csv(o->measurements), c.robot);
      calib::ValidationOptions vo = o->v;
      vo.register_on = registration_rows(o->register_on, m);
      const calib::Validation v = calib::validate(c, m, vo);
      std::printf("validate: '%s' calibration (%s) on %s, %zu rows\n%s", c.method.c_str(), o->calibration.c_str(), o->measurements.c_str(),
                  m.size(), calib::format_validation(v).c_str());
      if (!o->out.empty()) calib::write_validation_poses(o->out, v);
      if (!o->out_dir.empty()) {
        std::filesystem::create_directories(o->out_dir);
        const std::string page = o->out_dir + "/validation.html";
        io::write_text_file(page, calib::validation_page(v, "Validation of " + o->calibration + " on " + o->measurements));
        std::printf("report: %s\n", page.c_str());
      }
      const double stat = o->statistic == "median" ? v.errors.median : o->statistic == "p95" ? v.errors.p95
                          : o->statistic == "max"  ? v.errors.max
                                                   : v.errors.mean;
      if (o->max_mm > 0 && stat * 1e3 > o->max_mm) {
        std::fprintf(stderr, "pa10cal validate: the %s error %.4f mm exceeds --max-mm %.4f\n", o->statistic.c_str(), stat * 1e3, o->max_mm);
        return 2;
      }
      return 0;
    };
  });
  return cmd;
}

}  // namespace pa10::tools
