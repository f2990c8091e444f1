// Helpers shared by the binding files: numpy conversions, signal checks.
#pragma once

#include <pybind11/numpy.h>

#include <algorithm>
#include <memory>
#include <vector>

namespace qsscontrol::bindings {

// The vector's storage handed to numpy without a copy: the vector moves into a capsule that
// the array keeps as its base and frees with it. `shape` must cover exactly its elements.
template <class T>
pybind11::array_t<T> take(std::vector<T>&& values, std::vector<pybind11::ssize_t> shape) {
  auto owner = std::make_unique<std::vector<T>>(std::move(values));
  T* data = owner->data();
  pybind11::capsule base(owner.get(), [](void* p) { std::unique_ptr<std::vector<T>>(static_cast<std::vector<T>*>(p)); });
  owner.release();  // the capsule owns it now
  return pybind11::array_t<T>(std::move(shape), data, base);
}

template <class T>
pybind11::array_t<T> take(std::vector<T>&& values) {
  const auto count = static_cast<pybind11::ssize_t>(values.size());
  return take(std::move(values), {count});
}

// A row-major flat buffer as a (len / width, width) array, without a copy.
template <class T>
pybind11::array_t<T> take_rows(std::vector<T>&& flat, pybind11::ssize_t width) {
  const pybind11::ssize_t count = width ? static_cast<pybind11::ssize_t>(flat.size()) / width : 0;
  if (width == 0) flat.clear();
  return take(std::move(flat), {count, width});
}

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
