// A plant wrapper for the tests of the integrator event's input-column pass: it forwards to a
// plant P, offers or hides P's input-column pass, and counts the plant passes of either kind,
// so that one run with the capability and one without can be compared bit for bit.
#pragma once

#include <string>

#include "plant.hpp"

namespace qsscontrol::testing {

template <class P>
class CountingPlant : public Plant {
 public:
  CountingPlant(bool offer, const P& plant) : offer_(offer), plant_(plant) {}
  int n_states() const override { return plant_.n_states(); }
  int n_inputs() const override { return plant_.n_inputs(); }
  std::string name() const override { return "Counting" + plant_.name(); }
  bool is_angle(int state) const override { return plant_.is_angle(state); }
  void derivatives(const double* x, const double* u, double* xdot) const override { plant_.derivatives(x, u, xdot); }
  bool has_jacobian() const override { return true; }
  void jacobian_column(const double* x, const double* u, int k, double* column) const override {
    plant_.jacobian_column(x, u, k, column);
  }
  void directional_derivative(const double* x, const double* u, const double* dx, const double* du,
                              double* out) const override {
    plant_.directional_derivative(x, u, dx, du, out);
  }
  void derivatives_and_tangents(const double* x, const double* u, int count, const double* seeds, double* xdot,
                                double* tangents) const override {
    ++wide_passes;
    plant_.derivatives_and_tangents(x, u, count, seeds, xdot, tangents);
  }
  int input_columns_pass_seeds() const override { return offer_ ? plant_.input_columns_pass_seeds() : 0; }
  void derivatives_tangents_and_input_columns(const double* x, const double* u, int count, const double* seeds,
                                              double* xdot, double* tangents, double* input_columns) const override {
    ++input_column_passes;
    plant_.derivatives_tangents_and_input_columns(x, u, count, seeds, xdot, tangents, input_columns);
  }
  DependencyPattern dependency_pattern() const override { return plant_.dependency_pattern(); }

  mutable long wide_passes = 0, input_column_passes = 0;

 private:
  bool offer_;
  P plant_;
};

}  // namespace qsscontrol::testing
