#include "pa10/experiments/report.hpp"
#include "pa10/calib/method.hpp"

#include "pa10/calib/markup.hpp"
#include "pa10/compensator/stats.hpp"
#include "pa10/compensator/errors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace pa10::experiments {
namespace {

using calib::xml_escape;

std::string num(double v, int decimals = 3) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

}  // namespace

std::string method_name(const std::string& m) { return calib::method_label(m); }

namespace {

/// Every verification error of a row label over the trials.
std::vector<double> all_errors(const ExperimentResult& r, const std::string& label) {
  std::vector<double> e;
  for (const auto& t : r.trials) {
    if (t.method == label) e.insert(e.end(), t.errors_m.begin(), t.errors_m.end());
  }
  return e;
}

const io::Calibration* calibration_of(const ExperimentResult& r, const std::string& label) {
  for (std::size_t i = 0; i < r.calibrations.size(); ++i) {
    const std::string l = i < r.labels.size() ? r.labels[i] : r.calibrations[i].method;
    if (l == label) return &r.calibrations[i];
  }
  return nullptr;
}

std::vector<std::string> row_labels(const ExperimentResult& r) {
  std::vector<std::string> out;
  for (const auto& t : r.trials) {
    if (std::find(out.begin(), out.end(), t.method) == out.end()) out.push_back(t.method);
  }
  return out;
}

std::string ratio_text(double before, double after) {
  if (!(after > 0.0)) return "-";
  return num(before / after, 1) + "x";
}

}  // namespace

std::string format_iso9283(const calib::iso9283::Result& a, const calib::iso9283::Result* b, const std::string& frame) {
  std::ostringstream o;
  char line[256];
  const bool any_rot = std::any_of(a.poses.begin(), a.poses.end(), [](const auto& p) { return p.orientation; });
  o << "ISO 9283:1998 pose characteristics, " << (any_rot ? "positions and orientations" : "positions only")
    << " (7.2.1 AP, 7.2.2 RP, 7.4 AD/RD), mm, robot base frame (" << frame << ")\n";
  o << a.cycles << " cycles" << (b ? ", uncompensated | compensated (" + std::to_string(b->cycles) + " cycles)" : std::string()) << "\n";
  std::snprintf(line, sizeof line, "%-4s %4s %8s %8s %8s %8s %8s", "pose", "n", "AP_P", "AP_x", "AP_y", "AP_z", "RP_l");
  o << line;
  if (b) {
    std::snprintf(line, sizeof line, " | %8s %8s %8s %8s %8s", "AP_P", "AP_x", "AP_y", "AP_z", "RP_l");
    o << line;
  }
  o << "\n";
  const auto row = [&](const calib::iso9283::PoseResult& p) {
    std::snprintf(line, sizeof line, " %8.4f %8.4f %8.4f %8.4f %8.4f", p.ap_m * 1e3, p.ap_xyz_m.x() * 1e3, p.ap_xyz_m.y() * 1e3,
                  p.ap_xyz_m.z() * 1e3, p.rp_m * 1e3);
    return std::string(line);
  };
  double ap_a = 0, ap_b = 0, rp_a = 0, rp_b = 0;
  for (int k = 0; k < 5; ++k) {
    std::snprintf(line, sizeof line, "P%-3d %4d", k + 1, a.poses[k].n);
    o << line << row(a.poses[k]);
    if (b) o << " |" << row(b->poses[k]);
    o << "\n";
    ap_a = std::max(ap_a, a.poses[k].ap_m);
    rp_a = std::max(rp_a, a.poses[k].rp_m);
    if (b) {
      ap_b = std::max(ap_b, b->poses[k].ap_m);
      rp_b = std::max(rp_b, b->poses[k].rp_m);
    }
  }
  const auto dist = [&](const calib::iso9283::DistanceResult& d) {
    std::snprintf(line, sizeof line, "D_c %.3f, AD_P %+.4f, RD +-%.4f (%d cycles)", d.commanded_m * 1e3, d.ad_m * 1e3, d.rd_m * 1e3, d.n);
    return std::string(line);
  };
  o << "distance P" << a.distance.from << "-P" << a.distance.to << ": " << dist(a.distance);
  if (b) o << " | " << dist(b->distance);
  o << "\n";
  if (b) {
    std::snprintf(line, sizeof line, "worst pose: AP_P %.4f -> %.4f mm (%s lower); RP_l %.4f -> %.4f mm (%+.1f %%)\n", ap_a * 1e3, ap_b * 1e3,
                  ratio_text(ap_a, ap_b).c_str(), rp_a * 1e3, rp_b * 1e3, rp_a > 0 ? 100.0 * (rp_b - rp_a) / rp_a : 0.0);
    o << line;
  }
  // Orientation (a 6-DoF probe): AP_a..c where the commanded orientation is known, RP_a..c = +-3 S.
  const bool rot = std::any_of(a.poses.begin(), a.poses.end(), [](const auto& p) { return p.orientation; });
  if (rot) {
    o << "orientation (6-DoF probe), mrad about the base axes x, y, z" << (b ? ", uncompensated | compensated" : "") << "\n";
    std::snprintf(line, sizeof line, "%-4s %8s %8s %8s %8s %8s %8s", "pose", "AP_a", "AP_b", "AP_c", "RP_a", "RP_b", "RP_c");
    o << line << (b ? " | AP_a AP_b AP_c RP_a RP_b RP_c" : "") << "\n";
    const auto orow = [&](const calib::iso9283::PoseResult& p) {
      if (!p.orientation) return std::string("   (no orientation)");
      char ap[80] = "       -        -        -";
      if (p.orientation_accuracy) {
        std::snprintf(ap, sizeof ap, "%8.4f %8.4f %8.4f", p.ap_abc_rad.x() * 1e3, p.ap_abc_rad.y() * 1e3, p.ap_abc_rad.z() * 1e3);
      }
      std::snprintf(line, sizeof line, " %s %8.4f %8.4f %8.4f", ap, p.rp_abc_rad.x() * 1e3, p.rp_abc_rad.y() * 1e3, p.rp_abc_rad.z() * 1e3);
      return std::string(line);
    };
    for (int k = 0; k < 5; ++k) {
      o << "P" << k + 1 << "  " << orow(a.poses[k]);
      if (b) o << " |" << orow(b->poses[k]);
      o << "\n";
    }
    if (!a.poses[0].orientation_accuracy) o << "(AP_a..c need the commanded orientation: a --calibration whose tool has the probe)\n";
  }
  return o.str();
}

namespace {
/// The real-time loop during the trials.
void rt_section(std::ostream& h, const ReportInput& in) {
  if (in.rt.empty()) return;
  h << "<h2>The real-time loop during the trials</h2>\n<p>" << xml_escape(in.rt_note) << "</p>\n"
    << "<table id='rt'><tr><th>trial</th><th>method</th><th>cycles</th><th>period p99</th><th>period max</th>"
       "<th>overruns</th><th>missed feedback</th><th>refused</th><th>compensator median</th><th>p99</th><th>max</th></tr>\n";
  for (const auto& x : in.rt) {
    const runtime::RtResult& rt = x.r;
    h << "<tr><td>" << x.trial << "</td><td>" << xml_escape(method_name(x.method)) << (rt.completed ? "" : " (aborted)") << "</td><td>"
      << rt.cycles << "</td><td>" << num(rt.period_us.p99, 0) << " &micro;s</td><td>" << num(rt.period_us.max, 0)
      << " &micro;s</td><td>" << rt.overruns << "</td><td>" << rt.missed_feedback << "</td><td>" << rt.refused << "</td><td>"
      << num(rt.compensator_us.median, 2) << " &micro;s</td><td>" << num(rt.compensator_us.p99, 2) << " &micro;s</td><td>"
      << num(rt.compensator_us.max, 2) << " &micro;s</td></tr>\n";
  }
  h << "</table>\n";
}

/// ISO 9283 before and after the compensation.
void iso_section(std::ostream& h, const ReportInput& in) {
  if (!(in.iso_before && in.iso_after)) return;
  const auto& a = *in.iso_before;
  const auto& b = *in.iso_after;
  h << "<h2>ISO 9283 pose accuracy and repeatability</h2>\n<p>" << xml_escape(in.iso_note)
    << " AP<sub>P</sub>: distance of the barycentre of the attained positions from the commanded one (ISO 9283:1998, "
       "7.2.1); RP<sub>l</sub> = l&#772; + 3 S<sub>l</sub> (7.2.2); AD/RD between P2 and P4 (7.4). Positions only, "
       "robot base frame, mm.</p>\n<table id='iso9283'><tr><th rowspan='2'>pose</th><th colspan='5'>uncompensated</th>"
       "<th colspan='5'>compensated</th></tr>\n<tr>";
  for (int i = 0; i < 2; ++i) h << "<th>AP<sub>P</sub></th><th>AP<sub>x</sub></th><th>AP<sub>y</sub></th><th>AP<sub>z</sub></th><th>RP<sub>l</sub></th>";
  h << "</tr>\n";
  const auto cells = [&](const calib::iso9283::PoseResult& p) {
    return "<td>" + num(p.ap_m * 1e3, 4) + "</td><td>" + num(p.ap_xyz_m.x() * 1e3, 4) + "</td><td>" + num(p.ap_xyz_m.y() * 1e3, 4) +
           "</td><td>" + num(p.ap_xyz_m.z() * 1e3, 4) + "</td><td>" + num(p.rp_m * 1e3, 4) + "</td>";
  };
  for (int k = 0; k < 5; ++k) h << "<tr><td>P" << k + 1 << "</td>" << cells(a.poses[k]) << cells(b.poses[k]) << "</tr>\n";
  const auto dcells = [&](const calib::iso9283::DistanceResult& d) {
    return "<td colspan='3'>AD<sub>P</sub> " + num(d.ad_m * 1e3, 4) + "</td><td colspan='2'>RD &plusmn;" + num(d.rd_m * 1e3, 4) + "</td>";
  };
  h << "<tr><td>P2&ndash;P4</td>" << dcells(a.distance) << dcells(b.distance) << "</tr>\n</table>\n";
}

/// The robot program before and after filter.
void program_section(std::ostream& h, const ReportInput& in) {
  if (!in.program) return;
  const ReportProgram& p = *in.program;
  h << "<h2>A robot program for the arm's own controller, filtered</h2>\n<p>" << xml_escape(p.note) << " Program: <a href='"
    << xml_escape(p.program) << "'>" << xml_escape(p.program) << "</a>; filtered: <a href='" << xml_escape(p.filtered) << "'>"
    << xml_escape(p.filtered) << "</a>. Error: the measured TCP from the programmed one, mm.</p>\n"
    << "<table id='program'><tr><th>line</th><th>command</th><th>status</th><th>correction</th><th>error before</th>"
       "<th>error after</th></tr>\n";
  double sb = 0, sa = 0, mb = 0, ma = 0;
  int n = 0;
  for (const auto& t : p.targets) {
    h << "<tr><td>" << t.line << "</td><td>" << xml_escape(t.command) << "</td><td>" << xml_escape(t.status) << "</td><td>"
      << num(t.correction_mm, 3) << "</td><td>" << (t.measured ? num(t.before_mm, 3) : "&ndash;") << "</td><td>"
      << (t.measured ? num(t.after_mm, 3) : "&ndash;") << "</td></tr>\n";
    if (!t.measured) continue;
    ++n;
    sb += t.before_mm;
    sa += t.after_mm;
    mb = std::max(mb, t.before_mm);
    ma = std::max(ma, t.after_mm);
  }
  if (n > 0) {
    h << "<tr><th colspan='4'>mean / max of " << n << "</th><th>" << num(sb / n, 3) << " / " << num(mb, 3) << "</th><th>"
      << num(sa / n, 3) << " / " << num(ma, 3) << "</th></tr>\n";
  }
  h << "</table>\n";
}

/// Choosing measuring points (Fig. 12).
void selection_section(std::ostream& h, const ReportInput& in) {
  if (!in.selection) return;
  h << "<h2>Choosing measuring points (Fig. 12)</h2>\n<p>Observability index O1 of point sets and the Trial 1 error "
       "of a geometric calibration from them, on the digital twin.</p>\n<table id='selection'><tr><th>points</th>"
       "<th>set</th><th>O1</th><th>Trial 1 mean</th></tr>\n";
  for (const auto& row : in.selection->rows) {
    h << "<tr><td>" << row.k << "</td><td>" << xml_escape(row.stage) << "</td><td>" << num(row.oi) << "</td><td>"
      << (row.error_mean_m < 0 ? std::string("failed") : num(row.error_mean_m * 1e3) + " mm") << "</td></tr>\n";
  }
  h << "</table>\n";
}

}  // namespace

std::string report_html(const ReportInput& in) {
  if (!in.experiment) throw Error("report: no trial results");
  const ExperimentResult& r = *in.experiment;
  std::ostringstream h;
  h << "<!doctype html>\n<html lang='en'><head><meta charset='utf-8'><title>" << xml_escape(in.title) << "</title>\n"
    << "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}"
       "table{border-collapse:collapse;margin:0.5em 0 1.5em}th,td{border:1px solid #bbb;padding:3px 8px;text-align:right}"
       "th:first-child,td:first-child{text-align:left}th{background:#eee}.headline{font-size:1.3em;background:#f4f8ff;"
       "border:1px solid #9ab;padding:0.6em 1em}figure{margin:1em 0}figcaption{font-size:0.9em;color:#444}"
       "img{max-width:100%}.small{font-size:0.85em;color:#555}</style></head>\n<body>\n";
  h << "<h1>" << xml_escape(in.title) << "</h1>\n<p>" << xml_escape(in.setup) << "</p>\n";
  // Headline: nominal -> shipped, over every verification pose of the trials.
  const Summary nom = summarize(all_errors(r, "nominal"));
  const std::string shipped = in.shipped_label.empty() ? row_labels(r).back() : in.shipped_label;
  const Summary shp = summarize(all_errors(r, shipped));
  const io::Calibration* sc = calibration_of(r, shipped);
  const std::string shipped_method = sc ? sc->method : shipped;
  h << "<div class='headline' id='headline'><table id='headline-table'>\n"
    << "<tr><th>positioning error at the " << shp.n << " verification poses</th><th>mean</th><th>p95</th><th>max</th></tr>\n"
    << "<tr><td>nominal (registered)</td><td>" << num(nom.mean * 1e3) << " mm</td><td>" << num(nom.p95 * 1e3)
    << " mm</td><td>" << num(nom.max * 1e3) << " mm</td></tr>\n"
    << "<tr><td><b>shipped: " << xml_escape(method_name(shipped_method)) << (shipped == "auto" ? ", chosen by cross-validation" : "")
    << "</b></td><td><b>" << num(shp.mean * 1e3) << " mm</b></td><td>" << num(shp.p95 * 1e3) << " mm</td><td>"
    << num(shp.max * 1e3) << " mm</td></tr>\n</table>";
  if (nom.mean > 0 && shp.mean > 0) h << "<p>" << num(nom.mean / shp.mean, 0) << "x more accurate than the registered nominal model.</p>";
  h << "</div>\n";
  // Methods x trials.
  h << "<h2>Every method, every trial</h2>\n<table id='trials'><tr><th>method</th>";
  int trials = 0;
  for (const auto& t : r.trials) trials = std::max(trials, t.trial);
  for (int t = 1; t <= trials; ++t) h << "<th>Trial " << t << " mean</th><th>Trial " << t << " max</th>";
  h << "<th>refused</th></tr>\n";
  for (const auto& label : row_labels(r)) {
    const io::Calibration* c = calibration_of(r, label);
    std::string name = method_name(label);
    if (label == "auto" && c) name = "auto (ships " + method_name(c->method) + ")";
    h << "<tr><td>" << xml_escape(name) << "</td>";
    int refused = 0;
    for (int t = 1; t <= trials; ++t) {
      const auto& e = r.at(label, t);
      refused += e.refused;
      h << "<td>" << num(e.mean_m * 1e3) << " mm</td><td>" << num(e.max_m * 1e3) << " mm</td>";
    }
    h << "<td>" << refused << "</td></tr>\n";
  }
  h << "</table>\n";
  // Cross-validation (the shipped calibration's).
  if (sc && sc->fit.cross_validation && !sc->fit.cross_validation->rows.empty()) {
    const auto& cv = *sc->fit.cross_validation;
    h << "<h2>Cross-validation of the calibration</h2>\n<p>" << cv.folds << "-fold, " << cv.poses
      << " poses, seed " << cv.seed << ": errors of the left-out poses; the paired difference is to geometric on the "
      << "same poses. Shipped: <b>" << xml_escape(method_name(cv.shipped)) << "</b> (" << xml_escape(cv.reason) << ").</p>\n"
      << "<table id='cv'><tr><th>method</th><th>mean</th><th>&plusmn; se</th><th>median</th><th>p95</th><th>max</th>"
         "<th>vs geometric</th><th>&plusmn; se</th></tr>\n";
    for (const auto& row : cv.rows) {
      if (!row.error.empty()) {
        h << "<tr><td>" << xml_escape(method_name(row.method)) << "</td><td colspan='7'>left out: " << xml_escape(row.error) << "</td></tr>\n";
        continue;
      }
      h << "<tr><td>" << xml_escape(method_name(row.method)) << "</td><td>" << num(row.mean_mm) << " mm</td><td>" << num(row.se_mm)
        << "</td><td>" << num(row.median_mm) << "</td><td>" << num(row.p95_mm) << "</td><td>" << num(row.max_mm) << "</td><td>"
        << num(row.paired_diff_mm) << "</td><td>" << num(row.paired_se_mm) << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  // Parameters of the shipped calibration.
  if (sc) {
    h << "<h2>Parameters of the shipped calibration</h2>\n<p class='small'>Value and 1-sigma standard deviation "
         "(residual variance times the scaled covariance); parameters not identified are fixed at their nominal value. "
         "Frames and the parameter layout: docs/frames.md, docs/calibration.md.</p>\n"
      << "<table id='parameters'><tr><th>parameter</th><th>value</th><th>&sigma;</th><th>unit</th><th>identified</th></tr>\n";
    const ChainStructure cs = sc->robot.structure();
    const auto t = cs.parameter_table();
    const bool whole = sc->method != "nominal" && calib::calibration_method(sc->method).estimates_non_geometric();
    const int n = whole ? cs.size() : cs.geometric_size();
    for (int i = 0; i < n; ++i) {
      const bool m = t[i].unit == ParamUnit::kMetre;
      const double scale = 1e3;  // mm and mrad
      const char* unit = m ? "mm" : "mrad";
      h << "<tr><td>" << xml_escape(t[i].name) << "</td><td>" << num(sc->parameters[i] * scale, 4) << "</td><td>"
        << (sc->identified.test(i) ? num(sc->parameter_std[i] * scale, 4) : std::string("&ndash;")) << "</td><td>" << unit
        << "</td><td>" << (sc->identified.test(i) ? "yes" : "no") << "</td></tr>\n";
    }
    h << "</table>\n";
    if (sc->fit.residual) {
      const auto& rs = *sc->fit.residual;
      h << "<p>Residual model: " << rs.inputs << " inputs, " << rs.support << " support poses (" << rs.excluded
        << " left out as gross errors), signal " << num(rs.signal_std_mm) << " mm, noise " << num(rs.noise_std_mm)
        << " mm per axis (docs/residual-model.md).</p>\n";
    }
  }
  rt_section(h, in);
  iso_section(h, in);
  program_section(h, in);
  selection_section(h, in);
  for (const auto& f : in.figures) {
    h << "<figure><img src='" << xml_escape(f.file) << "' alt='" << xml_escape(f.caption) << "'><figcaption>" << xml_escape(f.caption)
      << "</figcaption></figure>\n";
  }
  if (!in.data_files.empty()) {
    h << "<h2>Data</h2><ul>";
    for (const auto& d : in.data_files) h << "<li><a href='" << xml_escape(d) << "'>" << xml_escape(d) << "</a></li>";
    h << "</ul>\n";
  }
  // The page checks its own images once loaded (the test reads this from the rendered DOM).
  h << "<script>window.addEventListener('load',function(){var b=0,n=0;document.querySelectorAll('img').forEach("
       "function(i){n++;if(!i.complete||i.naturalWidth===0)b++;});document.body.setAttribute('data-images',n);"
       "document.body.setAttribute('data-broken-images',b);});</script>\n</body></html>\n";
  return h.str();
}

std::string write_report(const ReportInput& in, const std::string& dir) {
  const std::string path = dir + "/index.html";
  std::ofstream f(path);
  if (!f) throw FileError(path, 0, "", "cannot write the report");
  f << report_html(in);
  if (!f) throw FileError(path, 0, "", "write failed");
  return path;
}

}  // namespace pa10::experiments
