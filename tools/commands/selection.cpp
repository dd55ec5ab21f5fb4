// select-points' and oi's shared parts: the design of a tool's readings and the optimisers
// (select_candidates.cpp: the choice among candidate postures).
#include "selection.hpp"
#include "pa10/compensator/errors.hpp"

namespace pa10::tools {
void write_history(const std::string& path, const calib::SelectionResult& res) {
  if (path.empty()) return;
  io::CsvWriter h(path, {"generation", "evaluations", "best_oi", "mean_oi"});
  for (const auto& x : res.history) h.row({double(x.generation), double(x.evaluations), x.best, x.mean});
}

/// The optimiser --optimiser names; auto: the paper's GA in a box, the GA polished by the exchange
/// among candidates (never worse on the criterion than the GA alone).
std::string optimiser_of(const SelectOptions& o) {
  if (o.optimiser != "auto") return o.optimiser;
  return o.candidates.empty() ? "ga" : "ga-exchange";
}

/// The optimiser --optimiser names, on either problem (`per_axis`: the exchange's grid in a box).
calib::SelectionResult run_optimiser(calib::SelectionProblem& prob, const SelectOptions& o, int per_axis, std::size_t candidates,
                                     const std::string& what) {
  calib::GaOptions gs;
  gs.points = o.count;
  gs.generations = o.generations;
  gs.population = o.population;
  gs.seed = o.seed;
  gs.progress_label = what;
  const std::string m = optimiser_of(o);
  if (m == "exchange") return calib::select_points_exchange(prob, o.count, per_axis, gs.evaluations(), o.seed);
  if (m == "ga-exchange") {
    return calib::select_points_ga_exchange(prob, gs, calib::polish_budget(o.count, candidates));
  }
  return calib::select_points_ga(prob, gs, {});
}

std::string optimiser_name(const SelectOptions& o) {
  const std::string m = optimiser_of(o);
  if (m == "exchange") return "exchange";
  return std::to_string(o.generations) + " GA generations" + (m == "ga-exchange" ? " and the exchange" : "");
}

ToolDesign tool_design(const KinematicModel& model, const io::Tool& tool, const std::vector<JointVector>& q, double sigma_pos_mm,
                       double sigma_rot_mrad) {
  if (!(sigma_pos_mm > 0) || !(sigma_rot_mrad > 0)) throw Error("--sigma-pos-mm and --sigma-rot-mrad must be > 0");
  ToolDesign d;
  d.B = calib::design_jacobian(model, tool, calib::design_measurements(model, tool, q), sigma_pos_mm * 1e-3, sigma_rot_mrad * 1e-3);
  const ChainStructure& cs = model.structure();
  std::vector<int> candidates;
  const ParamMask geo = cs.geometric_mask();
  for (int i = 0; i < cs.size(); ++i) {
    if (geo.test(static_cast<std::size_t>(i))) candidates.push_back(i);
  }
  for (int i = cs.size(); i < cs.size() + tool.size(); ++i) candidates.push_back(i);
  d.id = calib::identifiability_of_columns(d.B, candidates, 1e-3);
  for (const auto& e : cs.parameter_table()) d.names.push_back(e.name);
  for (const auto& n : tool.parameter_names()) d.names.push_back(n);
  return d;
}

}  // namespace pa10::tools
