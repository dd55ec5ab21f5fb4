#pragma once
// What oi and select-points share: the design of a tool's readings, the optimisers' options.
#include "commands.hpp"
#include "pa10/calib/identification.hpp"
#include "pa10/calib/point_selection.hpp"
#include "pa10/io/tool_io.hpp"

#include <string>
#include <vector>

namespace pa10::tools {

/// The design of a tool at postures q: its stacked whitened Jacobian (every reflector, the probe's
/// orientation), which of the chain's geometric parameters and the tool's it identifies, and
/// every column's name.
struct ToolDesign {
  Eigen::MatrixXd B;
  calib::Identifiability id;
  std::vector<std::string> names;
};
ToolDesign tool_design(const KinematicModel& model, const io::Tool& tool, const std::vector<JointVector>& q, double sigma_pos_mm,
                       double sigma_rot_mrad);

/// select-points' options.
struct SelectOptions {
  std::string candidates, box, out = "-", history, work, curve, plot, floor_from, tool, optimiser = "auto", criterion = "auto";
  Frame frame = Frame::kTracker;
  double sigma_pos_mm = 0.025, sigma_rot_mrad = 0.17;  ///< --tool: the rows' noise (a T-Mac class tracker)
  int count = 8, generations = 1000, population = 6, max_count = 60;
  double target_accuracy_mm = 0;
  unsigned seed = 1;
};
/// The optimiser --optimiser names; auto: the paper's GA in a box, the GA polished by the exchange
/// among candidates (never worse on the criterion than the GA alone).
std::string optimiser_of(const SelectOptions& o);
/// "1000 GA generations and the exchange"
std::string optimiser_name(const SelectOptions& o);
/// The optimiser on either problem (`per_axis`: the exchange's grid in a box).
calib::SelectionResult run_optimiser(calib::SelectionProblem& prob, const SelectOptions& o, int per_axis, std::size_t candidates,
                                     const std::string& what = "O1");
/// The OI history CSV (generation, evaluations, best_oi, mean_oi); nothing for an empty path.
void write_history(const std::string& path, const calib::SelectionResult& res);
/// select-points --candidates: choose among the postures of a joints file (exit code).
int select_from_candidates(const SelectOptions& o, const RobotDescription& robot, const std::string& robot_path);

}  // namespace pa10::tools
