#include "scenario_validation.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "controllers/controller_registry.hpp"
#include "estimation/estimated_loop.hpp"
#include "qss/methods.hpp"
#include "simulation.hpp"

namespace qsscontrol {

ScenarioValueError::ScenarioValueError(std::string key_path, std::string problem)
    : std::invalid_argument("scenario: " + (key_path.empty() ? problem : key_path + ": " + problem)),
      key_path_(std::move(key_path)),
      problem_(std::move(problem)) {}

namespace {

// %.6g, as the messages of the Python layer always wrote numbers.
std::string fmt(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

// 1e13 rather than 1e+13 or 10000000000000: large numbers as a person writes them.
std::string sci(double value, int digits = 3) {
  if (!std::isfinite(value)) return fmt(value);
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*e", digits - 1, value);
  std::string text(buffer);
  const auto e = text.find('e');
  std::string mantissa = text.substr(0, e);
  const int exponent = std::stoi(text.substr(e + 1));
  if (mantissa.find('.') != std::string::npos) {
    mantissa.erase(mantissa.find_last_not_of('0') + 1);
    if (mantissa.back() == '.') mantissa.pop_back();
  }
  return mantissa + "e" + std::to_string(exponent);
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out;
}

// Ratcliff/Obershelp similarity, as Python's difflib.SequenceMatcher.ratio() computes it: the
// longest common block, then the same on either side of it.
std::size_t matching_characters(const std::string& a, const std::string& b) {
  std::size_t best = 0, at_a = 0, at_b = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) {
      std::size_t k = 0;
      while (i + k < a.size() && j + k < b.size() && a[i + k] == b[j + k]) ++k;
      if (k > best) std::tie(best, at_a, at_b) = std::make_tuple(k, i, j);
    }
  if (best == 0) return 0;
  return best + matching_characters(a.substr(0, at_a), b.substr(0, at_b)) +
         matching_characters(a.substr(at_a + best), b.substr(at_b + best));
}

std::string unknown(const std::string& what, const std::string& name, const std::vector<std::string>& known) {
  return "unknown " + what + " '" + name + "'" + suggest_name(name, known);
}

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

class Checker {
 public:
  Checker(const Scenario& s, const PlantDescriptor& d, std::size_t memory_budget)
      : s_(s), d_(d), memory_budget_(memory_budget), states_(d.state_names()), inputs_(d.input_names()) {}

  void run() {
    scalars();
    state_values();
    // The objectives before the inputs: an input's preset left out of a file is the trim at the
    // references, so a reference out of range is the problem to name, not the preset it implies.
    objectives();
    input_values();
    penalty();
    controller();
    events();
    guidance();
  }

 private:
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw ScenarioValueError(key, problem);
  }
  void finite(const std::string& key, double value) const {
    if (!std::isfinite(value)) fail(key, "expected a finite number, got " + fmt(value));
  }
  void positive(const std::string& key, double value, const std::string& what) const {
    finite(key, value);
    if (!(value > 0.0)) fail(key, "the " + what + " must be > 0, got " + fmt(value));
  }
  // Why `value` is no reference for state i (its descriptor range), or "".
  std::string reference_problem(int i, double value) const {
    if (!std::isfinite(value)) return "the reference must be finite, got " + fmt(value);
    const ReferenceRange* range = d_.reference_range(i);
    if (range && !(value >= range->lower && value <= range->upper))
      return fmt(value) + " is outside the model's range: expected " + range->reason;
    return "";
  }
  int state_index(const std::string& name) const {
    return static_cast<int>(std::find(states_.begin(), states_.end(), name) - states_.begin());
  }
  int input_index(const std::string& name) const {
    return static_cast<int>(std::find(inputs_.begin(), inputs_.end(), name) - inputs_.begin());
  }
  void sized(const std::string& key, Eigen::Index size, int n, const char* per) const {
    if (size != n)
      fail(key, "needs " + std::to_string(n) + " values (one per " + per + "), got " + std::to_string(size));
  }

  void method() const {
    const QssMethod* method = find_qss_method(s_.method);
    if (!method)
      fail("quantum.method", "unknown QSS method '" + s_.method + "'; the known methods are " + qss_method_list());
    if (s_.controller.kind == "odc") {
      const std::string problem = odc_method_problem(s_.method);
      if (!problem.empty()) fail("quantum.method", problem);
    }
  }

  void scalars() const {
    positive("t_end", s_.t_end, "run length");
    if (s_.t_end > ScenarioLimits::kLongestRun)
      fail("t_end", "t_end = " + sci(s_.t_end, 12) + " s; at most " + sci(ScenarioLimits::kLongestRun) + " s");
    positive("sample_period", s_.sample_period, "sample period");
    if (s_.sample_period > s_.t_end)
      fail("sample_period", fmt(s_.sample_period) + " s is longer than the run (t_end = " + fmt(s_.t_end) + " s)");
    const double samples = s_.t_end / s_.sample_period;
    if (samples > ScenarioLimits::kMostSamples)
      fail("sample_period", "t_end / sample_period = " + sci(samples) + " samples; at most " +
                                sci(ScenarioLimits::kMostSamples) + " (choose a longer sample_period)");
    memory();
    finite("quantum.dq_rel", s_.dq_rel);
    if (s_.dq_rel < 0) fail("quantum.dq_rel", "the relative quantum must be >= 0, got " + fmt(s_.dq_rel));
    method();
    const Horizon& h = s_.horizon;
    // [horizon] before [controller], as in the file.
    if (const auto problem = horizon_problem(h)) fail(problem->key, problem->problem);
    if (!(s_.series_terms == 0 || (s_.series_terms >= 1 && s_.series_terms <= ScenarioLimits::kMostSeriesTerms)))
      fail("controller.series_terms", "expected 0 (the exact Gamma) or 1..200 terms of the paper's series, got " +
                                          std::to_string(s_.series_terms));
    if (s_.series_terms > 0 && h.policy == Horizon::Policy::Adaptive)
      fail("controller.series_terms",
           "the adaptive horizon needs the exact Gamma: set series_terms = 0 or choose another horizon.policy");
    finite("controller.guard_lookahead", s_.guard_lookahead);
    if (!ControllerConfig::valid_guard_lookahead(s_.guard_lookahead))
      fail("controller.guard_lookahead", "expected 1 to 1e6 (multiples of each input's horizon), got " +
                                             fmt(s_.guard_lookahead));
    finite("controller.boundary_layer", s_.boundary_layer);
    if (!(s_.boundary_layer >= 0 && s_.boundary_layer <= ControllerConfig::kWidestBoundaryLayer))
      fail("controller.boundary_layer", "expected 0 (bang-bang) to " + fmt(ControllerConfig::kWidestBoundaryLayer) +
                                            " (in units of tau^2 P_ii), got " + fmt(s_.boundary_layer));
  }

  // The samples of the run against the memory budget (the figures ScenarioRun reserves).
  void memory() const {
    const std::size_t budget = resolve_memory_budget(memory_budget_);
    const std::size_t samples = scenario_sample_count(s_.t_end, s_.sample_period);
    const std::size_t bytes = scenario_sample_bytes(s_);
    const double need = static_cast<double>(samples) * static_cast<double>(bytes);
    if (need > static_cast<double>(budget)) {
      std::ostringstream msg;
      msg << "scenario: sample_period: t_end / sample_period gives " << samples << " samples of " << bytes
          << " bytes, " << format_bytes(need) << ", more than the memory budget of "
          << format_bytes(static_cast<double>(budget)) << " ("
          << (memory_budget_ ? std::string("memory_budget") : memory_budget_origin())
          << "); choose a longer sample_period or a shorter t_end, or raise memory_budget";
      throw MemoryBudgetError(msg.str());
    }
  }

  void state_values() const {
    const int n = d_.n_states();
    sized("x0", s_.x0.size(), n, "state");
    sized("dq_min", s_.dq_min.size(), n, "state");
    for (int i = 0; i < n; ++i) {
      const std::string key = "states." + states_[i];
      finite(key + ".initial", s_.x0[i]);
      finite(key + ".dq_min", s_.dq_min[i]);
      if (!(s_.dq_min[i] > 0)) fail(key + ".dq_min", "the quantum must be > 0, got " + fmt(s_.dq_min[i]));
    }
    const int surge = d_.roles.surge;
    if (surge >= 0 && !(s_.x0[surge] >= ScenarioLimits::kMinSurgeSpeed))
      fail("states." + states_[surge] + ".initial",
           "the vehicle must start moving forward (" + states_[surge] + " >= " + fmt(ScenarioLimits::kMinSurgeSpeed) +
               " m/s; the thrust model is singular at " + states_[surge] + " = 0), got " + fmt(s_.x0[surge]));
    // The other ranges hold for the start too (a depth below the surface, a pitch short of
    // the Euler angles' singularity); the surge range is what the propeller sustains, which a
    // start need not be.
    for (const auto& range : d_.reference_ranges) {
      if (range.state == surge) continue;
      const std::string problem = reference_problem(range.state, s_.x0[range.state]);
      if (!problem.empty()) fail("states." + states_[range.state] + ".initial", problem);
    }
  }

  void input_values() const {
    const int m = d_.n_inputs();
    sized("u0", s_.u0.size(), m, "input");
    sized("lower", s_.lower.size(), m, "input");
    sized("upper", s_.upper.size(), m, "input");
    sized("rate_limit", s_.rate_limit.size(), m, "input");
    sized("u_f", s_.u_f.size(), m, "input");
    for (int i = 0; i < m; ++i) {
      const std::string key = "inputs." + inputs_[i];
      const double u0 = s_.u0[i], lower = s_.lower[i], upper = s_.upper[i], u_f = s_.u_f[i];
      finite(key + ".initial", u0);
      finite(key + ".lower", lower);
      finite(key + ".upper", upper);
      finite(key + ".rate_limit", s_.rate_limit[i]);
      finite(key + ".u_f", u_f);
      if (!(s_.rate_limit[i] > 0)) fail(key + ".rate_limit", "the rate limit must be > 0, got " + fmt(s_.rate_limit[i]));
      if (!(lower < upper))
        fail(key + ".lower", "the lower limit " + fmt(lower) + " must lie below the upper limit " + fmt(upper));
      const InputInfo& info = d_.inputs[i];
      const std::string model = "[" + fmt(info.model_lower) + ", " + fmt(info.model_upper) + "]";
      if (lower < info.model_lower)
        fail(key + ".lower", fmt(lower) + " is outside the model's range " + model + " (the model clips there)");
      if (upper > info.model_upper)
        fail(key + ".upper", fmt(upper) + " is outside the model's range " + model + " (the model clips there)");
      const std::string limits = "[" + fmt(lower) + ", " + fmt(upper) + "]";
      if (!(lower <= u0 && u0 <= upper)) fail(key + ".initial", fmt(u0) + " lies outside its limits " + limits);
      if (!(lower <= u_f && u_f <= upper))
        fail(key + ".u_f", "the preset level " + fmt(u_f) + " lies outside its limits " + limits);
    }
  }

  void penalty() const {
    const int m = d_.n_inputs();
    const Matrix& P = s_.P;
    const std::string full = "controller.P";
    if (P.rows() != m || P.cols() != m)
      fail(full, "P must be " + std::to_string(m) + "x" + std::to_string(m) + ", got " + std::to_string(P.rows()) +
                     "x" + std::to_string(P.cols()));
    if (!P.allFinite()) fail(full, "P has non-finite entries");
    // Symmetric to rounding (as numpy.allclose with rtol 1e-12, atol 0).
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j)
        if (std::abs(P(i, j) - P(j, i)) > 1e-12 * std::abs(P(j, i))) fail(full, "P must be symmetric");
    bool diagonal = true;
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j)
        if (i != j && P(i, j) != 0.0) diagonal = false;
    if (diagonal) {
      for (int i = 0; i < m; ++i)
        if (!(P(i, i) > 0))
          fail("inputs." + inputs_[i] + ".P",
               "P must be positive definite: its entry must be > 0, got " + fmt(P(i, i)));
    } else if (Eigen::LLT<Matrix>(P).info() != Eigen::Success) {
      fail(full, "P must be positive definite");
    }
  }

  void objectives() const {
    if (s_.objectives.empty()) fail("objectives", "no objectives: expected at least one [[objectives]] table");
    std::map<std::string, std::size_t> seen;
    std::map<std::string, std::string> owner;
    for (std::size_t k = 0; k < s_.objectives.size(); ++k) {
      const ObjectiveSpec& o = s_.objectives[k];
      const std::string key = "objectives[" + std::to_string(k) + "]";
      if (o.name.empty()) fail(key + ".name", "expected a non-empty name");
      if (seen.count(o.name))
        fail(key + ".name", "two objectives named '" + o.name + "' (objectives[" + std::to_string(seen[o.name]) +
                                "] too)");
      seen[o.name] = k;
      if (o.states.empty()) fail(key + ".states", "objective '" + o.name + "' has no states");
      for (const auto& state : o.states)
        if (!contains(states_, state)) fail(key + ".states", unknown("state", state, states_));
      if (std::set<std::string>(o.states.begin(), o.states.end()).size() != o.states.size())
        fail(key + ".states", "a state appears twice");
      for (const auto& [field, size] : {std::pair<const char*, std::size_t>{"weights", o.weights.size()},
                                        {"references", o.references.size()}})
        if (size != o.states.size())
          fail(key + "." + field, "expected " + std::to_string(o.states.size()) +
                                      " values (one per state in states), got " + std::to_string(size));
      for (double w : o.weights) positive(key + ".weights", w, "weight");
      for (std::size_t i = 0; i < o.states.size(); ++i) {
        const std::string problem = reference_problem(state_index(o.states[i]), o.references[i]);
        if (!problem.empty()) fail(key + ".references", o.states[i] + ": " + problem);
      }
      if (o.actuators.empty()) fail(key + ".actuators", "objective '" + o.name + "' has no actuator");
      for (const auto& name : o.actuators) {
        if (!contains(inputs_, name)) fail(key + ".actuators", unknown("input", name, inputs_));
        if (owner.count(name))
          fail(key + ".actuators", "actuator sets overlap: " + name + " is in the sets of '" + owner[name] +
                                       "' and '" + o.name + "' (eq. 19)");
        owner[name] = o.name;
      }
    }
  }

  // [controller] kind and its [controller.<kind>] gains. The gain rules are the registry's
  // (resolve_gains, and the kind's own check of the law's configuration); their messages
  // start with the key ("controller.pid.pitch_kp must be >= 0 ..."), which becomes the key path.
  void controller() const {
    const ControllerChoice& c = s_.controller;
    const std::vector<std::string> kinds = baselines::controller_kinds();
    if (!contains(kinds, c.kind)) fail("controller.kind", unknown("controller", c.kind, kinds));
    const baselines::ControllerKind kind = baselines::controller_kind(c.kind);
    if (kind.needs_python && kind.gains.empty()) {
      // Its table is Python's (e.g. qsscontrol.mpc.MpcConfig, checked there).
      if (!c.gains.empty()) fail("controller." + c.kind, kind.no_gains);
      return;
    }
    try {
      const baselines::Gains resolved = baselines::resolve_gains(c.kind, c.gains, s_.plant);
      if (!kind.check) return;
      // The law's configuration as the run builds it, for the plant's structure and the law's
      // own rules; the propeller's start and preset as the scenario gives them.
      const int thrust = d_.roles.thrust;
      const bool sized = s_.u0.size() == d_.n_inputs() && s_.u_f.size() == d_.n_inputs() &&
                         s_.rate_limit.size() == d_.n_inputs();
      if (!sized) return;  // completed later (complete_scenario), sizes named by input_values()
      const double initial = thrust >= 0 ? s_.u0[thrust] : 0.0;
      const double preset = thrust >= 0 ? s_.u_f[thrust] : initial;
      kind.check(resolved, d_, s_.rate_limit, initial, preset);
    } catch (const ScenarioValueError&) {
      throw;
    } catch (const std::invalid_argument& error) {
      registry_error(error.what());
    }
  }

  // "controller.pid.x: problem" or "controller.pid.x must be ..." as key path and problem.
  [[noreturn]] void registry_error(const std::string& message) const {
    const std::size_t end = message.find_first_of(": ");
    if (end == std::string::npos || message.compare(0, 11, "controller.") != 0) fail("controller", message);
    std::size_t rest = end;
    while (rest < message.size() && (message[rest] == ':' || message[rest] == ' ')) ++rest;
    fail(message.substr(0, end), message.substr(rest));
  }

  void event_time(const std::string& key, double time) const {
    finite(key + ".time", time);
    if (!(time >= 0 && time <= s_.t_end))
      fail(key + ".time", fmt(time) + " s lies outside the run [0, " + fmt(s_.t_end) + "] s");
  }

  const ObjectiveSpec& objective_named(const std::string& key, const std::string& name) const {
    std::vector<std::string> names;
    for (const auto& o : s_.objectives) {
      if (o.name == name) return o;
      names.push_back(o.name);
    }
    fail(key, unknown("objective", name, names));
  }

  void events() const {
    for (std::size_t k = 0; k < s_.reference_changes.size(); ++k) {
      const ReferenceChange& e = s_.reference_changes[k];
      const std::string key = "reference_changes[" + std::to_string(k) + "]";
      event_time(key, e.time);
      const ObjectiveSpec& o = objective_named(key + ".objective", e.objective);
      if (!contains(o.states, e.state))
        fail(key + ".state", "objective '" + o.name + "' has no term in '" + e.state + "'" +
                                 suggest_name(e.state, contains(states_, e.state) ? o.states : states_));
      const std::string problem = reference_problem(state_index(e.state), e.value);
      if (!problem.empty()) fail(key + ".value", problem);
    }
    for (std::size_t k = 0; k < s_.faults.size(); ++k) {
      const InputFault& f = s_.faults[k];
      const std::string key = "faults[" + std::to_string(k) + "]";
      event_time(key, f.time);
      if (!contains(inputs_, f.input)) fail(key + ".input", unknown("input", f.input, inputs_));
      finite(key + ".value", f.value);
      const int i = input_index(f.input);
      if (!(s_.lower[i] <= f.value && f.value <= s_.upper[i]))
        fail(key + ".value", fmt(f.value) + " lies outside the limits of " + f.input + " [" + fmt(s_.lower[i]) +
                                 ", " + fmt(s_.upper[i]) + "]");
    }
    for (std::size_t k = 0; k < s_.reallocations.size(); ++k) {
      const Reallocation& r = s_.reallocations[k];
      const std::string key = "reallocations[" + std::to_string(k) + "]";
      event_time(key, r.time);
      objective_named(key + ".objective", r.objective);
      if (r.actuators.empty()) fail(key + ".actuators", "objective '" + r.objective + "' would have no actuator");
      for (const auto& name : r.actuators)
        if (!contains(inputs_, name)) fail(key + ".actuators", unknown("input", name, inputs_));
    }
    replay_allocations();
  }

  // Applies faults and reallocations in the order ScenarioRun runs them (time order; at equal
  // times the faults first, as it schedules them first) and checks every allocation on the way.
  void replay_allocations() const {
    std::map<std::string, std::vector<std::string>> sets;
    for (const auto& o : s_.objectives) sets[o.name] = o.actuators;
    std::set<std::string> failed;
    std::vector<std::tuple<double, int, std::size_t>> timeline;
    for (std::size_t k = 0; k < s_.faults.size(); ++k) timeline.emplace_back(s_.faults[k].time, 0, k);
    for (std::size_t k = 0; k < s_.reallocations.size(); ++k) timeline.emplace_back(s_.reallocations[k].time, 1, k);
    std::sort(timeline.begin(), timeline.end());
    for (const auto& [time, kind, k] : timeline) {
      if (kind == 0) {
        const std::string& input = s_.faults[k].input;
        failed.insert(input);
        for (auto& [name, acts] : sets) acts.erase(std::remove(acts.begin(), acts.end(), input), acts.end());
        continue;
      }
      const Reallocation& r = s_.reallocations[k];
      const std::string key = "reallocations[" + std::to_string(k) + "].actuators";
      for (const auto& name : r.actuators) {
        if (failed.count(name)) fail(key, name + " has failed by t = " + fmt(time) + " s and cannot be allocated");
        for (const auto& [other, acts] : sets)
          if (other != r.objective && contains(acts, name))
            fail(key, "actuator sets overlap: " + name + " still serves '" + other + "' at t = " + fmt(time) +
                          " s (eq. 19)");
      }
      sets[r.objective] = r.actuators;
    }
  }

  void guidance() const {
    const GuidanceConfig& g = s_.guidance;
    if (g.waypoints.empty()) return;
    positive("guidance.acceptance_radius", g.acceptance_radius, "acceptance radius");
    positive("guidance.lookahead", g.lookahead, "lookahead");
    positive("guidance.period", g.period, "period");
    finite("guidance.crab_gain", g.crab_gain);
    if (g.crab_gain < 0) fail("guidance.crab_gain", "the ALOS adaptation gain must be >= 0, got " + fmt(g.crab_gain));
    if (g.period < ScenarioLimits::kShortestGuidancePeriod)
      fail("guidance.period", fmt(g.period) + " s is shorter than " + fmt(ScenarioLimits::kShortestGuidancePeriod) +
                                  " s: every guidance update is a control calculation, and references that move "
                                  "faster than the controller acts (tens of Hz) only cost time");
    const PlantRoles& roles = d_.roles;
    if (roles.surge < 0 || roles.heading < 0 || roles.depth < 0 || roles.north < 0 || roles.east < 0)
      fail("waypoints", "the plant " + d_.model + " has no surge, heading, position and depth states to guide");
    std::set<int> terms;
    for (const auto& o : s_.objectives)
      for (const auto& state : o.states) terms.insert(state_index(state));
    std::vector<std::string> missing;
    for (int role : {roles.surge, roles.heading, roles.depth})
      if (!terms.count(role)) missing.push_back(states_[role]);
    if (!missing.empty())
      fail("waypoints", "guidance sets the references of terms in " + states_[roles.surge] + ", " +
                            states_[roles.heading] + " and " + states_[roles.depth] + "; no objective has a term in " +
                            joined(missing));
    for (std::size_t k = 0; k < g.waypoints.size(); ++k) {
      const Waypoint& w = g.waypoints[k];
      const std::string key = "waypoints[" + std::to_string(k) + "]";
      finite(key + ".x", w.x);
      finite(key + ".y", w.y);
      finite(key + ".z", w.z);
      finite(key + ".speed", w.speed);
      std::string problem = reference_problem(roles.depth, w.z);
      if (!problem.empty()) fail(key + ".z", problem);
      problem = reference_problem(roles.surge, w.speed);
      if (problem.empty() && !(w.speed > 0)) problem = "the speed must be > 0, got " + fmt(w.speed);
      if (!problem.empty()) fail(key + ".speed", problem);
    }
  }

  const Scenario& s_;
  const PlantDescriptor& d_;
  std::size_t memory_budget_;
  std::vector<std::string> states_, inputs_;
};

}  // namespace

std::string suggest_name(const std::string& name, const std::vector<std::string>& known) {
  // The best match with a ratio >= 0.6 (difflib.get_close_matches' default cutoff).
  double best = 0.6;
  const std::string* close = nullptr;
  for (const auto& candidate : known) {
    const double total = static_cast<double>(name.size() + candidate.size());
    const double ratio = total > 0 ? 2.0 * static_cast<double>(matching_characters(candidate, name)) / total : 1.0;
    // Ties go to the larger name, as get_close_matches' nlargest over (ratio, name) does.
    if (ratio >= best && (!close || ratio > best || candidate > *close)) {
      best = ratio;
      close = &candidate;
    }
  }
  if (close) return " (did you mean '" + *close + "'?)";
  return "; expected one of: " + joined(known);
}

void validate_plant_config(const PlantConfig& config, const PlantModel& model) {
  if (!model.variants.empty() && !config.variant.empty() && !contains(model.variants, config.variant))
    throw ScenarioValueError("plant.variant", unknown("plant variant", config.variant, model.variants));
  if (model.variants.empty() && !config.variant.empty())
    throw ScenarioValueError("plant.variant", "the model " + model.name + " has no variants");
  std::vector<std::string> names;
  for (const auto& parameter : model.parameters) names.push_back(parameter.name);
  for (const auto& [name, value] : config.parameters) {
    if (!contains(names, name))
      throw ScenarioValueError("plant." + name, unknown("parameter of " + model.name, name,
                                                        names.empty() ? std::vector<std::string>{"(none)"} : names));
    if (!std::isfinite(value)) throw ScenarioValueError("plant." + name, "expected a finite number, got " + fmt(value));
  }
}

void validate_scenario(const Scenario& scenario, const PlantDescriptor& plant, std::size_t memory_budget) {
  Checker(scenario, plant, memory_budget).run();
  // The estimation tables: their components check themselves and name the key first in their
  // messages ("sensors.dvl.rate must be ..."); the key is split off here.
  try {
    estimation::validate_estimation(scenario.estimation, scenario.plant, plant);
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    const std::size_t end = message.find_first_of(" :[");
    std::size_t key_end = end;
    if (end != std::string::npos && message[end] == '[') key_end = message.find(']', end) + 1;
    const std::string key = message.substr(0, key_end);
    std::string problem = message.substr(std::min(key_end, message.size()));
    if (problem.rfind(":", 0) == 0) problem.erase(0, 1);
    if (!problem.empty() && problem[0] == ' ') problem.erase(0, 1);
    throw ScenarioValueError(key, problem);
  }
}

void validate_plant_config(const PlantConfig& config) {
  const auto names = plant_model_names();
  if (!contains(names, config.model)) throw ScenarioValueError("plant.model", unknown("plant model", config.model, names));
  validate_plant_config(config, plant_model(config.model));
}

void validate_scenario(const Scenario& scenario, std::size_t memory_budget) {
  validate_plant_config(scenario.plant);
  validate_scenario(scenario, describe_plant(scenario.plant), memory_budget);
}

}  // namespace qsscontrol
