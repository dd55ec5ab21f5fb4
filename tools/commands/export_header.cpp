// pa10cal export-header: a calibration as a C++ header of constexpr arrays.
#include "commands.hpp"
#include "pa10/io/text_file.hpp"

#include <memory>

namespace pa10::tools {

CLI::App* add_export_header(CLI::App& app, Action& run) {
  struct Opts {
    std::string calibration, out = "-";
  };
  auto o = std::make_shared<Opts>();
  auto* exp = app.add_subcommand("export-header",
                                 "Write the calibration's parameters and network as a C++ header of constexpr arrays "
                                 "(for builds that compile the weights in).");
  exp->add_option("--calibration", o->calibration, "Calibration JSON")->required();
  exp->add_option("--out", o->out, "Header file, '-' = stdout")->capture_default_str();
  exp->callback([o, &run] {
    run = [o] {
      io::write_text_file(o->out, io::export_header(io::load_calibration(o->calibration)));
      return 0;
    };
  });
  return exp;
}

}  // namespace pa10::tools
