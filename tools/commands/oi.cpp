// pa10cal oi: the observability indices of a point set.
#include "selection.hpp"
#include "pa10/compensator/ik.hpp"

#include <cstdio>
#include <memory>

namespace pa10::tools {
namespace {

/// Every reading of the tool: its reflectors' rows and the probe's orientation rows.
void print_tool_oi(const KinematicModel& model, const std::string& tool_path, const std::vector<JointVector>& q, double sigma_pos_mm,
                   double sigma_rot_mrad) {
  const io::Tool tool = io::load_tool_yaml(tool_path);
  const ToolDesign d = tool_design(model, tool, q, sigma_pos_mm, sigma_rot_mrad);
  const auto sc = calib::column_scaling(d.B, q.size(), d.id.identifiable);
  const auto ind = calib::observability(calib::scaled_columns(d.B, sc), q.size(), 1e-3);
  const std::size_t ncand = d.id.identifiable.size() + d.id.unidentifiable.size();
  std::printf("points %zu, %lld equations (tool %s: %zu reflector(s)%s, position noise %.3f mm, orientation %.3f mrad)\n", q.size(),
              static_cast<long long>(d.B.rows()), tool_path.c_str(), tool.smr.size() + 1, tool.probe ? " and a 6-DoF probe" : "", sigma_pos_mm,
              sigma_rot_mrad);
  std::printf("identifiable parameters %zu of %zu (geometric and the tool's; threshold 1e-3)\n", d.id.identifiable.size(), ncand);
  std::printf("O1 (OI) %.6g\nO2 %.6g\nO3 %.6g\nO4 %.6g\neffective rank %d of %zu\n", ind.O1, ind.O2, ind.O3, ind.O4, ind.effective_rank,
              d.id.identifiable.size());
  std::printf("not identifiable:");
  for (int i : d.id.unidentifiable) std::printf(" %s", d.names[static_cast<std::size_t>(i)].c_str());
  std::printf("\n");
}

void print_oi(const KinematicModel& model, const std::vector<JointVector>& q) {
  const auto id = calib::analyse_identifiability(model, q, model.structure().geometric_mask(), 1e-3);
  const int ngeo = model.structure().geometric_size();
  const auto sc = calib::column_scaling(model, q, id.identifiable);
  const auto ind = calib::observability(model, q, sc, 1e-3);
  std::printf("points %zu, identifiable geometric parameters %zu of %d (threshold 1e-3)\n", q.size(), id.identifiable.size(), ngeo);
  std::printf("O1 (OI) %.6g\nO2 %.6g\nO3 %.6g\nO4 %.6g\neffective rank %d of %zu\n", ind.O1, ind.O2, ind.O3, ind.O4, ind.effective_rank,
              id.identifiable.size());
  std::printf("singular values (scaled, over the identifiable parameters):");
  for (Eigen::Index i = 0; i < ind.singular_values.size(); ++i) std::printf(" %.4g", ind.singular_values[i]);
  std::printf("\nfull-set singular values (all %d, scaled by column norms):", ngeo);
  for (Eigen::Index i = 0; i < id.singular_values.size(); ++i) std::printf(" %.3g", id.singular_values[i]);
  std::printf("\nnot identifiable:");
  const auto names = model.structure().parameter_table();
  for (int i : id.unidentifiable) std::printf(" %s", names[static_cast<std::size_t>(i)].name.c_str());
  std::printf("\n");
}
}  // namespace

CLI::App* add_oi(CLI::App& app, Action& run) {
  struct Opts {
    std::string joints, targets, tool;
    Frame frame = Frame::kTracker;
    double sigma_pos_mm = 0.025, sigma_rot_mrad = 0.17;
  };
  auto o = std::make_shared<Opts>();
  auto* oi = app.add_subcommand(
      "oi", "Observability of a point set: O1 (the paper's OI, Borm & Menq), O2 (inverse condition number), O3 "
            "(minimum singular value), O4 (noise amplification), the singular values of the column-scaled "
            "parameter Jacobian and its effective rank (docs/observability.md).");
  auto robot = robot_option(*oi, "Robot description");
  auto* jo = oi->add_option("--joints", o->joints, "Joints CSV (q1_rad..qN_rad)");
  oi->add_option("--targets", o->targets, "Targets CSV (x_mm,y_mm,z_mm), solved by nominal IK")->excludes(jo);
  add_frame_option(*oi, o->frame, "Frame of --targets");
  oi->add_option("--tool", o->tool,
                 "Tool file: count every reading it gives per point (its reflectors, its 6-DoF probe's orientation) and its parameters")
      ->check(CLI::ExistingFile);
  oi->add_option("--sigma-pos-mm", o->sigma_pos_mm, "--tool: position noise per coordinate")->capture_default_str();
  oi->add_option("--sigma-rot-mrad", o->sigma_rot_mrad, "--tool: orientation noise per axis (the rows' weight sigma_pos / sigma_rot)")
      ->capture_default_str();
  oi->callback([o, robot, &run] {
    run = [o, robot] {
      const auto r = robot->load();
      const KinematicModel model = r.nominal_model();
      std::vector<JointVector> q;
      if (!o->joints.empty()) {
        q = io::joints_from(io::read_csv(o->joints), r);
      } else if (!o->targets.empty()) {
        const JointLimits lim{r.lower_limits(), r.upper_limits()};
        for (const auto& x : in_tracker_frame(r, io::positions_from(io::read_csv(o->targets)), o->frame)) {
          const auto ik = solve_position_ik(model, lim, x, r.reference_posture_rad, r.reference_posture_rad);
          if (ik.status != IkStatus::kConverged) throw Error("oi: a target is unreachable by IK: " + std::string(to_string(ik.status)));
          q.push_back(ik.q_rad);
        }
      } else {
        throw Error("oi: give --joints or --targets");
      }
      if (!o->tool.empty()) {
        print_tool_oi(model, o->tool, q, o->sigma_pos_mm, o->sigma_rot_mrad);
      } else {
        print_oi(model, q);
      }
      return 0;
    };
  });
  return oi;
}

}  // namespace pa10::tools
