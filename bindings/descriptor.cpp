// The plant registry and descriptors as plain Python values: what the Python layers read
// instead of knowing the vehicle.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>

#include "plant_descriptor.hpp"

namespace py = pybind11;
using namespace qsscontrol;

namespace {

// The descriptor's "unbounded" marker as an infinity, which Python compares naturally.
double bound(double value) {
  if (value >= InputInfo::kUnbounded) return INFINITY;
  if (value <= -InputInfo::kUnbounded) return -INFINITY;
  return value;
}

py::dict descriptor_dict(const std::string& model, const std::string& variant,
                         const std::map<std::string, double>& parameters) {
  const PlantModel& registered = plant_model(model);
  const PlantDescriptor d = describe_plant(PlantConfig{model, variant, parameters});
  py::dict out;
  out["model"] = d.model;
  out["description"] = registered.description;
  out["variants"] = registered.variants;
  py::list parameter_list;
  for (const auto& p : registered.parameters) {
    py::dict pd;
    pd["name"] = p.name;
    pd["unit"] = p.unit;
    pd["help"] = p.help;
    pd["default"] = p.default_value;
    parameter_list.append(pd);
  }
  out["parameters"] = parameter_list;
  py::list states;
  for (const auto& s : d.states) {
    py::dict sd;
    sd["name"] = s.name;
    sd["unit"] = s.unit;
    sd["scale"] = s.scale;
    sd["angle"] = s.angle;
    states.append(sd);
  }
  out["states"] = states;
  py::list inputs;
  for (const auto& i : d.inputs) {
    py::dict id;
    id["name"] = i.name;
    id["unit"] = i.unit;
    id["lower"] = bound(i.lower);
    id["upper"] = bound(i.upper);
    id["model_lower"] = bound(i.model_lower);
    id["model_upper"] = bound(i.model_upper);
    id["rate_limit"] = bound(i.rate_limit);
    id["penalty"] = i.penalty;
    inputs.append(id);
  }
  out["inputs"] = inputs;
  py::list ranges;
  for (const auto& r : d.reference_ranges) {
    py::dict rd;
    rd["state"] = d.states[r.state].name;
    rd["lower"] = r.lower;
    rd["upper"] = r.upper;
    rd["reason"] = r.reason;
    ranges.append(rd);
  }
  out["reference_ranges"] = ranges;
  py::list envelope;
  for (const auto& e : d.safe_envelope) {
    py::dict ed;
    ed["state"] = d.states[e.state].name;
    ed["lower"] = e.lower;
    ed["upper"] = e.upper;
    ed["description"] = e.description;
    envelope.append(ed);
  }
  out["safe_envelope"] = envelope;
  py::dict roles;
  auto state_role = [&](const char* role, int index) {
    roles[role] = index >= 0 ? py::object(py::str(d.states[index].name)) : py::object(py::none());
  };
  state_role("surge", d.roles.surge);
  state_role("heading", d.roles.heading);
  state_role("north", d.roles.north);
  state_role("east", d.roles.east);
  state_role("depth", d.roles.depth);
  roles["thrust"] = d.roles.thrust >= 0 ? py::object(py::str(d.inputs[d.roles.thrust].name)) : py::object(py::none());
  out["roles"] = roles;
  return out;
}

}  // namespace

void bind_descriptor(py::module_& m) {
  m.def("plant_models", &plant_model_names, "The names of the registered plant models.");
  m.def("plant_descriptor", &descriptor_dict, py::arg("model"), py::arg("variant") = "",
        py::arg("parameters") = std::map<std::string, double>{},
        "The descriptor of a registered plant model as a dict: states (name, unit, scale, angle), inputs (name, "
        "unit, lower, upper, rate_limit, penalty), reference_ranges, safe_envelope and roles (state and input names "
        "or None), with the model's description, variants and parameters. ValueError for an unknown model, variant "
        "or parameter.");
  m.def(
      "plant_trim",
      [](const std::string& model, const std::vector<double>& x, const std::string& variant,
         const std::map<std::string, double>& parameters) {
        const PlantDescriptor d = describe_plant(PlantConfig{model, variant, parameters});
        if (static_cast<int>(x.size()) != d.n_states())
          throw std::invalid_argument("plant_trim: x needs " + std::to_string(d.n_states()) + " values");
        const Vector u = d.trim(Eigen::Map<const Vector>(x.data(), static_cast<Eigen::Index>(x.size())));
        return std::vector<double>(u.data(), u.data() + u.size());
      },
      py::arg("model"), py::arg("x"), py::arg("variant") = "", py::arg("parameters") = std::map<std::string, double>{},
      "The plant's trim inputs at the state x (the inputs a scenario without u0 starts from).");
}
