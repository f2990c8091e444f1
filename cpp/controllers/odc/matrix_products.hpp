// The products of row-major matrices that Gamma's ladder is built from, for any n and, for
// n = 12 (the AUVs), in explicit 4-wide vectors. Every function here is inlined into the
// SIMD-cloned kernels that call it (simd.hpp), so that the AVX2 clone gets wide vectors too.
// Only gamma_ladder.cpp includes this.
#pragma once

#include <cstddef>

#include "simd.hpp"

namespace qsscontrol::odc_kernels {

// Z = X Y for row-major n x n matrices: row i of Z is the sum of the rows of Y weighted by row
// i of X, accumulated in a local row (registers for n = 12) without reductions, so it
// vectorises (as series_row_kernel in series.cpp). Z must not alias X or Y.
template <int N>
QSSCONTROL_INLINE void matrix_product(const double* __restrict X, const double* __restrict Y, double* __restrict Z,
                                      int n_dynamic) {
  const int n = N > 0 ? N : n_dynamic;
  constexpr int kRow = N > 0 ? N : 64;
  for (int i = 0; i < n; ++i) {
    if (N > 0 || n <= kRow) {
      double acc[kRow];
      for (int c = 0; c < n; ++c) acc[c] = 0.0;
      for (int k = 0; k < n; ++k) {
        const double weight = X[i * n + k];
        if (weight == 0.0) continue;  // the AUV's A and Phi are a third zeros (no x, y, z feedback)
        const double* y = Y + k * n;
        for (int c = 0; c < n; ++c) acc[c] += weight * y[c];
      }
      for (int c = 0; c < n; ++c) Z[i * n + c] = acc[c];
    } else {
      double* z = Z + i * n;
      for (int c = 0; c < n; ++c) z[c] = 0.0;
      for (int k = 0; k < n; ++k) {
        const double weight = X[i * n + k];
        const double* y = Y + k * n;
        for (int c = 0; c < n; ++c) z[c] += weight * y[c];
      }
    }
  }
}

// out = r Y for a row r and a row-major n x n Y; out must not alias r or Y.
template <int N>
QSSCONTROL_INLINE void row_product(const double* __restrict r, const double* __restrict Y, double* __restrict out,
                                   int n_dynamic) {
  const int n = N > 0 ? N : n_dynamic;
  for (int c = 0; c < n; ++c) out[c] = 0.0;
  for (int k = 0; k < n; ++k) {
    const double weight = r[k];
    const double* y = Y + k * n;
    for (int c = 0; c < n; ++c) out[c] += weight * y[c];
  }
}

// The same two products for n = 12 in explicit 4-wide vectors (GCC's vector extension: one
// AVX2 register in the avx2 clone, two SSE2 ones in the baseline), three rows at a time: one
// loaded row of Y feeds nine independent accumulators. One row at a time is a chain of 12
// dependent additions per lane, latency-bound; nine chains keep the adders busy. Every entry is
// the same sum, in the same order, of the same products as the loops above give (a skipped
// zero weight is skipped here too), so the results are the same bit for bit.
using V4 = double __attribute__((vector_size(32)));

// By reference: a 32-byte vector passed or returned by value changes the ABI without AVX
// (-Wpsabi), even where it is inlined.
QSSCONTROL_INLINE void load4(V4& v, const double* p) { __builtin_memcpy(&v, p, sizeof v); }
QSSCONTROL_INLINE void store4(double* p, const V4& v) { __builtin_memcpy(p, &v, sizeof v); }

// Z = X Y, X rows x 12, Y 12 x 12, all row-major; SkipZeros as matrix_product (true) or
// row_product (false).
template <bool SkipZeros>
QSSCONTROL_INLINE void rows_times_12(const double* __restrict X, int row_count, const double* __restrict Y,
                                     double* __restrict Z) {
  const std::ptrdiff_t rows = row_count;
  std::ptrdiff_t i = 0;
  for (; i + 3 <= rows; i += 3) {
    const double* x0 = X + i * 12;
    const double* x1 = x0 + 12;
    const double* x2 = x1 + 12;
    V4 a0 = {0, 0, 0, 0}, a1 = a0, a2 = a0, b0 = a0, b1 = a0, b2 = a0, c0 = a0, c1 = a0, c2 = a0;
    for (int k = 0; k < 12; ++k) {
      const double w0 = x0[k], w1 = x1[k], w2 = x2[k];
      if (SkipZeros && w0 == 0.0 && w1 == 0.0 && w2 == 0.0) continue;
      V4 y0, y1, y2;
      load4(y0, Y + k * 12), load4(y1, Y + k * 12 + 4), load4(y2, Y + k * 12 + 8);
      if (!SkipZeros || w0 != 0.0) {
        a0 += w0 * y0;
        a1 += w0 * y1;
        a2 += w0 * y2;
      }
      if (!SkipZeros || w1 != 0.0) {
        b0 += w1 * y0;
        b1 += w1 * y1;
        b2 += w1 * y2;
      }
      if (!SkipZeros || w2 != 0.0) {
        c0 += w2 * y0;
        c1 += w2 * y1;
        c2 += w2 * y2;
      }
    }
    double* z = Z + i * 12;
    store4(z, a0), store4(z + 4, a1), store4(z + 8, a2);
    store4(z + 12, b0), store4(z + 16, b1), store4(z + 20, b2);
    store4(z + 24, c0), store4(z + 28, c1), store4(z + 32, c2);
  }
  double* z = Z + i * 12;
  for (const double* x0 = X + i * 12; x0 != X + rows * 12; x0 += 12, z += 12) {
    V4 a0 = {0, 0, 0, 0}, a1 = a0, a2 = a0;
    for (int k = 0; k < 12; ++k) {
      const double w0 = x0[k];
      if (SkipZeros && w0 == 0.0) continue;
      V4 y0, y1, y2;
      load4(y0, Y + k * 12), load4(y1, Y + k * 12 + 4), load4(y2, Y + k * 12 + 8);
      a0 += w0 * y0;
      a1 += w0 * y1;
      a2 += w0 * y2;
    }
    store4(z, a0), store4(z + 4, a1), store4(z + 8, a2);
  }
}

template <int N>
QSSCONTROL_INLINE void square_product(const double* __restrict X, const double* __restrict Y, double* __restrict Z,
                                      int n) {
  if constexpr (N == 12)
    rows_times_12<true>(X, 12, Y, Z);
  else
    matrix_product<N>(X, Y, Z, n);
}

// out_r = r_r Y for `rows` rows (row-major rows x n), each as row_product gives it.
template <int N>
QSSCONTROL_INLINE void rows_product(const double* __restrict r, int rows, const double* __restrict Y,
                                    double* __restrict out, int n) {
  if constexpr (N == 12) {
    rows_times_12<false>(r, rows, Y, out);
  } else {
    for (int i = 0; i < rows; ++i) row_product<N>(r + i * n, Y, out + i * n, n);
  }
}

}  // namespace qsscontrol::odc_kernels
