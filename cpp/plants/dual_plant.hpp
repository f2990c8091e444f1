// The dual-number passes every plant written as a template over its scalar type shares: f with
// `count` directional derivatives in as few, wide passes as possible, one Jacobian column, one
// directional derivative. A model gives its evaluation (double and Duals<K>) and its names for
// the errors; the widths are a model's choice (what its tests and timings were made with).
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dual.hpp"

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

}  // namespace qsscontrol::dual_plant
