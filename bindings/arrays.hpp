// Helpers shared by the binding files: numpy conversions, signal checks.
#pragma once

#include <pybind11/numpy.h>

#include <algorithm>
#include <vector>

namespace qsscontrol::bindings {

// A row-major flat buffer as a (len / width, width) array.
inline pybind11::array_t<double> rows(const std::vector<double>& flat, pybind11::ssize_t width) {
  const pybind11::ssize_t count = width ? static_cast<pybind11::ssize_t>(flat.size()) / width : 0;
  pybind11::array_t<double> out({count, width});
  std::copy(flat.begin(), flat.end(), out.mutable_data());
  return out;
}

// Called from long C++ loops: lets Ctrl-C (and other Python signals) stop them.
inline void check_python_signals() {
  pybind11::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) throw pybind11::error_already_set();
}

}  // namespace qsscontrol::bindings
