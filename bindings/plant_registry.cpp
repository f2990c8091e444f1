// Plant models registered from Python: a `make(variant, parameters)` callable and a descriptor
// given as a dict (the keys `_core.plant_descriptor` returns), put into the C++ registry so that
// a scenario with `plant_model = name` builds them like a built-in. Slow (every f crosses into
// Python when the plant is a PythonPlant), for prototyping.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "plant_descriptor.hpp"

namespace py = pybind11;
using namespace qsscontrol;

namespace {

// A Python object held by the registry for the life of the process. The registry is a static
// that outlives the interpreter, so its references are never dropped: a Py_DECREF after
// Py_Finalize would crash at exit. (Registered models cannot be removed, so nothing leaks
// that would otherwise be freed.)
class ForeverRef {
 public:
  explicit ForeverRef(const py::object& object) : handle_(object.inc_ref()) {}
  py::handle get() const { return handle_; }

 private:
  py::handle handle_;
};

// ---------------------------------------------------------------------------------------------
// The descriptor dict, read with the key path in every error ("descriptor.inputs[1].rate_limit").

std::string type_name(const py::handle& value) { return py::str(py::type::of(value).attr("__name__")); }

py::object item(const py::dict& d, const char* key, const std::string& path, bool needed) {
  if (!d.contains(key)) {
    if (needed) throw std::invalid_argument(path + ": missing key '" + key + "'");
    return py::none();
  }
  return d[key];
}

std::string text(const py::dict& d, const char* key, const std::string& path, bool needed) {
  const py::object value = item(d, key, path, needed);
  if (value.is_none()) return "";
  if (!py::isinstance<py::str>(value))
    throw std::invalid_argument(path + "." + key + " must be a str, got a " + type_name(value));
  return value.cast<std::string>();
}

// A number; +-inf stands for the descriptor's "unbounded" marker.
double number(const py::dict& d, const char* key, const std::string& path, bool needed, double fallback) {
  const py::object value = item(d, key, path, needed);
  if (value.is_none()) return fallback;
  if (py::isinstance<py::bool_>(value) || !(py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value)))
    throw std::invalid_argument(path + "." + key + " must be a number, got a " + type_name(value));
  const double x = value.cast<double>();
  if (std::isnan(x)) throw std::invalid_argument(path + "." + key + " is NaN");
  if (x == INFINITY) return InputInfo::kUnbounded;
  if (x == -INFINITY) return -InputInfo::kUnbounded;
  return x;
}

double finite(const py::dict& d, const char* key, const std::string& path, bool needed, double fallback) {
  const double x = number(d, key, path, needed, fallback);
  if (std::abs(x) >= InputInfo::kUnbounded) throw std::invalid_argument(path + "." + key + " must be finite");
  return x;
}

bool flag(const py::dict& d, const char* key, const std::string& path) {
  const py::object value = item(d, key, path, false);
  if (value.is_none()) return false;
  if (!py::isinstance<py::bool_>(value))
    throw std::invalid_argument(path + "." + key + " must be a bool, got a " + type_name(value));
  return value.cast<bool>();
}

std::vector<py::dict> entries(const py::dict& d, const char* key, const std::string& path, bool needed) {
  const py::object value = item(d, key, path, needed);
  std::vector<py::dict> out;
  if (value.is_none()) return out;
  if (!(py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)))
    throw std::invalid_argument(path + "." + key + " must be a list, got a " + type_name(value));
  int i = 0;
  for (const auto& entry : value) {
    const std::string here = path + "." + key + "[" + std::to_string(i++) + "]";
    if (!py::isinstance<py::dict>(entry))
      throw std::invalid_argument(here + " must be a dict, got a " + type_name(entry));
    out.push_back(py::reinterpret_borrow<py::dict>(entry));
  }
  return out;
}

int index_in(const std::vector<std::string>& names, const std::string& name, const std::string& path,
             const char* what) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument(path + ": unknown " + what + " '" + name + "'; known: " + known);
}

std::vector<std::string> unique_names(const std::vector<py::dict>& list, const std::string& path) {
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string here = path + "[" + std::to_string(i) + "]";
    const std::string name = text(list[i], "name", here, true);
    if (name.empty()) throw std::invalid_argument(here + ".name is empty");
    if (!seen.insert(name).second) throw std::invalid_argument(here + ".name '" + name + "' is used twice");
    names.push_back(name);
  }
  return names;
}

PlantDescriptor descriptor_from_dict(const py::dict& d, const std::string& model) {
  const std::string path = "descriptor";
  PlantDescriptor out;
  out.model = model;
  const auto states = entries(d, "states", path, true);
  const auto inputs = entries(d, "inputs", path, true);
  if (states.empty()) throw std::invalid_argument(path + ".states is empty: a plant has at least one state");
  const auto state_names = unique_names(states, path + ".states");
  const auto input_names = unique_names(inputs, path + ".inputs");
  for (std::size_t i = 0; i < states.size(); ++i) {
    const std::string here = path + ".states[" + std::to_string(i) + "]";
    StateInfo s;
    s.name = state_names[i];
    s.unit = text(states[i], "unit", here, false);
    s.scale = finite(states[i], "scale", here, false, 1.0);
    if (!(s.scale > 0.0)) throw std::invalid_argument(here + ".scale must be > 0");
    s.angle = flag(states[i], "angle", here);
    out.states.push_back(s);
  }
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const std::string here = path + ".inputs[" + std::to_string(i) + "]";
    InputInfo u;
    u.name = input_names[i];
    u.unit = text(inputs[i], "unit", here, false);
    u.lower = number(inputs[i], "lower", here, false, -InputInfo::kUnbounded);
    u.upper = number(inputs[i], "upper", here, false, InputInfo::kUnbounded);
    if (!(u.lower < u.upper)) throw std::invalid_argument(here + ": lower must be < upper");
    u.rate_limit = number(inputs[i], "rate_limit", here, false, InputInfo::kUnbounded);
    if (!(u.rate_limit > 0.0)) throw std::invalid_argument(here + ".rate_limit must be > 0");
    u.penalty = finite(inputs[i], "penalty", here, false, 0.0);
    if (u.penalty < 0.0) throw std::invalid_argument(here + ".penalty must be >= 0");
    u.model_lower = number(inputs[i], "model_lower", here, false, -InputInfo::kUnbounded);
    u.model_upper = number(inputs[i], "model_upper", here, false, InputInfo::kUnbounded);
    if (!(u.model_lower <= u.lower && u.upper <= u.model_upper))
      throw std::invalid_argument(here + ": lower..upper must lie within model_lower..model_upper");
    out.inputs.push_back(u);
  }
  const auto ranges = entries(d, "reference_ranges", path, false);
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const std::string here = path + ".reference_ranges[" + std::to_string(i) + "]";
    ReferenceRange r;
    r.state = index_in(state_names, text(ranges[i], "state", here, true), here + ".state", "state");
    r.lower = number(ranges[i], "lower", here, true, 0.0);
    r.upper = number(ranges[i], "upper", here, true, 0.0);
    if (!(r.lower <= r.upper)) throw std::invalid_argument(here + ": lower must be <= upper");
    r.reason = text(ranges[i], "reason", here, false);
    out.reference_ranges.push_back(r);
  }
  const auto envelope = entries(d, "safe_envelope", path, false);
  for (std::size_t i = 0; i < envelope.size(); ++i) {
    const std::string here = path + ".safe_envelope[" + std::to_string(i) + "]";
    EnvelopeRule e;
    e.state = index_in(state_names, text(envelope[i], "state", here, true), here + ".state", "state");
    // The envelope compares against infinities directly (a one-sided rule).
    const double lower = number(envelope[i], "lower", here, false, -InputInfo::kUnbounded);
    const double upper = number(envelope[i], "upper", here, false, InputInfo::kUnbounded);
    e.lower = lower <= -InputInfo::kUnbounded ? -INFINITY : lower;
    e.upper = upper >= InputInfo::kUnbounded ? INFINITY : upper;
    if (!(e.lower <= e.upper)) throw std::invalid_argument(here + ": lower must be <= upper");
    e.description = text(envelope[i], "description", here, false);
    out.safe_envelope.push_back(e);
  }
  const py::object roles_value = item(d, "roles", path, false);
  if (!roles_value.is_none()) {
    if (!py::isinstance<py::dict>(roles_value))
      throw std::invalid_argument(path + ".roles must be a dict, got a " + type_name(roles_value));
    const py::dict roles = roles_value.cast<py::dict>();
    const std::string here = path + ".roles";
    for (const auto& [key, value] : roles) {
      const std::string role = py::str(key);
      if (role != "surge" && role != "heading" && role != "north" && role != "east" && role != "depth" &&
          role != "thrust")
        throw std::invalid_argument(here + ": unknown role '" + role +
                                    "'; known: surge, heading, north, east, depth, thrust");
      (void)value;
    }
    auto state_role = [&](const char* role, int& index) {
      const std::string name = text(roles, role, here, false);
      if (!name.empty()) index = index_in(state_names, name, here + "." + role, "state");
    };
    state_role("surge", out.roles.surge);
    state_role("heading", out.roles.heading);
    state_role("north", out.roles.north);
    state_role("east", out.roles.east);
    state_role("depth", out.roles.depth);
    const std::string thrust = text(roles, "thrust", here, false);
    if (!thrust.empty()) out.roles.thrust = index_in(input_names, thrust, here + ".thrust", "input");
  }
  // The tuned gains per controller kind: {"pid": {"pitch_kp": 0.3, ...}, ...} (checked against
  // the kind's table when a scenario resolves them, with the controller.<kind> key).
  const py::object gains_value = item(d, "baseline_gains", path, false);
  if (!gains_value.is_none()) {
    if (!py::isinstance<py::dict>(gains_value))
      throw std::invalid_argument(path + ".baseline_gains must be a dict, got a " + type_name(gains_value));
    for (const auto& [kind, table] : gains_value.cast<py::dict>()) {
      const std::string here = path + ".baseline_gains." + py::str(kind).cast<std::string>();
      if (!py::isinstance<py::str>(kind)) throw std::invalid_argument(path + ".baseline_gains: a kind must be a str");
      if (!py::isinstance<py::dict>(table))
        throw std::invalid_argument(here + " must be a dict of gains, got a " + type_name(table));
      const py::dict gains = py::reinterpret_borrow<py::dict>(table);
      auto& into = out.baseline_gains[kind.cast<std::string>()];
      for (const auto& [name, value] : gains) {
        (void)value;
        const std::string key = py::str(name);
        into[key] = number(gains, key.c_str(), here, true, 0.0);
      }
    }
  }
  // A 6-DOF vehicle's rigid-body data: {"six_dof_states": [12 state names, u v w p q r x y z
  // phi theta psi], "inverse_mass_matrix": 6 rows of 6 numbers (optional)}.
  const py::object body_value = item(d, "rigid_body", path, false);
  if (!body_value.is_none()) {
    const std::string here = path + ".rigid_body";
    if (!py::isinstance<py::dict>(body_value))
      throw std::invalid_argument(here + " must be a dict, got a " + type_name(body_value));
    const py::dict body = body_value.cast<py::dict>();
    const py::object layout = item(body, "six_dof_states", here, true);
    const auto names = layout.cast<std::vector<std::string>>();
    if (static_cast<int>(names.size()) != RigidBodyInfo::kSixDofStates)
      throw std::invalid_argument(here + ".six_dof_states needs the 12 states u v w p q r x y z phi theta psi, got " +
                                  std::to_string(names.size()));
    for (std::size_t i = 0; i < names.size(); ++i)
      out.rigid_body.six_dof_states.push_back(
          index_in(state_names, names[i], here + ".six_dof_states[" + std::to_string(i) + "]", "state"));
    const py::object minv = item(body, "inverse_mass_matrix", here, false);
    if (!minv.is_none()) {
      const auto rows = minv.cast<std::vector<std::vector<double>>>();
      if (rows.size() != 6)
        throw std::invalid_argument(here + ".inverse_mass_matrix needs 6 rows, got " + std::to_string(rows.size()));
      out.rigid_body.inverse_mass.resize(6, 6);
      for (int i = 0; i < 6; ++i) {
        if (rows[static_cast<std::size_t>(i)].size() != 6)
          throw std::invalid_argument(here + ".inverse_mass_matrix[" + std::to_string(i) + "] needs 6 values");
        for (int j = 0; j < 6; ++j) {
          const double v = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
          if (!std::isfinite(v))
            throw std::invalid_argument(here + ".inverse_mass_matrix[" + std::to_string(i) + "][" +
                                        std::to_string(j) + "] must be finite");
          out.rigid_body.inverse_mass(i, j) = v;
        }
      }
    }
  }
  return out;
}

std::string describe(const Vector& v) {
  std::ostringstream out;
  out.precision(17);
  out << '[';
  for (Eigen::Index i = 0; i < v.size(); ++i) out << (i ? ", " : "") << v[i];
  out << ']';
  return out.str();
}

// The trim through Python. It runs inside a closed-loop run (the guidance's thrust preset) where
// the GIL is released, so it takes the GIL itself; a Python exception keeps its type and
// traceback with a note of the model and the state.
std::function<Vector(const Vector&)> python_trim(const std::shared_ptr<ForeverRef>& trim, const std::string& model,
                                                 int n, int m) {
  return [trim, model, n, m](const Vector& x) -> Vector {
    py::gil_scoped_acquire gil;
    const std::string where = "plant model '" + model + "': trim(x)";
    py::object result;
    try {
      result = trim->get()(py::array_t<double>(n, x.data()));
    } catch (py::error_already_set& error) {
      const std::string note = where + " raised at x = " + describe(x);
      if (py::hasattr(error.value(), "add_note")) error.value().attr("add_note")(note);
      throw;
    }
    const std::string expected = where + " must return an array of shape (" + std::to_string(m) + ",), got ";
    if (result.is_none()) throw std::invalid_argument(expected + "None");
    const auto u = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(result);
    if (!u) throw std::invalid_argument(expected + "a " + type_name(result));
    if (u.ndim() != 1 || u.shape(0) != m)
      throw std::invalid_argument(expected + std::to_string(u.ndim()) + " dimension(s) and " +
                                  std::to_string(u.size()) + " values");
    Vector out = Eigen::Map<const Vector>(u.data(), m);
    if (!out.allFinite())
      throw std::invalid_argument(where + " returned a non-finite value at x = " + describe(x) + ": " + describe(out));
    return out;
  };
}

// A plant whose names and angles come from the descriptor: the closed loop asks the plant for
// its state names (objectives) and angles (wrapped errors and quanta), and a PythonPlant without
// names, or a LinearPlant, cannot give them. Every other call is forwarded unchanged, so the run
// follows the same floating-point path as the plant itself.
class DescribedPlant final : public Plant {
 public:
  DescribedPlant(std::shared_ptr<Plant> plant, const PlantDescriptor& d)
      : plant_(std::move(plant)), states_(d.state_names()), inputs_(d.input_names()) {
    for (const auto& s : d.states) angles_.push_back(s.angle);
  }
  int n_states() const override { return plant_->n_states(); }
  int n_inputs() const override { return plant_->n_inputs(); }
  std::string name() const override { return plant_->name(); }
  std::vector<std::string> state_names() const override { return states_; }
  std::vector<std::string> input_names() const override { return inputs_; }
  bool is_angle(int state) const override { return angles_[static_cast<std::size_t>(state)]; }
  void derivatives(const double* x, const double* u, double* xdot) const override { plant_->derivatives(x, u, xdot); }
  bool has_jacobian() const override { return plant_->has_jacobian(); }
  void jacobian_column(const double* x, const double* u, int k, double* column) const override {
    plant_->jacobian_column(x, u, k, column);
  }
  void directional_derivative(const double* x, const double* u, const double* dx, const double* du,
                              double* out) const override {
    plant_->directional_derivative(x, u, dx, du, out);
  }
  void derivatives_and_tangents(const double* x, const double* u, int count, const double* seeds, double* xdot,
                                double* tangents) const override {
    plant_->derivatives_and_tangents(x, u, count, seeds, xdot, tangents);
  }
  DependencyPattern dependency_pattern() const override { return plant_->dependency_pattern(); }
  std::vector<EnvelopeRule> safe_envelope() const override { return plant_->safe_envelope(); }

 private:
  std::shared_ptr<Plant> plant_;
  std::vector<std::string> states_, inputs_;
  std::vector<bool> angles_;
};

bool default_names(const std::vector<std::string>& names, char prefix) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] != prefix + std::to_string(i)) return false;
  return true;
}

// make(variant, parameters) through Python, checked against the descriptor. The plant may be a
// PythonPlant or any bound C++ plant. It can be called with the GIL released (a ScenarioRun built
// in a C++ thread), so it takes the GIL; the plant it returns is released under the GIL too,
// because a PythonPlant holds Python callables.
std::shared_ptr<Plant> python_make(const ForeverRef& make, const PlantConfig& config, const PlantDescriptor& d) {
  py::gil_scoped_acquire gil;
  const std::string where = "plant model '" + config.model + "': make(" +
                            (config.variant.empty() ? std::string("''") : "'" + config.variant + "'") + ", parameters)";
  py::dict parameters;
  for (const auto& [name, value] : config.parameters) parameters[py::str(name)] = value;
  py::object made;
  try {
    made = make.get()(config.variant, parameters);
  } catch (py::error_already_set& error) {
    if (py::hasattr(error.value(), "add_note")) error.value().attr("add_note")(where + " raised");
    throw;
  }
  if (!py::isinstance<Plant>(made))
    throw std::invalid_argument(where + " must return a qsscontrol Plant (PythonPlant, LinearPlant, ...), got " +
                                (made.is_none() ? std::string("None") : "a " + type_name(made)));
  auto held = made.cast<std::shared_ptr<Plant>>();
  made = py::object();
  if (held->n_states() != d.n_states() || held->n_inputs() != d.n_inputs())
    throw std::invalid_argument(where + ": the plant has " + std::to_string(held->n_states()) + " states and " +
                                std::to_string(held->n_inputs()) + " inputs, its descriptor " +
                                std::to_string(d.n_states()) + " (descriptor.states) and " +
                                std::to_string(d.n_inputs()) + " (descriptor.inputs)");
  // Names the plant chose itself must be the descriptor's (a PythonPlant without names has x0, x1, ...).
  const auto states = held->state_names(), inputs = held->input_names();
  for (int i = 0; i < d.n_states(); ++i)
    if (!default_names(states, 'x') && states[i] != d.states[i].name)
      throw std::invalid_argument(where + ": the plant's state " + std::to_string(i) + " is '" + states[i] +
                                  "', descriptor.states[" + std::to_string(i) + "].name is '" + d.states[i].name + "'");
  for (int i = 0; i < d.n_inputs(); ++i)
    if (!default_names(inputs, 'u') && inputs[i] != d.inputs[i].name)
      throw std::invalid_argument(where + ": the plant's input " + std::to_string(i) + " is '" + inputs[i] +
                                  "', descriptor.inputs[" + std::to_string(i) + "].name is '" + d.inputs[i].name + "'");
  bool differ = states != d.state_names() || inputs != d.input_names();
  for (int i = 0; i < d.n_states(); ++i) {
    if (held->is_angle(i) && !d.states[i].angle)
      throw std::invalid_argument(where + ": the plant's state '" + d.states[i].name +
                                  "' is an angle, descriptor.states[" + std::to_string(i) + "].angle is False");
    differ = differ || held->is_angle(i) != d.states[i].angle;
  }
  // The last reference may go in a thread without the GIL: drop it under the GIL.
  std::shared_ptr<Plant> plant(held.get(), [keep = held](Plant*) mutable {
    py::gil_scoped_acquire release_gil;
    keep.reset();
  });
  if (differ) return std::make_shared<DescribedPlant>(std::move(plant), d);
  return plant;
}

void register_python_model(const std::string& name, const py::function& make, const py::dict& descriptor,
                           const std::optional<py::function>& trim, const std::vector<std::string>& variants,
                           const std::vector<py::dict>& parameters, const std::string& description) {
  if (name.empty()) throw std::invalid_argument("register_plant_model: the model needs a name");
  for (const auto& known : plant_model_names())
    if (known == name)
      throw std::invalid_argument("register_plant_model: a model named '" + name +
                                  "' is registered already (models cannot be replaced; choose another name)");
  PlantDescriptor d = descriptor_from_dict(descriptor, name);
  const std::set<std::string> distinct(variants.begin(), variants.end());
  if (distinct.size() != variants.size()) throw std::invalid_argument("register_plant_model: variants has a duplicate");
  for (const auto& v : variants)
    if (v.empty()) throw std::invalid_argument("register_plant_model: a variant name is empty");
  PlantModel model;
  model.name = name;
  model.description = description;
  model.variants = variants;
  std::set<std::string> parameter_names;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const std::string here = "parameters[" + std::to_string(i) + "]";
    PlantParameter p;
    p.name = text(parameters[i], "name", here, true);
    if (p.name.empty() || !parameter_names.insert(p.name).second)
      throw std::invalid_argument(here + ".name '" + p.name + "' is empty or used twice");
    p.unit = text(parameters[i], "unit", here, false);
    p.help = text(parameters[i], "help", here, false);
    p.default_value = finite(parameters[i], "default", here, false, 0.0);
    model.parameters.push_back(p);
  }
  if (trim) d.trim = python_trim(std::make_shared<ForeverRef>(*trim), name, d.n_states(), d.n_inputs());
  const auto maker = std::make_shared<ForeverRef>(make);
  const auto shared = std::make_shared<const PlantDescriptor>(std::move(d));
  model.make = [maker, shared](const PlantConfig& config) { return python_make(*maker, config, *shared); };
  model.describe = [shared](const PlantConfig&) { return *shared; };
  // Build the default plant once now, so that a descriptor that disagrees with the plant is
  // reported at registration rather than at the first run.
  PlantConfig probe{name, variants.empty() ? std::string() : variants.front(), {}};
  for (const auto& p : model.parameters) probe.parameters[p.name] = p.default_value;
  (void)model.make(probe);
  register_plant_model(std::move(model));
}

}  // namespace

void bind_plant_registry(py::module_& m) {
  m.def("register_plant_model", &register_python_model, py::arg("name"), py::arg("make"), py::arg("descriptor"),
        py::arg("trim") = py::none(), py::arg("variants") = std::vector<std::string>{},
        py::arg("parameters") = std::vector<py::dict>{}, py::arg("description") = "",
        "Registers a plant model built by the Python callable make(variant, parameters) -> Plant, with its "
        "descriptor as a dict (the keys plant_descriptor returns) and an optional trim(x) -> u. Use "
        "qsscontrol.register_plant_model, which also takes the typed descriptor.");
}
