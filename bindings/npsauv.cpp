#include <pybind11/pybind11.h>
void bind_npsauv(pybind11::module_&) {}
