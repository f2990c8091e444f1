// The gains of a control law, declared once per law next to its configuration: each entry is the
// gain's name (the key of a [controller.<kind>] table), where it lives in the law's config, the
// rule its value must keep, its default (if the law has one) and a line of documentation. The
// names, the checks, the defaults, the reading and writing of a config and the reference text all
// come from this one table, so that a gain is spelled once.
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace qsscontrol::baselines {

using Gains = std::map<std::string, double>;

// What a gain may be: any finite value, >= 0, > 0, +-1, 0 or 1 (a switch), > 0 or +inf.
enum class GainRule { Any, NonNegative, Positive, Sign, Switch, PositiveOrInf };

// The rule as the messages and the reference state it: ">= 0 and finite", "1 or -1", ...
inline const char* gain_rule_text(GainRule rule) {
  switch (rule) {
    case GainRule::Any: return "finite";
    case GainRule::NonNegative: return ">= 0 and finite";
    case GainRule::Positive: return "> 0 and finite";
    case GainRule::Sign: return "1 or -1";
    case GainRule::Switch: return "0 or 1";
    case GainRule::PositiveOrInf: return "> 0 (inf: off)";
  }
  return "";
}

// Its short name for tables.
inline const char* gain_rule_name(GainRule rule) {
  switch (rule) {
    case GainRule::Any: return "any";
    case GainRule::NonNegative: return "nonnegative";
    case GainRule::Positive: return "positive";
    case GainRule::Sign: return "sign";
    case GainRule::Switch: return "switch";
    case GainRule::PositiveOrInf: return "positive_or_inf";
  }
  return "";
}

inline bool gain_keeps_rule(GainRule rule, double v) {
  if (std::isnan(v)) return false;
  switch (rule) {
    case GainRule::Any: return std::isfinite(v);
    case GainRule::NonNegative: return std::isfinite(v) && v >= 0.0;
    case GainRule::Positive: return std::isfinite(v) && v > 0.0;
    case GainRule::Sign: return v == 1.0 || v == -1.0;
    case GainRule::Switch: return v == 0.0 || v == 1.0;
    case GainRule::PositiveOrInf: return v > 0.0;
  }
  return false;
}

// Throws std::invalid_argument "<key> must be <rule text>, got <value>" (NaN: "must be a number").
inline void check_gain(GainRule rule, double value, const std::string& key) {
  if (gain_keeps_rule(rule, value)) return;
  std::ostringstream msg;
  msg << key << " must be " << (std::isnan(value) ? "a number" : gain_rule_text(rule)) << ", got " << value;
  throw std::invalid_argument(msg.str());
}

// One row of a law's table without its config type: what a registry, a binding or a reference
// page needs.
struct GainRow {
  std::string name;
  GainRule rule = GainRule::Any;
  bool has_default = false;
  double default_value = std::numeric_limits<double>::quiet_NaN();
  std::string doc;
};

// One entry of a law's table: the row plus the accessors of the value in Config.
template <class Config>
struct GainField {
  GainRow row;
  std::function<double(const Config&)> get;
  std::function<void(Config&, double)> set;
};

template <class Config>
using GainTable = std::vector<GainField<Config>>;

// Entry builders. A gain without a law-level default takes it from the vehicle's tuned set
// (PlantDescriptor::baseline_gains) or from the scenario.
inline constexpr double kNoDefault = std::numeric_limits<double>::quiet_NaN();

template <class Config>
GainField<Config> gain(const char* name, double Config::*member, GainRule rule, double default_value,
                       const char* doc) {
  return {{name, rule, !std::isnan(default_value), default_value, doc},
          [member](const Config& c) { return c.*member; },
          [member](Config& c, double v) { c.*member = v; }};
}

// A switch held as a bool: 1 is true, 0 false.
template <class Config>
GainField<Config> gain(const char* name, bool Config::*member, GainRule rule, double default_value, const char* doc) {
  return {{name, rule, !std::isnan(default_value), default_value, doc},
          [member](const Config& c) { return c.*member ? 1.0 : 0.0; },
          [member](Config& c, double v) { c.*member = v != 0.0; }};
}

// A member of a member (the speed loop's "speed.kp").
template <class Config, class Part, class Value>
GainField<Config> gain(const char* name, Part Config::*part, Value Part::*member, GainRule rule, double default_value,
                       const char* doc) {
  GainField<Part> inner = gain(name, member, rule, default_value, doc);
  return {inner.row, [part, get = inner.get](const Config& c) { return get(c.*part); },
          [part, set = inner.set](Config& c, double v) { set(c.*part, v); }};
}

template <class Config>
std::vector<GainRow> gain_rows(const GainTable<Config>& table) {
  std::vector<GainRow> rows;
  for (const auto& f : table) rows.push_back(f.row);
  return rows;
}

// Writes every gain of the table from `gains` into the config (each must be present).
template <class Config>
void apply_gains(const GainTable<Config>& table, const Gains& gains, Config& config) {
  for (const auto& f : table) f.set(config, gains.at(f.row.name));
}

// The table's gains as the config holds them.
template <class Config>
Gains read_gains(const GainTable<Config>& table, const Config& config) {
  Gains out;
  for (const auto& f : table) out[f.row.name] = f.get(config);
  return out;
}

// Checks every gain of the config against its rule; a message names `prefix` + the gain.
template <class Config>
void check_gains(const GainTable<Config>& table, const Config& config, const std::string& prefix = "") {
  for (const auto& f : table) check_gain(f.row.rule, f.get(config), prefix + f.row.name);
}

}  // namespace qsscontrol::baselines
