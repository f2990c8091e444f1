// Benchmark (not a test): nanoseconds per call of the NPS AUV II plant's f, one exact Jacobian
// column, the directional derivative and the full 18-column Jacobian, over the 200 random
// points of tests/data/npsauv_xdot.csv.
//
//   qsscontrol_bench_npsauv [CSV] [--samples S] [--min-ms T]
//
// Each operation runs over all points, repeated until one sample takes at least T ms (50); the
// median (and minimum) of S samples (9) is printed as one line "<name> <median> ns/call ...".
// Calls go through `const Plant&`, as the QSS2 engine makes them.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "plants/npsauv.hpp"

#ifndef QSSCONTROL_SOURCE_DIR
#define QSSCONTROL_SOURCE_DIR "."
#endif

using qsscontrol::Matrix;
using qsscontrol::NpsAuv;
using qsscontrol::Plant;
using qsscontrol::Vector;

namespace {

constexpr int kN = NpsAuv::kStates, kM = NpsAuv::kInputs, kZ = kN + kM;
constexpr int kRandomRows = 200;  // rows 1-200 of the CSV; 201-216 are edge cases

volatile double g_sink = 0.0;  // every result ends up here, so nothing is optimised away

struct Point {
  std::array<double, kN> x, xdot_ref, dx;
  std::array<double, kM> u, du;  // u in the paper's order
  Vector xv, uv;                 // the same, for the Eigen wrapper
};

[[noreturn]] void fail(const std::string& message) {
  std::fprintf(stderr, "bench_npsauv: %s\n", message.c_str());
  std::exit(1);
}

std::vector<Point> load_points(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail("cannot open " + path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<Point> points;
  std::mt19937_64 rng(1993);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  while (static_cast<int>(points.size()) < kRandomRows && std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream fields(line);
    for (std::string cell; std::getline(fields, cell, ',');) v.push_back(std::stod(cell));
    if (v.size() != 31) fail(path + ": a row with " + std::to_string(v.size()) + " columns");
    Point p;
    std::copy(v.begin(), v.begin() + kN, p.x.begin());
    NpsAuv::InputVector toolbox_order = Eigen::Map<const NpsAuv::InputVector>(&v[kN]);
    NpsAuv::InputVector paper_order = NpsAuv::inputs_from_toolbox_order(toolbox_order);
    std::copy(paper_order.data(), paper_order.data() + kM, p.u.begin());
    std::copy(v.begin() + kZ, v.begin() + kZ + kN, p.xdot_ref.begin());
    for (double& d : p.dx) d = unit(rng);
    for (double& d : p.du) d = unit(rng);
    p.xv = Eigen::Map<const Vector>(p.x.data(), kN);
    p.uv = Eigen::Map<const Vector>(p.u.data(), kM);
    points.push_back(std::move(p));
  }
  if (static_cast<int>(points.size()) != kRandomRows)
    fail(path + ": expected at least " + std::to_string(kRandomRows) + " data rows");
  return points;
}

// f must agree with the toolbox's numbers, or the timings would be of something else.
void check(const Plant& plant, const std::vector<Point>& points) {
  double worst = 0.0;
  std::array<double, kN> xdot;
  for (const Point& p : points) {
    plant.derivatives(p.x.data(), p.u.data(), xdot.data());
    for (int i = 0; i < kN; ++i)
      worst = std::max(worst, std::abs(xdot[i] - p.xdot_ref[i]) /
                                  std::max(1.0, std::abs(p.xdot_ref[i])));
  }
  if (!(worst <= 1e-12)) fail("derivatives disagree with the CSV: " + std::to_string(worst));
}

struct Timing {
  double median_ns, min_ns;
  long passes;
};

// body() makes calls_per_pass calls and returns a number that depends on all their results.
template <class Body>
Timing time_per_call(Body&& body, long calls_per_pass, int samples, double min_seconds) {
  using Clock = std::chrono::steady_clock;
  auto run = [&](long passes) {
    double acc = 0.0;
    const auto start = Clock::now();
    for (long i = 0; i < passes; ++i) acc += body();
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    g_sink = g_sink + acc;
    return seconds;
  };
  long passes = 1;
  while (run(passes) < min_seconds) passes *= 2;  // calibrate (also warms up)
  std::vector<double> ns(samples);
  for (double& t : ns) t = run(passes) * 1e9 / (static_cast<double>(passes) * calls_per_pass);
  std::sort(ns.begin(), ns.end());
  return {ns[samples / 2], ns.front(), passes};
}

}  // namespace

int main(int argc, char** argv) {
  std::string csv = std::string(QSSCONTROL_SOURCE_DIR) + "/tests/data/npsauv_xdot.csv";
  int samples = 9;
  double min_ms = 50.0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--samples" && i + 1 < argc) samples = std::max(1, std::atoi(argv[++i]));
    else if (arg == "--min-ms" && i + 1 < argc) min_ms = std::atof(argv[++i]);
    else if (!arg.empty() && arg[0] != '-') csv = arg;
    else fail("usage: qsscontrol_bench_npsauv [CSV] [--samples S] [--min-ms T]");
  }

  const NpsAuv auv;
  const Plant& plant = auv;
  const std::vector<Point> points = load_points(csv);
  check(plant, points);
  const long n_points = static_cast<long>(points.size());
  const double min_seconds = min_ms * 1e-3;

  auto report = [&](const char* name, const Timing& t, long calls_per_pass) {
    std::printf("%-26s %10.1f ns/call  (min %.1f; %ld calls x %ld passes x %d samples)\n", name,
                t.median_ns, t.min_ns, calls_per_pass, t.passes, samples);
  };

  std::printf("# NpsAuv(toolbox), %ld points from %s\n", n_points, csv.c_str());

  std::array<double, kN> out;
  report("derivatives", time_per_call([&] {
    double s = 0.0;
    for (const Point& p : points) {
      plant.derivatives(p.x.data(), p.u.data(), out.data());
      s += out[0] + out[11];
    }
    return s;
  }, n_points, samples, min_seconds), n_points);

  // One column per call, cycling through all 18 columns over the points.
  report("jacobian_column", time_per_call([&] {
    double s = 0.0;
    int k = 0;
    for (const Point& p : points) {
      plant.jacobian_column(p.x.data(), p.u.data(), k, out.data());
      s += out[0] + out[11];
      k = (k + 1) % kZ;
    }
    return s;
  }, n_points, samples, min_seconds), n_points);

  report("directional_derivative", time_per_call([&] {
    double s = 0.0;
    for (const Point& p : points) {
      plant.directional_derivative(p.x.data(), p.u.data(), p.dx.data(), p.du.data(), out.data());
      s += out[0] + out[11];
    }
    return s;
  }, n_points, samples, min_seconds), n_points);

  std::array<double, kN * kZ> J;  // column-major 12 x 18
  report("jacobian_18_columns", time_per_call([&] {
    double s = 0.0;
    for (const Point& p : points) {
      for (int k = 0; k < kZ; ++k) plant.jacobian_column(p.x.data(), p.u.data(), k, &J[k * kN]);
      s += J[0] + J[kN * kZ - 1];
    }
    return s;
  }, n_points, samples, min_seconds), n_points);

  report("plant_jacobian_wrapper", time_per_call([&] {
    double s = 0.0;
    for (const Point& p : points) {
      const Matrix A = plant.jacobian(p.xv, p.uv);  // size checks + allocation + 18 columns
      s += A(0, 0) + A(kN - 1, kZ - 1);
    }
    return s;
  }, n_points, samples, min_seconds), n_points);

  std::printf("# sink %.3g\n", static_cast<double>(g_sink));
  return 0;
}
