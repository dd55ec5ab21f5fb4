// pa10cal select-experiment: the paper's Fig. 12/13 on the twin, or the same question on real
// measurements (held-out poses).
#include "commands.hpp"
#include "pa10/experiments/experiment.hpp"

#include <cstdio>
#include <memory>

namespace pa10::tools {
using namespace experiments;
namespace {

struct Opts {
  std::string twin = shipped_twin(), measurements, robot = default_robot(), out_dir = "selection";
  unsigned seed = 1;
  int generations = 1000, splits = 1;
};

int on_measurements(const Opts& o) {
  CandidateExperimentOptions co;
  co.robot_path = o.robot;
  co.measurements_path = o.measurements;
  if (o.seed != 1) co.seed = o.seed;
  co.generations = o.generations;
  std::vector<CandidateExperimentResult> splits;
  std::vector<unsigned> seeds;
  for (int s = 0; s < o.splits; ++s) {
    CandidateExperimentOptions cs = co;
    cs.seed = co.seed + static_cast<unsigned>(s);
    if (o.splits > 1) std::fprintf(stderr, "select-experiment: split %d of %d (seed %u)\n", s + 1, o.splits, cs.seed);
    splits.push_back(run_candidate_experiment(cs));
    seeds.push_back(cs.seed);
    if (o.splits > 1) std::printf("Split seed %u\n", cs.seed);
    std::printf("%s", format_candidate_table(splits.back()).c_str());
    std::fflush(stdout);
  }
  if (o.splits > 1) std::printf("\n%s", format_split_summary(splits, seeds).c_str());
  const auto& cr = splits.front();
  const std::string png = write_candidate_fig12(cr, o.out_dir);
  std::printf("plot: %s\n", png.empty() ? (o.out_dir + "/fig12_real.csv (gnuplot missing)").c_str() : png.c_str());
  const std::string plan_png = write_candidate_plan(cr, o.out_dir);
  if (!cr.plan_curve.empty()) {
    std::printf("plot: %s\n", plan_png.empty() ? (o.out_dir + "/plan_real.csv (gnuplot missing)").c_str() : plan_png.c_str());
  }
  return 0;
}

int on_twin(const Opts& o) {
  SelectionExperimentOptions so;
  so.twin_path = o.twin;
  so.seed = o.seed;
  so.generations = o.generations;
  const auto r = run_selection_experiment(so);
  std::printf("%s", format_selection_table(r).c_str());
  const std::string ga = "ga gen " + std::to_string(so.generations);
  for (int k : so.ks) {
    std::printf("k = %2d: GA O1 %.4f = %.1fx the mean of random sets (%.4f)\n", k, r.find(k, ga).oi, r.find(k, ga).oi / r.mean_random_oi(k),
                r.mean_random_oi(k));
  }
  for (const auto& p : write_fig12_13(r, o.out_dir)) std::printf("plot: %s\n", p.c_str());
  return 0;
}
}  // namespace

CLI::App* add_select_experiment(CLI::App& app, Action& run) {
  auto o = std::make_shared<Opts>();
  auto* se = app.add_subcommand(
      "select-experiment",
      "The paper's Fig. 12/13 on the digital twin: for k = 8, 12, 15, O1 and the Trial 1 verification error of "
      "random sets, of the GA at several generations and of the exchange optimiser, with the 100-point grid for "
      "reference; prints the table and the OI-vs-evaluations comparison, writes fig12.png and fig13.png. "
      "With --measurements, the same question on real measurements instead: a seeded third of the poses is held "
      "out, sets are chosen among the others and verified on the held-out poses (docs/observability.md).");
  se->add_option("--twin", o->twin, "Twin file")->capture_default_str();
  auto* mo = se->add_option("--measurements", o->measurements,
                            "Real measurements CSV (q1_rad..qN_rad, x_mm,y_mm,z_mm): choose among them instead of the twin");
  se->add_option("--robot", o->robot, "Robot description (with --measurements)")->needs(mo)->capture_default_str();
  se->add_option("--seed", o->seed, "Seed")->capture_default_str();
  se->add_option("--splits", o->splits,
                 "With --measurements: repeat over this many splits (seeds --seed, --seed + 1, ...; default seed 2022) and "
                 "print the summary over them after each split's table")
      ->needs(mo)
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  se->add_option("--generations", o->generations, "GA generations")->capture_default_str();
  se->add_option("--out-dir", o->out_dir, "Folder for the plots")->capture_default_str();
  se->callback([o, &run] {
    run = [o] { return o->measurements.empty() ? on_twin(*o) : on_measurements(*o); };
  });
  return se;
}

}  // namespace pa10::tools
