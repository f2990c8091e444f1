#include "controllers/odc/series.hpp"

#include <stdexcept>
#include <vector>

#include "controllers/odc/gamma_ladder.hpp"  // check_linear_model
#include "simd.hpp"

namespace qsscontrol {

namespace {

// sum = sum_{j<terms} e A^j tau^(j+1)/(j+1)! for one row vector e, with A given row-major
// (n x n). Each next term is a sum of rows of A weighted by the current term: contiguous, no
// reduction, so it vectorises without reassociating anything. N > 0 fixes n at compile time
// (fully unrolled for the 12-state AUV); N = 0 takes it from the argument.
template <int N>
QSSCONTROL_INLINE void series_row_kernel(const double* a_rows, int n_dynamic, const double* e, double tau, int terms,
                                         double* sum, double* term, double* next) {
  const int n = N > 0 ? N : n_dynamic;
  for (int c = 0; c < n; ++c) sum[c] = term[c] = tau * e[c];
  for (int j = 1; j < terms; ++j) {
    for (int c = 0; c < n; ++c) next[c] = 0.0;
    for (int k = 0; k < n; ++k) {
      const double weight = term[k];
      const double* row = a_rows + k * n;
      for (int c = 0; c < n; ++c) next[c] += weight * row[c];
    }
    const double scale = tau / (j + 1);
    for (int c = 0; c < n; ++c) {
      term[c] = next[c] * scale;
      sum[c] += term[c];
    }
  }
}

QSSCONTROL_SIMD_CLONES
void series_row_12(const double* a_rows, const double* e, double tau, int terms, double* sum) {
  alignas(64) double term[12], next[12];
  series_row_kernel<12>(a_rows, 12, e, tau, terms, sum, term, next);
}

QSSCONTROL_SIMD_CLONES
void series_row_any(const double* a_rows, int n, const double* e, double tau, int terms, double* sum, double* term,
                    double* next) {
  series_row_kernel<0>(a_rows, n, e, tau, terms, sum, term, next);
}

}  // namespace

void series_row(const double* a_rows, int n, const double* e, double tau, int terms, double* sum, double* term,
                double* next) {
  if (n == 12)
    series_row_12(a_rows, e, tau, terms, sum);
  else
    series_row_any(a_rows, n, e, tau, terms, sum, term, next);
}

void series_gamma_rows(const double* a_rows, int n, const double* e_rows, int rows, double tau, int terms,
                       double* out) {
  std::vector<double> term(n), next(n);
  for (int r = 0; r < rows; ++r) series_row(a_rows, n, e_rows + r * n, tau, terms, out + r * n, term.data(), next.data());
}

Matrix gamma_series(const Matrix& A, const Matrix& B, double tau, int terms) {
  check_linear_model(A, B, "gamma");
  if (!(tau >= 0.0) || !std::isfinite(tau)) throw std::invalid_argument("gamma: tau must be finite and >= 0");
  if (terms < 1 || terms > 200) throw std::invalid_argument("gamma: terms must lie in 1..200");
  Matrix sum = Matrix::Zero(A.rows(), B.cols());
  Matrix term = tau * B;  // A^k tau^(k+1)/(k+1)! B for k = 0
  for (int k = 0; k < terms; ++k) {
    sum += term;
    term = (A * term) * (tau / (k + 2));
  }
  return sum;
}

}  // namespace qsscontrol
