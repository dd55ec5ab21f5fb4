#include "pa10/experiments/robustness.hpp"

#include "pa10/calib/outliers.hpp"
#include "pa10/compensator/errors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <set>

namespace pa10::experiments {

RobustnessResult run_robustness(const RobotDescription& robot, const std::vector<io::Measurement>& clean, const RobustnessOptions& o,
                                const std::function<void(const std::string&)>& progress) {
  if (!(o.fraction > 0 && o.fraction < 0.5)) throw Error("robustness: the fraction moved must be in (0, 0.5), not " + std::to_string(o.fraction));
  if (!(o.min_mm > 0 && o.max_mm >= o.min_mm)) throw Error("robustness: the displacement range must be 0 < min <= max");
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  RobustnessResult r;
  std::mt19937_64 rng(o.seed);
  std::vector<int> order(clean.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  const auto count = static_cast<std::size_t>(std::lround(o.fraction * static_cast<double>(clean.size())));
  r.moved.assign(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(count));
  std::sort(r.moved.begin(), r.moved.end());
  std::vector<io::Measurement> bad = clean;
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> size(o.min_mm, o.max_mm);
  for (int i : r.moved) {
    Vector3d dir(gauss(rng), gauss(rng), gauss(rng));
    dir.normalize();
    bad[static_cast<std::size_t>(i)].p_tracker_m += dir * size(rng) * 1e-3;
  }
  const std::vector<std::string> methods = o.methods.empty() ? calib::calibration_methods() : o.methods;
  const calib::Loss robust = o.calibrate.loss == calib::Loss::kSquared ? calib::Loss::kHuber : o.calibrate.loss;
  for (const calib::Loss loss : {robust, calib::Loss::kSquared}) {
    for (const bool corrupted : {false, true}) {
      RobustnessRow row;
      row.loss = calib::to_string(loss);
      row.data = corrupted ? "corrupted" : "clean";
      say("cross-validation: " + row.loss + " loss, " + row.data + " data");
      calib::CalibrateOptions co = o.calibrate;
      co.loss = loss;
      co.verbose = false;
      row.cv = calib::cross_validate(robot, corrupted ? bad : clean, co, methods, nullptr, &clean);
      calib::decide_shipped(row.cv);
      row.shipped = row.cv.shipped;
      for (const auto& c : row.cv.rows) {
        if (c.method == row.shipped) row.shipped_mean_mm = c.mean_mm;
      }
      r.rows.push_back(row);
    }
  }
  // The outlier report of the corrupted data's calibration with the robust loss, the method its
  // cross-validation ships; and of the clean data's, for the flags that were there before.
  auto flags = [&](const std::vector<io::Measurement>& data, const std::string& method, std::string* model) {
    calib::CalibrateOptions co = o.calibrate;
    co.loss = robust;
    co.method = method;
    co.verbose = false;
    std::vector<calib::RowFit> rows;
    (void)calib::calibrate(robot, data, co, &rows, model);
    std::vector<bool> g(data.size());
    for (std::size_t i = 0; i < data.size(); ++i) g[i] = rows[i].gross;
    r.downweighted = static_cast<int>(std::count_if(rows.begin(), rows.end(), [](const calib::RowFit& x) { return x.weight < 1; }));
    return g;
  };
  const std::string shipped = r.rows[1].shipped;
  say("outlier report: " + shipped + " on the clean and the corrupted data");
  std::string model;
  const std::vector<bool> before = flags(clean, shipped, &model);
  const std::vector<bool> after = flags(bad, shipped, &r.report_model);
  const std::set<int> moved(r.moved.begin(), r.moved.end());
  for (std::size_t i = 0; i < clean.size(); ++i) {
    if (moved.count(static_cast<int>(i))) {
      r.moved_named += after[i] ? 1 : 0;
    } else {
      ++r.others;
      r.others_flagged += after[i] ? 1 : 0;
      r.clean_flagged += after[i] && before[i] ? 1 : 0;
    }
  }
  return r;
}

std::string format_robustness(const RobustnessResult& r, const RobustnessOptions& o) {
  std::string out;
  char b[400];
  std::snprintf(b, sizeof b,
                "gross errors: %zu of %zu measurements moved by %.0f-%.0f mm in random directions (seed %u); %d-fold CV, "
                "every left-out pose compared with its clean reading (mean error, mm)\n",
                r.moved.size(), r.others + r.moved.size(), o.min_mm, o.max_mm, o.seed, o.calibrate.cv_folds);
  out += b;
  std::vector<std::string> methods;
  for (const auto& c : r.rows.front().cv.rows) methods.push_back(c.method);
  std::snprintf(b, sizeof b, "%-8s %-10s", "loss", "data");
  out += b;
  for (const auto& m : methods) {
    std::snprintf(b, sizeof b, " %9s", m.c_str());
    out += b;
  }
  out += "   shipped\n";
  for (const auto& row : r.rows) {
    std::snprintf(b, sizeof b, "%-8s %-10s", row.loss.c_str(), row.data.c_str());
    out += b;
    for (const auto& c : row.cv.rows) {
      if (!c.error.empty()) {
        std::snprintf(b, sizeof b, " %9s", "failed");
      } else {
        std::snprintf(b, sizeof b, " %9.3f", c.mean_mm);
      }
      out += b;
    }
    std::snprintf(b, sizeof b, "   %s %.3f\n", row.shipped.c_str(), row.shipped_mean_mm);
    out += b;
  }
  for (const char* loss : {"robust", "squared"}) {
    const std::size_t k = std::string(loss) == "robust" ? 0 : 2;
    const double rise = 100.0 * (r.rows[k + 1].shipped_mean_mm / r.rows[k].shipped_mean_mm - 1.0);
    std::snprintf(b, sizeof b, "%s loss (%s): the shipped calibration's CV error %+.1f %% with the gross errors\n", loss,
                  r.rows[k].loss.c_str(), rise);
    out += b;
  }
  std::snprintf(b, sizeof b,
                "outlier report (%s, corrupted data): names %d of %zu moved poses (%.0f %%), flags %d of %d others (%.1f %%; %d of them "
                "flagged on the clean data too); %d measurements down-weighted\n",
                r.report_model.c_str(), r.moved_named, r.moved.size(), 100.0 * r.moved_named / static_cast<double>(std::max<std::size_t>(1, r.moved.size())),
                r.others_flagged, r.others, 100.0 * r.others_flagged / std::max(1, r.others), r.clean_flagged, r.downweighted);
  out += b;
  return out;
}

}  // namespace pa10::experiments
