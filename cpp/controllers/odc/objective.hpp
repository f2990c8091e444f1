// The objectives of objective directed control: convex scalar functions of the state whose
// gradient E = dv/dx the controller combines with Gamma(tau), and the slope rule that turns
// an objective's c into the slope of one input.
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

namespace qsscontrol {

// A convex scalar function of the state and its gradient E = dv/dx.
class Objective {
 public:
  virtual ~Objective() = default;
  virtual std::string name() const = 0;
  virtual double value(const double* x) const = 0;
  virtual void gradient(const double* x, double* E) const = 0;
  // The states of its terms, for the adaptive horizon (empty: the gradient as a whole). An
  // objective that declares them reads only those states in value() and gradient(), and its
  // gradient is zero elsewhere: the controller predicts only those states.
  virtual std::vector<int> term_states() const { return {}; }
};

// v(x) = sum_i w_i e_i^2 over chosen states s_i, e_i = x_{s_i} - r_i. For an angle state
// (angles[i]) e_i is the wrapped error in (-pi, pi], the shortest turn, in the value and the
// gradient alike; its reference is normalised to (-pi, pi].
class QuadraticObjective final : public Objective {
 public:
  QuadraticObjective(std::string name, std::vector<int> states, std::vector<double> weights,
                     std::vector<double> references, std::vector<bool> angles = {});
  std::string name() const override { return name_; }
  double value(const double* x) const override;
  void gradient(const double* x, double* E) const override;
  const std::vector<int>& states() const { return states_; }
  const std::vector<double>& references() const { return references_; }
  const std::vector<bool>& angles() const { return angles_; }
  void set_reference(int state, double reference);  // state: index into x
  std::vector<int> term_states() const override { return states_; }

 private:
  double error(std::size_t term, const double* x) const;
  std::string name_;
  std::vector<int> states_;
  std::vector<double> weights_, references_;
  std::vector<bool> angles_;
};

// The slope of one input: the minimiser of c u_dot + (curvature / 2) u_dot^2 over
// down <= u_dot <= up, that is -c / curvature clipped to the bounds; with curvature = 0 it is
// eq. (17): down when c > 0, up when c < 0 (0 when c = 0). The result always lies in
// [down, up] (given down <= up): the bounds of eq. (16) hold as in the paper.
// Inline: the control calculation calls it once per input.
inline double objective_directed_slope(double c, double down, double up, double curvature) {
  if (curvature > 0.0) return std::min(up, std::max(down, -c / curvature));
  return c > 0.0 ? down : (c < 0.0 ? up : 0.0);
}

}  // namespace qsscontrol
