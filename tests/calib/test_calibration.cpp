#include <nlohmann/json.hpp>
#include "pa10/experiments/experiment.hpp"
#include "pa10/io/calibration_file.hpp"
#include "pa10/io/csv.hpp"
#include "pa10/calib/identification.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/vcan/twin.hpp"
#include "test_util.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <numeric>

using namespace pa10;

namespace {
vcan::DigitalTwin default_twin() {
  const auto cfg = vcan::load_twin_config(test::source_path("twins/default.yaml"));
  return vcan::DigitalTwin(io::load_robot_yaml(cfg.robot_path), cfg);
}

std::vector<io::Measurement> grid_measurements(const vcan::DigitalTwin& twin, unsigned seed) {
  return vcan::measure_teaching_grid(twin, seed);
}
}  // namespace

TEST_CASE("the twin is deterministic per seed and differs from the nominal model", "[twin]") {
  const auto a = default_twin();
  const auto b = default_twin();
  CHECK(a.true_parameters() == b.true_parameters());
  const ParamVector nominal = a.nominal().nominal_parameters();
  const ChainStructure s = a.nominal().structure();
  CHECK((a.true_parameters().head(s.geometric_size()) - nominal.head(s.geometric_size())).norm() > 1e-3);
  CHECK(a.true_parameters().tail(s.size() - s.geometric_size()).norm() > 1e-4);
  std::mt19937_64 r1(5), r2(5);
  const JointVector q = a.nominal().reference_posture_rad;
  CHECK(a.measure(q, r1) == b.measure(q, r2));
  // Tracker noise of the SMART310 class: about 5 ppm of ~2 m, i.e. ~10 um, not mm.
  std::mt19937_64 r3(9);
  double worst = 0;
  for (int i = 0; i < 200; ++i) worst = std::max(worst, (a.measure(q, r3) - a.true_position(q)).norm());
  CHECK(worst < 1e-4);
  CHECK(worst > 1e-6);
}

TEST_CASE("geometric calibration recovers a noise-free geometric twin exactly", "[calib]") {
  // Only geometric deviations and no noise: the fit must reach the noise-free floor.
  auto cfg = vcan::load_twin_config(test::source_path("twins/default.yaml"));
  cfg.gear_scale = cfg.compliance_scale = cfg.unmodelled_scale = cfg.tracker_scale = 0.0;
  cfg.visit_scatter_m = 0.0;  // the positioning scatter is noise too
  const vcan::DigitalTwin twin(io::load_robot_yaml(cfg.robot_path), cfg);
  const auto m = grid_measurements(twin, 1);
  // Noise-free data identify even the weak directions: fix only the structural zeros.
  calib::LmOptions lm;
  lm.relative_threshold = 1e-9;
  lm.max_iterations = 3000;
  const auto fit = calib::calibrate_geometric(twin.nominal(), m, lm);
  INFO("after " << fit.after.max * 1e3 << " mm, " << fit.termination);
  CHECK(fit.before.mean > 1e-3);
  CHECK(fit.after.max < 1e-6);
  CHECK(fit.converged);
}

TEST_CASE("identifiability on the 100-point grid names the unidentifiable parameters", "[calib]") {
  const auto twin = default_twin();
  const auto m = grid_measurements(twin, 1);
  const auto fit = calib::calibrate_geometric(twin.nominal(), m);
  const auto& id = fit.identifiability;
  CHECK(id.candidates.size() == 37);
  CHECK(id.identifiable.size() + id.unidentifiable.size() == 37);
  CHECK(static_cast<int>(id.identifiable.size()) == id.effective_rank);
  CHECK(id.singular_values.size() == 37);
  // Structural redundancies that hold for any data: base yaw vs joint 1 offset, base z vs d1.
  auto fixed = [&](const char* n) {
    return std::count(id.unidentifiable.begin(), id.unidentifiable.end(), test::pa10_chain().parameter_index(n)) == 1;
  };
  CHECK((fixed("base_yaw") || fixed("j1_theta")));
  CHECK((fixed("base_z") || fixed("j1_d")));
  CHECK(id.effective_rank >= 20);
  CHECK(id.effective_rank <= 31);
  // The singular values below the threshold are exactly the dropped count.
  int below = 0;
  for (Eigen::Index i = 0; i < id.singular_values.size(); ++i) {
    below += id.singular_values[i] <= id.relative_threshold * id.singular_values[0];
  }
  CHECK(below == static_cast<int>(id.unidentifiable.size()));
}

TEST_CASE("too few measurements: the calibration says so and returns nothing", "[calib]") {
  const auto twin = default_twin();
  auto m = grid_measurements(twin, 1);
  m.resize(2);
  CHECK_THROWS_AS(calib::calibrate_geometric(twin.nominal(), m), NumericalError);
}

TEST_CASE("real data: Motoman left arm geometric calibration on a 2/3 - 1/3 split", "[calib][real]") {
  const auto robot = test::motoman_robot();
  const auto all = io::measurements_from(
      io::read_csv(std::string(PA10_DATA_DIR) + "/motoman-left-leica/measurements.csv"), robot);
  REQUIRE(all.size() == 208);
  std::vector<std::size_t> idx(all.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::mt19937_64 rng(2022);
  std::shuffle(idx.begin(), idx.end(), rng);
  std::vector<io::Measurement> train, test;
  for (std::size_t k = 0; k < idx.size(); ++k) (k < idx.size() * 2 / 3 ? train : test).push_back(all[idx[k]]);
  const ParamVector registered = calib::register_base(robot.nominal_model(), train).parameters();
  const auto before = calib::model_errors(KinematicModel(robot.structure(), registered), test);
  const auto fit = calib::calibrate_geometric(robot, train);
  const auto after = calib::model_errors(fit.model(), test);
  INFO("test mean error: registered nominal " << before.mean * 1e3 << " mm, calibrated " << after.mean * 1e3
                                              << " mm; rank " << fit.identifiability.effective_rank);
  CHECK(before.mean > 0.25e-3);
  CHECK(before.mean < 0.6e-3);
  CHECK(after.mean <= 0.09e-3);
  // The turntable never moves in this set: its offset cannot be identified.
  CHECK(std::count(fit.identifiability.unidentifiable.begin(), fit.identifiability.unidentifiable.end(),
                   test::pa10_chain().parameter_index("j1_theta")) + std::count(fit.identifiability.unidentifiable.begin(),
                   fit.identifiability.unidentifiable.end(), test::pa10_chain().parameter_index("base_yaw")) >= 1);
}

TEST_CASE("real data: points chosen by O1 among the Motoman poses calibrate better than random ones", "[calib][real][ga]") {
  // Issue 4 on measurements no simulator made: a seeded third of the 208 poses is held out; sets
  // of 8 are chosen among the other 139; each is calibrated from its own measurements and
  // verified on the held-out poses. Measured: GA O1 1.8x the random mean; GA error 0.102 mm
  // (10 seeds) against 0.132 mm for random sets and 0.072 mm for all 139 (1.41x).
  experiments::CandidateExperimentOptions o;
  o.robot_path = test::source_path("robots/motoman-left.yaml");
  o.measurements_path = std::string(PA10_DATA_DIR) + "/motoman-left-leica/measurements.csv";
  o.ks = {8};
  o.o4 = false;
  o.quiet = true;
  const auto r = experiments::run_candidate_experiment(o);
  INFO(experiments::format_candidate_table(r));
  REQUIRE(r.candidates == 139);
  REQUIRE(r.test == 69);
  const auto& every = r.find(139, "all");
  const auto& rnd = r.find(8, "random");
  const auto& ga = r.find(8, "ga");
  const auto& ex = r.find(8, "exchange");
  CHECK(every.error_mean_m < 0.09e-3);
  CHECK(rnd.failed == 0);
  CHECK(ga.failed == 0);
  CHECK(ga.oi > 1.5 * rnd.oi);
  CHECK(ex.oi >= ga.oi);
  CHECK(ga.error_mean_m < 0.85 * rnd.error_mean_m);
  CHECK(ga.error_mean_m < 1.5 * every.error_mean_m);
  CHECK(ex.error_mean_m < 1.6 * every.error_mean_m);
  // What the geometric model leaves on this robot changes from pose to pose (measured 0.22).
  CHECK(r.residuals.neighbour_correlation < 0.4);
}

TEST_CASE("calibration file round-trips and rejects broken content by field", "[calibfile]") {
  const auto twin = default_twin();
  const auto m = grid_measurements(twin, 1);
  calib::CalibrateOptions o;
  o.method = "nn";
  const auto c = calib::calibrate(twin.nominal(), m, o);
  const std::string path = "/tmp/pa10_cal_" + std::to_string(::getpid()) + ".json";
  io::save_calibration(path, c);
  const auto back = io::load_calibration(path);
  CHECK(back.method == "nn");
  CHECK((back.parameters - c.parameters).norm() == 0.0);
  CHECK(back.identified == c.identified);
  REQUIRE(back.network);
  CHECK((back.network->W1 - c.network->W1).norm() == 0.0);
  // The fit statistics are typed and survive the file.
  REQUIRE(c.fit.geometric);
  REQUIRE(back.fit.geometric);
  CHECK(back.fit.geometric->effective_rank == c.fit.geometric->effective_rank);
  CHECK(back.fit.geometric->unidentifiable == c.fit.geometric->unidentifiable);
  CHECK(back.fit.geometric->singular_values_scaled == c.fit.geometric->singular_values_scaled);
  CHECK(back.fit.geometric->mean_after_mm == c.fit.geometric->mean_after_mm);
  REQUIRE(back.fit.network);
  CHECK(back.fit.network->epochs == c.fit.network->epochs);
  CHECK(back.fit.network->input == c.fit.network->input);
  CHECK_FALSE(back.fit.method1);
  const auto p1 = io::make_compensator_params(c);
  const auto p2 = io::make_compensator_params(back);
  const Vector3d target = m[10].p_tracker_m;
  CompensatorWorkspace w1, w2;
  JointVector q1(p1.model.joints()), q2(p2.model.joints());
  CHECK(correct(p1, w1, target, q1) == CorrectionStatus::kOk);
  CHECK(correct(p2, w2, target, q2) == CorrectionStatus::kOk);
  CHECK(q1 == q2);
  std::remove(path.c_str());

  auto j = io::to_json(c);
  CHECK(io::from_json(j, "c.json").fit.geometric->effective_rank == c.fit.geometric->effective_rank);
  auto expect = [&](nlohmann::json bad, const std::string& part) {
    try {
      io::from_json(bad, "c.json");
      FAIL("accepted: " << part);
    } catch (const FileError& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(part) != std::string::npos);
    }
  };
  auto bad = j;
  bad["version"] = 99;
  expect(bad, "version");
  bad = j;
  bad["parameters"].erase(3);
  expect(bad, "expected 68 parameters");
  bad = j;
  bad["parameters"][5]["value"] = "x";
  expect(bad, "parameters[5].value");
  bad = j;
  bad["network"]["W1"].erase(0);
  expect(bad, "network.W1");
  bad = j;
  bad["network"]["b2"][3] = nullptr;
  expect(bad, "network.b2[3]");
  bad = j;
  bad["network"]["input_scale"][0] = -1.0;
  expect(bad, "network.input_scale");
  bad = j;
  bad["parameters"][0]["name"] = "j1_d";
  expect(bad, "parameters[0].name");
  bad = j;
  bad["fit"]["geometric"]["effective_rank"] = "many";
  expect(bad, "fit.geometric");
}

TEST_CASE("the paper's experiment on the default twin: ordering and bounds", "[experiment]") {
  experiments::ExperimentOptions o;
  o.twin_path = test::source_path("twins/default.yaml");
  o.quiet = true;
  const auto r = experiments::run_experiment(o);
  INFO(experiments::format_table(r));
  const double nominal = r.at("nominal", 1).mean_m, geo = r.at("geometric", 1).mean_m,
               m1 = r.at("method1", 1).mean_m, nn = r.at("nn", 1).mean_m;
  CHECK(nominal > 3e-3);
  CHECK(nominal < 8e-3);
  CHECK(geo <= 0.30e-3);
  CHECK(m1 < geo);
  CHECK(nn < geo);
  // Issue 12: the fixed network and the residual model on the default twin, Trial 1.
  CHECK(nn <= 0.14e-3);
  CHECK(std::min({m1, nn, r.at("residual", 1).mean_m}) <= 0.11e-3);
  for (int t : {1, 3}) CHECK(r.at("auto", t).mean_m <= r.at("geometric", t).mean_m);
  for (const auto& t : r.trials) CHECK(t.refused == 0);
  CHECK(r.geometric_seconds < 0.5);  // loose sanity; the benchmark measures it
}

TEST_CASE("calibration methods are objects in one registry: names, order, labels, unknown names refused by name", "[calibration]") {
  const auto& names = calib::calibration_methods();
  REQUIRE(names == std::vector<std::string>{"geometric", "method1", "nn", "residual", "method1_residual", "residual_time"});
  for (const auto* m : calib::calibration_method_registry()) {
    CHECK(&calib::calibration_method(m->name()) == m);
    CHECK(calib::method_label(m->name()) == m->label());
  }
  CHECK(calib::calibration_method("method1").estimates_non_geometric());
  CHECK_FALSE(calib::calibration_method("residual").estimates_non_geometric());
  CHECK(calib::calibration_method("residual_time").needs_time());
  CHECK_FALSE(calib::calibration_method("residual").needs_time());
  CHECK(calib::method_label("nominal") == "nominal (registered)");
  try {
    calib::calibration_method("gp");
    FAIL("an unknown method was found");
  } catch (const Error& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("unknown method 'gp' (geometric, method1, nn, residual, method1_residual, residual_time, auto)"));
  }
}
