// pa10cal fk: the nominal model's forward kinematics, joints -> reflector positions.
#include "commands.hpp"

#include <memory>

namespace pa10::tools {

CLI::App* add_fk(CLI::App& app, Action& run) {
  struct Opts {
    std::string joints, out = "-";
  };
  auto o = std::make_shared<Opts>();
  auto* fk = app.add_subcommand(
      "fk", "Forward kinematics of the nominal model: joints CSV (q1_rad..qN_rad) -> reflector "
            "positions CSV (x_mm,y_mm,z_mm) in the tracker frame.");
  auto robot = robot_option(*fk, "Robot description");
  fk->add_option("--joints", o->joints, "Joints CSV (q1_rad..qN_rad)")->required();
  fk->add_option("--out", o->out, "Output positions CSV, '-' = stdout")->capture_default_str();
  fk->callback([o, robot, &run] {
    run = [o, robot] {
      const auto r = robot->load();
      const KinematicModel model = r.nominal_model();
      const auto q = io::joints_from(io::read_csv(o->joints), r);
      std::vector<Vector3d> p;
      for (const auto& x : q) p.push_back(model.position(x));
      io::write_positions(o->out, p, "reflector in the tracker frame, nominal model of " + r.name);
      return 0;
    };
  });
  return fk;
}

}  // namespace pa10::tools
