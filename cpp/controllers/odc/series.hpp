// The paper's truncated series for Gamma (eq. 13), sum_{k<N} A^k tau^(k+1)/(k+1)! B, kept for
// comparison with the exact Gamma (gamma_ladder.hpp): it is far off beyond a few seconds.
#pragma once

#include "plant.hpp"  // Matrix

namespace qsscontrol {

// sum = sum_{j<terms} e A^j tau^(j+1)/(j+1)! for one row vector e (n values), A row-major
// n x n; term and next are scratch of n values each (unused for n = 12).
void series_row(const double* a_rows, int n, const double* e, double tau, int terms, double* sum, double* term,
                double* next);

// E W(tau) by the paper's series truncated at `terms` (eq. 13 without B), rows x n into out:
// the kernel of the series_terms > 0 path, for the benchmark.
void series_gamma_rows(const double* a_rows, int n, const double* e_rows, int rows, double tau, int terms,
                       double* out);

// Gamma(tau) = sum_{k<N} A^k tau^(k+1)/(k+1)! B, formed explicitly (for tests and plots).
Matrix gamma_series(const Matrix& A, const Matrix& B, double tau, int terms);

}  // namespace qsscontrol
