#include "pa10/calib/outliers.hpp"

#include "pa10/compensator/errors.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace pa10::calib {

std::string to_string(OutlierCause c) {
  switch (c) {
    case OutlierCause::kTail: return "tail";
    case OutlierCause::kIsolatedJump: return "isolated jump";
    case OutlierCause::kRunOffset: return "run offset";
  }
  return "?";
}

OutlierReport outlier_report(const std::vector<RowFit>& fit, const std::vector<Measurement>& m, const std::string& model) {
  if (fit.size() != m.size()) {
    throw Error("outlier report: " + std::to_string(fit.size()) + " fitted rows for " + std::to_string(m.size()) + " measurements");
  }
  OutlierReport r;
  r.model = model;
  r.measurements = static_cast<int>(m.size());
  // Runs of consecutive flagged poses that share an offset. Rows of one pose (several
  // reflectors at the same joints) are one pose.
  std::vector<int> run(m.size(), 0);
  std::vector<std::size_t> flagged;
  for (std::size_t k = 0; k < m.size(); ++k) {
    if (fit[k].gross) flagged.push_back(k);
  }
  // Groups of flagged rows close in acquisition order (at most kRunGap rows between two), split
  // greedily into runs whose residuals share an offset (each within 35 % of their mean).
  std::size_t g = 0;
  while (g < flagged.size()) {
    std::size_t h = g + 1;
    while (h < flagged.size() && flagged[h] - flagged[h - 1] <= static_cast<std::size_t>(kRunGap) + 1) ++h;
    std::size_t a = g;
    while (a < h) {
      std::size_t b = a + 1;
      Vector3d sum = fit[flagged[a]].residual_m;
      while (b < h) {
        const Vector3d mean = (sum + fit[flagged[b]].residual_m) / static_cast<double>(b - a + 1);
        bool same = true;
        for (std::size_t k = a; k <= b && same; ++k) same = (fit[flagged[k]].residual_m - mean).norm() <= 0.35 * mean.norm();
        if (!same) break;
        sum += fit[flagged[b]].residual_m;
        ++b;
      }
      int poses = 1;
      for (std::size_t k = a + 1; k < b; ++k) poses += m[flagged[k]].q_rad != m[flagged[k - 1]].q_rad ? 1 : 0;
      for (std::size_t k = a; k < b; ++k) run[flagged[k]] = poses;
      a = b;
    }
    g = h;
  }
  for (std::size_t k = 0; k < m.size(); ++k) {
    const RowFit& f = fit[k];
    if (f.gross) ++r.gross;
    if (!(f.weight < 1)) continue;
    ++r.downweighted;
    OutlierRow o;
    o.index = static_cast<int>(k);
    o.line = m[k].line;
    o.smr = m[k].smr;
    o.residual_m = f.residual_m;
    o.standardized = f.standardized;
    o.weight = f.weight;
    o.gross = f.gross;
    o.run_length = run[k];
    o.cause = !f.gross ? OutlierCause::kTail : run[k] >= kMinRun ? OutlierCause::kRunOffset : OutlierCause::kIsolatedJump;
    r.rows.push_back(o);
  }
  std::stable_sort(r.rows.begin(), r.rows.end(), [](const OutlierRow& a, const OutlierRow& b) { return a.weight < b.weight; });
  return r;
}

void write_outliers(const std::string& path, const OutlierReport& r) {
  std::FILE* f = path == "-" ? stdout : std::fopen(path.c_str(), "w");
  if (!f) throw FileError(path, 0, "", std::string("cannot write: ") + std::strerror(errno));
  std::fprintf(f, "# what the %s fit's loss did: %d of %d measurements down-weighted, %d flagged as gross errors\n", r.model.c_str(),
               r.downweighted, r.measurements, r.gross);
  std::fprintf(f, "line,smr,residual_mm,dx_mm,dy_mm,dz_mm,standardized,weight,gross,cause,run_length\n");
  for (const auto& o : r.rows) {
    std::fprintf(f, "%d,%d,%.4f,%.4f,%.4f,%.4f,%.3f,%.4f,%d,%s,%d\n", o.line, o.smr, o.residual_m.norm() * 1e3, o.residual_m[0] * 1e3,
                 o.residual_m[1] * 1e3, o.residual_m[2] * 1e3, o.standardized, o.weight, o.gross ? 1 : 0, to_string(o.cause).c_str(),
                 o.run_length);
  }
  const bool bad = std::ferror(f) != 0;
  if (f != stdout) std::fclose(f);
  else std::fflush(f);
  if (bad) throw FileError(path, 0, "", "write failed");
}

}  // namespace pa10::calib
