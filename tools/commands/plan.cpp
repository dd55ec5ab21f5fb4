// pa10cal plan: a campaign's stops as a program in the arm's own controller language, for an arm
// pa10cal does not drive (io/robot_program.hpp, docs/campaign.md "Your own controller").
#include "commands.hpp"
#include "pa10/io/text_file.hpp"
#include "pa10/io/robot_program.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace pa10::tools {

CLI::App* add_plan(CLI::App& app, Action& run) {
  struct Opts {
    std::string joints, out;
    double dwell_s = 2.0, speed = 0.2;
    std::vector<int> external_joints;
    std::vector<double> pulses_per_unit;
  };
  auto o = std::make_shared<Opts>();
  auto* p = app.add_subcommand(
      "plan",
      "Write a campaign's stops (a joints CSV: `ik` of `points` or `select-points`) as a program for the arm's own controller, "
      "so that the robot drives them while the tracker measures: joint moves, a still dwell at each stop for the tracker's "
      "stable-point measurement, each stop named (URScript textmsg, RAPID TPWrite, a KRL comment and point name, an INFORM comment). Beside it, "
      "STEM_stops.csv: the stops' names and joints, the controller log `import` matches the tracker's points with. The "
      "language by --out's name: .script (URScript), .mod (ABB RAPID), .src (KUKA KRL, with its .dat), .jbi (Yaskawa INFORM, "
      "pulse positions: --pulses-per-degree), .csv.");
  auto robot = robot_option(*p, "Robot description (its joint count and types)");
  p->add_option("--joints", o->joints, "The stops: joints CSV (q1_rad..qN_rad; a `status` column from ik must be 0; a `name` column names them)")
      ->required();
  p->add_option("--out", o->out, "The program to write; its name picks the language")->required();
  p->add_option("--dwell", o->dwell_s, "Seconds still at each stop (the tracker's stable-point measurement)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 600.0));
  p->add_option("--speed", o->speed, "Fraction of the joints' speed between stops (0..1]")->capture_default_str()->check(CLI::Range(0.01, 1.0));
  add_controller_axes_options(*p, o->external_joints, o->pulses_per_unit);
  p->callback([o, robot, &run] {
    run = [o, robot] {
      const auto r = robot->load();
      const io::ProgramLanguage& language = io::program_language_of(o->out);
      const io::CsvTable t = io::read_csv(o->joints);
      const auto q = io::joints_from(t, r);
      if (q.empty()) throw FileError(o->joints, 0, "", "no stops");
      const int status = t.has_column("status") ? t.column("status") : -1;
      const int name = t.has_column("name") ? t.column("name") : -1;
      std::vector<io::PlannedStop> stops;
      const JointLimits lim{r.lower_limits(), r.upper_limits()};
      for (std::size_t i = 0; i < q.size(); ++i) {
        if (status >= 0 && t.cells[i][static_cast<std::size_t>(status)] != "0") {
          throw FileError(o->joints, t.lines[i], "status", "the IK did not reach this stop (status " + t.cells[i][static_cast<std::size_t>(status)] +
                                                              "): leave it out of the plan");
        }
        for (int j = 0; j < r.joint_count(); ++j) {
          if (q[i][j] < lim.lower_rad[j] || q[i][j] > lim.upper_rad[j]) {
            throw FileError(o->joints, t.lines[i], "q" + std::to_string(j + 1) + "_rad", "outside the joint's limits");
          }
        }
        char n[32];
        std::snprintf(n, sizeof n, "S%03zu", i + 1);
        stops.push_back({name >= 0 ? t.cells[i][static_cast<std::size_t>(name)] : std::string(n),
                         std::vector<double>(q[i].data(), q[i].data() + q[i].size())});
      }
      io::PlanOptions po;
      po.dwell_s = o->dwell_s;
      po.speed_fraction = o->speed;
      for (const auto& j : r.joints) {
        po.arm.prismatic.push_back(j.type == JointType::kPrismatic);
        po.arm.held.push_back(j.locked ? j.locked_value : std::nan(""));
      }
      po.arm.external_joints = o->external_joints;
      po.arm.pulses_per_unit = o->pulses_per_unit;
      // Which of the arm's joints the language's external axes are (a seven-joint arm in RAPID, KRL, INFORM).
      const io::AxisMap axes = language.axes(po.arm);
      if (!axes.external.empty()) {
        std::printf("plan: %s (--external-joints to choose)\n",
                    axes.describe(language.first_external_axis()).c_str());
      }
      std::filesystem::path stem(o->out);
      stem.replace_extension();
      po.name = stem.filename().string();
      for (auto& c : po.name) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      if (po.name.empty() || std::isdigit(static_cast<unsigned char>(po.name[0]))) po.name = "p" + po.name;
      auto files = language.plan(stops, po, stem.string());
      files.at(0).path = o->out;  // the program as named (INFORM's own name is STEM.JBI)
      for (const auto& f : files) {
        io::write_text_file(f.path, f.text);
        std::printf("wrote %s\n", f.path.c_str());
      }
      if (language.format() != io::ProgramFormat::kCsv) {
        // The controller log import reads: the stops' names and joints.
        const auto log = io::program_language(io::ProgramFormat::kCsv).plan(stops, po, stem.string() + "_stops");
        io::write_text_file(log.at(0).path, log.at(0).text);
        std::printf("wrote %s (the stops: pa10cal import --stops)\n", log.at(0).path.c_str());
      }
      std::printf("plan: %zu stops in %s, %.1f s still at each\n", stops.size(), std::string(language.name()).c_str(), o->dwell_s);
      return 0;
    };
  });
  return p;
}

}  // namespace pa10::tools
