// The paper's manoeuvre without Python: runs it, prints the statistics next to the paper's
// and, with --check, exits non-zero unless the outcome meets the acceptance criteria.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "plants/npsauv.hpp"
#include "scenario.hpp"

using namespace qsscontrol;

namespace {

struct Checks {
  int failed = 0;
  void expect(bool ok, const std::string& what) {
    std::printf("  [%s] %s\n", ok ? "ok" : "FAIL", what.c_str());
    if (!ok) ++failed;
  }
};

// The process's CPU time [s] (not the time it waits for a core).
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// One plain f per visited state, in the fastest of 20 passes (the least disturbed by the
// machine), {wall, CPU} seconds: the f-equivalents' unit. The same loop as the Python
// binding's vectorised Plant.derivatives (bench/bench_paper.py's baseline): each row's x and u
// checked, f through the Plant interface with its finiteness check, so that both benchmarks
// divide by the same f (a direct, devirtualised call without the checks is about 10 % faster).
std::pair<double, double> per_f_at(const ScenarioResult& run, double& sink) {
  const NpsAuv nps;
  const Plant& plant = nps;
  const std::size_t samples = run.t.size();
  std::vector<double> f(12);
  double wall = 1e9, cpu = 1e9;
  for (int block = 0; block < 20; ++block) {
    const double started = wall_seconds(), cpu_started = cpu_seconds();
    for (std::size_t s = 0; s < samples; ++s) {
      const double* x = &run.x[s * 12];
      const double* u = &run.u[s * 6];
      // The binding checks its arguments row by row as well.
      if (!std::all_of(x, x + 12, [](double v) { return std::isfinite(v); }) ||
          !std::all_of(u, u + 6, [](double v) { return std::isfinite(v); }))
        throw std::invalid_argument("a visited state is not finite");
      plant.derivatives(x, u, f.data());
      plant.check_finite_derivatives(f.data());
      sink += f[0];
    }
    cpu = std::min(cpu, (cpu_seconds() - cpu_started) / static_cast<double>(samples));
    wall = std::min(wall, (wall_seconds() - started) / static_cast<double>(samples));
  }
  return {wall, cpu};
}

// --cpu-runs N: one untimed run (pages in the code and data, as bench_paper.py's warm-up
// does), then N runs of run_scenario(paper_scenario()), each timed in CPU time from the
// scenario in to the result out; prints the median in ms. bench_paper.py alternates this
// with the same runs in its own process, so both builds are compared on the same work.
int cpu_runs(int runs) {
  const Scenario scenario = paper_scenario();
  run_scenario(scenario);
  std::vector<double> cpu;
  for (int r = 0; r < runs; ++r) {
    const double started = cpu_seconds();
    const ScenarioResult result = run_scenario(scenario);
    cpu.push_back(cpu_seconds() - started);
  }
  std::printf("%.4f\n", 1e3 * median(cpu));
  return 0;
}

std::pair<double, double> range(const std::vector<double>& v) {
  return {*std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end())};
}

// Real-time factor over repeated runs, and the cost of an event measured against the cost of
// one f evaluation at the states the run visited, both in this process. The figures are
// defined as bench_paper.py's are (its "paper" block measures the same run from Python): a
// warm-up run first; the core's own wall clock (ScenarioResult::wall_time, the event loop) and
// the CPU time of the whole run_scenario call (setup included), profiled as the preset is;
// the unprofiled run's real-time factor beside them for the cost of the clock reads.
int bench(int runs) {
  Scenario scenario = paper_scenario();
  std::vector<double> profiled, unprofiled, cpu_profiled, wall_profiled;
  scenario.profile = true;
  ScenarioResult last = run_scenario(scenario);  // warm-up
  for (int r = 0; r < runs; ++r) {
    scenario.profile = true;
    const double cpu_started = cpu_seconds();
    last = run_scenario(scenario);
    cpu_profiled.push_back(cpu_seconds() - cpu_started);
    profiled.push_back(last.t_end / last.wall_time);
    wall_profiled.push_back(last.wall_time);
    scenario.profile = false;
    const ScenarioResult plain = run_scenario(scenario);
    unprofiled.push_back(plain.t_end / plain.wall_time);
  }
  double sink = 0.0;
  const auto [per_f, per_f_cpu] = per_f_at(last, sink);
  // One control calculation (the controller's profile time per calculation, in the run): the
  // paper's 12-term series at the fixed-length horizon as before, the exact Gamma at the same
  // horizon, and the default adaptive horizon (exact Gamma up to the cap, the sign search),
  // each with the paper's slope rule and with the default one (the predicted gradient adds the
  // ladder rows at each input's tau; the series then also needs the ladder for the prediction).
  struct Variant {
    const char* what;
    Horizon::Policy policy;
    int series_terms;
    bool papers_rule;  // bang-bang with E at x_bar and no envelope guard, instead of the defaults
    bool guard;
    std::vector<double> per_calculation;
  };
  std::vector<Variant> variants = {
      {"series (12 terms), at_least 1.8 s, paper's rule", Horizon::Policy::AtLeast, 12, true, false, {}},
      {"exact, at_least 1.8 s, paper's rule", Horizon::Policy::AtLeast, 0, true, false, {}},
      {"exact, adaptive, paper's rule", Horizon::Policy::Adaptive, 0, true, false, {}},
      {"series (12 terms), at_least 1.8 s", Horizon::Policy::AtLeast, 12, false, true, {}},
      {"exact, at_least 1.8 s", Horizon::Policy::AtLeast, 0, false, true, {}},
      {"exact, adaptive, no envelope guard", Horizon::Policy::Adaptive, 0, false, false, {}},
      {"exact, adaptive (default)", Horizon::Policy::Adaptive, 0, false, true, {}}};
  for (int r = 0; r < runs; ++r)
    for (auto& v : variants) {
      Scenario s = paper_scenario();
      s.profile = true;
      s.horizon.policy = v.policy;
      s.series_terms = v.series_terms;
      if (v.papers_rule) {
        s.boundary_layer = 0.0;
        s.gradient = ControllerConfig::Gradient::Current;
      }
      s.envelope_guard = v.guard;
      const ScenarioResult result = run_scenario(s);
      v.per_calculation.push_back(result.control_fraction * result.wall_time /
                                  static_cast<double>(result.control_calculations));
    }
  const double events = static_cast<double>(last.integrator_events + last.input_events);
  const double integrator = static_cast<double>(last.integrator_events);
  const double wall = median(wall_profiled), cpu = median(cpu_profiled);
  std::printf("paper manoeuvre, %d runs (median, min..max); profiled unless said\n", runs);
  std::printf("  events: %.0f (%lld integrator, %lld input), %lld control calculations\n", events,
              static_cast<long long>(last.integrator_events), static_cast<long long>(last.input_events),
              static_cast<long long>(last.control_calculations));
  std::printf("  real-time factor, core wall clock     %8.0f  (%.0f..%.0f)\n", median(profiled), range(profiled).first,
              range(profiled).second);
  std::vector<double> rtf_cpu;
  for (double c : cpu_profiled) rtf_cpu.push_back(last.t_end / c);
  std::printf("  real-time factor, core CPU time       %8.0f  (%.0f..%.0f)\n", median(rtf_cpu), range(rtf_cpu).first,
              range(rtf_cpu).second);
  std::printf("  real-time factor, unprofiled, wall    %8.0f  (%.0f..%.0f)\n", median(unprofiled),
              range(unprofiled).first, range(unprofiled).second);
  std::printf("  CPU time per run                      %8.3f ms\n", 1e3 * cpu);
  std::printf("  plain f at the visited states         %.0f ns wall, %.0f ns CPU\n", 1e9 * per_f, 1e9 * per_f_cpu);
  // The time per integrator event in plain f evaluations.
  std::printf("  f-equivalents per integrator event    %8.1f\n", wall / integrator / per_f);
  std::printf("    the same in CPU time                %8.1f\n", cpu / integrator / per_f_cpu);
  std::printf("  f-equivalents per event               %8.1f\n", wall / events / per_f);
  std::printf("    the same in CPU time                %8.1f\n", cpu / events / per_f_cpu);
  std::printf("  split qss2/control/executor           %.0f/%.0f/%.0f %%\n", 100 * last.qss2_fraction,
              100 * last.control_fraction, 100 * last.executor_fraction);
  std::printf("one control calculation (median over the runs)\n");
  for (const auto& v : variants)
    std::printf("  %-50s %6.2f us\n", v.what, 1e6 * median(v.per_calculation));
  return sink == 12345.0 ? 1 : 0;  // keeps the timed loop from being optimised away
}

}  // namespace

int main(int argc, char** argv) {
  bool check = false;
  int bench_runs = 0;
  int repeat_runs = 1;
  int timed_runs = 0;
  for (int a = 1; a < argc; ++a) {
    if (std::strcmp(argv[a], "--check") == 0) {
      check = true;
    } else if (std::strcmp(argv[a], "--bench") == 0 && a + 1 < argc && std::atoi(argv[a + 1]) > 0) {
      bench_runs = std::atoi(argv[++a]);
    } else if (std::strcmp(argv[a], "--runs") == 0 && a + 1 < argc && std::atoi(argv[a + 1]) > 0) {
      repeat_runs = std::atoi(argv[++a]);  // for a profiler: the default run, repeated
    } else if (std::strcmp(argv[a], "--cpu-runs") == 0 && a + 1 < argc && std::atoi(argv[a + 1]) > 0) {
      timed_runs = std::atoi(argv[++a]);
    } else {
      std::fprintf(stderr, "usage: %s [--check] [--bench RUNS] [--runs N] [--cpu-runs N]\n", argv[0]);
      return 2;
    }
  }
  try {
    if (bench_runs > 0) return bench(bench_runs);
    if (timed_runs > 0) return cpu_runs(timed_runs);
    const Scenario scenario = paper_scenario();
    for (int r = 1; r < repeat_runs; ++r) run_scenario(scenario);
    const ScenarioResult r = run_scenario(scenario);
    const double rate = r.control_calculations / r.t_end;
    std::printf("NPS AUV II combined manoeuvre, %g s (ours | paper)\n", r.t_end);
    std::printf("  control calculations  %10lld | 15334\n", static_cast<long long>(r.control_calculations));
    std::printf("  mean update rate      %10.1f | 51 Hz\n", rate);
    std::printf("  real-time factor      %10.0f | 35x\n", r.t_end / r.wall_time);
    std::printf("  split qss2/control/executor  %2.0f/%2.0f/%2.0f %% | 36/52/12 %%\n", 100 * r.qss2_fraction,
                100 * r.control_fraction, 100 * r.executor_fraction);
    std::printf("  integrator events %lld, input events %lld, f evaluations %lld\n",
                static_cast<long long>(r.integrator_events), static_cast<long long>(r.input_events),
                static_cast<long long>(r.f_evaluations));
    if (!check) return 0;

    const int n = 12, m = 6;
    const double z_ref = scenario.objectives[2].references[0];
    const double psi_ref = scenario.objectives[1].references[0];
    double depth_error_after_150 = 0, depth_error_last_100 = 0, heading_error_after_60 = 0, max_roll = 0;
    double top_bottom_bow_plane = 0;
    bool inside_limits = true;
    for (std::size_t s = 0; s < r.t.size(); ++s) {
      const double* x = &r.x[s * n];
      const double* u = &r.u[s * m];
      if (r.t[s] >= 150) depth_error_after_150 = std::max(depth_error_after_150, std::abs(x[NpsAuv::kZ] - z_ref));
      if (r.t[s] >= r.t_end - 100) depth_error_last_100 = std::max(depth_error_last_100, std::abs(x[NpsAuv::kZ] - z_ref));
      if (r.t[s] >= 60)
        heading_error_after_60 = std::max(heading_error_after_60, std::abs(wrap_angle(x[NpsAuv::kPsi] - psi_ref)));
      top_bottom_bow_plane = std::max(top_bottom_bow_plane, std::abs(u[NpsAuv::kBowPlanesTopBottom]));
      max_roll = std::max(max_roll, std::abs(x[NpsAuv::kPhi]));
      for (int k = 0; k < m; ++k)
        inside_limits &= u[k] >= scenario.lower[k] - 1e-12 && u[k] <= scenario.upper[k] + 1e-12;
    }
    const double u_end = r.x[(r.t.size() - 1) * n + NpsAuv::kU];
    char line[160];
    Checks checks;
    std::snprintf(line, sizeof line, "depth within 0.3 m of z_r from 150 s (max error %.3f m)", depth_error_after_150);
    checks.expect(depth_error_after_150 < 0.3, line);
    std::snprintf(line, sizeof line, "depth within 0.16 m over the last 100 s (max error %.3f m)", depth_error_last_100);
    checks.expect(depth_error_last_100 < 0.16, line);
    std::snprintf(line, sizeof line, "heading within 0.005 rad from 60 s (max error %.4f rad)", heading_error_after_60);
    checks.expect(heading_error_after_60 < 0.005, line);
    std::snprintf(line, sizeof line, "the top-bottom bow plane stays at zero (max %.2g rad)", top_bottom_bow_plane);
    checks.expect(top_bottom_bow_plane == 0.0, line);
    std::snprintf(line, sizeof line, "|roll| below 5 deg throughout (max %.3f deg)", max_roll * 180 / M_PI);
    checks.expect(max_roll < 5 * M_PI / 180, line);
    std::snprintf(line, sizeof line, "surge speed above 1.45 m/s at the end (%.4f m/s)", u_end);
    checks.expect(u_end > 1.45, line);
    checks.expect(inside_limits, "no input leaves its limits");
    std::printf("%d checks failed\n", checks.failed);
    return checks.failed == 0 ? 0 : 1;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "qsscontrol_paper: %s\n", error.what());
    return 2;
  }
}
