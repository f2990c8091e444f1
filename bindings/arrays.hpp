// numpy conversions shared by the binding files.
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

}  // namespace qsscontrol::bindings
