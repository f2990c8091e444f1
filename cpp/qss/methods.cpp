#include "qss/methods.hpp"

#include <stdexcept>

#include "qss/qss1.hpp"
#include "qss/qss2.hpp"

namespace qsscontrol {

namespace {

template <class Method>
std::unique_ptr<Integrator> make(std::shared_ptr<const Plant> plant, Executor& executor, const Vector& x0,
                                 const Vector& u0, const QssOptions& options) {
  return std::make_unique<Method>(std::move(plant), executor, x0, u0, options);
}

}  // namespace

const std::vector<QssMethod>& qss_methods() {
  static const std::vector<QssMethod> methods = {
      {"qss1", "first order: piecewise-constant quantised states, linear trajectories", false, &make<Qss1>},
      {"qss2", "second order: linear quantised states, parabolic trajectories (the default)", true, &make<Qss2>},
  };
  return methods;
}

std::vector<std::string> qss_method_names() {
  std::vector<std::string> names;
  for (const auto& method : qss_methods()) names.emplace_back(method.name);
  return names;
}

const QssMethod* find_qss_method(const std::string& name) {
  for (const auto& method : qss_methods())
    if (name == method.name) return &method;
  return nullptr;
}

std::string qss_method_list() {
  std::string out;
  for (const auto& method : qss_methods()) out += (out.empty() ? "" : ", ") + std::string(method.name);
  return out;
}

std::string odc_method_problem(const std::string& name) {
  const QssMethod* method = find_qss_method(name);
  if (!method || method->input_ramps) return "";
  return "'" + name + "' cannot run the objective directed controller (controller.kind = 'odc'): ODC drives the " +
         "inputs as ramps and reads the input columns and slopes of QSS2's first-order quantised trajectories; " +
         "use 'qss2', or a sampled controller (pid, smc, mpc), which holds its inputs piecewise constant";
}

std::unique_ptr<Integrator> make_integrator(const std::string& name, std::shared_ptr<const Plant> plant,
                                            Executor& executor, const Vector& x0, const Vector& u0,
                                            const QssOptions& options) {
  const QssMethod* method = find_qss_method(name);
  if (!method)
    throw std::invalid_argument("unknown QSS method '" + name + "'; the known methods are " + qss_method_list());
  return method->make(std::move(plant), executor, x0, u0, options);
}

}  // namespace qsscontrol
