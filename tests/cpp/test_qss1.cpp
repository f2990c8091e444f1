// QSS1 against closed forms, and the registration table of the QSS methods.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "plants/basic.hpp"
#include "qss/methods.hpp"
#include "qss/qss1.hpp"
#include "simulation.hpp"

using namespace qsscontrol;

namespace {

SimulationOptions qss1_options(int n, double t_end, double dq, std::vector<double> samples = {}) {
  SimulationOptions options;
  options.method = "qss1";
  options.t_end = t_end;
  options.qss.dq_rel = Vector::Constant(n, 0.0);  // absolute quanta: the closed forms below
  options.qss.dq_min = Vector::Constant(n, dq);
  options.sample_times = std::move(samples);
  return options;
}

std::shared_ptr<LinearPlant> decay(double a) { return std::make_shared<LinearPlant>(Matrix::Constant(1, 1, -a), Matrix(1, 0)); }

}  // namespace

TEST(QssMethods, TheTableNamesBothMethodsAndRefusesAnUnknownOne) {
  EXPECT_EQ(qss_method_names(), (std::vector<std::string>{"qss1", "qss2"}));
  ASSERT_NE(find_qss_method("qss2"), nullptr);
  EXPECT_TRUE(find_qss_method("qss2")->input_ramps);
  EXPECT_FALSE(find_qss_method("qss1")->input_ramps);
  Executor executor;
  QssOptions options;
  options.dq_rel = Vector::Zero(1);
  options.dq_min = Vector::Constant(1, 1e-3);
  for (const char* name : {"qss1", "qss2"})
    EXPECT_STREQ(make_integrator(name, decay(1.0), executor, Vector::Ones(1), Vector(), options)->method(), name);
  try {
    make_integrator("rk4", decay(1.0), executor, Vector::Ones(1), Vector(), options);
    FAIL() << "an unknown method was accepted";
  } catch (const std::invalid_argument& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("'rk4'"), std::string::npos) << what;
    EXPECT_NE(what.find("qss1, qss2"), std::string::npos) << what;
  }
}

TEST(Qss1, DecayStepsDownOneQuantumPerEventAtTheClosedFormTimes) {
  // x' = -x from 1 with quantum dq: q_k = 1 - k dq, and x falls from q_k at the slope -q_k, so
  // event k + 1 follows event k after dq / q_k. A second-order method or a wrong next-event
  // time gives other times.
  const double dq = 1e-2;
  SimulationOptions options = qss1_options(1, 3.0, dq);
  options.qss.log_events = true;
  Simulation sim(decay(1.0), Vector::Ones(1), Vector(), options);
  sim.run();
  const auto& log = sim.qss().event_log();
  ASSERT_GT(log.size(), 90u);
  double t = 0.0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    t += dq / (1.0 - static_cast<double>(k) * dq);
    ASSERT_NEAR(log[k].time, t, 1e-12 * (1.0 + t)) << "event " << k;
  }
  const double q = sim.qss().quantised(0, 3.0);
  EXPECT_NEAR(q, 1.0 - static_cast<double>(log.size()) * dq, 1e-12);
  EXPECT_EQ(sim.qss().state_derivative(0, 3.0), -q);  // x' = f(q), constant between events
}

TEST(Qss1, DecayErrorIsBoundedByTheQuantumAndEventsScaleAsOneOverTheQuantum) {
  // Kofman's bound for a stable scalar linear system: |x - exp(-a t) x0| <= dq at all t.
  const double a = 2.0;
  std::vector<double> samples;
  for (int k = 0; k <= 400; ++k) samples.push_back(0.01 * k);
  std::vector<double> events;
  for (double dq : {4e-3, 2e-3, 1e-3, 5e-4}) {
    Simulation sim(decay(a), Vector::Ones(1), Vector(), qss1_options(1, 4.0, dq, samples));
    sim.run();
    double worst = 0.0;
    const auto& t = sim.sampler().times();
    const auto& x = sim.sampler().values();
    for (std::size_t s = 0; s < t.size(); ++s) worst = std::max(worst, std::abs(x[s] - std::exp(-a * t[s])));
    EXPECT_LE(worst, dq) << "dq " << dq;
    EXPECT_GE(worst, 0.3 * dq) << "dq " << dq;  // first order: the error is of the quantum's size
    events.push_back(static_cast<double>(sim.qss().events_per_state()[0]));
  }
  for (std::size_t k = 1; k < events.size(); ++k) {
    const double ratio = events[k] / events[k - 1];
    EXPECT_GT(ratio, 1.9) << k;
    EXPECT_LT(ratio, 2.1) << k;
  }
}

TEST(Qss1, ConstantInputRampsTheStateExactly) {
  // x' = u with u constant: x' never changes, so x is exact and the events are (t u) / dq.
  auto plant = std::make_shared<LinearPlant>(Matrix::Zero(1, 1), Matrix::Ones(1, 1));
  const double u = 0.5, dq = 1e-2;
  Simulation sim(plant, Vector::Constant(1, 0.25), Vector::Constant(1, u), qss1_options(1, 10.0, dq, {0.0, 3.3, 7.7, 10.0}));
  sim.run();
  const auto& t = sim.sampler().times();
  const auto& x = sim.sampler().values();
  ASSERT_EQ(t.size(), 4u);
  for (std::size_t s = 0; s < t.size(); ++s) EXPECT_NEAR(x[s], 0.25 + u * t[s], 1e-12);
  EXPECT_NEAR(static_cast<double>(sim.qss().events_per_state()[0]), u * 10.0 / dq, 1.0);
}

TEST(Qss1, APiecewiseConstantInputIsFollowedAndARampIsRefused) {
  auto plant = std::make_shared<LinearPlant>(Matrix::Zero(1, 1), Matrix::Ones(1, 1));
  Executor executor;
  QssOptions options;
  options.dq_rel = Vector::Zero(1);
  options.dq_min = Vector::Constant(1, 1e-2);
  Qss1 qss(plant, executor, Vector::Zero(1), Vector::Constant(1, 1.0), options);
  while (executor.step(2.0)) {
  }
  executor.set_now(2.0);
  const double value = -3.0, flat = 0.0;
  qss.set_inputs(2.0, {0}, &value, &flat);
  while (executor.step(3.0)) {
  }
  EXPECT_NEAR(qss.state(0, 3.0), 2.0 - 3.0, 1e-12);
  EXPECT_EQ(qss.input_events(), 1);
  const double ramp = 0.5;
  EXPECT_THROW(qss.set_inputs(3.0, {0}, &value, &ramp), std::invalid_argument);
}

TEST(Qss1, OscillatorFollowsCosineAndSine) {
  // x'' = -x: QSS1's error grows with time on an undamped system, but over one period it stays
  // a small multiple of the quantum, and halving the quantum halves it.
  Matrix A(2, 2);
  A << 0, 1, -1, 0;
  auto plant = std::make_shared<LinearPlant>(A, Matrix(2, 0));
  std::vector<double> samples;
  const double period = 2.0 * M_PI;
  for (int k = 0; k <= 100; ++k) samples.push_back(period * k / 100.0);
  std::vector<double> worst;
  for (double dq : {1e-3, 5e-4}) {
    Simulation sim(plant, Vector::Unit(2, 0), Vector(), qss1_options(2, period, dq, samples));
    sim.run();
    const auto& t = sim.sampler().times();
    const auto& x = sim.sampler().values();
    double w = 0.0;
    for (std::size_t s = 0; s < t.size(); ++s)
      w = std::max({w, std::abs(x[2 * s] - std::cos(t[s])), std::abs(x[2 * s + 1] + std::sin(t[s]))});
    EXPECT_LE(w, 10.0 * dq) << "dq " << dq;
    worst.push_back(w);
  }
  EXPECT_GT(worst[0] / worst[1], 1.5);
  EXPECT_LT(worst[0] / worst[1], 2.5);
}

TEST(Qss1, ResetStatesStartsAfreshAtTheGivenState) {
  Executor a, b;
  QssOptions options;
  options.dq_rel = Vector::Zero(1);
  options.dq_min = Vector::Constant(1, 1e-3);
  Qss1 first(decay(1.0), a, Vector::Ones(1), Vector(), options);
  while (a.step(0.5)) {
  }
  a.set_now(0.5);
  const double x = 0.7;
  first.reset_states(0.5, &x);
  while (a.step(1.5)) {
  }
  b.set_now(0.5);
  Qss1 second(decay(1.0), b, Vector::Constant(1, x), Vector(), options);
  while (b.step(1.5)) {
  }
  EXPECT_EQ(first.state(0, 1.5), second.state(0, 1.5));
}

TEST(Qss1, CorrectStatesRequantisesOnlyOutsideTheBandAndFollowsTheClosedForm) {
  // x' = -x: inside the band the quantised value stays, so x' = -q stays and the state ramps
  // from the corrected value; outside, q jumps to it and the decay goes on from there.
  Executor a;
  QssOptions options;
  options.dq_rel = Vector::Zero(1);
  options.dq_min = Vector::Constant(1, 1e-3);
  Qss1 model(decay(1.0), a, Vector::Ones(1), Vector(), options);
  while (a.step(0.5)) {
  }
  a.set_now(0.5);
  const double q = model.quantised(0, 0.5);
  const double inside = q + 0.4e-3;
  EXPECT_EQ(model.correct_states(0.5, &inside), 0);
  EXPECT_EQ(model.quantised(0, 0.5), q);
  EXPECT_EQ(model.state_derivative(0, 0.5), -q);
  // The next event: where inside - q t reaches q - 1e-3 (the band's lower edge).
  EXPECT_NEAR(a.next_time() - 0.5, (inside - (q - 1e-3)) / q, 1e-12);
  const double outside = 0.7;
  EXPECT_EQ(model.correct_states(0.5, &outside), 1);
  EXPECT_EQ(model.quantised(0, 0.5), outside);
  while (a.step(1.5)) {
  }
  // QSS1 of x' = -x keeps |x - exact| within dQ (the bound of the scalar decay).
  EXPECT_NEAR(model.state(0, 1.5), outside * std::exp(-1.0), 1e-3);
}
