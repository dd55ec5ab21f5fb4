// The registry of calibration methods (pa10/calib/method.hpp): one line per method, in the order
// `--method auto` compares them.
#include "pa10/calib/method.hpp"

#include "pa10/compensator/errors.hpp"

namespace pa10::calib {

const CalibrationMethod& geometric_method();  // methods/geometric.cpp
const CalibrationMethod& method1_method();    // methods/method1.cpp
const CalibrationMethod& network_method();    // methods/nn.cpp
const CalibrationMethod& residual_method();   // methods/residual.cpp
const CalibrationMethod& residual_time_method();  // methods/residual.cpp
const CalibrationMethod& method1_residual_method();  // methods/residual.cpp

const std::vector<const CalibrationMethod*>& calibration_method_registry() {
  static const std::vector<const CalibrationMethod*> r{&geometric_method(), &method1_method(), &network_method(), &residual_method(), &method1_residual_method(), &residual_time_method()};
  return r;
}

const std::vector<std::string>& calibration_methods() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto* m : calibration_method_registry()) n.push_back(m->name());
    return n;
  }();
  return names;
}

const CalibrationMethod& calibration_method(const std::string& name) {
  std::string known;
  for (const auto* m : calibration_method_registry()) {
    if (m->name() == name) return *m;
    known += (known.empty() ? "" : ", ") + m->name();
  }
  throw Error("unknown method '" + name + "' (" + known + ", auto)");
}

std::string method_label(const std::string& name) {
  if (name == "nominal") return "nominal (registered)";
  for (const auto* m : calibration_method_registry()) {
    if (m->name() == name) return m->label();
  }
  return name;
}

}  // namespace pa10::calib
