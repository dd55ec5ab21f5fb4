// pa10cal robustness: the gross-error study (the robust loss against plain least squares).
#include "commands.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/experiments/robustness.hpp"

#include <cstdio>
#include <memory>

namespace pa10::tools {

CLI::App* add_robustness(CLI::App& app, Action& run) {
  struct Opts {
    std::string measurements;
    experiments::RobustnessOptions r;
  };
  auto o = std::make_shared<Opts>();
  auto* rob = app.add_subcommand(
      "robustness",
      "The gross-error study: move a seeded fraction of the measurements by a few millimetres in random directions, then "
      "cross-validate every method with the robust loss and with plain least squares, on the clean and on the corrupted "
      "data, each left-out pose compared with its clean reading; and check the corrupted calibration's outlier report "
      "against the poses that were moved (docs/calibration.md, \"Weights and robust loss\").");
  auto robot = robot_option(*rob, "Robot description");
  rob->add_option("--measurements", o->measurements, "Measurements CSV (the clean readings)")->required();
  rob->add_option("--fraction", o->r.fraction, "Share of the measurements moved")->check(CLI::Range(0.001, 0.49))->capture_default_str();
  rob->add_option("--min-mm", o->r.min_mm, "Smallest displacement [mm]")->check(CLI::PositiveNumber)->capture_default_str();
  rob->add_option("--max-mm", o->r.max_mm, "Largest displacement [mm]")->check(CLI::PositiveNumber)->capture_default_str();
  rob->add_option("--seed", o->r.seed, "Seed of which poses move, how far and where")->capture_default_str();
  add_enum_option(*rob, "--loss", o->r.calibrate.loss, {{"huber", calib::Loss::kHuber}, {"cauchy", calib::Loss::kCauchy}},
                  "The robust loss compared with squared");
  add_enum_option(*rob, "--prior", o->r.calibrate.prior, calib::noise_prior_names(), "As calibrate --prior");
  rob->add_option("--cv-folds", o->r.calibrate.cv_folds, "Folds of the cross-validation")->check(CLI::Range(2, 100))->capture_default_str();
  rob->add_option("--cv-methods", o->r.methods, "The candidates (default: all; geometric must be among them)")
      ->delimiter(',')
      ->check(CLI::IsMember(calib::calibration_methods()));
  rob->callback([o, robot, &run] {
    run = [o, robot] {
      const auto r = robot->load();
      const auto m = io::measurements_from(io::read_csv(o->measurements), r);
      const auto res = experiments::run_robustness(r, m, o->r, [](const std::string& s) { std::fprintf(stderr, "robustness: %s\n", s.c_str()); });
      std::fputs(experiments::format_robustness(res, o->r).c_str(), stdout);
      return 0;
    };
  });
  return rob;
}

}  // namespace pa10::tools
