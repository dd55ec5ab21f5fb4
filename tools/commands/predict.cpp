// pa10cal predict: the positions a calibration expects for joint commands, with their sigma.
#include "commands.hpp"
#include "pa10/calib/pipeline.hpp"

#include <cmath>
#include <cstdio>
#include <memory>

namespace pa10::tools {

CLI::App* add_predict(CLI::App& app, Action& run) {
  struct Opts {
    std::string calibration, joints, out = "-";
  };
  auto o = std::make_shared<Opts>();
  auto* pred = app.add_subcommand("predict",
                                  "Positions the calibrated model (with its compensation) expects for joint commands: "
                                  "joints CSV -> positions CSV (tracker frame) with the predicted 1-sigma uncertainty per "
                                  "axis (sigma_mm: the residual model's posterior, or the parameter covariance "
                                  "propagated) and whether the pose lies inside the calibration data (covered, 1/0). A calibration "
                                  "with a drift or a model over time predicts each row at its own time where the joints file has "
                                  "the calibration's time column (pose_id or t_s), else at the reference time (the campaign's end).");
  pred->add_option("--calibration", o->calibration, "Calibration JSON")->required();
  pred->add_option("--joints", o->joints, "Joints CSV")->required();
  pred->add_option("--out", o->out, "Positions CSV, '-' = stdout")->capture_default_str();
  pred->callback([o, &run] {
    run = [o] {
      const auto c = io::load_calibration(o->calibration);
      const auto p = std::make_unique<CompensatorParams>(io::make_compensator_params(c));
      const auto table = io::read_csv(o->joints);
      const auto qs = io::joints_from(table, c.robot);
      const auto times = row_times(c, table);
      const auto sigma = calib::predicted_sigma_m(c, qs);
      io::CsvWriter w(o->out, {"x_mm", "y_mm", "z_mm", "sigma_mm", "covered"});
      w.comment("predicted by a '" + c.method + "' calibration; sigma_mm: 1-sigma per axis; covered: inside the data");
      int outside = 0;
      for (std::size_t i = 0; i < qs.size(); ++i) {
        double d = 0;
        Vector3d x = calib::predict(*p, qs[i], &d);
        if (std::isfinite(times[i])) {
          io::Measurement row{qs[i], Vector3d::Zero(), 0};
          row.pose_id = static_cast<int>(times[i]);
          row.t_s = times[i];
          x = calib::predict_at(c, *p, row);
        }
        const bool covered = p->residual.covers(d);
        outside += !covered;
        w.row({x[0] * 1e3, x[1] * 1e3, x[2] * 1e3, sigma[i] * 1e3, covered ? 1.0 : 0.0});
      }
      if (outside) std::fprintf(stderr, "pa10cal predict: %d poses outside the calibration data (covered = 0)\n", outside);
      return 0;
    };
  });
  return pred;
}

}  // namespace pa10::tools
