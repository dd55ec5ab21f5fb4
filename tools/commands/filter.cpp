// pa10cal filter: a robot program whose targets the controller's nominal kinematics turns into
// the programmed TCP poses on the real arm (calib/program_filter.hpp, docs/program-filter.md).
#include "commands.hpp"
#include "pa10/calib/program_filter.hpp"
#include "pa10/compensator/rotation.hpp"
#include "pa10/io/robot_program.hpp"
#include "pa10/io/tool_io.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

namespace pa10::tools {

CLI::App* add_filter(CLI::App& app, Action& run) {
  struct Opts {
    std::string calibration, program, out, report, tool;
    std::vector<double> tcp, frame;
    std::vector<std::string> data;
    std::vector<int> external_joints;
    std::vector<double> pulses_per_unit;
    bool allow_partial = false;
    double max_mm = 20, max_mrad = 50;
  };
  auto o = std::make_shared<Opts>();
  auto* f = app.add_subcommand(
      "filter",
      "A robot program for the arm's own controller, its targets replaced by the ones the controller's nominal "
      "kinematics turns into the programmed TCP poses on the real arm: a Cartesian target becomes the nominal forward "
      "kinematics of the corrected joints (position and orientation; the configuration kept), a joint target the "
      "corrected joints. Everything else in the file stays byte for byte. URScript (.script: movej, movel, movep, movec, "
      "servoj, set_tcp), ABB RAPID (.mod/.modx/.prg/.sys: MoveJ, MoveL, MoveC, MoveAbsJ with robtarget, jointtarget, "
      "tooldata, wobjdata), KUKA KRL (.src with its .dat: PTP, LIN, CIRC, SPTP, SLIN, SCIRC with E6POS, POS, FRAME, E6AXIS, "
      "AXIS; TOOL_DATA/BASE_DATA from --data $config.dat) and CSV (poses or joints); docs/program-filter.md. A target that cannot be corrected, or one computed at run time, stops the "
      "filter with its line unless --allow-partial.");
  f->add_option("--calibration", o->calibration, "Calibration JSON")->required();
  f->add_option("--program", o->program, "The program (by its name: .script / .urscript, .mod / .modx / .prg / .sys, .src, .jbi, .csv)")
      ->required();
  f->add_option("--out", o->out,
                "The filtered program to write (never the input; KRL: its .dat is written beside it with the same name: keep the "
                "input's name, which is the DEF's, in another directory)")
      ->required();
  f->add_option("--tool", o->tool,
                "The campaign's tool file, for a calibration measured with several reflectors or a 6-DoF probe: the nests' "
                "nominal places on the flange, which the TCP is rigid with (default: the one calibrate --tool kept; "
                "docs/program-filter.md)");
  f->add_option("--data", o->data,
                "Files read for their declarations only, never rewritten: KRL's $config.dat (TOOL_DATA, BASE_DATA, XHOME)");
  f->add_option("--tcp", o->tcp,
                "The TCP on the flange where the program declares none: x,y,z in m and a rotation vector rx,ry,rz in rad "
                "(URScript's set_tcp convention; default the flange)")
      ->delimiter(',')
      ->expected(6);
  f->add_option("--frame", o->frame,
                "The frame the program's targets are written in, in the base frame, where the program declares none (a user "
                "frame; RAPID's wobj0; a KRL base without its $config.dat): x,y,z in m and a rotation vector in rad (default "
                "the base)")
      ->delimiter(',')
      ->expected(6);
  f->add_option("--report", o->report,
                "Per-target CSV: line, kind, name, command, status, correction_mm, correction_mrad, sigma_mm, coverage, file");
  f->add_option("--max-correction-mm", o->max_mm, "A larger correction is refused (beyond_bound)")->capture_default_str();
  f->add_option("--max-correction-mrad", o->max_mrad, "A larger rotation correction is refused")->capture_default_str();
  add_controller_axes_options(*f, o->external_joints, o->pulses_per_unit);
  f->add_flag("--allow-partial", o->allow_partial,
              "Write the program even where targets were refused or are computed at run time (those stay as they are)");
  f->callback([o, &run] {
    run = [o] {
      namespace fs = std::filesystem;
      const auto c = io::load_calibration(o->calibration);
      const io::RobotProgram prog = io::read_program(o->program, o->data);
      // Where each of the program's files goes: the first to --out, the others (KRL's .dat) beside
      // it with its name; never onto an input.
      std::vector<std::string> out_paths;
      for (std::size_t k = 0; k < prog.sources.size(); ++k) {
        if (prog.sources[k].reference) continue;
        fs::path p(o->out);
        if (k > 0) p.replace_extension(fs::path(prog.sources[k].path).extension());
        for (const auto& in : prog.sources) {
          if (fs::exists(p) && fs::equivalent(p, in.path)) {
            throw Error(p.string() + ": --out is the input program (" + in.path + "); write the filtered one elsewhere");
          }
        }
        out_paths.push_back(p.string());
      }
      calib::PoseFilterOptions po;
      po.max_correction_m = o->max_mm * 1e-3;
      po.max_correction_rad = o->max_mrad * 1e-3;
      std::optional<io::Tool> tool;
      if (!o->tool.empty()) tool = io::load_tool_yaml(o->tool);
      const calib::ProgramCorrector corrector(c, po, tool ? &*tool : nullptr);
      calib::ProgramFilterOptions fo;
      auto pose_of = [](const std::vector<double>& v) {
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        if (v.size() == 6) {
          T.translation() = Vector3d(v[0], v[1], v[2]);
          T.linear() = rotation_exp(Vector3d(v[3], v[4], v[5]));
        }
        return T;
      };
      fo.T_flange_tcp = pose_of(o->tcp);
      fo.T_base_frame = pose_of(o->frame);
      fo.external_joints = o->external_joints;
      fo.pulses_per_unit = o->pulses_per_unit;
      const calib::ProgramFilterResult r = calib::filter_program(prog, corrector, fo);
      int poses = 0, lists = 0, rewritten = 0, outside = 0;
      double sum_mm = 0, max_mm = 0, sum_mrad = 0, max_mrad = 0;
      for (const auto& t : r.targets) {
        (t.item.kind == io::ProgramItem::Kind::kJoints ? lists : poses)++;
        if (calib::refused(t.result.status)) {
          std::fprintf(stderr, "%s: %s: %s: %s\n", prog.where(t.item.source, t.item.line).c_str(), t.item.command.c_str(),
                       std::string(calib::to_string(t.result.status)).c_str(), t.result.detail.c_str());
          continue;
        }
        rewritten += t.rewritten;
        outside += t.result.status == calib::TargetStatus::kOutsideData;
        sum_mm += t.result.correction_m * 1e3;
        sum_mrad += t.result.correction_rad * 1e3;
        max_mm = std::max(max_mm, t.result.correction_m * 1e3);
        max_mrad = std::max(max_mrad, t.result.correction_rad * 1e3);
      }
      for (const auto& g : r.gaps) {
        std::fprintf(stderr, "%s: %s: %s\n", prog.where(g.source, g.line).c_str(), g.command.c_str(), g.why.c_str());
      }
      if (!o->report.empty()) {
        std::ofstream rep(o->report);
        if (!rep) throw Error(o->report + ": cannot write the report");
        rep << "# pa10cal filter " << o->program << " with " << o->calibration
            << "; status: ok, outside_data (corrected, an extrapolation), unreachable, outside_limits, beyond_bound\n"
            << "line,kind,name,command,status,correction_mm,correction_mrad,sigma_mm,coverage,file\n";
        char buf[512];
        for (const auto& t : r.targets) {
          std::snprintf(buf, sizeof buf, "%d,%s,%s,%s,%s,%.6f,%.6f,%.6f,%d,", t.item.line,
                        t.item.kind == io::ProgramItem::Kind::kJoints ? "joints" : "pose", t.item.name.c_str(), t.item.command.c_str(),
                        std::string(calib::to_string(t.result.status)).c_str(), t.result.correction_m * 1e3,
                        t.result.correction_rad * 1e3, t.result.sigma_m * 1e3, static_cast<int>(t.result.coverage));
          rep << buf << prog.sources.at(t.item.source).path << "\n";
        }
        for (const auto& g : r.gaps) rep << g.line << ",computed,," << g.command << ",computed,,,,," << prog.sources.at(g.source).path << "\n";
      }
      const int n = static_cast<int>(r.targets.size()), ok = n - r.refused;
      std::printf("filter: %d targets (%d poses, %d joint lists): %d corrected, %d refused, %zu computed at run time\n", n, poses,
                  lists, ok, r.refused, r.gaps.size());
      if (ok > 0) {
        std::printf("filter: correction mean %.3f mm / %.3f mrad, max %.3f mm / %.3f mrad; %d literals rewritten%s\n",
                    sum_mm / ok, sum_mrad / ok, max_mm, max_mrad, rewritten,
                    outside ? (", " + std::to_string(outside) + " outside the calibration's data (an extrapolation)").c_str() : "");
      }
      if ((r.refused > 0 || !r.gaps.empty()) && !o->allow_partial) {
        std::fprintf(stderr, "pa10cal filter: %s not written: %d targets refused, %zu computed at run time (--allow-partial writes "
                             "the program with those as they are)\n", o->out.c_str(), r.refused, r.gaps.size());
        return 1;
      }
      for (std::size_t k = 0; k < r.files.size(); ++k) {
        std::ofstream out(out_paths.at(k), std::ios::binary);
        if (!out) throw Error(out_paths[k] + ": cannot write");
        out << r.files[k].text;
        if (!out) throw Error(out_paths[k] + ": write failed");
        std::printf("wrote %s\n", out_paths[k].c_str());
      }
      return 0;
    };
  });
  return f;
}

}  // namespace pa10::tools
