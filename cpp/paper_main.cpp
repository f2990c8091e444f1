// The paper's manoeuvre without Python: runs it, prints the statistics next to the paper's
// and, with --check, exits non-zero unless the outcome meets the acceptance criteria.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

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

}  // namespace

int main(int argc, char** argv) {
  bool check = false;
  for (int a = 1; a < argc; ++a) {
    if (std::strcmp(argv[a], "--check") == 0) {
      check = true;
    } else {
      std::fprintf(stderr, "usage: %s [--check]\n", argv[0]);
      return 2;
    }
  }
  try {
    const Scenario scenario = paper_scenario();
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
    bool inside_limits = true;
    for (std::size_t s = 0; s < r.t.size(); ++s) {
      const double* x = &r.x[s * n];
      const double* u = &r.u[s * m];
      if (r.t[s] >= 150) depth_error_after_150 = std::max(depth_error_after_150, std::abs(x[NpsAuv::kZ] - z_ref));
      if (r.t[s] >= r.t_end - 100) depth_error_last_100 = std::max(depth_error_last_100, std::abs(x[NpsAuv::kZ] - z_ref));
      if (r.t[s] >= 60) heading_error_after_60 = std::max(heading_error_after_60, std::abs(x[NpsAuv::kPsi] - psi_ref));
      max_roll = std::max(max_roll, std::abs(x[NpsAuv::kPhi]));
      for (int k = 0; k < m; ++k)
        inside_limits &= u[k] >= scenario.lower[k] - 1e-12 && u[k] <= scenario.upper[k] + 1e-12;
    }
    const double u_end = r.x[(r.t.size() - 1) * n + NpsAuv::kU];
    char line[160];
    Checks checks;
    std::snprintf(line, sizeof line, "depth within 1 m of z_r from 150 s (max error %.3f m)", depth_error_after_150);
    checks.expect(depth_error_after_150 < 1.0, line);
    std::snprintf(line, sizeof line, "depth within 0.3 m over the last 100 s (max error %.3f m)", depth_error_last_100);
    checks.expect(depth_error_last_100 < 0.3, line);
    std::snprintf(line, sizeof line, "heading within 0.02 rad from 60 s (max error %.4f rad)", heading_error_after_60);
    checks.expect(heading_error_after_60 < 0.02, line);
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
