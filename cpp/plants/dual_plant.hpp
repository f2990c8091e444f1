// The dual-number passes every plant written as a template over its scalar type shares: f with
// `count` directional derivatives in as few, wide passes as possible, one Jacobian column, one
// directional derivative. A model gives its evaluation (double and Duals<K>) and its names for
// the errors; the widths are a model's choice (what its tests and timings were made with).
// DualPlant (below) is the Plant overrides built on them, written once for every such vehicle.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dual.hpp"
#include "plant.hpp"
#include "simd.hpp"

namespace qsscontrol::dual_plant {

// Model needs:
//   static constexpr int kStates, kInputs;
//   template <class TX, class TU> void evaluate(const TX* x, const TU* u, TU* xdot) const;
//     (TX = TU but for input_columns_pass)
//   [[noreturn]] void non_finite(const double* x, const double* u, const std::string& quantity, double value) const;
//   std::string rate_name(int i) const;     // "udot"
//   std::string variable_name(int k) const; // name of z_k, z = [x; u]
//   const char* name() const;               // "NpsAuv", for the range error

// f and the tangents of a pass's first `count` lanes out of fd (n duals), each checked finite:
// the model names the first one that is not.
template <class Model, class D>
void store_checked(const Model& model, const double* x, const double* u, const D* fd, int count, double* xdot,
                   double* tangents) {
  constexpr int n = Model::kStates;
  for (int i = 0; i < n; ++i) {
    xdot[i] = fd[i].value;
    if (!std::isfinite(xdot[i])) model.non_finite(x, u, model.rate_name(i), xdot[i]);
    for (int j = 0; j < count; ++j) {
      tangents[j * n + i] = fd[i].d[j];
      if (!std::isfinite(fd[i].d[j]))
        model.non_finite(x, u, "d" + model.rate_name(i) + " along seed " + std::to_string(j), fd[i].d[j]);
    }
  }
}

// One pass with count <= K seeds; unused tangent slots stay zero.
template <int K, class Model>
void tangent_pass(const Model& model, const double* x, const double* u, int count, const double* seeds,
                  double* xdot, double* tangents) {
  constexpr int n = Model::kStates, m = Model::kInputs, z = n + m;
  Duals<K> xd[n], ud[m], fd[n];
  for (int i = 0; i < n; ++i) xd[i] = Duals<K>(x[i]);
  for (int i = 0; i < m; ++i) ud[i] = Duals<K>(u[i]);
  for (int j = 0; j < count; ++j) {
    for (int i = 0; i < n; ++i) xd[i].d[j] = seeds[j * z + i];
    for (int i = 0; i < m; ++i) ud[i].d[j] = seeds[j * z + n + i];
  }
  model.evaluate(xd, ud, fd);
  store_checked(model, x, u, fd, count, xdot, tangents);
}

// Passes of widths 1, 2, 4, (6 when WithSix), 8: the value part is computed once per pass, so
// fewer, wider passes are cheaper than one pass per seed.
// wide8, when given, runs the passes of width 7 or 8 instead of tangent_pass<8> (a model's
// own copy, e.g. compiled for wider vectors; it must give the same values).
using WidePass = void (*)(const void* model, const double* x, const double* u, int count, const double* seeds,
                          double* xdot, double* tangents);
template <bool WithSix, class Model>
void derivatives_and_tangents(const Model& model, const double* x, const double* u, int count, const double* seeds,
                              double* xdot, double* tangents, WidePass wide8 = nullptr) {
  constexpr int n = Model::kStates, z = Model::kStates + Model::kInputs;
  for (int done = 0; done < count;) {
    const int width = std::min(count - done, 8);
    const double* s = seeds + done * z;
    double* t = tangents + done * n;
    if (width == 1)
      tangent_pass<1>(model, x, u, width, s, xdot, t);
    else if (width == 2)
      tangent_pass<2>(model, x, u, width, s, xdot, t);
    else if (width <= 4)
      tangent_pass<4>(model, x, u, width, s, xdot, t);
    else if (WithSix && width <= 6)
      tangent_pass<WithSix ? 6 : 8>(model, x, u, width, s, xdot, t);
    else if (wide8)
      wide8(&model, x, u, width, s, xdot, t);
    else
      tangent_pass<8>(model, x, u, width, s, xdot, t);
    done += width;
  }
}

// f, the tangents along count <= 2 seeds and the m input columns df/du (n x m, column-major) in
// one pass in the lane-compressed form (dual.hpp): per lane the arithmetic of a pass of width
// 2 + m with the seeds [s_0, s_1, e_u0 .. e_u(m-1)], so bit for bit its results, with the
// state's quantities carried in three lanes. Model::evaluate must take the state and the
// inputs as two scalar types (Duals<3> and Duals<2 + m>).
template <class Model>
void input_columns_pass(const Model& model, const double* x, const double* u, int count, const double* seeds,
                        double* xdot, double* tangents, double* input_columns) {
  constexpr int n = Model::kStates, m = Model::kInputs, z = n + m;
  using XLanes = Duals<3>;
  using ZLanes = Duals<2 + m>;
  XLanes xd[n];
  ZLanes ud[m], fd[n];
  for (int i = 0; i < n; ++i) xd[i] = XLanes(x[i]);
  for (int i = 0; i < m; ++i) {
    ud[i] = ZLanes(u[i]);
    ud[i].d[2 + i] = 1.0;
  }
  for (int j = 0; j < count; ++j) {
    for (int i = 0; i < n; ++i) xd[i].d[j] = seeds[j * z + i];
    for (int i = 0; i < m; ++i) ud[i].d[j] = seeds[j * z + n + i];
  }
  model.evaluate(xd, ud, fd);
  store_checked(model, x, u, fd, count, xdot, tangents);
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < m; ++c) {
      input_columns[c * n + i] = fd[i].d[2 + c];
      if (!std::isfinite(fd[i].d[2 + c]))
        model.non_finite(x, u, "d" + model.rate_name(i) + "/d" + model.variable_name(n + c), fd[i].d[2 + c]);
    }
  }
}

// (df/dx) dx + (df/du) du in one pass of width 1.
template <class Model>
void directional_derivative(const Model& model, const double* x, const double* u, const double* dx, const double* du,
                            double* out) {
  constexpr int n = Model::kStates, m = Model::kInputs;
  double seed[n + m], value[n];
  std::copy(dx, dx + n, seed);
  std::copy(du, du + m, seed + n);
  tangent_pass<1>(model, x, u, 1, seed, value, out);
}

// Column k of df/dz, seeded with dz_k = 1.
template <class Model>
void jacobian_column(const Model& model, const double* x, const double* u, int k, double* column) {
  constexpr int n = Model::kStates, m = Model::kInputs;
  if (k < 0 || k >= n + m)
    throw std::out_of_range(std::string(model.name()) + "::jacobian_column: k = " + std::to_string(k) +
                            " outside [0, " + std::to_string(n + m) + ")");
  Dual xd[n], ud[m], fd[n];
  for (int i = 0; i < n; ++i) xd[i] = Dual(x[i]);
  for (int i = 0; i < m; ++i) ud[i] = Dual(u[i]);
  if (k < n)
    xd[k].d[0] = 1.0;
  else
    ud[k - n].d[0] = 1.0;
  model.evaluate(xd, ud, fd);
  for (int i = 0; i < n; ++i) column[i] = fd[i].deriv();
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(fd[i].value)) model.non_finite(x, u, model.rate_name(i), fd[i].value);
    if (!std::isfinite(column[i]))
      model.non_finite(x, u, "d" + model.rate_name(i) + "/d" + model.variable_name(k), column[i]);
  }
}

// The pass the QSS2 integrator event makes at width 8, with every call inlined into one body
// compiled twice, for AVX2 and for the baseline (simd.hpp): the tangent arithmetic is loops over
// eight doubles, two AVX2 registers instead of four SSE2 ones. Without FMA both copies round
// every operation as the double code path does: the value part stays bit for bit f. Instantiated
// in the vehicle's own file, where Model::evaluate is visible to be inlined.
template <class Model>
QSSCONTROL_SIMD_CLONES __attribute__((flatten)) void simd_tangent_pass_8(const void* model, const double* x,
                                                                          const double* u, int count,
                                                                          const double* seeds, double* xdot,
                                                                          double* tangents) {
  tangent_pass<8>(*static_cast<const Model*>(model), x, u, count, seeds, xdot, tangents);
}

// input_columns_pass with every call inlined, compiled twice like simd_tangent_pass_8: per lane
// the arithmetic of the wide pass with the seeds [s_0, s_1, e_u0 .. e_u(m-1)], so bit for bit its
// results, with the state's quantities in three lanes instead of eight.
template <class Model>
QSSCONTROL_SIMD_CLONES __attribute__((flatten)) void simd_input_columns_pass(const Model& model, const double* x,
                                                                              const double* u, int count,
                                                                              const double* seeds, double* xdot,
                                                                              double* tangents,
                                                                              double* input_columns) {
  input_columns_pass(model, x, u, count, seeds, xdot, tangents, input_columns);
}

}  // namespace qsscontrol::dual_plant

namespace qsscontrol {

// The Plant overrides of a vehicle whose model is a template over its scalar type: the exact
// Jacobian column, the directional derivative, the tangent passes and the integrator event's
// input-column pass, all through dual_plant's passes. The vehicle declares
//   struct DualModel;                      // the Model of dual_plant above, defined in its .cpp
//   DualModel dual_model() const;          // its parameters for one evaluation
//   static constexpr bool kPassOfSix;      // a pass of width 6 between 4 and 8 (its timing's choice)
// and its .cpp, where DualModel is complete, instantiates `template class DualPlant<Vehicle>;`
// (its header says `extern template`), so that the passes are compiled, cloned and inlined with
// the model's own code and nowhere else.
template <class Vehicle>
class DualPlant : public Plant {
 public:
  bool has_jacobian() const override { return true; }
  // Exact: one forward-mode dual evaluation seeded with dz_k = 1.
  void jacobian_column(const double* x, const double* u, int k, double* column) const override;
  // df/dx dx + df/du du in one dual evaluation seeded with (dx, du).
  void directional_derivative(const double* x, const double* u, const double* dx, const double* du,
                              double* out) const override;
  void derivatives_and_tangents(const double* x, const double* u, int count, const double* seeds, double* xdot,
                                double* tangents) const override;

  // The integrator event's pass: the tangents along up to two seeds (the changed state's column
  // and zdot) and every input column, bit for bit those of derivatives_and_tangents with the seeds
  // followed by the input unit vectors (one wide pass), but computing what depends on x alone
  // with three lanes instead of eight.
  static constexpr int kInputColumnsPassSeeds = 2;
  int input_columns_pass_seeds() const override { return kInputColumnsPassSeeds; }
  void derivatives_tangents_and_input_columns(const double* x, const double* u, int count, const double* seeds,
                                              double* xdot, double* tangents,
                                              double* input_columns) const override;

 private:
  const Vehicle& vehicle() const { return static_cast<const Vehicle&>(*this); }
};

template <class Vehicle>
void DualPlant<Vehicle>::jacobian_column(const double* x, const double* u, int k, double* column) const {
  dual_plant::jacobian_column(vehicle().dual_model(), x, u, k, column);
}

template <class Vehicle>
void DualPlant<Vehicle>::directional_derivative(const double* x, const double* u, const double* dx, const double* du,
                                                double* out) const {
  dual_plant::directional_derivative(vehicle().dual_model(), x, u, dx, du, out);
}

template <class Vehicle>
void DualPlant<Vehicle>::derivatives_and_tangents(const double* x, const double* u, int count, const double* seeds,
                                                  double* xdot, double* tangents) const {
  if (count <= 0) {
    vehicle().derivatives(x, u, xdot);
    return;
  }
  using Model = typename Vehicle::DualModel;
  dual_plant::derivatives_and_tangents<Vehicle::kPassOfSix>(vehicle().dual_model(), x, u, count, seeds, xdot,
                                                           tangents, &dual_plant::simd_tangent_pass_8<Model>);
}

template <class Vehicle>
void DualPlant<Vehicle>::derivatives_tangents_and_input_columns(const double* x, const double* u, int count,
                                                                const double* seeds, double* xdot, double* tangents,
                                                                double* input_columns) const {
  if (count < 0 || count > kInputColumnsPassSeeds)
    throw std::out_of_range(vehicle().name() + "::derivatives_tangents_and_input_columns: count = " +
                            std::to_string(count) + " outside [0, " + std::to_string(kInputColumnsPassSeeds) + "]");
  dual_plant::simd_input_columns_pass(vehicle().dual_model(), x, u, count, seeds, xdot, tangents, input_columns);
}

}  // namespace qsscontrol
