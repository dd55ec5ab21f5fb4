#include "pa10/calib/point_selection.hpp"

#include "pa10/calib/identification.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/log.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

namespace pa10::calib {

PointSelectionProblem::PointSelectionProblem(const KinematicModel& nominal, const JointLimits& limits,
                                             const JointVector& reference, const Eigen::Isometry3d& T,
                                             const Box& box, const std::vector<int>& params)
    : model_(nominal), limits_(limits), reference_(reference), T_(T), box_(box) {
  // Column scaling from a 5 x 5 x 5 reference grid of the box (fixed for the whole search).
  std::vector<JointVector> ref;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      for (int k = 0; k < 5; ++k) {
        const Vector3d f(i / 4.0, j / 4.0, k / 4.0);
        const Vector3d p = box.lo_m + (box.hi_m - box.lo_m).cwiseProduct(f);
        const auto ik = solve_position_ik(model_, limits_, T_ * p, reference_, reference_);
        if (ik.status == IkStatus::kConverged) ref.push_back(ik.q_rad);
      }
    }
  }
  if (ref.size() < 10) {
    throw Error("point selection: only " + std::to_string(ref.size()) +
                " of the 125 points of a 5x5x5 grid of the box are reachable by the nominal IK; choose a box inside the workspace");
  }
  std::vector<int> use = params;
  if (use.empty()) {
    // The parameters this box can identify at all (identifiability of the reference grid).
    use = analyse_identifiability(model_, ref, model_.structure().geometric_mask(), 1e-3).identifiable;
  }
  scaling_ = column_scaling(model_, ref, use);
}

Vector3d PointSelectionProblem::decode(std::uint32_t code) const {
  const Vector3d f((code & 0xff) / 255.0, ((code >> 8) & 0xff) / 255.0, ((code >> 16) & 0xff) / 255.0);
  return box_.lo_m + (box_.hi_m - box_.lo_m).cwiseProduct(f);
}

std::uint32_t PointSelectionProblem::encode(const Vector3d& p) const {
  std::uint32_t code = 0;
  for (int a = 0; a < 3; ++a) {
    const double f = (p[a] - box_.lo_m[a]) / (box_.hi_m[a] - box_.lo_m[a]);
    const auto v = static_cast<std::uint32_t>(std::clamp(std::lround(f * 255.0), 0L, 255L));
    code |= v << (8 * a);
  }
  return code;
}

const PointSelectionProblem::Entry& PointSelectionProblem::entry(std::uint32_t code) {
  auto it = cache_.find(code);
  if (it != cache_.end()) return it->second;
  Entry e;
  e.repaired = code;
  auto ik = solve_position_ik(model_, limits_, T_ * decode(code), reference_, reference_);
  // Repair: move an unreachable point toward the box centre in eighths until the IK reaches it.
  const Vector3d centre = 0.5 * (box_.lo_m + box_.hi_m);
  for (int step = 1; step <= 8 && ik.status != IkStatus::kConverged; ++step) {
    const Vector3d p = decode(code) + (centre - decode(code)) * (step / 8.0);
    e.repaired = encode(p);
    ik = solve_position_ik(model_, limits_, T_ * decode(e.repaired), reference_, reference_);
  }
  e.reachable = ik.status == IkStatus::kConverged;
  if (!e.reachable) e.repaired = code;
  e.q = ik.q_rad;
  if (e.reachable) e.rows = scaled_jacobian(model_, {e.q}, scaling_);
  return cache_.emplace(code, std::move(e)).first->second;
}

std::uint32_t PointSelectionProblem::repaired(std::uint32_t code) { return entry(code).repaired; }

bool PointSelectionProblem::joints(std::uint32_t code, JointVector& q) {
  const Entry& e = entry(code);
  q = e.q;
  return e.reachable;
}

double PointSelectionProblem::fitness(const std::vector<std::uint32_t>& codes) {
  ++evaluations_;
  const Eigen::Index n = static_cast<Eigen::Index>(scaling_.params.size());
  B_.resize(3 * static_cast<Eigen::Index>(codes.size()), n);
  Eigen::Index rows = 0;
  for (auto c : codes) {
    const Entry& e = entry(c);
    if (!e.reachable) continue;
    B_.middleRows(rows, 3) = e.rows;
    rows += 3;
  }
  const std::size_t reach = static_cast<std::size_t>(rows / 3);
  if (reach == 0) return 0.0;
  const double oi = observability_index(B_.topRows(rows), reach);
  const double f = static_cast<double>(reach) / static_cast<double>(codes.size());
  return oi * f * f;
}

std::vector<std::uint32_t> PointSelectionProblem::exchange_candidates(int per_axis) {
  std::vector<std::uint32_t> cand;
  const int n = std::max(2, per_axis);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int l = 0; l < n; ++l) {
        const auto v = [&](int t) { return static_cast<std::uint32_t>(std::lround(255.0 * t / (n - 1))); };
        const std::uint32_t c = v(i) | (v(j) << 8) | (v(l) << 16);
        JointVector q;
        if (joints(c, q)) cand.push_back(c);
      }
    }
  }
  return cand;
}

CandidateSetProblem::CandidateSetProblem(std::size_t n) : n_(n) {
  if (n_ < 2) throw Error("point selection: need at least 2 candidate postures, got " + std::to_string(n_));
  if (n_ > (std::size_t{1} << 24)) throw Error("point selection: more than 2^24 candidate postures");
  bits_ = 1;
  while ((std::size_t{1} << bits_) < n_) ++bits_;
  seen_.assign(n_, 0);
}

std::size_t CandidateSetProblem::index(std::uint32_t code) const {
  const std::uint64_t c = code & ((std::uint64_t{1} << bits_) - 1);
  return static_cast<std::size_t>((c * n_) >> bits_);
}

std::uint32_t CandidateSetProblem::code_of(std::size_t i) const {
  // The smallest code that maps to i: ceil(i * 2^bits / N).
  return static_cast<std::uint32_t>(((static_cast<std::uint64_t>(i) << bits_) + n_ - 1) / n_);
}

std::vector<std::uint32_t> CandidateSetProblem::exchange_candidates(int) {
  std::vector<std::uint32_t> c(n_);
  for (std::size_t i = 0; i < n_; ++i) c[i] = code_of(i);
  return c;
}

const std::vector<std::size_t>& CandidateSetProblem::distinct(const std::vector<std::uint32_t>& codes) {
  distinct_.clear();
  for (auto c : codes) {
    const std::size_t i = index(c);
    if (!seen_[i]) distinct_.push_back(i);
    seen_[i] = 1;
  }
  for (auto i : distinct_) seen_[i] = 0;
  return distinct_;
}

CandidateSelectionProblem::CandidateSelectionProblem(const KinematicModel& nominal, const std::vector<JointVector>& candidates,
                                                     const std::vector<int>& params, Index index)
    : CandidateSetProblem(candidates.size()), index_(index) {
  std::vector<int> use = params;
  if (use.empty()) use = analyse_identifiability(nominal, candidates, nominal.structure().geometric_mask(), 1e-3).identifiable;
  scaling_ = column_scaling(nominal, candidates, use);
  rows_ = scaled_jacobian(nominal, candidates, scaling_);
}

CandidateSelectionProblem::CandidateSelectionProblem(const Eigen::MatrixXd& B, std::size_t candidates, const std::vector<int>& params,
                                                     Index index)
    : CandidateSetProblem(candidates), index_(index) {
  if (candidates == 0 || B.rows() % static_cast<Eigen::Index>(candidates) != 0) {
    throw Error("point selection: " + std::to_string(B.rows()) + " rows for " + std::to_string(candidates) + " candidates");
  }
  per_ = B.rows() / static_cast<Eigen::Index>(candidates);
  scaling_ = column_scaling(B, candidates, params);
  rows_ = scaled_columns(B, scaling_);
}

double CandidateSelectionProblem::fitness(const std::vector<std::uint32_t>& codes) {
  ++evaluations_;
  const auto& idx = distinct(codes);
  if (idx.empty()) return 0.0;
  B_.resize(per_ * static_cast<Eigen::Index>(idx.size()), rows_.cols());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    B_.middleRows(per_ * static_cast<Eigen::Index>(k), per_) = rows_.middleRows(per_ * static_cast<Eigen::Index>(idx[k]), per_);
  }
  const double f = static_cast<double>(idx.size()) / static_cast<double>(codes.size());
  if (index_ == Index::kO4) {
    if (B_.rows() < B_.cols()) return 0.0;  // sigma_n = 0
    // The singular values from the eigenvalues of B^T B (n x n, cheaper than the SVD of B), descending.
    const Eigen::MatrixXd G = B_.transpose() * B_;
    const Eigen::VectorXd lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(G, Eigen::EigenvaluesOnly).eigenvalues();
    const Eigen::VectorXd sv = lambda.reverse().cwiseMax(0.0).cwiseSqrt();
    return indices_from_singular_values(sv, idx.size(), 1e-3).O4 * f * f;
  }
  return observability_index(B_, idx.size()) * f * f;
}

AccuracySelectionProblem::AccuracySelectionProblem(const KinematicModel& model, const std::vector<JointVector>& candidates,
                                                   const std::vector<JointVector>& work, const std::vector<int>& params,
                                                   const ParamVector& prior_std, double noise_m)
    : CandidateSetProblem(candidates.size()), noise_(noise_m) {
  if (params.empty()) throw Error("point selection (accuracy): no parameters to estimate");
  if (!(noise_m > 0)) throw Error("point selection (accuracy): the noise must be > 0 (the description's tolerances: unmodelled)");
  for (int i : params) {
    if (!(prior_std[i] > 0)) {
      throw Error("point selection (accuracy): parameter " + model.structure().parameter_table()[static_cast<std::size_t>(i)].name +
                  " has no prior (give the robot description tolerances)");
    }
  }
  const ColumnScaling sc = column_scaling(model, candidates, params);
  rows_ = scaled_jacobian(model, candidates, sc);
  const Eigen::MatrixXd W = scaled_jacobian(model, work.empty() ? candidates : work, sc);
  work_ = W.transpose() * W / static_cast<double>(W.rows() / 3);
  work_rows_ = W;
  for (const auto& q : candidates) candidate_tips_.push_back(model.position(q));
  for (const auto& q : work.empty() ? candidates : work) work_tips_.push_back(model.position(q));
  prior_info_.resize(static_cast<Eigen::Index>(params.size()));
  for (std::size_t k = 0; k < params.size(); ++k) {
    const double sd = prior_std[params[k]] * sc.scale[static_cast<Eigen::Index>(k)];  // the prior of the scaled column
    prior_info_[static_cast<Eigen::Index>(k)] = 1.0 / (sd * sd);
  }
}

double AccuracySelectionProblem::variance(const std::vector<std::size_t>& idx) {
  const double w = 1.0 / (noise_ * noise_);
  info_ = prior_info_.asDiagonal();
  for (auto i : idx) {
    const auto r = rows_.middleRows(3 * static_cast<Eigen::Index>(i), 3);
    info_.noalias() += w * r.transpose() * r;
  }
  // trace(C M) with C = info^-1: one Cholesky solve against M.
  const Eigen::LLT<Eigen::MatrixXd> llt(info_);
  return llt.solve(work_).trace();
}

void AccuracySelectionProblem::set_correlation(double nugget, double length_m) {
  length_ = length_m;
  if (length_m <= 0) return;
  if (!(nugget >= 0 && nugget <= 1)) throw Error("point selection (accuracy): the nugget must be in [0, 1]");
  const std::vector<Vector3d>& pc = candidate_tips_;
  const std::vector<Vector3d>& pw = work_tips_;
  auto rho = [&](const Vector3d& a, const Vector3d& b) {
    const double d2 = (a - b).squaredNorm();
    return d2 == 0 ? 1.0 : (1 - nugget) * std::exp(-d2 / (2 * length_m * length_m));
  };
  const auto N = static_cast<Eigen::Index>(pc.size());
  rho_.resize(N, N);
  for (Eigen::Index i = 0; i < N; ++i) {
    for (Eigen::Index j = 0; j < N; ++j) rho_(i, j) = rho(pc[static_cast<std::size_t>(i)], pc[static_cast<std::size_t>(j)]);
  }
  const Eigen::MatrixXd& W = work_rows_;
  g_ = Eigen::MatrixXd::Zero(3 * N, rows_.cols());
  const double nw = static_cast<double>(pw.size());
  for (Eigen::Index i = 0; i < N; ++i) {
    for (std::size_t w = 0; w < pw.size(); ++w) {
      const double r = rho(pc[static_cast<std::size_t>(i)], pw[w]);
      if (r < 1e-6) continue;
      g_.middleRows(3 * i, 3) += (r / nw) * W.middleRows(3 * static_cast<Eigen::Index>(w), 3);
    }
  }
}

double AccuracySelectionProblem::correlated_error(const std::vector<std::size_t>& idx) {
  const double w = 1.0 / (noise_ * noise_);
  const auto k = static_cast<Eigen::Index>(idx.size());
  const Eigen::Index n = rows_.cols();
  js_.resize(3 * k, n);
  for (Eigen::Index a = 0; a < k; ++a) js_.middleRows(3 * a, 3) = rows_.middleRows(3 * static_cast<Eigen::Index>(idx[static_cast<std::size_t>(a)]), 3);
  rjs_.resize(3 * k, n);  // (R_SS kron I3) J_S
  for (Eigen::Index a = 0; a < k; ++a) {
    rjs_.middleRows(3 * a, 3).setZero();
    for (Eigen::Index b = 0; b < k; ++b) {
      rjs_.middleRows(3 * a, 3) += rho_(static_cast<Eigen::Index>(idx[static_cast<std::size_t>(a)]), static_cast<Eigen::Index>(idx[static_cast<std::size_t>(b)])) *
                                   js_.middleRows(3 * b, 3);
    }
  }
  info_ = prior_info_.asDiagonal();
  info_.noalias() += w * js_.transpose() * js_;
  Eigen::MatrixXd A = prior_info_.asDiagonal();
  A.noalias() += w * js_.transpose() * rjs_;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index a = 0; a < k; ++a) {
    H.noalias() += js_.middleRows(3 * a, 3).transpose() * g_.middleRows(3 * static_cast<Eigen::Index>(idx[static_cast<std::size_t>(a)]), 3);
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(info_);
  const Eigen::MatrixXd CM = llt.solve(work_);  // C M
  const Eigen::MatrixXd CA = llt.solve(A);      // C A
  return 3 * noise_ * noise_ + (CA * CM).trace() - 2 * llt.solve(H).trace();
}

double AccuracySelectionProblem::expected_square_error_m2(const std::vector<std::uint32_t>& codes) {
  const auto& idx = distinct(codes);
  return correlated() ? correlated_error(idx) : 3 * noise_ * noise_ + variance(idx);
}

double AccuracySelectionProblem::fitness(const std::vector<std::uint32_t>& codes) {
  ++evaluations_;
  const auto& idx = distinct(codes);
  const double f = codes.empty() ? 1.0 : static_cast<double>(idx.size()) / static_cast<double>(codes.size());
  if (correlated()) return f * f / std::sqrt(std::max(correlated_error(idx), 1e-30));
  return f * f / std::sqrt(variance(idx));
}

double AccuracySelectionProblem::predicted_rms_m(const std::vector<std::uint32_t>& codes) { return std::sqrt(variance(distinct(codes))); }

AccuracySelectionProblem accuracy_problem(const RobotDescription& robot, const KinematicModel& model,
                                          const std::vector<JointVector>& candidates, const std::vector<JointVector>& work) {
  if (!robot.tolerances.present()) {
    throw Error("point selection (accuracy): the robot description " + robot.name +
                " has no tolerances (the prior and the noise the criterion needs; docs/robot-description.md)");
  }
  const LmOptions s = geometric_settings(robot, LmOptions{});
  const auto params = analyse_identifiability(model, s.design_postures, model.structure().geometric_mask(), s.relative_threshold).identifiable;
  AccuracySelectionProblem p(model, candidates, work, params, s.prior_std, s.prior_noise_m);
  if (robot.tolerances.unmodelled_length_m > 0) {
    p.set_correlation(robot.tolerances.unmodelled_nugget, robot.tolerances.unmodelled_length_m);
  }
  return p;
}

double AccuracySelectionProblem::predicted_mean_m(const std::vector<std::uint32_t>& codes) {
  if (!correlated()) return predicted_mean_error_m(predicted_rms_m(codes), noise_);
  return predicted_mean_error_m(std::sqrt(std::max(expected_square_error_m2(codes), 0.0)), 0.0);  // s^2 = E / 3
}

double predicted_mean_error_m(double model_rms_m, double unmodelled_m) {
  const double s = std::sqrt(unmodelled_m * unmodelled_m + model_rms_m * model_rms_m / 3.0);
  return 2.0 * std::sqrt(2.0 / std::numbers::pi) * s;  // the mean of a Maxwell distribution
}

SelectionPlan plan_selection(AccuracySelectionProblem& p, double unmodelled_m, int k_max, double target_mean_m) {
  SelectionPlan plan;
  const std::size_t n = p.size(), kmax = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, k_max)));
  plan.floor_mean_m = p.correlated() ? p.predicted_mean_m(p.exchange_candidates(0)) : predicted_mean_error_m(0.0, unmodelled_m);
  std::vector<char> used(n, 0);
  std::vector<std::uint32_t> codes;
  for (std::size_t k = 1; k <= kmax; ++k) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t arg = n;
    codes.push_back(0);
    for (std::size_t i = 0; i < n; ++i) {
      if (used[i]) continue;
      codes.back() = p.code_of(i);
      const double v = p.correlated() ? p.expected_square_error_m2(codes) : p.predicted_rms_m(codes);
      if (v < best) {
        best = v;
        arg = i;
      }
    }
    codes.back() = p.code_of(arg);
    used[arg] = 1;
    plan.order.push_back(arg);
    // best is E (correlated field: mean of a normal error of E / 3 per coordinate) or sqrt(V).
    const double mean = p.correlated() ? predicted_mean_error_m(std::sqrt(std::max(best, 0.0)), 0.0) : predicted_mean_error_m(best, unmodelled_m);
    const double model = p.correlated() ? std::sqrt(std::max(best - 3 * unmodelled_m * unmodelled_m, 0.0)) : best;
    plan.curve.push_back({static_cast<int>(k), model, mean});
    if (plan.chosen_k == 0 && mean <= target_mean_m) plan.chosen_k = static_cast<int>(k);
  }
  return plan;
}

std::vector<std::size_t> sample_distinct(std::size_t n, std::size_t k, std::mt19937_64& rng) {
  if (k > n) throw Error("sample_distinct: " + std::to_string(k) + " distinct of " + std::to_string(n));
  std::vector<std::size_t> p(n);
  std::iota(p.begin(), p.end(), 0);
  for (std::size_t i = 0; i < k; ++i) std::swap(p[i], p[std::uniform_int_distribution<std::size_t>(i, n - 1)(rng)]);
  p.resize(k);
  return p;
}

std::vector<std::uint32_t> random_codes(int k, int bits, std::mt19937_64& rng) {
  std::uniform_int_distribution<std::uint32_t> u(0, static_cast<std::uint32_t>((std::uint64_t{1} << bits) - 1));
  std::vector<std::uint32_t> c(static_cast<std::size_t>(k));
  for (auto& x : c) x = u(rng);
  return c;
}

std::vector<std::uint32_t> random_codes(int k, std::mt19937_64& rng) { return random_codes(k, 24, rng); }

SelectionResult select_points_ga(SelectionProblem& prob, const GaOptions& s,
                                 const std::vector<int>& snaps) {
  const auto t0 = std::chrono::steady_clock::now();
  std::mt19937_64 rng(s.seed);
  const int bits = prob.bits_per_point();
  const int k = s.points, L = bits * k;
  const int progress_every = std::max(1, s.generations / 50);
  const double pm = s.mutation_probability < 0 ? 1.0 / L : s.mutation_probability;
  std::vector<std::vector<std::uint32_t>> pop(s.population);
  for (auto& c : pop) c = random_codes(k, bits, rng);
  std::vector<double> fit(s.population);
  for (int i = 0; i < s.population; ++i) fit[i] = prob.fitness(pop[i]);
  SelectionResult r;
  auto best_index = [&] { return static_cast<int>(std::max_element(fit.begin(), fit.end()) - fit.begin()); };
  auto record = [&](int gen) {
    const int b = best_index();
    r.history.push_back({gen, prob.evaluations(), fit[b], std::accumulate(fit.begin(), fit.end(), 0.0) / static_cast<double>(fit.size())});
    if (std::find(snaps.begin(), snaps.end(), gen) != snaps.end()) {
      std::vector<std::uint32_t> c = pop[b];
      for (auto& x : c) x = prob.repaired(x);
      r.snapshots.emplace_back(gen, c);
    }
  };
  record(0);
  std::uniform_real_distribution<double> u01(0, 1);
  std::uniform_int_distribution<int> pick(0, s.population - 1);
  auto tournament = [&]() -> const std::vector<std::uint32_t>& {
    const int a = pick(rng), b = pick(rng);
    return fit[a] >= fit[b] ? pop[a] : pop[b];
  };
  auto get_bit = [bits](const std::vector<std::uint32_t>& c, int i) { return (c[i / bits] >> (i % bits)) & 1u; };
  auto set_bit = [bits](std::vector<std::uint32_t>& c, int i, std::uint32_t v) {
    c[i / bits] = (c[i / bits] & ~(1u << (i % bits))) | (v << (i % bits));
  };
  std::vector<std::vector<std::uint32_t>> next(s.population);
  for (int gen = 1; gen <= s.generations; ++gen) {
    next[0] = pop[best_index()];  // elitism
    for (int i = 1; i < s.population; i += 2) {
      std::vector<std::uint32_t> a = tournament(), b = tournament();
      if (u01(rng) < s.crossover_probability) {
        const int cut = std::uniform_int_distribution<int>(1, L - 1)(rng);
        for (int bit = cut; bit < L; ++bit) {
          const auto x = get_bit(a, bit), y = get_bit(b, bit);
          set_bit(a, bit, y);
          set_bit(b, bit, x);
        }
      }
      for (auto* c : {&a, &b}) {
        for (int bit = 0; bit < L; ++bit) {
          if (u01(rng) < pm) set_bit(*c, bit, get_bit(*c, bit) ^ 1u);
        }
      }
      next[i] = std::move(a);
      if (i + 1 < s.population) next[i + 1] = std::move(b);
    }
    pop.swap(next);
    for (int i = 0; i < s.population; ++i) fit[i] = prob.fitness(pop[i]);
    record(gen);
    if (!s.progress_label.empty() && (gen % progress_every == 0 || gen == s.generations)) {
      char detail[64];
      std::snprintf(detail, sizeof detail, "best %s %.4g", s.progress_label.c_str(), r.history.back().best);
      log::progress({"select-points", static_cast<double>(gen), static_cast<double>(s.generations), "generations", detail, -1,
                     gen == s.generations});
    }
  }
  const int b = best_index();
  r.codes = pop[b];
  for (auto& x : r.codes) x = prob.repaired(x);
  r.oi = fit[b];
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

SelectionResult improve_by_exchange(SelectionProblem& prob, std::vector<std::uint32_t> set, int per_axis, std::size_t budget) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::uint32_t> cand = prob.exchange_candidates(per_axis);
  if (cand.empty()) throw Error("point selection: no candidate point for the exchange");
  if (set.empty()) throw Error("point selection: the exchange needs a start set of at least one point");
  const int k = static_cast<int>(set.size());
  SelectionResult r;
  const std::size_t start = prob.evaluations();
  double best = prob.fitness(set);
  r.history.push_back({0, prob.evaluations() - start, best, best});
  int round = 0;
  bool improved = true;
  while (improved && prob.evaluations() - start < budget) {
    improved = false;
    ++round;
    // One pass: for each position, the best replacement among all candidates.
    for (int pos = 0; pos < k && prob.evaluations() - start < budget; ++pos) {
      std::uint32_t best_c = set[pos];
      std::vector<std::uint32_t> trial = set;
      for (auto c : cand) {
        if (prob.evaluations() - start >= budget) break;
        trial[pos] = c;
        const double f = prob.fitness(trial);
        if (f > best * (1 + 1e-12)) {
          best = f;
          best_c = c;
          improved = true;
        }
      }
      set[pos] = best_c;
      r.history.push_back({round, prob.evaluations() - start, best, best});
    }
  }
  r.codes = set;
  r.oi = best;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

SelectionResult select_points_exchange(SelectionProblem& prob, int k, int per_axis, std::size_t budget,
                                       unsigned seed) {
  const auto t0 = std::chrono::steady_clock::now();
  std::mt19937_64 rng(seed);
  const std::vector<std::uint32_t> cand = prob.exchange_candidates(per_axis);
  if (cand.empty()) throw Error("point selection: no candidate point for the exchange");
  // Start from k distinct candidates (with replacement only if there are fewer than k).
  std::vector<std::uint32_t> set;
  for (auto i : sample_distinct(cand.size(), std::min(cand.size(), static_cast<std::size_t>(k)), rng)) set.push_back(cand[i]);
  while (set.size() < static_cast<std::size_t>(k)) {
    set.push_back(cand[std::uniform_int_distribution<std::size_t>(0, cand.size() - 1)(rng)]);
  }
  SelectionResult r = improve_by_exchange(prob, std::move(set), per_axis, budget);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::size_t polish_budget(int k, std::size_t candidates) { return 20 * static_cast<std::size_t>(std::max(k, 1)) * candidates; }

SelectionResult select_points_ga_exchange(SelectionProblem& prob, const GaOptions& s, std::size_t exchange_budget) {
  SelectionResult ga = select_points_ga(prob, s, {});
  SelectionResult x = improve_by_exchange(prob, ga.codes, 0, exchange_budget);
  const std::size_t offset = ga.history.empty() ? 0 : ga.history.back().evaluations;
  const int last_generation = ga.history.empty() ? 0 : ga.history.back().generation;
  for (auto h : x.history) {
    h.generation += last_generation;
    h.evaluations += offset;
    ga.history.push_back(h);
  }
  ga.codes = std::move(x.codes);
  ga.oi = x.oi;
  ga.seconds += x.seconds;
  return ga;
}

SelectionResult select_points_es(PointSelectionProblem& prob, int k, std::size_t budget, unsigned seed) {
  const auto t0 = std::chrono::steady_clock::now();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0, 1);
  std::uniform_int_distribution<int> pick(0, k - 1);
  const std::size_t start = prob.evaluations();
  SelectionResult r;
  std::vector<std::uint32_t> set = random_codes(k, rng);
  for (auto& c : set) c = prob.repaired(c);
  double best = prob.fitness(set);
  double sigma = 0.15;  // of the box edge
  int tries = 0, wins = 0;
  r.history.push_back({0, prob.evaluations() - start, best, best});
  while (prob.evaluations() - start < budget) {
    std::vector<std::uint32_t> trial = set;
    const int i = pick(rng);
    std::uint32_t c = 0;
    for (int a = 0; a < 3; ++a) {
      const double v = static_cast<double>((set[i] >> (8 * a)) & 0xff) + sigma * 255.0 * n01(rng);
      c |= static_cast<std::uint32_t>(std::clamp(std::lround(v), 0L, 255L)) << (8 * a);
    }
    trial[i] = prob.repaired(c);
    const double f = prob.fitness(trial);
    ++tries;
    if (f >= best) {
      wins += f > best;
      best = f;
      set = trial;
    }
    if (tries == 20) {  // 1/5th success rule
      sigma = std::clamp(sigma * (wins * 5 > tries ? 1.5 : 0.7), 1.0 / 255.0, 0.5);
      tries = wins = 0;
    }
    r.history.push_back({0, prob.evaluations() - start, best, best});
  }
  r.codes = set;
  r.oi = best;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace pa10::calib
