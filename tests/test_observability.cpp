#include "pa10/calib/identification.hpp"
#include "pa10/calib/observability.hpp"
#include "pa10/calib/point_selection.hpp"
#include "pa10/calib/robot_io.hpp"
#include "pa10/calib/workspace.hpp"
#include "test_util.hpp"

#include "pa10/compensator/errors.hpp"

#include <catch2/catch.hpp>

#include <numbers>
#include <set>

#include <Eigen/SVD>

using namespace pa10;

namespace {
using Setup = test::NominalPa10;
}  // namespace

TEST_CASE("indices from hand-computed singular values", "[oi]") {
  Eigen::VectorXd sv(3);
  sv << 4, 2, 1;
  const auto o = calib::indices_from_singular_values(sv, 2);
  CHECK(o.O1 == Approx(2.0 / std::sqrt(2.0)));  // (4*2*1)^(1/3) / sqrt(2)
  CHECK(o.O2 == Approx(0.25));
  CHECK(o.O3 == Approx(1.0));
  CHECK(o.O4 == Approx(0.25));
  CHECK(o.effective_rank == 3);
  // A diagonal B: the fast O1 (via Cholesky of B^T B) equals the definition.
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(6, 3);
  B(0, 0) = 4;
  B(1, 1) = 2;
  B(5, 2) = 1;
  CHECK(calib::observability_index(B, 2) == Approx(o.O1).epsilon(1e-12));
  // Rank-deficient: O1 is 0, never NaN.
  B(5, 2) = 0;
  CHECK(calib::observability_index(B, 2) == 0.0);
}

TEST_CASE("indices agree with a brute-force SVD of a finite-difference Jacobian", "[oi]") {
  Setup s;
  const auto q = s.grid_q();
  const auto id = calib::analyse_identifiability(s.m, q, geometric_mask(), 1e-3);
  const auto sc = calib::column_scaling(s.m, q, id.identifiable);
  const auto o = calib::observability(s.m, q, sc);
  // Independent: finite differences of FK, own scaling, Eigen's BDC SVD.
  const Eigen::Index n = static_cast<Eigen::Index>(id.identifiable.size());
  Eigen::MatrixXd B(3 * q.size(), n);
  const double h = 1e-6;
  for (Eigen::Index k = 0; k < n; ++k) {
    ParamVector pp = s.m.parameters(), pm = pp;
    pp[id.identifiable[k]] += h;
    pm[id.identifiable[k]] -= h;
    const KinematicModel mp(pp), mm(pm);
    for (std::size_t i = 0; i < q.size(); ++i) B.block<3, 1>(3 * i, k) = (mp.position(q[i]) - mm.position(q[i])) / (2 * h);
    B.col(k) /= std::sqrt(B.col(k).squaredNorm() / static_cast<double>(q.size()));
  }
  const Eigen::VectorXd sv = Eigen::BDCSVD<Eigen::MatrixXd>(B).singularValues();
  double logsum = 0;
  for (Eigen::Index i = 0; i < n; ++i) logsum += std::log(sv[i]);
  const double O1 = std::exp(logsum / static_cast<double>(n)) / std::sqrt(static_cast<double>(q.size()));
  CHECK(o.O1 == Approx(O1).epsilon(1e-6));
  CHECK(o.O2 == Approx(sv[n - 1] / sv[0]).epsilon(1e-5));
  CHECK(o.O3 == Approx(sv[n - 1]).epsilon(1e-5));
  CHECK(o.O4 == Approx(sv[n - 1] * sv[n - 1] / sv[0]).epsilon(1e-5));
  CHECK(calib::observability_index(calib::scaled_jacobian(s.m, q, sc), q.size()) == Approx(o.O1).epsilon(1e-9));
  // The paper found 23 effective parameters of 37 on this grid.
  CHECK(id.effective_rank == 23);
}

TEST_CASE("GA: deterministic per seed, far above random sets, exchange as good on the same budget", "[ga]") {
  Setup s;
  const calib::Box box{Vector3d(0.3, -0.1, 0.45), Vector3d(0.7, 0.3, 0.75)};
  calib::PointSelectionProblem prob(s.m, s.lim, s.r.reference_posture_rad, s.T, box, {});
  calib::GaSettings g;
  g.seed = 4;
  const auto a = calib::select_points_ga(prob, g);
  const auto b = calib::select_points_ga(prob, g);
  CHECK(a.codes == b.codes);
  CHECK(a.oi == b.oi);
  REQUIRE(a.history.size() == 1001);
  for (std::size_t i = 1; i < a.history.size(); ++i) CHECK(a.history[i].best >= a.history[i - 1].best);  // elitism
  std::mt19937_64 rng(99);
  double mean = 0;
  for (int i = 0; i < 50; ++i) mean += prob.fitness(calib::random_codes(8, rng)) / 50;
  INFO("GA O1 " << a.oi << ", random mean " << mean);
  CHECK(a.oi > 2.0 * mean);  // measured 2.9x (the paper reports 5.8x; see docs/observability.md)
  const auto ex = calib::select_points_exchange(prob, 8, 9, 6006, 4);
  CHECK(ex.oi > 0.9 * a.oi);
  // The (1+1)-ES: at least the GA's O1 on half the GA's budget.
  const auto es = calib::select_points_es(prob, 8, 3003, 4);
  CHECK(es.oi > 0.97 * a.oi);
  // Every chosen point is reachable.
  for (auto c : a.codes) {
    Vector7d q;
    CHECK(prob.joints(c, q));
  }
}

TEST_CASE("GA: a box out of reach is refused, partly unreachable points are penalised", "[ga]") {
  Setup s;
  const calib::Box far{Vector3d(2.0, 2.0, 2.0), Vector3d(2.4, 2.4, 2.3)};  // beyond the reach
  CHECK_THROWS_WITH(calib::PointSelectionProblem(s.m, s.lim, s.r.reference_posture_rad, s.T, far, {}),
                    Catch::Contains("reachable"));
  // A box that sticks out of the workspace: the GA keeps only reachable points.
  const calib::Box big{Vector3d(0.3, -0.1, 0.45), Vector3d(1.3, 0.3, 0.75)};
  calib::PointSelectionProblem prob(s.m, s.lim, s.r.reference_posture_rad, s.T, big, {});
  // A point out of reach is repaired toward the centre, into reach.
  const std::uint32_t out = prob.encode(Vector3d(1.3, 0.3, 0.75));
  Vector7d q;
  REQUIRE(prob.joints(out, q));
  CHECK(prob.repaired(out) != out);
  CHECK((s.m.position(q) - s.T * prob.decode(prob.repaired(out))).norm() < 1e-9);
  CHECK((s.T * prob.decode(out) - s.m.position(q)).norm() > 0.05);
  calib::GaSettings g;
  g.generations = 300;
  const auto r = calib::select_points_ga(prob, g);
  for (auto c : r.codes) CHECK(prob.joints(c, q));
}

TEST_CASE("candidate selection: codes cover every candidate, repeats count once, O1 equals the SVD", "[ga]") {
  Setup s;
  std::vector<Vector7d> qs;
  for (const auto& p : calib::paper_grid_base()) {
    const auto ik = solve_position_ik(s.m, s.lim, s.T * p, s.r.reference_posture_rad, s.r.reference_posture_rad);
    REQUIRE(ik.status == IkStatus::kConverged);
    qs.push_back(ik.q_rad);
  }
  calib::CandidateSelectionProblem prob(s.m, qs, {});
  REQUIRE(prob.size() == 100);
  CHECK(prob.bits_per_point() == 7);
  CHECK(prob.scaling().params.size() == 23);  // as on the box's grid (the paper's 23)
  std::vector<int> hits(100, 0);
  for (std::uint32_t c = 0; c < 128; ++c) {
    REQUIRE(prob.index(c) < 100);
    ++hits[prob.index(c)];
  }
  for (std::size_t i = 0; i < 100; ++i) {
    CHECK(hits[i] >= 1);
    CHECK(hits[i] <= 2);
    CHECK(prob.index(prob.code_of(i)) == i);
  }
  // O1 of the chosen rows against an SVD of their scaled Jacobian.
  const std::vector<std::size_t> pick{3, 17, 24, 40, 55, 61, 78, 90, 99};
  std::vector<std::uint32_t> codes;
  std::vector<Vector7d> q9;
  for (auto i : pick) {
    codes.push_back(prob.code_of(i));
    q9.push_back(qs[i]);
  }
  const double o9 = calib::observability(s.m, q9, prob.scaling(), 1e-3).O1;
  CHECK(prob.fitness(codes) == Approx(o9).epsilon(1e-9));
  // A repeat adds no rows and costs (distinct / k)^2.
  codes.push_back(codes[4]);
  CHECK(prob.fitness(codes) == Approx(o9 * 0.81).epsilon(1e-9));
  // Too few distinct candidates for the parameters: O1 = 0.
  CHECK(prob.fitness(std::vector<std::uint32_t>(8, codes[0])) == 0.0);
  // O4 = sigma_n^2 / sigma_1 of the same rows (the SVD's), 0 with fewer equations than parameters.
  calib::CandidateSelectionProblem prob4(s.m, qs, prob.scaling().params, calib::CandidateSelectionProblem::Index::kO4);
  codes.pop_back();
  const double o4 = calib::observability(s.m, q9, prob.scaling(), 1e-3).O4;
  REQUIRE(o4 > 0);
  CHECK(prob4.fitness(codes) == Approx(o4).epsilon(1e-6));
  CHECK(prob4.fitness(std::vector<std::uint32_t>(codes.begin(), codes.begin() + 7)) == 0.0);  // 21 equations, 23 parameters
  codes.push_back(codes[4]);
  // GA and exchange over the candidates: deterministic, far above random subsets.
  calib::GaSettings g;
  g.seed = 5;
  const auto a = calib::select_points_ga(prob, g);
  CHECK(calib::select_points_ga(prob, g).codes == a.codes);
  std::mt19937_64 rng(7);
  double mean = 0;
  for (int i = 0; i < 50; ++i) mean += prob.fitness(calib::random_codes(8, prob.bits_per_point(), rng)) / 50;
  INFO("GA O1 " << a.oi << ", random mean " << mean);
  CHECK(a.oi > 2.0 * mean);
  const auto ex = calib::select_points_exchange(prob, 8, 0, 6006, 5);
  CHECK(ex.oi > 0.9 * a.oi);
  CHECK_THROWS_WITH(calib::CandidateSelectionProblem(s.m, {qs[0]}, {}), Catch::Contains("at least 2"));
}

TEST_CASE("residual structure: a constant offset correlates fully, alternating errors anti-correlate", "[oi]") {
  Setup s;
  const auto q = s.grid_q();
  std::vector<calib::Measurement> same, alternating;
  const Vector3d d(30e-6, -40e-6, 0);  // 50 um
  for (std::size_t i = 0; i < 25; ++i) {  // the bottom layer: a 5 x 5 grid, 100 mm apart
    const Vector3d p = s.m.position(q[i]);
    same.push_back({q[i], p - d, 0});
    const int ix = static_cast<int>(i % 5), iy = static_cast<int>(i / 5);
    alternating.push_back({q[i], p - ((ix + iy) % 2 ? d : Vector3d(-d)), 0});
  }
  const auto a = calib::residual_structure(s.m, same);
  CHECK(a.neighbour_correlation == Approx(1.0).epsilon(1e-12));
  CHECK(a.rms_per_axis_m == Approx(50e-6 / std::sqrt(3.0)).epsilon(1e-9));
  CHECK(a.neighbour_distance_m == Approx(0.1).epsilon(1e-6));
  // On a checkerboard every nearest neighbour has the opposite error.
  CHECK(calib::residual_structure(s.m, alternating).neighbour_correlation == Approx(-1.0).epsilon(1e-12));
}

TEST_CASE("accuracy criterion: equals the posterior variance computed directly, falls with every pose, the plan is nested",
          "[ga]") {
  // Motoman right's tolerances on its nominal model; a handful of its workspace postures.
  const auto robot = calib::load_robot_yaml(test::source_path("robots/motoman-right.yaml"));
  const KinematicModel model(robot.nominal_parameters());
  const auto cand = calib::workspace_postures(robot, 40, 7);
  auto p = calib::accuracy_problem(robot, model, cand);
  // Direct: C = (B^T B / u^2 + diag(1/t^2))^-1 over the fit's parameters, V = mean_w trace(J_w C J_w^T).
  const calib::LmSettings s = calib::geometric_settings(robot, {});
  const auto params = calib::analyse_identifiability(model, s.design_postures, geometric_mask(), s.relative_threshold).identifiable;
  const auto n = static_cast<Eigen::Index>(params.size());
  const auto B = [&](const std::vector<Vector7d>& q) {
    const Eigen::MatrixXd full = calib::stacked_parameter_jacobian(model, q);
    Eigen::MatrixXd b(full.rows(), n);
    for (Eigen::Index c = 0; c < n; ++c) b.col(c) = full.col(params[static_cast<std::size_t>(c)]);
    return b;
  };
  const std::vector<std::size_t> set{3, 11, 17, 29, 35};
  std::vector<Vector7d> qs;
  std::vector<std::uint32_t> codes;
  for (auto i : set) {
    qs.push_back(cand[i]);
    codes.push_back(p.code_of(i));
  }
  Eigen::MatrixXd info = B(qs).transpose() * B(qs) / (s.prior_noise_m * s.prior_noise_m);
  for (Eigen::Index c = 0; c < n; ++c) info(c, c) += 1.0 / std::pow(s.prior_std[params[static_cast<std::size_t>(c)]], 2);
  const Eigen::MatrixXd W = B(cand);
  const double v = (W * info.inverse() * W.transpose()).trace() / static_cast<double>(cand.size());
  CHECK(p.predicted_rms_m(codes) == Approx(std::sqrt(v)).epsilon(1e-6));
  CHECK(p.fitness(codes) == Approx(1.0 / std::sqrt(v)).epsilon(1e-6));
  // A repeat adds nothing and is charged; one more distinct pose lowers the variance.
  auto rep = codes;
  rep.push_back(codes.front());
  CHECK(p.predicted_rms_m(rep) == Approx(p.predicted_rms_m(codes)));
  CHECK(p.fitness(rep) < p.fitness(codes));
  auto more = codes;
  more.push_back(p.code_of(0));
  CHECK(p.predicted_rms_m(more) < p.predicted_rms_m(codes));
  // No pose: the prior alone, finite.
  CHECK(std::isfinite(p.predicted_rms_m({})));
  // The plan: every k adds one candidate, the curve falls, the chosen k is the first to reach the target.
  const double u = robot.tolerances.unmodelled_m;
  const auto plan = calib::plan_selection(p, u, 30, 2.9e-3);
  REQUIRE(plan.curve.size() == 30);
  for (std::size_t k = 1; k < plan.curve.size(); ++k) CHECK(plan.curve[k].model_rms_m <= plan.curve[k - 1].model_rms_m);
  CHECK(std::set<std::size_t>(plan.order.begin(), plan.order.end()).size() == 30);
  CHECK(plan.floor_mean_m == Approx(calib::predicted_mean_error_m(0.0, u)));
  CHECK(plan.floor_mean_m == Approx(2.0 * std::sqrt(2.0 / std::numbers::pi) * u));
  REQUIRE(plan.chosen_k > 0);
  CHECK(plan.curve[static_cast<std::size_t>(plan.chosen_k - 1)].predicted_mean_m <= 2.9e-3);
  if (plan.chosen_k > 1) CHECK(plan.curve[static_cast<std::size_t>(plan.chosen_k - 2)].predicted_mean_m > 2.9e-3);
  // A target below the floor: no k.
  CHECK(calib::plan_selection(p, u, 30, 0.5 * plan.floor_mean_m).chosen_k == 0);
  // Without tolerances the criterion is refused by name.
  CHECK_THROWS_WITH(calib::accuracy_problem(calib::load_robot_yaml(test::source_path("robots/pa10-7c.yaml")), model, cand),
                    Catch::Contains("no tolerances"));
}

TEST_CASE("regularised geometric fit: defined for fewer equations than parameters, unchanged with many poses", "[calib]") {
  const auto robot = calib::load_robot_yaml(test::source_path("robots/motoman-right.yaml"));
  const auto m = calib::measurements_from(calib::read_csv(std::string(PA10_SHARED_DIR) + "/data/motoman-right-leica/measurements.csv"));
  // 5 poses: 15 equations for the workspace's parameters. Unregularised this is refused; with
  // the prior it is an estimate that is no worse than the registered nominal model elsewhere.
  const std::vector<calib::Measurement> few(m.begin(), m.begin() + 5), rest(m.begin() + 5, m.end());
  calib::LmSettings plain;
  plain.use_tolerances = false;
  // Unregularised, the few poses are interpolated (the noise fitted exactly); with the prior not.
  const auto interp = calib::calibrate_geometric(robot, few, plain);
  CHECK(interp.after.rms_m < 1e-3 * robot.tolerances.unmodelled_m);
  const auto fit = calib::calibrate_geometric(robot, few);
  CHECK(fit.after.rms_m > 0.1 * robot.tolerances.unmodelled_m);
  CHECK(fit.identified.count() > 15);
  CHECK(std::isfinite(calib::model_errors(KinematicModel(fit.parameters), rest).mean_m));
  // The posterior sigma: positive, and never above the prior (data can only tighten it).
  const ParamVector prior = calib::geometric_settings(robot, {}).prior_std;
  const auto sd = calib::posterior_parameter_std(KinematicModel(fit.parameters), few, fit.identified, prior, robot.tolerances.unmodelled_m);
  for (int i = 0; i < kNumGeometricParams; ++i) {
    if (fit.identified.test(i)) {
      CHECK(sd[i] > 0);
      CHECK(sd[i] <= prior[i] * (1 + 1e-9));
    }
  }
  // Many poses: the fit explains the data as well with the prior as without (the held-out
  // comparison is in tests/test_accuracy.cpp).
  const auto a = calib::calibrate_geometric(robot, m), b = calib::calibrate_geometric(robot, m, plain);
  INFO("mean residual over the 391 poses: " << a.after.mean_m * 1e3 << " mm with the prior, " << b.after.mean_m * 1e3 << " without");
  CHECK(std::abs(a.after.mean_m - b.after.mean_m) < 0.01 * b.after.mean_m);
}
