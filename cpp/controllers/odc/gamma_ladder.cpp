#include "controllers/odc/gamma_ladder.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "controllers/odc/matrix_products.hpp"
#include "simd.hpp"

namespace qsscontrol {

namespace {

using odc_kernels::load4;
using odc_kernels::rows_product;
using odc_kernels::square_product;
using odc_kernels::store4;
using odc_kernels::V4;

// Taylor terms for ||A h||_1 = theta <= 1/8: the first term left out, theta^(K+1)/(K+1)!,
// below 1e-17, a tenth of the rounding of the sum.
int taylor_terms(double theta) {
  int terms = 1;
  double left_out = theta * theta / 2.0;
  while (left_out > 1e-17 && terms < 29) {
    ++terms;
    left_out *= theta / (terms + 1);
  }
  return terms;
}

// scratch: 5 n^2. phi: levels n^2 (Phi(h 2^j), j < levels). rows_out: (levels + 1) rows n.
template <int N>
QSSCONTROL_INLINE void ladder_kernel(const double* a_rows, int n_dynamic, const double* e_rows, int rows, double h,
                                     int levels, int terms, double* phi, double* rows_out, double* scratch) {
  const int n = N > 0 ? N : n_dynamic;
  const int nn = n * n;
  // W(h)/h = sum_{k<=K} X^k/(k+1)!, X = A h, by Paterson-Stockmeyer in blocks of three
  // powers (K/3 + 2 products instead of K), then Phi(h) = I + X W(h)/h.
  double* x1 = scratch;
  double* x2 = scratch + nn;
  double* x3 = scratch + 2 * nn;
  double* acc = scratch + 3 * nn;
  double* product = scratch + 4 * nn;
  double* w_over_h = acc;
  for (int i = 0; i < nn; ++i) x1[i] = a_rows[i] * h;
  square_product<N>(x1, x1, x2, n);
  square_product<N>(x2, x1, x3, n);
  double coefficient[33];  // 1/(k+1)!
  coefficient[0] = 1.0;
  for (int k = 1; k <= terms; ++k) coefficient[k] = coefficient[k - 1] / (k + 1);
  for (int k = terms + 1; k < 33; ++k) coefficient[k] = 0.0;
  const int blocks = terms / 3 + 1;
  auto add_block = [&](int block, double* into) {  // into += c0 I + c1 X + c2 X^2
    const double c0 = coefficient[3 * block], c1 = coefficient[3 * block + 1], c2 = coefficient[3 * block + 2];
    for (int i = 0; i < nn; ++i) into[i] += c1 * x1[i] + c2 * x2[i];
    for (int i = 0; i < n; ++i) into[i * n + i] += c0;
  };
  for (int i = 0; i < nn; ++i) acc[i] = 0.0;
  add_block(blocks - 1, acc);
  for (int block = blocks - 2; block >= 0; --block) {
    square_product<N>(acc, x3, product, n);
    for (int i = 0; i < nn; ++i) acc[i] = product[i];
    add_block(block, acc);
  }
  double* phi0 = phi;
  square_product<N>(x1, acc, phi0, n);
  for (int i = 0; i < n; ++i) phi0[i * n + i] += 1.0;
  for (int i = 0; i < nn; ++i) w_over_h[i] *= h;  // now W(h)
  rows_product<N>(e_rows, rows, w_over_h, rows_out, n);
  for (int j = 0; j < levels; ++j) {
    const double* phi_j = phi + j * nn;
    const double* from = rows_out + j * rows * n;
    double* to = rows_out + (j + 1) * rows * n;
    // e W(2t) = e W(t) + (e W(t)) Phi(t)
    rows_product<N>(from, rows, phi_j, to, n);
    for (int i = 0; i < rows * n; ++i) to[i] += from[i];
    if (j + 1 < levels) square_product<N>(phi_j, phi_j, phi + (j + 1) * nn, n);
  }
}

QSSCONTROL_SIMD_CLONES
void ladder_12(const double* a_rows, const double* e_rows, int rows, double h, int levels, int terms, double* phi,
               double* rows_out, double* scratch) {
  ladder_kernel<12>(a_rows, 12, e_rows, rows, h, levels, terms, phi, rows_out, scratch);
}

QSSCONTROL_SIMD_CLONES
void ladder_any(const double* a_rows, int n, const double* e_rows, int rows, double h, int levels, int terms,
                double* phi, double* rows_out, double* scratch) {
  ladder_kernel<0>(a_rows, n, e_rows, rows, h, levels, terms, phi, rows_out, scratch);
}

double norm_1(const double* a_rows, int n) {  // largest column sum of |A|
  double largest = 0.0;
  for (int c = 0; c < n; ++c) {
    double sum = 0.0;
    for (int r = 0; r < n; ++r) sum += std::abs(a_rows[r * n + c]);
    largest = std::max(largest, sum);
  }
  return largest;
}

constexpr double kTaylorRange = 0.125;  // ||A h||_1 at the bottom of the ladder

}  // namespace

GammaLadder::GammaLadder(int n, int rows) : n_(n), rows_n_(rows) {
  phi_.assign(static_cast<std::size_t>(kMaxLevels) * n * n, 0.0);
  rows_.assign(static_cast<std::size_t>(kMaxLevels + 1) * rows * n, 0.0);
  scratch_.assign(static_cast<std::size_t>(5) * n * n, 0.0);
  held_.assign(n, 0.0);
  last_a_.assign(static_cast<std::size_t>(n) * n, 0.0);
  last_e_.assign(static_cast<std::size_t>(rows) * n, 0.0);
}

int GammaLadder::halvings(const double* a_rows, int n, double tau) {
  const double size = norm_1(a_rows, n) * tau / kTaylorRange;
  if (!(size > 1.0)) return 0;
  const int s = static_cast<int>(std::ceil(std::log2(size)));
  if (s > kMaxLevels - 8)
    throw SimulationError("controller: ||A|| tau = " + std::to_string(size * kTaylorRange) +
                          " is too large for Gamma's ladder");
  return s;
}

void GammaLadder::build(const double* a_rows, const double* e_rows, double h, int levels) {
  if (levels < 0 || levels > kMaxLevels) throw std::invalid_argument("GammaLadder: levels must lie in 0..62");
  ++builds_;
  const std::size_t nn = static_cast<std::size_t>(n_) * n_, rn = static_cast<std::size_t>(rows_n_) * n_;
  // The ladder is a function of these four alone: the same bits give the same ladder.
  if (built_ && h == h_ && levels == levels_ && std::memcmp(a_rows, last_a_.data(), nn * sizeof(double)) == 0 &&
      std::memcmp(e_rows, last_e_.data(), rn * sizeof(double)) == 0) {
    ++reuses_;
    return;
  }
  built_ = false;
  h_ = h;
  levels_ = levels;
  const int terms = taylor_terms(norm_1(a_rows, n_) * h);
  if (n_ == 12)
    ladder_12(a_rows, e_rows, rows_n_, h, levels, terms, phi_.data(), rows_.data(), scratch_.data());
  else
    ladder_any(a_rows, n_, e_rows, rows_n_, h, levels, terms, phi_.data(), rows_.data(), scratch_.data());
  std::memcpy(last_a_.data(), a_rows, nn * sizeof(double));
  std::memcpy(last_e_.data(), e_rows, rn * sizeof(double));
  built_ = true;
}

namespace {
// row_at's digit loop for n = 12 in 4-wide vectors: the same sums in the same order as the
// loop in GammaLadder::row_at.
QSSCONTROL_SIMD_CLONES
void row_at_12(const double* phi, const double* rows, int rows_n, int r, std::uint64_t k, double* out) {
  int j = 0;
  while (!((k >> j) & 1u)) ++j;
  V4 o0, o1, o2;
  const double* first = rows + (static_cast<std::size_t>(j) * rows_n + r) * 12;
  load4(o0, first), load4(o1, first + 4), load4(o2, first + 8);
  for (++j; j < 64 && (k >> j); ++j) {
    if (!((k >> j) & 1u)) continue;
    double held[12];
    store4(held, o0), store4(held + 4, o1), store4(held + 8, o2);
    const double* phi_j = phi + static_cast<std::size_t>(j) * 144;
    const double* base = rows + (static_cast<std::size_t>(j) * rows_n + r) * 12;
    load4(o0, base), load4(o1, base + 4), load4(o2, base + 8);
    for (int q = 0; q < 12; ++q) {
      const double weight = held[q];
      V4 y0, y1, y2;
      load4(y0, phi_j + q * 12), load4(y1, phi_j + q * 12 + 4), load4(y2, phi_j + q * 12 + 8);
      o0 += weight * y0;
      o1 += weight * y1;
      o2 += weight * y2;
    }
  }
  store4(out, o0), store4(out + 4, o1), store4(out + 8, o2);
}
}  // namespace

void GammaLadder::row_at(int r, std::uint64_t k, double* out) const {
  if (k == 0 || (levels_ < 63 && k > (std::uint64_t{1} << levels_)))
    throw std::invalid_argument("GammaLadder::row_at: the multiple lies outside the ladder");
  if (n_ == 12) {
    row_at_12(phi_.data(), rows_.data(), rows_n_, r, k, out);
    return;
  }
  // Lowest binary digit first: acc = e W(T); a higher digit 2^j h makes it
  // e W(2^j h + T) = e W(2^j h) + acc Phi(2^j h).
  int j = 0;
  while (!((k >> j) & 1u)) ++j;
  const double* first = row(j, r);
  std::copy(first, first + n_, out);
  for (++j; j < 64 && (k >> j); ++j) {
    if (!((k >> j) & 1u)) continue;
    std::copy(out, out + n_, held_.begin());
    const double* phi_j = &phi_[static_cast<std::size_t>(j) * n_ * n_];
    const double* base = row(j, r);
    for (int c = 0; c < n_; ++c) out[c] = base[c];
    for (int q = 0; q < n_; ++q) {
      const double weight = held_[q];
      const double* y = phi_j + static_cast<std::size_t>(q) * n_;
      for (int c = 0; c < n_; ++c) out[c] += weight * y[c];
    }
  }
}

void check_linear_model(const Matrix& A, const Matrix& B, const char* who) {
  if (A.rows() != A.cols() || A.rows() == 0)
    throw std::invalid_argument(std::string(who) + ": A must be square and non-empty, got " + std::to_string(A.rows()) +
                                "x" + std::to_string(A.cols()));
  if (B.rows() != A.rows())
    throw std::invalid_argument(std::string(who) + ": B must have as many rows as A (" + std::to_string(A.rows()) +
                                "), got " + std::to_string(B.rows()));
  if (!A.allFinite() || !B.allFinite()) throw std::invalid_argument(std::string(who) + ": A and B must be finite");
}

Matrix gamma_exact(const Matrix& A, const Matrix& B, double tau, const Matrix* E) {
  check_linear_model(A, B, "gamma_exact");
  if (!(tau > 0.0) || !std::isfinite(tau)) throw std::invalid_argument("gamma_exact: tau must be finite and > 0");
  const int n = static_cast<int>(A.rows());
  const RowMajorMatrix rows = E ? RowMajorMatrix(*E) : RowMajorMatrix(Matrix::Identity(n, n));
  if (rows.cols() != n || rows.rows() == 0)
    throw std::invalid_argument("gamma_exact: E must have " + std::to_string(n) + " columns");
  const RowMajorMatrix a_rows = A;
  const int s = GammaLadder::halvings(a_rows.data(), n, tau);
  GammaLadder ladder(n, static_cast<int>(rows.rows()));
  ladder.build(a_rows.data(), rows.data(), std::ldexp(tau, -s), s);
  RowMajorMatrix w(rows.rows(), n);
  for (Eigen::Index r = 0; r < rows.rows(); ++r)
    std::copy(ladder.row(s, static_cast<int>(r)), ladder.row(s, static_cast<int>(r)) + n, w.row(r).data());
  return w * B;
}

}  // namespace qsscontrol
