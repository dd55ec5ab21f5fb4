#include "pa10/experiments/plot.hpp"

#include "pa10/compensator/errors.hpp"

#include <cstdlib>
#include <fstream>

namespace pa10::experiments {

bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

bool run_gnuplot(const std::string& gp_path, const std::string& script) {
  {
    std::ofstream g(gp_path);
    g << script;
    if (!g) throw FileError(gp_path, 0, "", "cannot write the gnuplot script");
  }
  if (!gnuplot_available()) return false;
  return std::system(("gnuplot '" + gp_path + "' 2>/dev/null").c_str()) == 0;
}

}  // namespace pa10::experiments
