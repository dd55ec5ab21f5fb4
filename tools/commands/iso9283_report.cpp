// pa10cal iso9283 report: AP, RP, AD, RD of a measured plan, before and after compensation.
#include "iso9283.hpp"
#include "pa10/calib/identification.hpp"
#include "pa10/calib/iso9283.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/experiments/report.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>

namespace pa10::tools {
namespace iso = calib::iso9283;
namespace {
nlohmann::json to_json(const iso::Result& r) {
  nlohmann::json poses = nlohmann::json::array();
  const auto mm = [](const Vector3d& v) { return std::vector<double>{v.x() * 1e3, v.y() * 1e3, v.z() * 1e3}; };
  for (const auto& p : r.poses) {
    poses.push_back({{"pose", p.pose}, {"n", p.n}, {"commanded_base_mm", mm(p.commanded_base_m)}, {"barycentre_base_mm", mm(p.mean_base_m)},
                     {"ap_mm", p.ap_m * 1e3}, {"ap_xyz_mm", mm(p.ap_xyz_m)}, {"l_mean_mm", p.l_mean_m * 1e3}, {"s_l_mm", p.s_l_m * 1e3},
                     {"rp_mm", p.rp_m * 1e3}});
    if (p.orientation) {
      const auto mrad = [](const Vector3d& v) { return std::vector<double>{v.x() * 1e3, v.y() * 1e3, v.z() * 1e3}; };
      poses.back()["rp_abc_mrad"] = mrad(p.rp_abc_rad);
      poses.back()["s_abc_mrad"] = mrad(p.s_abc_rad);
      if (p.orientation_accuracy) poses.back()["ap_abc_mrad"] = mrad(p.ap_abc_rad);
    }
  }
  const auto& d = r.distance;
  return {{"cycles", r.cycles},
          {"poses", poses},
          {"distance", {{"from", d.from}, {"to", d.to}, {"n", d.n}, {"commanded_mm", d.commanded_m * 1e3}, {"mean_mm", d.mean_m * 1e3},
                        {"ad_mm", d.ad_m * 1e3}, {"s_d_mm", d.s_d_m * 1e3}, {"rd_mm", d.rd_m * 1e3}}}};
}
}  // namespace

void add_iso9283_report(CLI::App& iso9283, Action& run) {
  struct ReportOpts {
    std::string calibration, plan, measurements, plan_c, measurements_c, json;
  };
  auto ro = std::make_shared<ReportOpts>();
  auto* rep = iso9283.add_subcommand(
      "report",
      "Evaluate a measured ISO 9283 plan: per pose AP_P with its x/y/z components (7.2.1) and RP_l = mean l + 3 S_l "
      "(7.2.2), and the distance accuracy AD_P and repeatability RD between P2 and P4 (7.4), in the base frame; with "
      "--compensated-plan/--compensated-measurements also the compensated run, side by side.");
  rep->add_option("--plan", ro->plan, "The plan the measurements were taken of (iso9283 plan --out)")->required()->check(CLI::ExistingFile);
  rep->add_option("--measurements", ro->measurements, "Its measurements (campaign --joints PLAN --out)")->required()->check(CLI::ExistingFile);
  auto* pc = rep->add_option("--compensated-plan", ro->plan_c, "The compensated plan (iso9283 plan --compensate)")->check(CLI::ExistingFile);
  auto* mc = rep->add_option("--compensated-measurements", ro->measurements_c, "Its measurements (campaign --joints COMPENSATED_PLAN --out)")->check(CLI::ExistingFile);
  pc->needs(mc);
  mc->needs(pc);
  rep->add_option("--calibration", ro->calibration, "The calibration given to plan (its registration maps tracker into base frame)")
      ->check(CLI::ExistingFile);
  auto rep_robot = robot_option(*rep, "Without --calibration: the robot description given to plan");
  rep->add_option("--json", ro->json, "Also write the results as JSON (for the report page)");
  rep->callback([ro, rep_robot, &run] {
    run = [ro, rep_robot] {
      std::optional<io::Calibration> c;
      if (!ro->calibration.empty()) c = io::load_calibration(ro->calibration);
      const auto reg = registration(*rep_robot, c);
      const Eigen::Isometry3d T = calib::tracker_from_base(reg.nominal);
      const auto evaluate = [&](const std::string& plan_path, const std::string& m_path) {
        const auto rows = iso::plan_from(io::read_csv(plan_path));
        int missing = 0, others = 0;
        // The commanded orientation of a 6-DoF probe: where the registered nominal model (what the
        // controller believes it commands) puts the calibration's probe at the planned joints.
        std::function<Matrix3d(const JointVector&)> commanded;
        if (c && c->tool.probe) {
          commanded = [model = KinematicModel(c->robot.structure(), c->nominal_registered), tool = c->tool](const JointVector& q) {
            return calib::predicted_orientation(model, tool, q);
          };
        }
        const auto visits = iso::measured_visits(rows, plan_path, io::read_csv(m_path), T, &missing, &others, commanded);
        if (others) {
          std::fprintf(stderr, "iso9283 report: %s: %d rows of further reflectors (smr > 0) skipped; the pose is the chain's reflector's\n",
                       m_path.c_str(), others);
        }
        if (missing) {
          std::fprintf(stderr, "iso9283 report: %s: %d of %zu planned visits are not measured; evaluated on the others\n", m_path.c_str(),
                       missing, rows.size());
        }
        return iso::evaluate(visits);
      };
      const auto a = evaluate(ro->plan, ro->measurements);
      std::optional<iso::Result> b;
      if (!ro->plan_c.empty()) {
        b = evaluate(ro->plan_c, ro->measurements_c);
        for (int k = 0; k < 5; ++k) {
          if ((a.poses[k].commanded_base_m - b->poses[k].commanded_base_m).norm() > 1e-9) {
            throw Error("iso9283 report: P" + std::to_string(k + 1) + " of " + ro->plan_c + " is not P" + std::to_string(k + 1) + " of " +
                        ro->plan + ": the two plans must share the cube");
          }
        }
      }
      std::printf("%s", experiments::format_iso9283(a, b ? &*b : nullptr, reg.source).c_str());
      if (!ro->json.empty()) {
        const bool rot = std::any_of(a.poses.begin(), a.poses.end(), [](const auto& p) { return p.orientation; });
        nlohmann::json j{{"standard", rot ? "ISO 9283:1998, positions and orientations" : "ISO 9283:1998, positions only"}, {"frame", "robot base, " + reg.source}, {"uncompensated", to_json(a)}};
        if (b) j["compensated"] = to_json(*b);
        std::ofstream f(ro->json);
        if (!f) throw Error("iso9283 report: cannot write " + ro->json);
        f << j.dump(2) << "\n";
      }
      return 0;
    };
  });
}

}  // namespace pa10::tools
