// pa10cal experiment: the paper's Table II on the digital twin, with Fig. 10 and the report page.
#include "commands.hpp"
#include "pa10/experiments/experiment.hpp"
#include "pa10/experiments/report.hpp"
#include "pa10/io/robot_io.hpp"

#include <cstdio>
#include <memory>

namespace pa10::tools {

CLI::App* add_experiment(CLI::App& app, Action& run) {
  struct Opts {
    experiments::ExperimentOptions e;
    std::string out_dir = "experiment";
  };
  auto o = std::make_shared<Opts>();
  o->e.twin_path = shipped_twin();
  auto* ex = app.add_subcommand(
      "experiment",
      "The paper's experiment on the digital twin: teaching grid (5x5x4) measured, all methods calibrated, "
      "Trials 1-3 (circles) executed with each method's compensation and measured; prints the Table II "
      "equivalent and writes Fig. 10 (gnuplot) and the report page (index.html) into --out-dir.");
  ex->add_option("--twin", o->e.twin_path, "Twin file")->capture_default_str();
  ex->add_option("--seed", o->e.seed, "Seed of noise and network")->capture_default_str();
  add_enum_option(*ex, "--network-input", o->e.network_input, network_input_names(), "position | joints");
  ex->add_option("--out-dir", o->out_dir, "Folder for the report, the plot and its data")->capture_default_str();
  ex->add_option("--twin-seed", o->e.twin_seed, "Replace the twin file's seed (other error draws, same magnitudes); 0: keep")
      ->capture_default_str();
  ex->callback([o, &run] {
    run = [o] {
      const auto r = experiments::run_experiment(o->e);
      std::printf("%s", experiments::format_table(r).c_str());
      const std::string png = experiments::write_fig10(r, o->out_dir);
      std::printf("Fig. 10: %s\n", png.empty() ? (o->out_dir + "/fig10_trial1.csv (gnuplot missing)").c_str() : png.c_str());
      experiments::ReportInput ri;
      ri.title = "pa10cal experiment: the paper's Table II on the digital twin";
      ri.setup = "The teaching grid (5 x 5 x 4, 100 poses) measured on the twin (" + io::display_path(o->e.twin_path) +
                 (o->e.twin_seed ? ", seed " + std::to_string(o->e.twin_seed) : std::string()) +
                 "); every method calibrated on it; each method's compensation executed on the twin along the full Trial "
                 "circles (100 points each) and measured.";
      ri.experiment = &r;
      ri.shipped_label = "auto";
      if (!png.empty()) ri.figures = {{"fig10_trial1.png", "Fig. 10: position error along the Trial 1 circle (log scale)."}};
      ri.data_files = {"fig10_trial1.csv"};
      std::printf("report: %s\n", experiments::write_report(ri, o->out_dir).c_str());
      return 0;
    };
  });
  return ex;
}

}  // namespace pa10::tools
