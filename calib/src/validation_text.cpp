// What `pa10cal validate` prints and writes: the summary text, the per-pose CSV, the page.
#include "pa10/calib/markup.hpp"
#include "pa10/calib/validation.hpp"
#include "pa10/compensator/rotation.hpp"
#include "pa10/compensator/text.hpp"

#include <algorithm>
#include <cmath>

namespace pa10::calib {

namespace {

std::string change_line(const ChangeTest& t) {
  std::string s = format_text("  %-34s", t.label.c_str());
  for (Eigen::Index k = 0; k < t.estimate.size(); ++k) {
    s += format_text(" %s %+.4f +- %.4f %s", t.parameters[static_cast<std::size_t>(k)].c_str(), t.estimate[k] * 1e3, t.std[k] * 1e3,
                     t.angle[static_cast<std::size_t>(k)] ? "mrad" : "mm");
  }
  return s + format_text("   (chi2 %.1f, %d dof, p %.2g; explains %.1f %% of the residual)\n", t.statistic, t.rank, t.p_value,
                         100 * t.explained);
}

}  // namespace

std::string format_validation(const Validation& v) {
  std::string s;
  const Station& st = v.station;
  if (v.registration == Registration::kNone) {
    s += "station: none (the campaign is read in the calibration's tracker frame)\n";
  } else {
    const Vector3d w = rotation_log(st.T_new_cal.linear());
    s += format_text("station (%s, on %d poses): moved %.3f mm, turned %.4f deg; residual %.4f mm rms per axis, chi2/dof %.2f\n",
                     registration_names().name(v.registration).c_str(), st.poses, st.T_new_cal.translation().norm() * 1e3,
                     w.norm() * 180.0 / M_PI, st.rms_m * 1e3, st.chi2_dof);
    if (st.registration == Registration::kRigidTool) {
      s += format_text("  reflector shift on the flange: %.4f %.4f %.4f mm\n", st.reflector_shift_m[0] * 1e3, st.reflector_shift_m[1] * 1e3,
                       st.reflector_shift_m[2] * 1e3);
    }
  }
  s += format_text("error of %d poses (%s): mean %.4f mm, median %.4f, p95 %.4f, max %.4f\n", v.evaluated,
                   v.leave_one_out ? "each with a station fitted on the others" : "the poses that did not fit the station", v.errors.mean * 1e3,
                   v.errors.median * 1e3, v.errors.p95 * 1e3, v.errors.max * 1e3);
  s += format_text("predicted sigma: %.1f %% of the error components within 1 sigma (Gaussian 68.3 %%), %.1f %% within 2 (95.4 %%)%s\n",
                   100 * v.within_1sigma, 100 * v.within_2sigma,
                   v.within_2sigma < 0.90 ? ": the calibration is over-confident here" : "");
  if (!v.repeated.empty()) {
    s += format_text("repeated poses (ISO 9283 7.2.1 and 7.2.2 against the prediction, tracker frame): %zu\n", v.repeated.size());
    s += "   pose  visits     AP_mm     RP_mm\n";
    for (const auto& r : v.repeated) s += format_text("  %5d  %6d  %8.4f  %8.4f\n", r.pose, r.n, r.ap_m * 1e3, r.rp_m * 1e3);
  }
  if (v.tests.empty()) return s;
  s += format_text("changes (each group tested beside the station with the calibration's uncertainty as its prior; named below p %.2g):\n",
                   v.p_threshold);
  if (v.changes.empty()) s += "  none: the arm matches its calibration\n";
  for (const auto& c : v.changes) s += change_line(c);
  std::vector<const ChangeTest*> rest;
  for (const auto& t : v.tests) {
    if (!t.named && t.rank > 0) rest.push_back(&t);
  }
  std::sort(rest.begin(), rest.end(), [](const ChangeTest* a, const ChangeTest* b) { return a->p_value < b->p_value; });
  if (!rest.empty()) s += "  closest of the others:\n";
  for (std::size_t k = 0; k < rest.size() && k < 3; ++k) s += "  " + change_line(*rest[k]);
  int untestable = 0;
  for (const auto& t : v.tests) untestable += t.rank == 0;
  if (untestable) s += format_text("  %d groups the station absorbs entirely (not testable with this registration)\n", untestable);
  return s;
}

void write_validation_poses(const std::string& path, const Validation& v) {
  CsvWriter w(path, {"row", "line", "pose_id", "x_mm", "y_mm", "z_mm", "ex_mm", "ey_mm", "ez_mm", "error_mm", "sigma_mm", "registration"});
  w.comment("validate: error = reading - prediction (tracker frame of the campaign); sigma_mm: predicted 1 sigma per axis");
  for (const auto& p : v.poses) {
    w.row({static_cast<double>(p.row), static_cast<double>(p.line), static_cast<double>(p.pose_id), p.measured_m[0] * 1e3,
           p.measured_m[1] * 1e3, p.measured_m[2] * 1e3, p.error_m[0] * 1e3, p.error_m[1] * 1e3, p.error_m[2] * 1e3, p.error_m.norm() * 1e3,
           p.sigma_m * 1e3, p.registration ? 1.0 : 0.0});
  }
}

namespace {

/// One projection of the readings (axes a, b), each a dot coloured from blue (0) to red (the
/// largest error); registration poses as rings.
std::string svg_map(const Validation& v, int a, int b, const char* name_a, const char* name_b) {
  const double W = 420, H = 320, m = 40;
  Vector3d lo = Vector3d::Constant(1e300), hi = Vector3d::Constant(-1e300);
  double emax = 1e-12;
  for (const auto& p : v.poses) {
    lo = lo.cwiseMin(p.measured_m);
    hi = hi.cwiseMax(p.measured_m);
    if (!p.registration) emax = std::max(emax, p.error_m.norm());
  }
  const double span = std::max({hi[a] - lo[a], hi[b] - lo[b], 1e-6});
  auto X = [&](double x) { return m + (x - lo[a]) / span * (W - 2 * m); };
  auto Y = [&](double y) { return H - m - (y - lo[b]) / span * (H - 2 * m); };
  std::string s = format_text("<svg xmlns='http://www.w3.org/2000/svg' width='%.0f' height='%.0f' style='border:1px solid #ccc'>", W, H);
  s += format_text("<text x='%.0f' y='%.0f' font-size='12'>%s [m] &#8594;</text>", W / 2, H - 8, name_a);
  s += format_text("<text x='8' y='%.0f' font-size='12' transform='rotate(-90 8 %.0f)'>%s [m] &#8594;</text>", H / 2, H / 2, name_b);
  for (const auto& p : v.poses) {
    const double u = std::min(1.0, p.error_m.norm() / emax);
    const int red = static_cast<int>(255 * u), blue = static_cast<int>(255 * (1 - u));
    if (p.registration) {
      s += format_text("<circle cx='%.1f' cy='%.1f' r='5' fill='none' stroke='black'/>", X(p.measured_m[a]), Y(p.measured_m[b]));
    } else {
      s += format_text("<circle cx='%.1f' cy='%.1f' r='4' fill='rgb(%d,60,%d)'><title>row %d: %.4f mm</title></circle>", X(p.measured_m[a]),
                       Y(p.measured_m[b]), red, blue, p.row, p.error_m.norm() * 1e3);
    }
  }
  return s + "</svg>";
}

}  // namespace

std::string validation_page(const Validation& v, const std::string& title) {
  double emax = 0;
  for (const auto& p : v.poses) emax = std::max(emax, p.registration ? 0.0 : p.error_m.norm());
  std::string s = "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>" + xml_escape(title) +
                  "</title></head>\n<body style='font-family:sans-serif'>\n<h1>" + xml_escape(title) + "</h1>\n<pre>" +
                  xml_escape(format_validation(v)) + "</pre>\n";
  s += format_text("<h2>The error over the workspace</h2>\n<p>Readings in the campaign's tracker frame; colour from blue (0) to red "
                   "(%.4f mm, the largest); rings: the poses that fitted the station.</p>\n",
                   emax * 1e3);
  s += svg_map(v, 0, 1, "x", "y") + "\n" + svg_map(v, 0, 2, "x", "z") + "\n</body></html>\n";
  return s;
}

}  // namespace pa10::calib
