// Accuracy where it matters (issue 12): the learned compensation on real data, chosen by
// cross-validation, and never worse than the plain fit on the twin. Fixed folds (seed 1), the
// shipped defaults. Not run under the sanitizers (seconds of linear algebra, no new code paths
// beyond tests/test_residual.cpp's).
#include "pa10/experiments/experiment.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/io/robot_io.hpp"
#include "test_util.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace pa10;

namespace {
// The real data are in the repository (data/): a missing file fails.
std::string real_data(const std::string& set) {
  const std::string p = std::string(PA10_DATA_DIR) + "/" + set + "/measurements.csv";
  REQUIRE(std::filesystem::exists(p));
  return p;
}
const io::CvRow& row(const io::CrossValidation& cv, const std::string& m) {
  for (const auto& r : cv.rows) {
    if (r.method == m) return r;
  }
  FAIL("no row " << m);
  return cv.rows.front();
}
}  // namespace

TEST_CASE("real data: Motoman right, 5-fold CV: auto ships the residual model, <= 1.0 mm mean", "[accuracy][real]") {
  const std::string csv = real_data("motoman-right-leica");
  const auto robot = io::load_robot_yaml(test::source_path("robots/motoman-right.yaml"));
  const auto m = io::measurements_from(io::read_csv(csv), robot);
  REQUIRE(m.size() == 391);
  calib::CalibrateOptions o;
  o.method = "auto";
  o.cv_methods = {"geometric", "method1", "residual"};
  const auto c = calib::calibrate(robot, m, o);
  REQUIRE(c.fit.cross_validation);
  const auto& cv = *c.fit.cross_validation;
  for (const auto& r : cv.rows) {
    INFO(r.method << ": mean " << r.mean_mm << " median " << r.median_mm << " p95 " << r.p95_mm << " max " << r.max_mm
                  << " vs geometric " << r.paired_diff_mm << " +- " << r.paired_se_mm);
    CHECK(r.error.empty());
  }
  CHECK(cv.shipped == "residual");
  CHECK(c.method == "residual");
  const auto& best = row(cv, cv.shipped);
  CHECK(best.mean_mm <= 1.0);
  CHECK(best.median_mm <= 0.55);
  CHECK(row(cv, "geometric").mean_mm > 2.0);  // the data set is what its README says
  // The shipped file's uncertainty is usable: every estimated parameter has a finite sigma.
  for (int i = 0; i < test::pa10_chain().size(); ++i) {
    if (c.identified.test(i)) CHECK((c.parameter_std[i] > 0 && std::isfinite(c.parameter_std[i])));
  }
}

TEST_CASE("real data: Motoman right, 5-fold CV: the fixed Method II (joint input) <= 1.3 mm", "[accuracy][real]") {
  const std::string csv = real_data("motoman-right-leica");
  const auto robot = io::load_robot_yaml(test::source_path("robots/motoman-right.yaml"));
  const auto m = io::measurements_from(io::read_csv(csv), robot);
  calib::CalibrateOptions o;
  o.network_input = NetworkInput::kJoints;
  const auto cv = calib::cross_validate(robot, m, o, {"geometric", "nn"});
  INFO("nn: mean " << row(cv, "nn").mean_mm << " geometric " << row(cv, "geometric").mean_mm);
  CHECK(row(cv, "nn").mean_mm <= 1.3);
  CHECK(row(cv, "nn").paired_diff_mm < -row(cv, "nn").paired_se_mm);
}

TEST_CASE("real data: Motoman right, Method I's non-geometric terms stay physical under the prior", "[accuracy][real]") {
  const auto robot = io::load_robot_yaml(test::source_path("robots/motoman-right.yaml"));
  const auto m = io::measurements_from(io::read_csv(real_data("motoman-right-leica")), robot);
  calib::CalibrateOptions o;
  o.method = "method1";
  const auto largest_nongeometric = [](const io::Calibration& cal) {
    const ChainStructure s = cal.robot.structure();
    return cal.parameters.tail(s.size() - s.geometric_size()).cwiseAbs().maxCoeff();
  };
  const auto c = calib::calibrate(robot, m, o);
  const double worst = largest_nongeometric(c);
  INFO("largest non-geometric parameter " << worst * 1e3 << " mrad");
  CHECK(worst < 0.02);
  // Without the prior, a seventh revolute turntable took 731 mrad (its harmonics, for an axis that
  // never moves, fitted the noise: the prior held it). Locked, it has no harmonics to fit: the same
  // fit stays physical without the prior (7.5 mrad measured), and the prior moves it by little.
  o.lm.nongeometric_prior_rad = 0;
  const auto free = calib::calibrate(robot, m, o);
  INFO("without the prior: " << largest_nongeometric(free) * 1e3 << " mrad");
  CHECK(largest_nongeometric(free) < 0.02);
  CHECK(free.robot.structure().gear(0) == -1);
}

TEST_CASE("real data: Motoman left, geometric stays <= 0.09 mm held out and auto never loses to it", "[accuracy][real]") {
  const std::string csv = real_data("motoman-left-leica");
  const auto robot = io::load_robot_yaml(test::source_path("robots/motoman-left.yaml"));
  const auto m = io::measurements_from(io::read_csv(csv), robot);
  calib::CalibrateOptions o;
  o.method = "auto";
  const auto c = calib::calibrate(robot, m, o);
  const auto& cv = *c.fit.cross_validation;
  INFO(cv.shipped << ": " << cv.reason);
  CHECK(row(cv, "geometric").mean_mm <= 0.09);
  CHECK(row(cv, cv.shipped).mean_mm <= row(cv, "geometric").mean_mm);
}

TEST_CASE("twin, four seeds: auto's Trials 1 and 3 are never worse than geometric's", "[accuracy][twin]") {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    experiments::ExperimentOptions o;
    o.twin_path = test::source_path("twins/default.yaml");
    o.twin_seed = seed;
    o.quiet = true;
    o.methods = {"geometric", "auto"};
    const auto r = experiments::run_experiment(o);
    INFO("twin seed " << seed << "\n" << experiments::format_table(r));
    for (int t : {1, 3}) CHECK(r.at("auto", t).mean_m <= r.at("geometric", t).mean_m);
  }
}

TEST_CASE("twin, k = 8 over 10 seeds: the accuracy criterion with the twin's prior, <= 0.75x the random median, <= 2x the grid",
          "[accuracy][twin][selection]") {
  experiments::SelectionExperimentOptions o;
  o.twin_path = test::source_path("twins/default.yaml");
  o.ks = {};  // Fig. 12/13 are not what this asserts
  o.quiet = true;
  const auto r = experiments::run_selection_experiment(o);
  INFO(experiments::format_selection_table(r));
  const auto& a = r.accuracy8;
  REQUIRE(a.chosen.runs == 10);
  REQUIRE(a.random_map.runs == 20);
  CHECK(a.chosen.failed == 0);
  const double grid = r.find(100, "grid").error_mean_m;
  CHECK(a.chosen.error_mean_m <= 0.75 * a.random_map.error_median_m);
  CHECK(a.chosen.error_mean_m <= 2.0 * grid);
  // Under today's unregularised fit the random sets are no better than with the prior.
  CHECK(a.random_map.error_median_m <= a.random_plain.error_median_m);
}

namespace {
// The candidate experiment on a fixed split (seed 2022, a third held out) with the shipped
// defaults: geometric calibrations regularised by the description's tolerances, sets chosen by
// the accuracy criterion with the unmodelled field the candidates show (the default of
// select-points with tolerances: the GA polished by the exchange, row "acc-ga+x").
experiments::CandidateExperimentResult few_pose_experiment(const std::string& robot_path, const std::string& set, std::vector<int> ks) {
  experiments::CandidateExperimentOptions o;
  o.robot_path = robot_path;
  o.measurements_path = real_data(set);
  o.ks = std::move(ks);
  o.random_sets = 60;
  o.optimiser_runs = 3;
  o.o4 = false;  // not what these tests assert
  o.independent_rows = false;
  o.quiet = true;
  return experiments::run_candidate_experiment(o);
}
// The same robot without its tolerances: today's unregularised fit.
std::string without_tolerances(const std::string& robot_path) {
  auto r = io::load_robot_yaml(robot_path);
  r.tolerances = {};
  const std::string p = "/tmp/pa10_test_" + std::filesystem::path(robot_path).stem().string() + "_no_tolerances.yaml";
  std::ofstream(p) << io::robot_to_yaml(r);
  return p;
}
}  // namespace

TEST_CASE("real data: Motoman right, few poses: the prior and the accuracy criterion reach the issue's bounds at k = 8, 12, 20",
          "[accuracy][real][selection]") {
  const std::string robot = test::source_path("robots/motoman-right.yaml");
  const auto r = few_pose_experiment(robot, "motoman-right-leica", {8, 12, 20});
  INFO("field fitted to the candidates: length " << r.field.length_m * 1e3 << " mm, nugget " << r.field.nugget);
  CHECK(r.field.length_m > 0.2);  // a smooth field, as on all shared poses (robots/motoman-right.yaml)
  const auto old = few_pose_experiment(without_tolerances(robot), "motoman-right-leica", {8});
  const double all = r.find(static_cast<int>(r.candidates), "all").error_mean_m;
  const double old_random8 = old.find(8, "random").error_median_m;
  // Plentiful data: the prior changes nothing (all candidates, with and without it).
  CHECK(std::abs(all - old.find(static_cast<int>(old.candidates), "all").error_mean_m) < 0.01 * all);
  for (int k : {8, 12, 20}) {
    const auto& chosen = r.find(k, "acc-ga+x");
    const auto& random = r.find(k, "random");
    INFO("k = " << k << ": chosen " << chosen.error_mean_m * 1e3 << " mm, random median " << random.error_median_m * 1e3
                << " mm, all " << all * 1e3 << " mm, unregularised random median (k = 8) " << old_random8 * 1e3
                << " mm, predicted " << chosen.predicted_mean_m * 1e3 << " mm");
    CHECK(chosen.failed == 0);
    if (k <= 12) CHECK(chosen.error_mean_m <= (k == 8 ? 1.35 : 1.25) * all);
    CHECK(chosen.error_mean_m <= random.error_median_m);
    if (k == 8) CHECK(chosen.error_mean_m <= 0.45 * old_random8);
    // The plan's prediction for the chosen sets.
    CHECK(std::abs(chosen.predicted_mean_m - chosen.error_mean_m) <= 0.25 * chosen.error_mean_m);
  }
}

TEST_CASE("real data: Motoman left, few poses: the chosen sets are no worse than random at every k, the plan within 25 %",
          "[accuracy][real][selection]") {
  const auto r = few_pose_experiment(test::source_path("robots/motoman-left.yaml"), "motoman-left-leica", {6, 8, 12});
  for (int k : {6, 8, 12}) {
    const auto& chosen = r.find(k, "acc-ga+x");
    INFO("k = " << k << ": chosen " << chosen.error_mean_m * 1e3 << " mm, random median " << r.find(k, "random").error_median_m * 1e3
                << " mm, predicted " << chosen.predicted_mean_m * 1e3 << " mm");
    CHECK(chosen.error_mean_m <= r.find(k, "random").error_median_m);
    CHECK(std::abs(chosen.predicted_mean_m - chosen.error_mean_m) <= 0.25 * chosen.error_mean_m);
  }
}
