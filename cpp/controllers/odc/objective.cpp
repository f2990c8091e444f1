#include "controllers/odc/objective.hpp"

#include <cmath>
#include <stdexcept>

#include "plant.hpp"  // wrap_angle

namespace qsscontrol {

QuadraticObjective::QuadraticObjective(std::string name, std::vector<int> states,
                                       std::vector<double> weights, std::vector<double> references,
                                       std::vector<bool> angles)
    : name_(std::move(name)), states_(std::move(states)), weights_(std::move(weights)),
      references_(std::move(references)), angles_(std::move(angles)) {
  if (states_.empty()) throw std::invalid_argument("objective '" + name_ + "' has no states");
  if (weights_.size() != states_.size() || references_.size() != states_.size())
    throw std::invalid_argument("objective '" + name_ + "': states, weights and references differ in length");
  if (angles_.empty()) angles_.assign(states_.size(), false);
  if (angles_.size() != states_.size())
    throw std::invalid_argument("objective '" + name_ + "': one angle flag per term needed");
  for (std::size_t i = 0; i < weights_.size(); ++i) {
    if (!(weights_[i] > 0.0) || !std::isfinite(weights_[i]))
      throw std::invalid_argument("objective '" + name_ + "': weight " + std::to_string(i) +
                                  " must be finite and > 0 (convexity)");
    if (!std::isfinite(references_[i]))
      throw std::invalid_argument("objective '" + name_ + "': reference " + std::to_string(i) + " is not finite");
    if (angles_[i]) references_[i] = wrap_angle(references_[i]);
  }
}

double QuadraticObjective::error(std::size_t i, const double* x) const {
  const double e = x[states_[i]] - references_[i];
  // The shortest turn: e and e +- 2 pi are the same heading.
  return angles_[i] ? wrap_angle(e) : e;
}

double QuadraticObjective::value(const double* x) const {
  double v = 0.0;
  for (std::size_t i = 0; i < states_.size(); ++i) {
    const double e = error(i, x);
    v += weights_[i] * e * e;
  }
  return v;
}

void QuadraticObjective::gradient(const double* x, double* E) const {
  // d/dx of w wrap(x - r)^2 is 2 w wrap(x - r) wherever the wrap is continuous (all but the
  // single direction half a turn away, where either turn is as short).
  for (std::size_t i = 0; i < states_.size(); ++i) E[states_[i]] += 2.0 * weights_[i] * error(i, x);
}

void QuadraticObjective::set_reference(int state, double reference) {
  if (!std::isfinite(reference)) throw std::invalid_argument("objective '" + name_ + "': reference is not finite");
  for (std::size_t i = 0; i < states_.size(); ++i)
    if (states_[i] == state) {
      references_[i] = angles_[i] ? wrap_angle(reference) : reference;
      return;
    }
  throw std::invalid_argument("objective '" + name_ + "' has no term in state " + std::to_string(state));
}

}  // namespace qsscontrol
