// A plant implemented by Python callables. Every call crosses into Python: prototyping only.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <optional>
#include <string>
#include <vector>

#include "plant.hpp"

namespace qsscontrol {

class PythonPlant final : public Plant {
 public:
  PythonPlant(pybind11::function f, int n_states, int n_inputs,
              std::optional<pybind11::function> jacobian,
              std::optional<std::vector<std::string>> state_names,
              std::optional<std::vector<std::string>> input_names, std::string name);

  int n_states() const override { return n_; }
  int n_inputs() const override { return m_; }
  std::string name() const override { return name_; }
  std::vector<std::string> state_names() const override;
  std::vector<std::string> input_names() const override;
  void derivatives(const double* x, const double* u, double* xdot) const override;
  bool has_jacobian() const override { return jacobian_.has_value(); }
  void jacobian_column(const double* x, const double* u, int k, double* column) const override;

 private:
  // Calls function(x, u), noting on a raised exception where it came from.
  pybind11::object call(const pybind11::function& function, const char* what, const double* x,
                        const double* u) const;
  // `value` as a float array, or a clear error if it is None, not an array or complex.
  pybind11::array_t<double> real_array(const pybind11::object& value, const std::string& what,
                                       const std::string& expected) const;
  pybind11::function f_;
  std::optional<pybind11::function> jacobian_;
  int n_, m_;
  std::vector<std::string> state_names_, input_names_;
  std::string name_;
  // One Python call gives the whole Jacobian; the engine asks for it a column at a time.
  mutable Vector cached_z_;
  mutable Matrix cached_jacobian_;
};

}  // namespace qsscontrol
