// pa10cal fk / ik / demo (the FK/IK part).
#include "commands.hpp"
#include "pa10/io/csv.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/ik.hpp"

#include <chrono>
#include <cstdio>
#include <memory>
#include <sstream>

namespace pa10::tools {
namespace {

JointVector parse_posture(const std::string& s, const RobotDescription& r) {
  if (s.empty()) return r.reference();
  std::stringstream ss(s);
  std::string item;
  const int nj = r.joint_count();
  JointVector q(nj);
  int n = 0;
  while (std::getline(ss, item, ',')) {
    if (n >= nj) throw Error("--seed-posture: more than " + std::to_string(nj) + " values (" + r.name + ")");
    try {
      q[n++] = std::stod(item);
    } catch (const std::exception&) {
      throw Error("--seed-posture: not a number: '" + item + "'");
    }
  }
  if (n != nj) throw Error("--seed-posture: expected " + std::to_string(nj) + " comma-separated joint values (rad, m)");
  return q;
}

}  // namespace

void add_kinematics_commands(CLI::App& app, Action& run) {
  struct Opts {
    std::string robot = shipped_robot("pa10-7c"), joints, targets, out = "-", posture, frame = "tracker";
  };
  auto o = std::make_shared<Opts>();

  auto* fk = app.add_subcommand(
      "fk", "Forward kinematics of the nominal model: joints CSV (q1_rad..qN_rad) -> reflector "
            "positions CSV (x_mm,y_mm,z_mm) in the tracker frame.");
  auto fk_robot = std::make_shared<RobotSource>();
  fk_robot->path = o->robot;
  add_robot_options(*fk, *fk_robot, "Robot description");
  fk->add_option("--joints", o->joints, "Joints CSV (q1_rad..qN_rad)")->required();
  fk->add_option("--out", o->out, "Output positions CSV, '-' = stdout")->capture_default_str();
  fk->callback([o, fk_robot, &run] {
    run = [o, fk_robot] {
      const auto robot = fk_robot->load();
      const KinematicModel model = robot.nominal_model();
      const auto q = io::joints_from(io::read_csv(o->joints), robot);
      std::vector<Vector3d> p;
      for (const auto& x : q) p.push_back(model.position(x));
      io::write_positions(o->out, p, "reflector in the tracker frame, nominal model of " + robot.name);
      return 0;
    };
  });

  auto* ik = app.add_subcommand(
      "ik", "Position IK of the nominal model: targets CSV (x_mm,y_mm,z_mm) -> joints CSV "
            "(q1_rad..qN_rad). Damped least squares with a null-space pull toward the reference "
            "posture; adds a 'status' column (0 converged, 1 iteration limit, 2 unreachable, "
            "3 limit-bound) and 'error_mm'. Exits 1 if any target did not converge.");
  auto ik_robot = robot_option(*ik, o->robot, "Robot description");
  ik->add_option("--targets", o->targets, "Targets CSV (x_mm,y_mm,z_mm)")->required();
  ik->add_option("--frame", o->frame, "Frame of the targets: tracker or base")
      ->check(CLI::IsMember({"tracker", "base"}))
      ->capture_default_str();
  ik->add_option("--seed-posture", o->posture,
                 "Reference/seed posture, 7 comma-separated rad (default: the description's)");
  ik->add_option("--out", o->out, "Output joints CSV, '-' = stdout")->capture_default_str();
  ik->callback([o, ik_robot, &run] {
    run = [o, ik_robot] {
      const auto robot = ik_robot->load();
      const KinematicModel model = robot.nominal_model();
      auto targets = io::positions_from(io::read_csv(o->targets));
      if (o->frame == "base") targets = calib::transform(calib::tracker_from_base(model.parameters()), targets);
      const JointVector ref = parse_posture(o->posture, robot);
      const JointLimits lim{robot.lower_limits(), robot.upper_limits()};
      auto cols = io::joint_columns(robot.joint_count());
      cols.push_back("status");
      cols.push_back("error_mm");
      io::CsvWriter w(o->out, cols);
      int failed = 0;
      for (const auto& t : targets) {
        const IkResult r = solve_position_ik(model, lim, t, ref, ref);
        std::vector<double> row(r.q_rad.data(), r.q_rad.data() + r.q_rad.size());
        row.push_back(static_cast<double>(r.status));
        row.push_back(r.error_m * 1e3);
        w.row(row);
        if (r.status != IkStatus::kConverged) ++failed;
      }
      if (failed) std::fprintf(stderr, "pa10cal ik: %d of %zu targets did not converge\n", failed, targets.size());
      return failed ? 1 : 0;
    };
  });

  auto* demo = app.add_subcommand(
      "kinematics-demo", "Short FK/IK demo on the PA10-7C: IK over the paper's 100-point teaching grid and "
              "the two verification circles, FK round trip, timing.");
  auto demo_robot = robot_option(*demo, o->robot, "Robot description");
  demo->callback([o, demo_robot, &run] {
    run = [o, demo_robot] {
      const auto robot = demo_robot->load();
      const KinematicModel model = robot.nominal_model();
      const JointLimits lim{robot.lower_limits(), robot.upper_limits()};
      const auto T = calib::tracker_from_base(model.parameters());
      std::printf("pa10cal demo: %s, nominal model, tracker frame = world (docs/frames.md)\n",
                  robot.name.c_str());
      struct Set { const char* name; std::vector<Vector3d> pts; };
      const Set sets[] = {{"teaching grid 5x5x4", calib::paper_grid_base()},
                          {"circle z=600 mm", calib::trial_circle_base(1)},
                          {"circle z=700 mm", calib::trial_circle_base(3)}};
      std::printf("%-22s %6s %10s %14s %10s %10s\n", "point set", "points", "converged",
                  "max error mm", "mean iter", "mean us");
      int bad = 0;
      for (const auto& set : sets) {
        int ok = 0, iters = 0;
        double worst = 0, us = 0;
        for (const auto& pb : set.pts) {
          const Vector3d t = T * pb;
          const auto a = std::chrono::steady_clock::now();
          const IkResult r = solve_position_ik(model, lim, t, robot.reference_posture_rad,
                                               robot.reference_posture_rad);
          us += std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count();
          ok += r.status == IkStatus::kConverged;
          iters += r.iterations;
          worst = std::max(worst, (model.position(r.q_rad) - t).norm());
        }
        const double n = static_cast<double>(set.pts.size());
        std::printf("%-22s %6zu %10d %14.3g %10.2f %10.2f\n", set.name, set.pts.size(), ok,
                    worst * 1e3, iters / n, us / n);
        bad += static_cast<int>(set.pts.size()) - ok;
      }
      std::printf("%s\n", bad ? "demo: some targets did not converge" : "demo: all targets reached");
      return bad ? 1 : 0;
    };
  });

  struct PointsOpts {
    std::string set = "grid", frame = "tracker", out = "-", robot = shipped_robot("pa10-7c");
  };
  auto po = std::make_shared<PointsOpts>();
  auto* pts = app.add_subcommand(
      "points", "Write one of the paper's point sets as a targets CSV (x_mm,y_mm,z_mm): the 5x5x4 teaching grid, "
                "the Trial 1/2 circle (z = 600 mm) or the Trial 3 circle (z = 700 mm), 100 points each.");
  pts->add_option("--set", po->set, "grid | circle1 | circle3")->check(CLI::IsMember({"grid", "circle1", "circle3"}))->capture_default_str();
  pts->add_option("--frame", po->frame, "base (as in the paper) or tracker (via the description's base pose)")
      ->check(CLI::IsMember({"tracker", "base"}))
      ->capture_default_str();
  auto pts_robot = robot_option(*pts, po->robot, "Robot description (for the tracker frame)");
  pts->add_option("--out", po->out, "Targets CSV, '-' = stdout")->capture_default_str();
  pts->callback([po, pts_robot, &run] {
    run = [po, pts_robot] {
      auto p = po->set == "grid" ? calib::paper_grid_base() : calib::trial_circle_base(po->set == "circle3" ? 3 : 1);
      if (po->frame == "tracker") {
        p = calib::transform(calib::tracker_from_base(pts_robot->load().nominal_parameters()), p);
      }
      io::write_positions(po->out, p, po->set + " in the " + po->frame + " frame");
      return 0;
    };
  });
}

}  // namespace pa10::tools
