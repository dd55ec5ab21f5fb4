#include "pa10/calib/pipeline.hpp"
#include "pa10/calib/validation.hpp"

#include "methods/method_util.hpp"
#include "pa10/calib/method.hpp"

#include "pa10/compensator/stats.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/log.hpp"

#include <sys/resource.h>

#include <atomic>
#include <mutex>
#include <thread>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <numeric>
#include <random>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace pa10::calib {

namespace {
/// Mean and standard error of the mean of v.
void mean_and_se(const std::vector<double>& v, double& mean, double& se) {
  const double n = static_cast<double>(v.size());
  mean = std::accumulate(v.begin(), v.end(), 0.0) / n;
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  se = n > 1 ? std::sqrt(ss / (n - 1) / n) : 0.0;
}

/// Row r's paired difference against `base` (the same poses in the same folds): its mean and
/// standard error [mm] from the per-pose errors e and base [m].
void set_paired(CvRow& r, const std::vector<double>& e, const std::vector<double>& base) {
  std::vector<double> d(e.size());
  for (std::size_t i = 0; i < e.size(); ++i) d[i] = e[i] - base[i];
  mean_and_se(d, r.paired_diff_mm, r.paired_se_mm);
  r.paired_diff_mm *= 1e3;
  r.paired_se_mm *= 1e3;
}

/// The shipping rule: among the rows other than `base`, the lowest mean of those that beat the
/// base by more than their paired standard error; `base` when none does (a smaller mean within
/// the noise of the folds is not a reason to ship a model that can extrapolate worse).
std::size_t best_beyond_paired_se(const std::vector<CvRow>& rows, std::size_t base) {
  std::size_t best = base;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const CvRow& r = rows[k];
    if (k == base || !r.error.empty() || -r.paired_diff_mm <= r.paired_se_mm) continue;
    if (best == base || r.mean_mm < rows[best].mean_mm) best = k;
  }
  return best;
}
}  // namespace

Calibration nominal_calibration(const RobotDescription& robot, const std::vector<Measurement>& m) {
  Calibration c;
  c.robot = robot;
  c.method = "nominal";
  c.nominal_registered = register_base(robot.nominal_model(), m).parameters();
  c.parameters = c.nominal_registered;
  c.fit.mean_after_mm = model_errors(c.model(), as_primary(c.model(), tool_for(c.model(), m), m)).mean * 1e3;
  return c;
}

namespace {

/// What the loss did, in one line, and the five worst measurements.
void say_weights(const std::string& stage, const FitResult& f, const std::vector<Measurement>& m,
                 const std::function<void(const std::string&)>& say) {
  char b[300];
  std::snprintf(b, sizeof b, "%s: %s loss, %d of %zu measurements down-weighted, %d of them gross errors (robust scale %.2f x noise%s)",
                stage.c_str(), f.loss.c_str(), f.downweighted(), m.size(), f.gross(), f.noise.scale,
                f.noise.tracker_share > 0 ? (", the tracker's uncertainty " + std::to_string(static_cast<int>(std::lround(f.noise.tracker_share * 100))) + " % of the variance").c_str() : "");
  say(b);
  std::vector<std::size_t> order(m.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t c) { return f.rows[a].weight < f.rows[c].weight; });
  std::string worst;
  for (std::size_t k = 0; k < std::min<std::size_t>(5, order.size()); ++k) {
    const RowFit& r = f.rows[order[k]];
    if (r.weight >= 1) break;
    std::snprintf(b, sizeof b, "%sline %d: %.3f mm, weight %.3f", worst.empty() ? "" : "; ", m[order[k]].line, r.residual_m.norm() * 1e3, r.weight);
    worst += b;
  }
  if (!worst.empty()) say(stage + ": the least trusted: " + worst);
}

Calibration calibrate_auto(const RobotDescription& robot, const std::vector<Measurement>& m, const CalibrateOptions& o,
                           std::vector<RowFit>* rows, std::string* rows_model) {
  std::vector<std::string> methods = o.cv_methods.empty() ? calibration_methods() : o.cv_methods;
  if (o.cv_methods.empty() && (io::time_column_of(m).empty() || o.drift.kind == DriftChoice::Kind::kOff)) {
    // Without time, the methods that need one are no candidates (rather than a row "left out").
    methods.erase(std::remove_if(methods.begin(), methods.end(), [](const std::string& n) { return calibration_method(n).needs_time(); }),
                  methods.end());
  }
  if (std::find(methods.begin(), methods.end(), "geometric") == methods.end()) {
    throw Error("--method auto compares against geometric: it must be among the candidates");
  }
  if (m.size() < 4 * static_cast<std::size_t>(o.cv_folds)) {
    // Too few poses to compare models honestly: the plain model, said so.
    if (o.verbose) {
      log::info("calibrate", "auto: " + std::to_string(m.size()) + " measurements are too few for " + std::to_string(o.cv_folds) +
                 "-fold cross-validation of the richer methods; ships geometric");
    }
    CalibrateOptions g = o;
    g.method = "geometric";
    Calibration c = calibrate(robot, m, g, rows, rows_model);
    CrossValidation cv;
    cv.folds = o.cv_folds;
    cv.poses = static_cast<int>(m.size());
    cv.seed = o.cv_seed;
    cv.shipped = "geometric";
    cv.reason = "too few measurements (" + std::to_string(m.size()) + ") for " + std::to_string(o.cv_folds) +
                "-fold cross-validation; at least " + std::to_string(4 * o.cv_folds) + " needed";
    c.fit.cross_validation = cv;
    return c;
  }
  CalibrateOptions od = o;
  CrossValidation drift_cv;
  od.drift = resolve_drift(robot, m, o, &drift_cv);
  // The folds: blocked (the next campaign) where the data carry time and the choice is auto,
  // random beside them; what ships is decided by the first.
  const bool timed = !io::time_column_of(m).empty();
  if (o.cv_fold_kind == CvFolds::kBlocked && !timed) throw Error("--cv-fold-kind blocked: the measurements carry no time (pose_id or t_s)");
  std::vector<CvFolds> kinds;
  if (o.cv_fold_kind == CvFolds::kBlocked || (o.cv_fold_kind == CvFolds::kAuto && timed)) kinds.push_back(CvFolds::kBlocked);
  if (o.cv_fold_kind != CvFolds::kBlocked) kinds.push_back(CvFolds::kRandom);
  std::vector<CrossValidation> cvs;
  for (CvFolds kind : kinds) {
    CalibrateOptions ok = od;
    ok.cv_fold_kind = kind;
    if (o.verbose && kinds.size() > 1) log::info("calibrate", "auto: " + cv_fold_names().name(kind) + " folds");
    CrossValidation cv = cross_validate(robot, m, ok, methods);
    bool usable = true;
    for (const auto& r : cv.rows) {
      if (r.method != "geometric" || r.error.empty()) continue;
      // A run too small or too straight to place its own tracker frame: the random folds decide.
      if (kind == CvFolds::kBlocked && o.cv_fold_kind == CvFolds::kAuto) {
        log::info("calibrate", "auto: the blocked folds cannot be evaluated (" + r.error + "); the random folds decide");
        usable = false;
      } else {
        throw Error("cross-validation: geometric: " + r.error);
      }
    }
    if (!usable) continue;
    decide_shipped(cv);
    cvs.push_back(cv);
  }
  const CrossValidation& cv = cvs.front();
  if (o.verbose) log::info("calibrate", "auto: ships " + cv.shipped + ": " + cv.reason);
  CalibrateOptions final_o = od;
  final_o.method = cv.shipped;
  Calibration c = calibrate(robot, m, final_o, rows, rows_model);
  c.fit.cross_validation = cv;
  if (cvs.size() > 1) {  // blocked, then random
    c.fit.cross_validation_random = cvs[1];
    c.fit.cross_validation_random->reason = "shown beside the blocked folds, which decide (this table would ship " +
                                            cvs[1].shipped + ")";
    c.fit.cross_validation_random->shipped = c.method;
  }
  if (!drift_cv.rows.empty()) c.fit.drift_selection = drift_cv;
  return c;
}

}  // namespace

void decide_shipped(CrossValidation& cv) {
  std::size_t geo = cv.rows.size();
  for (std::size_t k = 0; k < cv.rows.size(); ++k) {
    if (cv.rows[k].method == "geometric") geo = k;
  }
  if (geo == cv.rows.size()) throw Error("decide_shipped: the cross-validation has no geometric row");
  const std::size_t best = best_beyond_paired_se(cv.rows, geo);
  char why[256];
  if (best != geo) {
    cv.shipped = cv.rows[best].method;
    std::snprintf(why, sizeof why, "%s beats geometric by %.3f mm (paired standard error %.3f mm) in %d-fold %scross-validation",
                  cv.shipped.c_str(), -cv.rows[best].paired_diff_mm, cv.rows[best].paired_se_mm, cv.folds,
                  cv.fold_kind == "blocked" ? "blocked " : "");
  } else {
    cv.shipped = "geometric";
    std::snprintf(why, sizeof why, "no method beats geometric (CV mean %.3f mm) by more than its paired standard error",
                  cv.rows[geo].mean_mm);
  }
  cv.reason = why;
}

const EnumNames<NetworkLoss>& network_loss_names() {
  static const EnumNames<NetworkLoss> names{"network loss", {{"tip", NetworkLoss::kTip}, {"joint", NetworkLoss::kJoint}}};
  return names;
}
std::string to_string(NetworkLoss l) { return network_loss_names().name(l); }

const EnumNames<NetworkTeacher>& network_teacher_names() {
  static const EnumNames<NetworkTeacher> names{"network teacher", {{"none", NetworkTeacher::kNone}, {"residual", NetworkTeacher::kResidual}}};
  return names;
}
std::string to_string(NetworkTeacher t) { return network_teacher_names().name(t); }

LmOptions fit_settings(const CalibrateOptions& o) {
  LmOptions l = o.lm;
  l.loss = o.loss;
  const NoisePrior p = o.prior;
  if (p == NoisePrior::kOff) l.use_tolerances = false;
  l.estimate_noise = p == NoisePrior::kAuto;
  return l;
}

DriftChoice resolve_drift(const RobotDescription& robot, const std::vector<Measurement>& m, const CalibrateOptions& o,
                          CrossValidation* selection) {
  const DriftChoice c = o.drift;
  const std::string col = io::time_column_of(m);
  if (c.kind == DriftChoice::Kind::kOff) return c;
  if (col.empty() && c.kind == DriftChoice::Kind::kNone) return DriftChoice{DriftChoice::Kind::kOff, 0};
  if (col.empty()) {
    if (c.kind != DriftChoice::Kind::kAuto) {
      throw Error("--drift " + c.to_string() + ": the measurements carry no time (a pose_id or t_s column in every row)");
    }
    return DriftChoice{DriftChoice::Kind::kOff, 0};
  }
  if (c.kind != DriftChoice::Kind::kAuto) return c;
  if (m.size() < 4 * static_cast<std::size_t>(o.cv_folds)) return DriftChoice{DriftChoice::Kind::kNone, 0};
  // The candidates, each the geometric model's cross-validation with the pose's own time.
  std::vector<DriftChoice> cands{{DriftChoice::Kind::kNone, 0}, {DriftChoice::Kind::kSessions, 0}};
  std::vector<double> distinct;
  for (const auto& y : m) distinct.push_back(io::time_of(y, col));
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  for (int k : {2, 4, 8}) {
    if (static_cast<int>(distinct.size()) >= 10 * k) cands.push_back({DriftChoice::Kind::kSpline, k});
  }
  CrossValidation cv;
  cv.folds = o.cv_folds;
  cv.poses = static_cast<int>(m.size());
  cv.seed = o.cv_seed;
  std::vector<std::vector<double>> errs;
  for (const auto& cand : cands) {
    CalibrateOptions co = o;
    co.drift = cand;
    co.verbose = false;
    std::vector<std::vector<double>> e;
    const auto t0 = std::chrono::steady_clock::now();
    CrossValidation one = cross_validate(robot, m, co, {"geometric"}, &e);
    CvRow r = one.rows.front();
    r.method = cand.to_string();
    r.seconds = seconds_since(t0);
    errs.push_back(e.front());
    cv.rows.push_back(r);
    if (o.verbose) {
      char b[200];
      std::snprintf(b, sizeof b, "drift: %-9s geometric CV mean %.3f mm, median %.3f mm (%.1f s)", r.method.c_str(), r.mean_mm, r.median_mm, r.seconds);
      log::info("calibrate", b);
    }
  }
  // Paired against none; the same rule as the methods' (decide_shipped).
  for (std::size_t k = 0; k < cv.rows.size(); ++k) set_paired(cv.rows[k], errs[k], errs[0]);
  const std::size_t best = best_beyond_paired_se(cv.rows, 0);
  cv.shipped = cv.rows[best].method;
  char why[200];
  if (best == 0) {
    std::snprintf(why, sizeof why, "no drift model beats a rigid registration by more than its paired standard error");
  } else {
    std::snprintf(why, sizeof why, "%s beats a rigid registration by %.3f mm (paired standard error %.3f mm) in the geometric model's %d-fold CV",
                  cv.shipped.c_str(), -cv.rows[best].paired_diff_mm, cv.rows[best].paired_se_mm, cv.folds);
  }
  cv.reason = why;
  if (o.verbose) log::info("calibrate", "drift: " + cv.shipped + ": " + cv.reason);
  if (selection) *selection = cv;
  return cands[best];
}

FitResult geometric_stage(const RobotDescription& robot, const std::vector<Measurement>& m, const LmOptions& gs, const DriftChoice& choice,
                          const CalibrateOptions& o, const std::function<void(const std::string&)>& say) {
  if (choice.kind == DriftChoice::Kind::kAuto) throw Error("geometric_stage: the drift must be resolved (resolve_drift) first");
  if (choice.kind == DriftChoice::Kind::kOff || choice.kind == DriftChoice::Kind::kNone) return calibrate_geometric(robot, m, gs);
  const std::string col = io::time_column_of(m);
  if (col.empty()) throw Error("--drift " + choice.to_string() + ": the measurements carry no time (a pose_id or t_s column in every row)");
  // The rigid fit only where the sessions are found on its residuals (a spline needs none).
  Drift spec;
  const bool marked = std::all_of(m.begin(), m.end(), [](const Measurement& y) { return y.session >= 0; });
  if (choice.kind == DriftChoice::Kind::kSessions && !marked) {
    const FitResult rigid = calibrate_geometric(robot, m, gs);
    spec = detect_sessions(m, rigid.rows, col, o.change_points);
    if (spec.kind == Drift::Kind::kNone) {
      say("drift: " + spec.source + ": one session, a rigid registration");
      return rigid;
    }
  } else {
    spec = choice.kind == DriftChoice::Kind::kSessions ? sessions_from_column(m, col) : spline_drift(m, col, choice.intervals > 0 ? choice.intervals : 4);
    if (spec.kind == Drift::Kind::kNone) {
      say("drift: " + spec.source + ": one session, a rigid registration");
      return calibrate_geometric(robot, m, gs);
    }
  }
  spec.scale = o.drift_scale;
  double last = -std::numeric_limits<double>::infinity();
  for (const auto& y : m) last = std::max(last, io::time_of(y, col));
  spec.reference_time = last;
  LmOptions s = gs;
  s.drift = spec;
  const FitResult f = calibrate_geometric(robot, m, s);
  say("drift: " + spec.source + "; geometric mean error " + std::to_string(f.after.mean * 1e3) + " mm with the drift");
  return f;
}

namespace {

/// What every method starts from (registration, drift, geometric fit), made once: calibrate()
/// for one method, cross_validate() once per fold for all of them.
struct GeometricStage {
  CalibrateOptions o;
  Calibration c;
  FitResult geo;
  std::vector<Measurement> primary;
};

void geometric_part(const RobotDescription& robot, const std::vector<Measurement>& m, const CalibrateOptions& options,
                    const std::function<void(const std::string&)>& say, GeometricStage& st) {
  CalibrateOptions& o = st.o;
  Calibration& c = st.c;
  o = options;
  o.lm = fit_settings(options);
  c.robot = robot;
  c.method = o.method;
  c.nominal_registered = register_base(robot.nominal_model(), m).parameters();
  say("registration: mean error of the registered nominal model " +
      std::to_string(model_errors(c.nominal_model(), m).mean * 1e3) + " mm");
  // The geometric stage's settings, once: with the description's tolerances, a regularised fit.
  LmOptions gs = geometric_settings(robot, o.lm);
  if (o.nominal_tool && gs.tool.empty()) {
    // The nests start where the tool file puts them (those the measurements use).
    gs.tool = tool_for(c.nominal_model(), m);  // the registered nominal chain, as the fit's own start
    for (std::size_t k = 0; k < gs.tool.smr.size(); ++k) {
      const int at = o.nominal_tool->index_of(gs.tool.smr[k]);
      if (at < 0) throw Error("calibrate: the measurements use reflector " + std::to_string(gs.tool.smr[k]) + ", which the tool file does not place");
      gs.tool.offset_m[k] = o.nominal_tool->offset_m[static_cast<std::size_t>(at)];
    }
    if (gs.tool.probe && !o.nominal_tool->probe) throw Error("calibrate: the measurements carry orientations, the tool file has no probe");
  }
  c.nominal_tool = o.nominal_tool;
  const bool regularised = gs.prior_noise_m > 0;
  CrossValidation drift_cv;
  const DriftChoice drift = resolve_drift(robot, m, o, &drift_cv);
  if (!drift_cv.rows.empty()) c.fit.drift_selection = drift_cv;
  st.geo = geometric_stage(robot, m, gs, drift, o, say);
  const FitResult& geo = st.geo;
  if (regularised && o.lm.use_tolerances && robot.tolerances.present()) {
    char b[300];
    if (gs.estimate_noise) {
      std::snprintf(b, sizeof b, "geometric: regularised by the tolerances of %s (prior; noise %.4f mm per coordinate from the %s, "
                                 "the description's %.3f mm the first guess; the parameters decided on %zu workspace postures)",
                    robot.name.c_str(), geo.noise.position_m * 1e3, geo.noise.source.c_str(), gs.prior_noise_m * 1e3, gs.design_postures.size());
    } else {
      std::snprintf(b, sizeof b, "geometric: regularised by the tolerances of %s (prior; %.3f mm unmodelled per coordinate, the "
                                 "description's; the parameters decided on %zu workspace postures)", robot.name.c_str(), gs.prior_noise_m * 1e3, gs.design_postures.size());
    }
    say(b);
  } else {
    say("geometric: no prior (the plain fit); noise " + mm(geo.noise.position_m) + " per coordinate from the residuals");
  }
  say_weights("geometric", geo, m, say);
  say("geometric: " + std::to_string(geo.identifiability.identifiable.size()) + " of " +
      std::to_string(geo.identifiability.candidates.size()) + " parameters identifiable, mean error " +
      std::to_string(geo.after.mean * 1e3) + " mm (" + std::to_string(geo.iterations) + " iterations)");
  c.fit.geometric = summary_of(geo);
  {
    // What the geometric model leaves, as a smooth field: for planning the next campaign (select-points --floor-from).
    const UnmodelledField f = estimate_unmodelled_field(geo.model(), m);
    c.fit.unmodelled_field = UnmodelledFieldSummary{f.rms_per_axis_m * 1e3, f.length_m * 1e3, f.nugget, f.pairs};
    char b[200];
    if (f.length_m > 0) {
      std::snprintf(b, sizeof b, "geometric: residuals %.3f mm RMS per coordinate, a smooth field: correlation length %.0f mm, nugget %.2f",
                    f.rms_per_axis_m * 1e3, f.length_m * 1e3, f.nugget);
    } else {
      std::snprintf(b, sizeof b, "geometric: residuals %.3f mm RMS per coordinate, no spatial correlation found", f.rms_per_axis_m * 1e3);
    }
    say(b);
  }
  c.parameters = geo.parameters;
  c.identified = geo.identified;
  // The covariance of the whitened, weighted equations: with the prior where there is one (the
  // posterior, defined for any number of poses), else the classical s^2 (B^T B)^-1.
  c.parameter_std = geo.parameter_std;
  c.parameter_covariance = geo.covariance;
  c.tool = geo.tool;
  c.drift = geo.drift;
  // What the method adds to the geometric stage (calib/src/methods/). The position-only models
  // learn in the reference time's frame: the drift taken out of every reading.
  st.primary = as_primary(geo.model(), geo.tool, remove_drift(geo.drift, m));
}

/// The stage's calibration with method `name` added.
Calibration method_part(const GeometricStage& st, const RobotDescription& robot, const std::vector<Measurement>& m, const std::string& name,
                        const std::function<void(const std::string&)>& say, std::vector<RowFit>* rows_out, std::string* rows_model_out,
                        const std::map<std::string, Calibration>* done = nullptr) {
  const CalibrationMethod* method = &calibration_method(name);  // (throws naming the known ones)
  Calibration c = st.c;
  c.method = name;
  CalibrateOptions o = st.o;
  o.method = name;
  std::vector<RowFit> rows = st.geo.rows;
  std::string rows_model = "geometric";
  const MethodContext ctx{robot, m, st.primary, o, st.geo, rows, rows_model, say, done};
  method->fit(ctx, c);
  if (rows_out) *rows_out = std::move(rows);
  if (rows_model_out) *rows_model_out = rows_model;
  if (!c.residual) c.data_region = data_region(m);
  return c;
}

}  // namespace

Calibration calibrate(const RobotDescription& robot_in, const std::vector<Measurement>& m,
                      const CalibrateOptions& options_in, std::vector<RowFit>* rows_out, std::string* rows_model_out) {
  if (options_in.method != "auto") (void)calibration_method(options_in.method);  // an unknown name refused before any work
  // The wobble orders first: every fold and method below works on the resolved robot.
  CrossValidation wobble_cv;
  const RobotDescription robot = resolve_wobble(robot_in, m, options_in, &wobble_cv);
  CalibrateOptions options = options_in;
  options.wobble = "description";
  const std::function<void(const std::string&)> say = [&](const std::string& s) {
    if (options.verbose) log::info("calibrate", s);
  };
  Calibration c;
  if (options.method == "auto") {
    c = calibrate_auto(robot, m, options, rows_out, rows_model_out);
  } else {
    GeometricStage st;
    geometric_part(robot, m, options, say, st);
    c = method_part(st, robot, m, options.method, say, rows_out, rows_model_out);
  }
  if (!wobble_cv.rows.empty()) c.fit.wobble_selection = wobble_cv;
  return c;
}

namespace {
/// The joint a wobble entry names: a joint's name, else its 1-based number.
int wobble_joint(const RobotDescription& robot, const std::string& key) {
  for (int j = 0; j < robot.joint_count(); ++j) {
    if (!robot.joints[static_cast<std::size_t>(j)].name.empty() && robot.joints[static_cast<std::size_t>(j)].name == key) return j;
  }
  char* end = nullptr;
  const long v = std::strtol(key.c_str(), &end, 10);
  if (key.empty() || *end != '\0' || v < 1 || v > robot.joint_count()) {
    throw Error("--wobble: '" + key + "' is not a joint of " + robot.name + " (a joint's name or its number 1.." +
                std::to_string(robot.joint_count()) + ")");
  }
  return static_cast<int>(v) - 1;
}

std::string joint_label(const RobotDescription& robot, int j) {
  const std::string& n = robot.joints[static_cast<std::size_t>(j)].name;
  return n.empty() ? std::to_string(j + 1) : n;
}
}  // namespace

RobotDescription with_wobble(const RobotDescription& robot, const std::string& spec) {
  if (spec == "description" || spec.empty()) return robot;
  if (spec == "auto") throw Error("with_wobble: auto is resolved by resolve_wobble");
  RobotDescription r = robot;
  for (auto& j : r.joints) j.wobble = 0;
  if (spec == "off" || spec == "none") return r;
  std::size_t at = 0;
  while (at <= spec.size()) {
    const std::size_t comma = std::min(spec.find(',', at), spec.size());
    const std::string item = spec.substr(at, comma - at);
    const std::size_t colon = item.find(':');
    if (colon == std::string::npos) {
      throw Error("--wobble: '" + item + "' is not JOINT:ORDER (description, off, auto, or a list such as S:4,L:2)");
    }
    const int j = wobble_joint(robot, item.substr(0, colon));
    const std::string ord = item.substr(colon + 1);
    char* end = nullptr;
    const long k = std::strtol(ord.c_str(), &end, 10);
    if (ord.empty() || *end != '\0' || k < 0 || k > kMaxWobble) {
      throw Error("--wobble: '" + item + "': the order is an integer 0 to " + std::to_string(kMaxWobble));
    }
    r.joints[static_cast<std::size_t>(j)].wobble = static_cast<int>(k);
    at = comma + 1;
  }
  try {
    (void)r.structure();
  } catch (const std::invalid_argument& e) {
    throw Error(std::string("--wobble ") + spec + ": " + e.what());
  }
  return r;
}

std::string wobble_spec(const RobotDescription& robot) {
  std::string s;
  for (int j = 0; j < robot.joint_count(); ++j) {
    const int w = robot.joints[static_cast<std::size_t>(j)].wobble;
    if (w > 0) s += (s.empty() ? "" : ",") + joint_label(robot, j) + ":" + std::to_string(w);
  }
  return s.empty() ? "off" : s;
}

RobotDescription resolve_wobble(const RobotDescription& robot, const std::vector<Measurement>& m, const CalibrateOptions& o,
                                CrossValidation* selection) {
  if (o.wobble != "auto") return with_wobble(robot, o.wobble);
  if (m.size() < 4 * static_cast<std::size_t>(o.cv_folds)) {
    if (o.verbose) log::info("calibrate", "wobble: " + std::to_string(m.size()) + " measurements are too few to choose orders by cross-validation; none");
    return with_wobble(robot, "off");
  }
  // Greedy, base to tip: each driven revolute joint's best order among 1, 2, 4 against the
  // orders chosen so far, kept where it beats them by more than the paired standard error.
  CalibrateOptions co = o;
  co.wobble = "description";
  co.verbose = false;
  co.method = "method1";
  CrossValidation cv;
  cv.folds = o.cv_folds;
  cv.poses = static_cast<int>(m.size());
  cv.seed = o.cv_seed;
  auto run = [&](const RobotDescription& r, const std::string& label, const std::vector<double>* against, std::vector<double>& e) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::vector<double>> errs;
    CvRow row = cross_validate(r, m, co, {"method1"}, &errs).rows.front();
    row.method = label;
    row.seconds = seconds_since(t0);
    e = errs.front();
    if (against) set_paired(row, e, *against);
    if (o.verbose) {
      char b[240];
      std::snprintf(b, sizeof b, "wobble: %-14s Method I CV mean %.3f mm, median %.3f mm, %+.3f +- %.3f mm against the orders before (%.1f s)",
                    label.c_str(), row.mean_mm, row.median_mm, row.paired_diff_mm, row.paired_se_mm, row.seconds);
      log::info("calibrate", b);
    }
    cv.rows.push_back(row);
    return row;
  };
  RobotDescription current = with_wobble(robot, "off");
  std::vector<double> cur_err;
  run(current, "none", nullptr, cur_err);
  for (int j = 0; j < current.joint_count(); ++j) {
    const auto& jd = current.joints[static_cast<std::size_t>(j)];
    if (jd.locked || jd.type != JointType::kRevolute) continue;
    int used = 0;
    for (const auto& x : current.joints) used += x.wobble;
    int best_k = 0;
    double best_mean = 0;
    std::vector<double> best_err;
    for (int k : {1, 2, 4}) {
      if (used + k > kMaxWobbleHarmonics) continue;
      RobotDescription cand = current;
      cand.joints[static_cast<std::size_t>(j)].wobble = k;
      std::vector<double> e;
      const CvRow r = run(cand, joint_label(robot, j) + ":" + std::to_string(k), &cur_err, e);
      if (!r.error.empty() || -r.paired_diff_mm <= r.paired_se_mm) continue;
      if (best_k == 0 || r.mean_mm < best_mean) {
        best_k = k;
        best_mean = r.mean_mm;
        best_err = e;
      }
    }
    if (best_k > 0) {
      current.joints[static_cast<std::size_t>(j)].wobble = best_k;
      cur_err = best_err;
    }
  }
  cv.shipped = wobble_spec(current);
  cv.reason = cv.shipped == "off" ? "no joint's wobble beats Method I without it by more than its paired standard error"
                                  : "each order beat the orders before it by more than its paired standard error in Method I's " +
                                        std::to_string(cv.folds) + "-fold CV";
  if (o.verbose) log::info("calibrate", "wobble: " + cv.shipped + ": " + cv.reason);
  if (selection) *selection = cv;
  return current;
}

const EnumNames<CvFolds>& cv_fold_names() {
  static const EnumNames<CvFolds> names{"fold kind", {{"auto", CvFolds::kAuto}, {"random", CvFolds::kRandom}, {"blocked", CvFolds::kBlocked}}};
  return names;
}

std::vector<int> fold_assignment(const std::vector<Measurement>& m, int k, const CalibrateOptions& o) {
  std::vector<int> fold(m.size());
  std::mt19937_64 rng(o.cv_seed);
  if (o.cv_fold_kind != CvFolds::kBlocked) {
    std::vector<int> order(m.size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    for (std::size_t i = 0; i < order.size(); ++i) fold[order[i]] = static_cast<int>(i % k);
    return fold;
  }
  const std::string col = io::time_column_of(m);
  if (col.empty()) throw Error("cross-validation: blocked folds need the acquisition order (pose_id or t_s in every row)");
  std::vector<int> order(m.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return io::time_of(m[a], col) < io::time_of(m[b], col); });
  // Fold f: the poses [f n / k, (f + 1) n / k) of the acquisition order.
  for (std::size_t i = 0; i < order.size(); ++i) fold[static_cast<std::size_t>(order[i])] = static_cast<int>(i * static_cast<std::size_t>(k) / order.size());
  return fold;
}

CrossValidation cross_validate(const RobotDescription& robot, const std::vector<Measurement>& m,
                               const CalibrateOptions& o, const std::vector<std::string>& methods,
                               std::vector<std::vector<double>>* errors_out, const std::vector<Measurement>* truth) {
  const int k = o.cv_folds;
  if (truth && truth->size() != m.size()) throw Error("cross-validation: " + std::to_string(truth->size()) + " true readings for " + std::to_string(m.size()) + " measurements");
  if (k < 2 || static_cast<std::size_t>(k) > m.size()) {
    throw Error("cross-validation: " + std::to_string(k) + " folds for " + std::to_string(m.size()) + " measurements");
  }
  CrossValidation cv;
  cv.folds = k;
  cv.poses = static_cast<int>(m.size());
  cv.seed = o.cv_seed;
  const std::vector<int> fold = fold_assignment(m, k, o);
  cv.fold_kind = o.cv_fold_kind == CvFolds::kBlocked ? "blocked" : "random";
  // One fold: every method calibrated on the others, its poses predicted. The folds share
  // nothing, so they run on the cores there are (o.threads), each writing its own poses' errors;
  // the outcome is the same in any order.
  std::vector<std::vector<double>> err(methods.size(), std::vector<double>(m.size(), 0.0));
  std::vector<std::vector<double>> fold_secs(static_cast<std::size_t>(k), std::vector<double>(methods.size(), 0.0));
  std::vector<std::vector<std::string>> fold_failed(static_cast<std::size_t>(k), std::vector<std::string>(methods.size()));
  auto run_fold = [&](int f) {
    std::vector<double>& secs = fold_secs[static_cast<std::size_t>(f)];
    std::vector<std::string>& failed = fold_failed[static_cast<std::size_t>(f)];
    std::vector<Measurement> train, test;
    std::vector<int> test_idx;
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (fold[i] == f) {
        test.push_back(truth ? (*truth)[i] : m[i]);
        test_idx.push_back(static_cast<int>(i));
      } else {
        train.push_back(m[i]);
      }
    }
    // The geometric stage once per fold (every method starts from it), its time shared out.
    CalibrateOptions fo = o;
    fo.method = "geometric";
    fo.verbose = false;
    const std::function<void(const std::string&)> quiet = [](const std::string&) {};
    GeometricStage stage;
    std::string stage_error;
    const auto ts = std::chrono::steady_clock::now();
    try {
      geometric_part(robot, train, fo, quiet, stage);
    } catch (const Error& e) {
      stage_error = e.what();
    }
    const double stage_seconds = seconds_since(ts) / static_cast<double>(methods.size());
    std::map<std::string, Calibration> done;  // this fold's calibrations (a method may extend another's)
    for (std::size_t mi = 0; mi < methods.size(); ++mi) {
      const auto t0 = std::chrono::steady_clock::now();
      secs[mi] += stage_seconds;
      try {
        if (!stage_error.empty()) throw Error(stage_error);
        const Calibration& c = done[methods[mi]] = method_part(stage, robot, train, methods[mi], quiet, nullptr, nullptr, &done);
        if (o.cv_fold_kind == CvFolds::kBlocked) {
          // The left-out run as the next campaign: predicted at no time, read in a tracker
          // frame of its own (each pose by a station fitted on the run's other poses).
          ValidationOptions vo;
          vo.detect_changes = false;
          const Validation v = validate(c, test, vo);
          for (std::size_t t = 0; t < test.size(); ++t) err[mi][test_idx[t]] = v.poses[t].error_m.norm();
        } else {
          const auto params = std::make_unique<CompensatorParams>(make_compensator_params(c));
          // Every kind of row as the chain's reflector would have read it (the fold's own tool).
          const std::vector<Measurement> tp = as_primary(c.model(), c.tool, test);
          for (std::size_t t = 0; t < test.size(); ++t) {
            // Where the calibration expects the reading at the pose's own time (the drift's; the
            // reference time's registration for a calibration without one).
            const Vector3d p = predict_at(c, *params, tp[t]);
            err[mi][test_idx[t]] = (p - tp[t].p_tracker_m).norm();
          }
        }
      } catch (const Error& e) {  // a method that cannot be fitted on a fold is out of the comparison
        failed[mi] = "fold " + std::to_string(f + 1) + ": " + e.what();
      }
      secs[mi] += seconds_since(t0);
    }
  };
  const auto wall0 = std::chrono::steady_clock::now();
  std::atomic<int> next{0}, finished{0};
  std::mutex progress;
  auto worker = [&] {
    for (int f = next++; f < k; f = next++) {
      run_fold(f);
      if (o.verbose) {
        std::lock_guard<std::mutex> lock(progress);
        double total = 0;
        for (const auto& fs : fold_secs) total += std::accumulate(fs.begin(), fs.end(), 0.0);
        log::info("calibrate", "cross-validation: fold " + std::to_string(++finished) + " of " + std::to_string(k) + " done (" +
                                   std::to_string(static_cast<int>(total)) + " s)");
      }
    }
  };
  const int threads = std::max(1, std::min(k, o.threads > 0 ? o.threads : static_cast<int>(std::thread::hardware_concurrency())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  cv.wall_seconds = seconds_since(wall0);
  cv.threads = threads;
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) == 0) cv.peak_memory_mib = static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: KiB
  // A method fails where it failed on any fold (the first such fold's reason); its time is all folds'.
  std::vector<double> secs(methods.size(), 0.0);
  std::vector<std::string> failed(methods.size());
  for (int f = 0; f < k; ++f) {
    for (std::size_t mi = 0; mi < methods.size(); ++mi) {
      secs[mi] += fold_secs[static_cast<std::size_t>(f)][mi];
      if (failed[mi].empty()) failed[mi] = fold_failed[static_cast<std::size_t>(f)][mi];
    }
  }
  if (o.verbose) {
    for (std::size_t mi = 0; mi < methods.size(); ++mi) {
      if (!failed[mi].empty()) log::info("calibrate", "cross-validation: " + methods[mi] + " left out: " + failed[mi]);
    }
  }
  const auto geo_it = std::find(methods.begin(), methods.end(), "geometric");
  const std::vector<double>* geo = geo_it == methods.end() ? nullptr : &err[geo_it - methods.begin()];
  for (std::size_t mi = 0; mi < methods.size(); ++mi) {
    CvRow r;
    r.method = methods[mi];
    const Summary sum = summarize(err[mi]);
    mean_and_se(err[mi], r.mean_mm, r.se_mm);
    r.mean_mm *= 1e3;
    r.se_mm *= 1e3;
    r.median_mm = sum.median * 1e3;
    r.p95_mm = sum.p95 * 1e3;
    r.max_mm = sum.max * 1e3;
    if (geo) set_paired(r, err[mi], *geo);
    r.seconds = secs[mi];
    r.error = failed[mi];
    cv.rows.push_back(r);
  }
  if (errors_out) *errors_out = std::move(err);
  return cv;
}

Vector3d predict_at(const Calibration& c, const CompensatorParams& p, const Measurement& x) {
  if (c.temporal_residual) {
    const double t = io::time_of(x, c.temporal_residual->time_column);
    if (std::isfinite(t)) {
      const Vector3d at_ref = c.model().position(x.q_rad) + temporal_residual(*c.temporal_residual, c.model(), x.q_rad, t);
      return c.drift.apply(at_ref, io::time_of(x, c.drift.time_column));
    }
  }
  return c.drift.apply(predict(p, x.q_rad), io::time_of(x, c.drift.time_column));
}

Vector3d predict(const CompensatorParams& p, const JointVector& q, double* distance) {
  if (p.residual.has_mean) {
    const Vector3d x = p.model.position(q);
    return x + p.residual.evaluate(q, x, distance);
  }
  if (distance) p.residual.evaluate(q, Vector3d::Zero(), distance);  // the data region's distance only
  if (p.input == NetworkInput::kJoints) return p.model.position(q + p.net_joints.evaluate(q));
  if (p.input == NetworkInput::kPosition) {
    // x = model(q + dq(x)): fixed point, contraction for small corrections.
    Vector3d x = p.model.position(q);
    for (int i = 0; i < 5; ++i) x = p.model.position(q + p.net_position.evaluate(x));
    return x;
  }
  return p.model.position(q);
}

std::vector<Correction> correct_targets(const CompensatorParams& p, const std::vector<Vector3d>& targets,
                                        const Eigen::MatrixXd& seeds) {
  const auto offline_ptr = std::make_unique<CompensatorParams>(p);
  CompensatorParams& offline = *offline_ptr;
  offline.settings.max_step_rad = std::numeric_limits<double>::infinity();
  offline.settings.residual_iterations_cold = 8;  // offline: converge the fixed point fully
  const int n = p.model.joints();
  const bool seeded = seeds.rows() > 0 && seeds.cols() == n;
  std::vector<Vector3d> seed_at;  // the calibrated model's position at each seed
  std::vector<JointVector> seed_q;
  if (seeded) {
    for (Eigen::Index i = 0; i < seeds.rows(); ++i) {
      const JointVector q = seeds.row(i).transpose();
      if (!q.allFinite() || !p.limits.contains(q)) continue;
      seed_q.push_back(q);
      seed_at.push_back(p.model.position(q));
    }
  }
  std::vector<Correction> out;
  out.reserve(targets.size());
  for (const auto& t : targets) {
    if (!seed_q.empty()) {
      std::size_t best = 0;
      for (std::size_t i = 1; i < seed_at.size(); ++i) {
        if ((seed_at[i] - t).squaredNorm() < (seed_at[best] - t).squaredNorm()) best = i;
      }
      offline.reference = seed_q[best];
    }
    CompensatorWorkspace w;  // each target independent: cold start from the reference (or seed) posture
    Correction c{};
    c.status = correct(offline, w, t, c.q_rad);
    c.coverage = w.coverage;
    c.distance = w.last_distance;
    out.push_back(c);
  }
  return out;
}

Eigen::MatrixXd data_postures(const Calibration& c) {
  for (const auto* r : {c.residual ? &*c.residual : nullptr, c.data_region ? &*c.data_region : nullptr}) {
    if (!r) continue;
    if (r->data_q.rows() > 0) return r->data_q;
    if (r->support_q.rows() > 0) return r->support_q;
  }
  return {};
}

}  // namespace pa10::calib
