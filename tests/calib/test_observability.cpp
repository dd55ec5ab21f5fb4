#include "pa10/calib/identification.hpp"
#include "pa10/calib/observability.hpp"
#include "pa10/calib/point_selection.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/calib/workspace.hpp"
#include "test_util.hpp"

#include "pa10/compensator/errors.hpp"

#include <catch2/catch.hpp>

#include <numbers>
#include <numeric>
#include <random>
#include <set>

#include <Eigen/Eigenvalues>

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
  const auto id = calib::analyse_identifiability(s.m, q, test::pa10_chain().geometric_mask(), 1e-3);
  const auto sc = calib::column_scaling(s.m, q, id.identifiable);
  const auto o = calib::observability(s.m, q, sc);
  // Independent: finite differences of FK, own scaling, the singular values from B^T B.
  const Eigen::Index n = static_cast<Eigen::Index>(id.identifiable.size());
  Eigen::MatrixXd B(3 * q.size(), n);
  const double h = 1e-6;
  for (Eigen::Index k = 0; k < n; ++k) {
    ParamVector pp = s.m.parameters(), pm = pp;
    pp[id.identifiable[k]] += h;
    pm[id.identifiable[k]] -= h;
    const KinematicModel mp(s.m.structure(), pp), mm(s.m.structure(), pm);
    for (std::size_t i = 0; i < q.size(); ++i) B.block<3, 1>(3 * i, k) = (mp.position(q[i]) - mm.position(q[i])) / (2 * h);
    B.col(k) /= std::sqrt(B.col(k).squaredNorm() / static_cast<double>(q.size()));
  }
  // The singular values as the roots of B^T B's eigenvalues (an algorithm apart from the
  // library's Jacobi SVD; B is well enough conditioned here, its squared condition under 1e8),
  // largest first.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(B.transpose() * B, Eigen::EigenvaluesOnly);
  const Eigen::VectorXd sv = eig.eigenvalues().reverse().cwiseMax(0).cwiseSqrt();
  CHECK(sv[0] * sv[0] / (sv[n - 1] * sv[n - 1]) < 1e8);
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
  calib::GaOptions g;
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
    JointVector q(s.m.joints());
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
  JointVector q(s.m.joints());
  REQUIRE(prob.joints(out, q));
  CHECK(prob.repaired(out) != out);
  CHECK((s.m.position(q) - s.T * prob.decode(prob.repaired(out))).norm() < 1e-9);
  CHECK((s.T * prob.decode(out) - s.m.position(q)).norm() > 0.05);
  calib::GaOptions g;
  g.generations = 300;
  const auto r = calib::select_points_ga(prob, g);
  for (auto c : r.codes) CHECK(prob.joints(c, q));
}

TEST_CASE("candidate selection: codes cover every candidate, repeats count once, O1 equals the SVD", "[ga]") {
  Setup s;
  std::vector<JointVector> qs;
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
  std::vector<JointVector> q9;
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
  calib::GaOptions g;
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
  std::vector<io::Measurement> same, alternating;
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
  // Motoman right's tolerances on its nominal model (independent unmodelled errors); a handful of its workspace postures.
  auto robot = io::load_robot_yaml(test::source_path("robots/motoman-right.yaml"));
  robot.tolerances.unmodelled_length_m = 0;
  const KinematicModel model = robot.nominal_model();
  const auto cand = calib::workspace_postures(robot, 40, 7);
  auto p = calib::accuracy_problem(robot, model, cand);
  // Direct: C = (B^T B / u^2 + diag(1/t^2))^-1 over the fit's parameters, V = mean_w trace(J_w C J_w^T).
  const calib::LmOptions s = calib::geometric_settings(robot, {});
  const auto params = calib::analyse_identifiability(model, s.design_postures, test::pa10_chain().geometric_mask(), s.relative_threshold).identifiable;
  const auto n = static_cast<Eigen::Index>(params.size());
  const auto B = [&](const std::vector<JointVector>& q) {
    const Eigen::MatrixXd full = calib::stacked_parameter_jacobian(model, q);
    Eigen::MatrixXd b(full.rows(), n);
    for (Eigen::Index c = 0; c < n; ++c) b.col(c) = full.col(params[static_cast<std::size_t>(c)]);
    return b;
  };
  const std::vector<std::size_t> set{3, 11, 17, 29, 35};
  std::vector<JointVector> qs;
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
  CHECK_THROWS_WITH(calib::accuracy_problem(io::load_robot_yaml(test::source_path("robots/pa10-7c.yaml")), model, cand),
                    Catch::Contains("no tolerances"));
}

TEST_CASE("regularised geometric fit: defined for fewer equations than parameters, unchanged with many poses", "[calib]") {
  const auto robot = io::load_robot_yaml(test::source_path("robots/motoman-right.yaml"));
  const auto m = io::measurements_from(io::read_csv(std::string(PA10_DATA_DIR) + "/motoman-right-leica/measurements.csv"), robot);
  // 5 poses: 15 equations for the workspace's parameters. Unregularised this is refused; with
  // the prior it is an estimate that is no worse than the registered nominal model elsewhere.
  const std::vector<io::Measurement> few(m.begin(), m.begin() + 5), rest(m.begin() + 5, m.end());
  calib::LmOptions plain;
  plain.use_tolerances = false;
  // Unregularised, the few poses are interpolated (the noise fitted exactly); with the prior not.
  const auto interp = calib::calibrate_geometric(robot, few, plain);
  CHECK(interp.after.rms < 1e-3 * robot.tolerances.unmodelled_m);
  const auto fit = calib::calibrate_geometric(robot, few);
  CHECK(fit.after.rms > 0.1 * robot.tolerances.unmodelled_m);
  CHECK(fit.identified.count() > 15);
  CHECK(std::isfinite(calib::model_errors(fit.model(), rest).mean));
  // The posterior sigma: positive, and never above the prior (data can only tighten it).
  const ParamVector prior = calib::geometric_settings(robot, {}).prior_std;
  const auto sd = calib::posterior_parameter_std(fit.model(), few, fit.identified, prior, robot.tolerances.unmodelled_m);
  for (int i = 0; i < test::pa10_chain().geometric_size(); ++i) {
    if (fit.identified.test(i)) {
      CHECK(sd[i] > 0);
      CHECK(sd[i] <= prior[i] * (1 + 1e-9));
    }
  }
  // Many poses: the fit explains the data as well with the prior as without (the held-out
  // comparison is in tests/test_accuracy.cpp).
  const auto a = calib::calibrate_geometric(robot, m), b = calib::calibrate_geometric(robot, m, plain);
  INFO("mean residual over the 391 poses: " << a.after.mean * 1e3 << " mm with the prior, " << b.after.mean * 1e3 << " without");
  CHECK(std::abs(a.after.mean - b.after.mean) < 0.01 * b.after.mean);
}

TEST_CASE("unmodelled field: the correlogram fit recovers the length and nugget of a known field, none in white noise", "[oi]") {
  // A smooth field of known covariance (random Fourier features of a Gaussian kernel, length 0.3 m,
  // per coordinate) plus independent noise carrying 30 % of the variance, at 500 random points of a
  // 1.6 m cube; ten realisations, since one realisation of a field in a finite box can look longer
  // or shorter than its kernel.
  const double length = 0.3, nugget = 0.3;
  const int features = 600;
  std::vector<double> lengths, nuggets;
  for (unsigned seed = 11; seed < 21; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n01(0, 1);
    std::uniform_real_distribution<double> box(0, 1.6), phase(0, 2 * std::numbers::pi);
    std::vector<Vector3d> w(features * 3);
    std::vector<double> b(features * 3), a(features * 3);
    for (std::size_t f = 0; f < w.size(); ++f) {
      w[f] = Vector3d(n01(rng), n01(rng), n01(rng)) / length;
      b[f] = phase(rng);
      a[f] = n01(rng);
    }
    std::vector<Vector3d> p, r, white;
    for (int i = 0; i < 500; ++i) {
      const Vector3d x(box(rng), box(rng), box(rng));
      Vector3d v = Vector3d::Zero();
      for (int c = 0; c < 3; ++c) {
        for (int f = 0; f < features; ++f) {
          const auto k = static_cast<std::size_t>(c * features + f);
          v[c] += std::sqrt(2.0 / features) * a[k] * std::cos(w[k].dot(x) + b[k]);
        }
      }
      const Vector3d e(n01(rng), n01(rng), n01(rng));
      p.push_back(x);
      r.push_back(1e-3 * (std::sqrt(1 - nugget) * v + std::sqrt(nugget) * e));
      white.push_back(1e-3 * e);
    }
    const auto f = calib::fit_unmodelled_field(p, r);
    INFO("seed " << seed << ": length " << f.length_m << " m, nugget " << f.nugget << ", rms " << f.rms_per_axis_m);
    CHECK(f.length_m > length / 2.5);
    CHECK(f.length_m < length * 2.5);
    CHECK(f.rms_per_axis_m == Approx(1e-3).epsilon(0.3));
    CHECK(f.pairs == 500u * 499u / 2u);
    lengths.push_back(f.length_m);
    nuggets.push_back(f.nugget);
    // Independent errors: no correlation length, or (nearly) all of the variance in the nugget.
    const auto g = calib::fit_unmodelled_field(p, white);
    INFO("white: length " << g.length_m << " m, nugget " << g.nugget);
    CHECK((g.length_m == 0 || g.nugget > 0.95));
    if (seed == 11) CHECK_THROWS_WITH(calib::fit_unmodelled_field(p, {}), Catch::Contains("500 positions, 0 residuals"));
  }
  std::sort(lengths.begin(), lengths.end());
  std::sort(nuggets.begin(), nuggets.end());
  const double median_length = 0.5 * (lengths[4] + lengths[5]), median_nugget = 0.5 * (nuggets[4] + nuggets[5]);
  INFO("median length " << median_length << " m, median nugget " << median_nugget);
  CHECK(median_length == Approx(length).epsilon(0.2));
  CHECK(median_nugget == Approx(nugget).margin(0.1));
}

TEST_CASE("accuracy criterion with a correlated field: equals a Monte Carlo of the linearised fit, rewards spread", "[ga]") {
  // The linear model the criterion assumes: theta ~ N(0, diag(t^2)), a field b with covariance
  // u^2 rho(d) per coordinate, y = J_S theta + b_S; the white-weighted MAP estimate; the error
  // J_w (theta - theta_hat) + b_w at the work poses (the candidates). The criterion's expected mean
  // square error must match the Monte Carlo average.
  auto robot = io::load_robot_yaml(test::source_path("robots/motoman-right.yaml"));
  robot.tolerances.unmodelled_length_m = 0.4;
  robot.tolerances.unmodelled_nugget = 0.25;
  const KinematicModel model = robot.nominal_model();
  const auto cand = calib::workspace_postures(robot, 30, 5);
  auto p = calib::accuracy_problem(robot, model, cand);
  REQUIRE(p.correlated());
  const calib::LmOptions s = calib::geometric_settings(robot, {});
  const auto params = calib::analyse_identifiability(model, s.design_postures, test::pa10_chain().geometric_mask(), s.relative_threshold).identifiable;
  const auto n = static_cast<Eigen::Index>(params.size());
  const Eigen::MatrixXd full = calib::stacked_parameter_jacobian(model, cand);
  Eigen::MatrixXd J(full.rows(), n);
  Eigen::VectorXd t(n);
  for (Eigen::Index c = 0; c < n; ++c) {
    J.col(c) = full.col(params[static_cast<std::size_t>(c)]);
    t[c] = s.prior_std[params[static_cast<std::size_t>(c)]];
  }
  const double u = s.prior_noise_m;
  const auto N = static_cast<Eigen::Index>(cand.size());
  Eigen::MatrixXd R(N, N);
  for (Eigen::Index i = 0; i < N; ++i) {
    for (Eigen::Index j = 0; j < N; ++j) {
      const double d2 = (model.position(cand[static_cast<std::size_t>(i)]) - model.position(cand[static_cast<std::size_t>(j)])).squaredNorm();
      R(i, j) = i == j ? 1.0 : 0.75 * std::exp(-d2 / (2 * 0.4 * 0.4));
    }
  }
  const Eigen::MatrixXd L = (R + 1e-12 * Eigen::MatrixXd::Identity(N, N)).llt().matrixL();
  const std::vector<std::size_t> set{2, 7, 13, 21, 26, 29};
  std::vector<std::uint32_t> codes;
  Eigen::MatrixXd JS(3 * static_cast<Eigen::Index>(set.size()), n);
  for (std::size_t a = 0; a < set.size(); ++a) {
    codes.push_back(p.code_of(set[a]));
    JS.middleRows(3 * static_cast<Eigen::Index>(a), 3) = J.middleRows(3 * static_cast<Eigen::Index>(set[a]), 3);
  }
  Eigen::MatrixXd info = JS.transpose() * JS / (u * u);
  info.diagonal() += t.cwiseInverse().cwiseAbs2();
  const Eigen::LLT<Eigen::MatrixXd> llt(info);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01(0, 1);
  double sum = 0;
  const int draws = 20000;
  for (int d = 0; d < draws; ++d) {
    Eigen::VectorXd theta(n);
    for (Eigen::Index c = 0; c < n; ++c) theta[c] = t[c] * n01(rng);
    Eigen::MatrixXd z(N, 3);
    for (Eigen::Index i = 0; i < N; ++i) {
      for (int c = 0; c < 3; ++c) z(i, c) = n01(rng);
    }
    const Eigen::MatrixXd field = u * L * z;  // N x 3
    Eigen::VectorXd b(3 * N);
    for (Eigen::Index i = 0; i < N; ++i) b.segment<3>(3 * i) = field.row(i).transpose();
    Eigen::VectorXd y(JS.rows());
    for (std::size_t a = 0; a < set.size(); ++a) {
      const auto i = static_cast<Eigen::Index>(set[a]);
      y.segment<3>(3 * static_cast<Eigen::Index>(a)) = J.middleRows(3 * i, 3) * theta + b.segment<3>(3 * i);
    }
    const Eigen::VectorXd est = llt.solve(JS.transpose() * y / (u * u));
    sum += (J * (theta - est) + b).squaredNorm() / static_cast<double>(N);
  }
  const double mc = sum / draws;
  INFO("Monte Carlo " << mc * 1e6 << " mm^2, criterion " << p.expected_square_error_m2(codes) * 1e6 << " mm^2");
  CHECK(p.expected_square_error_m2(codes) == Approx(mc).epsilon(0.03));
  CHECK(p.fitness(codes) == Approx(1.0 / std::sqrt(p.expected_square_error_m2(codes))));
  CHECK(p.predicted_mean_m(codes) == Approx(2.0 * std::sqrt(2.0 / std::numbers::pi) * std::sqrt(p.expected_square_error_m2(codes) / 3.0)));
  // Six poses clustered around one: less information than six spread ones under a smooth field.
  std::vector<std::size_t> near(cand.size());
  std::iota(near.begin(), near.end(), 0);
  const Vector3d c0 = model.position(cand[0]);
  std::sort(near.begin(), near.end(), [&](std::size_t a, std::size_t b) {
    return (model.position(cand[a]) - c0).norm() < (model.position(cand[b]) - c0).norm();
  });
  std::vector<std::uint32_t> clustered;
  for (std::size_t a = 0; a < set.size(); ++a) clustered.push_back(p.code_of(near[a]));
  CHECK(p.expected_square_error_m2(clustered) > p.expected_square_error_m2(codes));
  // The plan is nested and its floor is the prediction for all candidates.
  const auto plan = calib::plan_selection(p, u, 10, 0.0);
  REQUIRE(plan.curve.size() == 10);
  CHECK(plan.floor_mean_m == Approx(p.predicted_mean_m(p.exchange_candidates(0))));
  CHECK(std::set<std::size_t>(plan.order.begin(), plan.order.end()).size() == 10);
}

TEST_CASE("a tool's design: the stacked Jacobian of every reading, its weights, and the selection over it", "[oi][tool]") {
  Setup s;
  const auto qs = s.grid_q();
  // No tool: the plain stacked parameter Jacobian, row for row, and the same selection problem.
  const calib::Tool none;
  const Eigen::MatrixXd B = calib::design_jacobian(s.m, none, calib::design_measurements(s.m, none, qs), 1e-5, 1e-4);
  REQUIRE(B.rows() == 300);
  REQUIRE(B.cols() == s.m.structure().size());
  Vector3d p;
  ParamJacobian J;
  double worst = 0;
  for (std::size_t i = 0; i < qs.size(); ++i) {
    s.m.parameter_jacobian(qs[i], p, J);
    worst = std::max(worst, (B.middleRows(3 * static_cast<Eigen::Index>(i), 3) - J.leftCols(B.cols())).cwiseAbs().maxCoeff());
  }
  CHECK(worst < 1e-12);
  calib::CandidateSelectionProblem legacy(s.m, qs, {});
  calib::CandidateSelectionProblem general(B, qs.size(), legacy.scaling().params);
  const std::vector<std::uint32_t> codes{legacy.code_of(3), legacy.code_of(17), legacy.code_of(40), legacy.code_of(55),
                                         legacy.code_of(61), legacy.code_of(78), legacy.code_of(90), legacy.code_of(99)};
  CHECK(general.fitness(codes) == Approx(legacy.fitness(codes)).epsilon(1e-9));
  CHECK_THROWS_WITH(calib::CandidateSelectionProblem(B.topRows(299), qs.size(), legacy.scaling().params), Catch::Contains("rows for"));

  // Three reflectors: 9 rows per posture; a further nest's rows move its own offset, not the chain's.
  calib::Tool three;
  three.smr = {1, 2};
  three.offset_m = {Vector3d(-0.025, 0.0433, 0.08), Vector3d(-0.025, -0.0433, 0.08)};
  three.offset_std_m = {Vector3d::Zero(), Vector3d::Zero()};
  const int np = s.m.structure().size(), refl = s.m.structure().reflector();
  const Eigen::MatrixXd B3 = calib::design_jacobian(s.m, three, calib::design_measurements(s.m, three, qs), 1e-5, 1e-4);
  REQUIRE(B3.rows() == 900);
  REQUIRE(B3.cols() == np + 6);
  ParamVector nest = s.m.parameters();
  nest.segment<3>(refl) = three.offset_m[0];
  KinematicModel(s.m.structure(), nest).parameter_jacobian(qs[7], p, J);
  CHECK((B3.block(9 * 7 + 3, np, 3, 3) - J.block(0, refl, 3, 3)).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(B3.block(9 * 7 + 3, refl, 3, 3).cwiseAbs().maxCoeff() == 0.0);
  CHECK(B3.block(9 * 7, np, 3, 6).cwiseAbs().maxCoeff() == 0.0);  // the chain's reflector moves no nest
  std::vector<int> cand;
  for (int i = 0; i < np; ++i) {
    if (s.m.structure().geometric_mask().test(static_cast<std::size_t>(i))) cand.push_back(i);
  }
  const auto id1 = calib::identifiability_of_columns(B, cand, 1e-3);
  for (int i = np; i < np + 6; ++i) cand.push_back(i);
  const auto id3 = calib::identifiability_of_columns(B3, cand, 1e-3);
  INFO("identifiable: one reflector " << id1.identifiable.size() << ", three " << id3.identifiable.size());
  CHECK(id1.identifiable.size() == 23);
  CHECK(id3.identifiable.size() > 23 + 3);  // more than the nests' own offsets

  // A probe: its orientation rows over the probe's rotation are R_tracker_probe, weighted by
  // sigma_pos / sigma_rot (a small rotation d on the flange side turns the probe by R d).
  calib::Tool probe;
  probe.probe = true;
  probe.R_flange_probe = Eigen::AngleAxisd(0.4, Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  const double sp = 25e-6, sr = 1.7e-4;
  const Eigen::MatrixXd Bp = calib::design_jacobian(s.m, probe, calib::design_measurements(s.m, probe, qs), sp, sr);
  REQUIRE(Bp.rows() == 600);
  const Matrix3d R = calib::predicted_orientation(s.m, probe, qs[11]);
  CHECK((Bp.block(6 * 11 + 3, np, 3, 3) - R * (sp / sr)).cwiseAbs().maxCoeff() < 1e-4 * sp / sr);
  CHECK(Bp.block(6 * 11, np, 3, 3).cwiseAbs().maxCoeff() == 0.0);  // the position does not see the probe's rotation
  CHECK_THROWS_WITH(calib::design_jacobian(s.m, probe, calib::design_measurements(s.m, probe, qs), 0, sr), Catch::Contains("> 0"));
}
