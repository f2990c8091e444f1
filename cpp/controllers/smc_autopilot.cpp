#include "controllers/smc_autopilot.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace qsscontrol::baselines {

namespace {

void require_finite(double value, const std::string& where) {
  if (!std::isfinite(value)) throw std::invalid_argument(where + " must be finite");
}

// A slot of one of a channel's vectors.
GainField<SmcAutopilotConfig> slot(const std::string& name, SlidingModeChannelConfig SmcAutopilotConfig::*channel,
                                   std::vector<double> SlidingModeChannelConfig::*values, std::size_t i, GainRule rule,
                                   const std::string& doc) {
  return {{name, rule, false, kNoDefault, doc},
          [=](const SmcAutopilotConfig& c) { return ((c.*channel).*values).at(i); },
          [=](SmcAutopilotConfig& c, double v) { ((c.*channel).*values).at(i) = v; }};
}

GainField<SmcAutopilotConfig> scalar(const std::string& name, SlidingModeChannelConfig SmcAutopilotConfig::*channel,
                                     double SlidingModeChannelConfig::*member, GainRule rule, const std::string& doc) {
  return {{name, rule, false, kNoDefault, doc}, [=](const SmcAutopilotConfig& c) { return (c.*channel).*member; },
          [=](SmcAutopilotConfig& c, double v) { (c.*channel).*member = v; }};
}

}  // namespace

const GainTable<SmcAutopilotConfig>& smc_gain_table() {
  using C = SmcAutopilotConfig;
  using Ch = SlidingModeChannelConfig;
  using R = GainRule;
  static const GainTable<C> table = [] {
    GainTable<C> t = {gain("period", &C::period, R::Positive, 0.05, "sampling period (s)")};
    const struct {
      const char* title;
      Ch C::*channel;
      int size;
      const char* slots;
    } channels[] = {{"steering", &C::steering, kSmcSteeringSlots, "v, r, psi"},
                    {"diving", &C::diving, kSmcDivingSlots, "w, q, theta, z"}};
    for (const auto& ch : channels) {
      const std::string title = ch.title, of = " (slots " + std::string(ch.slots) + ")";
      for (int i = 0; i < ch.size; ++i)
        t.push_back(slot(title + ".k" + std::to_string(i), ch.channel, &Ch::k, i, R::Any, "state feedback k" + of));
      for (int i = 0; i < ch.size; ++i)
        t.push_back(slot(title + ".s" + std::to_string(i), ch.channel, &Ch::s, i, R::Any, "sliding surface s" + of));
      t.push_back(scalar(title + ".s_dot_b", ch.channel, &Ch::s_dot_b, R::Any, "s^T b of the linear model (nonzero)"));
      t.push_back(scalar(title + ".eta", ch.channel, &Ch::eta, R::NonNegative, "switching gain (sigma per second)"));
      t.push_back(scalar(title + ".phi", ch.channel, &Ch::phi, R::Positive, "boundary layer thickness"));
      for (int i = 0; i < ch.size; ++i)
        t.push_back(slot(title + ".error_limit" + std::to_string(i), ch.channel, &Ch::error_limit, i, R::NonNegative,
                         "clamp of |x_tilde| (0: none)" + of));
    }
    t.push_back(gain("speed.kp", &C::speed, &SpeedLoopConfig::kp, R::NonNegative, 0.0,
                     "surge PI proportional gain (rpm per m/s)"));
    t.push_back(gain("speed.ki", &C::speed, &SpeedLoopConfig::ki, R::NonNegative, 0.0,
                     "surge PI integral gain (rpm per m)"));
    return t;
  }();
  return table;
}

void SlidingModeChannelConfig::check(const std::string& where, int n_states, int n_inputs) const {
  if (input < -1 || input >= n_inputs)
    throw std::invalid_argument(where + ".input = " + std::to_string(input) + " is not an input index (0.." +
                                std::to_string(n_inputs - 1) + ", or -1 for none)");
  if (input < 0) return;
  const std::size_t n = states.size();
  if (n < 1 || n > static_cast<std::size_t>(kMaxStates))
    throw std::invalid_argument(where + ".states must list 1.." + std::to_string(kMaxStates) + " states");
  const auto same = [&](std::size_t size, const char* field, bool optional) {
    if (size != n && !(optional && size == 0))
      throw std::invalid_argument(where + "." + field + " has " + std::to_string(size) + " entries, " +
                                  where + ".states has " + std::to_string(n));
  };
  same(trim.size(), "trim", false);
  same(k.size(), "k", false);
  same(s.size(), "s", false);
  same(wrap.size(), "wrap", true);
  same(error_limit.size(), "error_limit", true);
  for (std::size_t i = 0; i < n; ++i) {
    if (states[i] < 0 || states[i] >= n_states)
      throw std::invalid_argument(where + ".states[" + std::to_string(i) + "] = " + std::to_string(states[i]) +
                                  " is not a state index (0.." + std::to_string(n_states - 1) + ")");
    for (std::size_t j = 0; j < i; ++j)
      if (states[j] == states[i])
        throw std::invalid_argument(where + ".states lists state " + std::to_string(states[i]) + " twice");
    require_finite(trim[i], where + ".trim[" + std::to_string(i) + "]");
    require_finite(k[i], where + ".k[" + std::to_string(i) + "]");
    require_finite(s[i], where + ".s[" + std::to_string(i) + "]");
    if (!error_limit.empty() && std::isnan(error_limit[i]))
      throw std::invalid_argument(where + ".error_limit[" + std::to_string(i) + "] is NaN");
  }
  if (reference_slot < -1 || reference_slot >= static_cast<int>(n))
    throw std::invalid_argument(where + ".reference_slot = " + std::to_string(reference_slot) +
                                " is not a slot of " + where + ".states (or -1)");
  require_finite(s_dot_b, where + ".s_dot_b");
  if (s_dot_b == 0.0) throw std::invalid_argument(where + ".s_dot_b must be nonzero (the surface sees the input)");
  require_finite(eta, where + ".eta");
  if (eta < 0.0) throw std::invalid_argument(where + ".eta must be >= 0, got " + std::to_string(eta));
  require_finite(phi, where + ".phi");
  if (phi <= 0.0) throw std::invalid_argument(where + ".phi must be > 0, got " + std::to_string(phi));
  require_finite(input_trim, where + ".input_trim");
  require_finite(limit, where + ".limit");
  if (limit <= 0.0) throw std::invalid_argument(where + ".limit must be > 0, got " + std::to_string(limit));
}

void SmcAutopilotConfig::check() const {
  if (n_states < 1) throw std::invalid_argument("n_states must be >= 1");
  if (n_inputs < 1) throw std::invalid_argument("n_inputs must be >= 1");
  if (surge < 0 || surge >= n_states) throw std::invalid_argument("surge is not a state index");
  if (propeller < -1 || propeller >= n_inputs) throw std::invalid_argument("propeller is not an input index (or -1)");
  require_finite(period, "period");
  if (period <= 0.0) throw std::invalid_argument("period must be > 0");
  steering.check("steering", n_states, n_inputs);
  diving.check("diving", n_states, n_inputs);
  const int driven[] = {steering.input, diving.input, propeller};
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b)
      if (driven[a] >= 0 && driven[a] == driven[b])
        throw std::invalid_argument("steering.input, diving.input and propeller must be different inputs");
  if (propeller >= 0) {
    require_finite(speed.initial, "speed.initial");
    require_finite(speed.feedforward, "speed.feedforward");
    if (!(speed.kp >= 0.0) || !(speed.ki >= 0.0)) throw std::invalid_argument("speed.kp and speed.ki must be >= 0");
    if (!(speed.rate_per_step > 0.0)) throw std::invalid_argument("speed.rate_per_step must be > 0");
    if (!(speed.limit > 0.0)) throw std::invalid_argument("speed.limit must be > 0");
  }
}

SmcAutopilot::Channel SmcAutopilot::make_channel(const SlidingModeChannelConfig& c) {
  Channel ch;
  ch.input = c.input;
  if (c.input < 0) return ch;
  ch.size = static_cast<int>(c.states.size());
  ch.reference_slot = c.reference_slot;
  for (int i = 0; i < ch.size; ++i) {
    ch.states[i] = c.states[i];
    ch.trim[i] = c.trim[i];
    ch.k[i] = c.k[i];
    ch.s[i] = c.s[i];
    ch.wrap[i] = !c.wrap.empty() && c.wrap[i];
    const double limit = c.error_limit.empty() ? 0.0 : c.error_limit[i];
    ch.limit[i] = limit > 0.0 ? limit : std::numeric_limits<double>::infinity();
  }
  ch.gain = c.eta / c.s_dot_b;
  ch.phi = c.phi;
  ch.input_trim = c.input_trim;
  ch.input_limit = c.limit;
  return ch;
}

SmcAutopilot::SmcAutopilot(const SmcAutopilotConfig& config) : config_(config) {
  config_.check();
  channels_[0] = make_channel(config_.steering);
  channels_[1] = make_channel(config_.diving);
  n_ = config_.speed.initial;
}

void SmcAutopilot::set_references(double depth, double heading, double speed) {
  require_finite(depth, "depth reference");
  require_finite(heading, "heading reference");
  require_finite(speed, "speed reference");
  z_ref_ = depth;
  psi_ref_ = heading;
  u_ref_ = speed;
}

void SmcAutopilot::reset(const double*) {
  n_ = config_.speed.initial;
  u_int_ = 0.0;
  sigma_ = {0.0, 0.0};
  steps_ = 0;
}

double SmcAutopilot::command(const Channel& ch, const double* x, double reference, double* sigma) {
  double feedback = 0.0, s = 0.0;
  for (int i = 0; i < ch.size; ++i) {
    double e = x[ch.states[i]] - ch.trim[i] - (i == ch.reference_slot ? reference : 0.0);
    if (ch.wrap[i]) e = ssa(e);
    e = sat(e, ch.limit[i]);
    feedback += ch.k[i] * e;
    s += ch.s[i] * e;
  }
  *sigma = s;
  return sat(ch.input_trim - feedback - ch.gain * std::tanh(s / ch.phi), ch.input_limit);
}

void SmcAutopilot::step(double, const double* x, double* u) {
  const Channel& steer = channels_[0];
  const Channel& dive = channels_[1];
  if (steer.input >= 0) u[steer.input] = command(steer, x, psi_ref_, &sigma_[0]);
  if (dive.input >= 0) u[dive.input] = command(dive, x, z_ref_, &sigma_[1]);
  if (config_.propeller >= 0) {
    speed_loop_step(config_.speed, config_.anti_windup, u_ref_ - x[config_.surge], config_.period, n_, u_int_);
    u[config_.propeller] = n_;
  }
  ++steps_;
}

}  // namespace qsscontrol::baselines
