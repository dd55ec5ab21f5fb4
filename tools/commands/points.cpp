// pa10cal points: one of the paper's point sets as a targets file.
#include "commands.hpp"
#include "pa10/calib/workspace.hpp"

#include <memory>

namespace pa10::tools {

CLI::App* add_points(CLI::App& app, Action& run) {
  struct Opts {
    std::string set = "grid", out = "-";
    Frame frame = Frame::kTracker;
  };
  auto o = std::make_shared<Opts>();
  auto* pts = app.add_subcommand(
      "points", "Write one of the paper's point sets as a targets CSV (x_mm,y_mm,z_mm): the 5x5x4 teaching grid, "
                "the Trial 1/2 circle (z = 600 mm) or the Trial 3 circle (z = 700 mm), 100 points each.");
  pts->add_option("--set", o->set, "grid | circle1 | circle3")->check(CLI::IsMember({"grid", "circle1", "circle3"}))->capture_default_str();
  add_frame_option(*pts, o->frame, "base (as in the paper) or tracker (via the description's base pose)");
  auto robot = robot_option(*pts, "Robot description (for the tracker frame)");
  pts->add_option("--out", o->out, "Targets CSV, '-' = stdout")->capture_default_str();
  pts->callback([o, robot, &run] {
    run = [o, robot] {
      auto p = o->set == "grid" ? calib::paper_grid_base() : calib::trial_circle_base(o->set == "circle3" ? 3 : 1);
      if (o->frame == Frame::kBase) {
        io::write_positions(o->out, p, o->set + " in the base frame");
      } else {
        io::write_positions(o->out, in_tracker_frame(robot->load(), p, Frame::kBase), o->set + " in the tracker frame");
      }
      return 0;
    };
  });
  return pts;
}

}  // namespace pa10::tools
