// Gamma(tau) = W(tau) B, W(tau) = int_0^tau e^{A s} ds, exactly (to rounding) for any horizon:
// the ladder of W's rows at the doublings of a step in the Taylor range, from which the
// controller reads e W(tau) at every multiple of the step it needs.
#pragma once

#include <cstdint>
#include <vector>

#include "plant.hpp"  // Matrix

namespace qsscontrol {

// The layout of A, of the ladder's rows and of the controller's scratch: a row is contiguous.
using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Phi(h 2^j) and rows e W(h 2^j), W(tau) = int_0^tau e^{A s} ds, j = 0..levels, for a set of
// row vectors e: the Taylor series at h with ||A h||_1 <= 1/8, then doubling,
// Phi(2t) = Phi(t)^2 and e W(2t) = e W(t) (I + Phi(t)). e W(k h) for any 1 <= k <= 2^levels
// follows from the binary digits of k, W(a + b) = W(a) + W(b) Phi(a), with row products
// only. Gamma = W B. All storage is sized at construction; build() allocates nothing.
// A build with the same A, rows, step and levels as the last one (bit for bit) returns at
// once: the ladder it would make is the one it holds. In the closed loop A is unchanged after
// an event of a state that nothing reads (the AUVs' x, y, z): 187 of the paper run's 1842
// calculations.
class GammaLadder {
 public:
  static constexpr int kMaxLevels = 62;
  GammaLadder() = default;
  GammaLadder(int n, int rows);
  // The number of halvings of tau that brings ||A tau||_1 down to the Taylor range.
  static int halvings(const double* a_rows, int n, double tau);
  // A row-major n x n, e_rows row-major rows x n.
  void build(const double* a_rows, const double* e_rows, double h, int levels);
  double step() const { return h_; }
  int levels() const { return levels_; }
  std::int64_t builds() const { return builds_; }  // calls of build(), reused or not
  std::int64_t reuses() const { return reuses_; }
  const double* row(int level, int r) const { return &rows_[(static_cast<std::size_t>(level) * rows_n_ + r) * n_]; }
  // e_r W(k h) into out (n values); 1 <= k <= 2^levels.
  void row_at(int r, std::uint64_t k, double* out) const;

 private:
  int n_ = 0, rows_n_ = 0, levels_ = 0;
  double h_ = 0.0;
  std::vector<double> phi_, rows_, scratch_;  // phi_: kMaxLevels n x n, rows_: (kMaxLevels + 1) rows x n
  mutable std::vector<double> held_;
  // The inputs of the last build, for reuse.
  bool built_ = false;
  std::vector<double> last_a_, last_e_;
  std::int64_t builds_ = 0, reuses_ = 0;
};

// Gamma(tau) = int_0^tau e^{A s} ds B by the controller's own ladder (E = I), or E Gamma
// (for tests and plots).
Matrix gamma_exact(const Matrix& A, const Matrix& B, double tau, const Matrix* E = nullptr);

// The checks of a linear model (A, B) given to an analysis function: A square and non-empty,
// B with as many rows, both finite; the message starts with `who`.
void check_linear_model(const Matrix& A, const Matrix& B, const char* who);

}  // namespace qsscontrol
