// pa10cal iso9283: ISO 9283 pose accuracy and repeatability (docs/iso9283.md): plan and report.
#include "iso9283.hpp"

namespace pa10::tools {

CLI::App* add_iso9283(CLI::App& app, Action& run) {
  auto* iso9283 = app.add_subcommand("iso9283",
                                     "ISO 9283:1998 pose accuracy (AP) and repeatability (RP), distance accuracy (AD) and repeatability "
                                     "(RD), positions only: `plan` writes the five test poses and the cycles for `campaign --joints`, "
                                     "`report` evaluates the measured plan, before and after compensation (docs/iso9283.md).");
  iso9283->require_subcommand(1);

  add_iso9283_plan(*iso9283, run);
  add_iso9283_report(*iso9283, run);
  return iso9283;
}

}  // namespace pa10::tools
