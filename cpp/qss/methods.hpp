// The registered QSS methods, keyed on the names a scenario's [quantum] method and
// qsscontrol.simulate(method=...) take. Adding a method: its class in one file pair beside
// qss1.* (a final QssCore), and one entry in the table of methods.cpp.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "qss/core.hpp"

namespace qsscontrol {

struct QssMethod {
  const char* name;     // "qss2"
  const char* summary;  // for messages and documentation
  // Follows input ramps (value and slope) and keeps the function block's input columns and
  // slopes: what the objective directed controller needs. A method without them holds inputs
  // piecewise constant, enough for the sampled controllers (PID, SMC, MPC: zero-order hold).
  bool input_ramps;
  std::unique_ptr<Integrator> (*make)(std::shared_ptr<const Plant> plant, Executor& executor, const Vector& x0,
                                      const Vector& u0, const QssOptions& options);
};

inline constexpr const char* kDefaultQssMethod = "qss2";

// In the table's order.
const std::vector<QssMethod>& qss_methods();
std::vector<std::string> qss_method_names();
// Null when no method has that name.
const QssMethod* find_qss_method(const std::string& name);
// "qss1, qss2": the names for a message.
std::string qss_method_list();

// Why ODC cannot run on method `name` ("" when it can, or when there is no such method).
std::string odc_method_problem(const std::string& name);

// The integrator of method `name` (std::invalid_argument naming the known methods when there is
// none of that name), attached to `executor` at its now.
std::unique_ptr<Integrator> make_integrator(const std::string& name, std::shared_ptr<const Plant> plant,
                                            Executor& executor, const Vector& x0, const Vector& u0,
                                            const QssOptions& options);

}  // namespace qsscontrol
