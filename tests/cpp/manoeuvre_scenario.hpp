// The paper-like manoeuvre the baseline tests fly (compare.npsauv_manoeuvre in Python): straight
// and level at 1.5 m/s and 10 m on the plant's trim; references 30 m, 0.9 rad, 1.5 m/s from
// t = 0; the plant descriptor's limits, penalties and quanta.
#pragma once

#include <string>

#include "scenario.hpp"

namespace qsscontrol::test_scenarios {

inline Scenario manoeuvre_scenario(const std::string& model, double t_end) {
  Scenario s;
  s.plant.model = model;
  s.plant.variant.clear();
  s.x0 = Vector::Zero(12);
  s.x0[0] = 1.5;
  s.x0[8] = 10.0;
  s.objectives = {{"speed", {"u"}, {10.0}, {1.5}, {"n"}},
                  {"heading", {"psi"}, {2.0}, {0.9}, {"delta_r"}},
                  {"depth", {"z", "q"}, {1.0, 3.0}, {30.0, 0.0}, {"delta_s"}}};
  s.t_end = t_end;
  s.sample_period = 0.1;
  return s;
}

}  // namespace qsscontrol::test_scenarios
