// Small dense linear algebra on fixed-size arrays, templated on size and scalar: a Cholesky
// solve with a pivot-ratio conditioning check, and the cyclic Jacobi eigen-decomposition of a
// symmetric matrix (Golub & Van Loan, Matrix Computations, 4th ed., sections 4.2 and 8.5).
// Used by the calibration fits, which run once and in double even in a float build.
#pragma once

#include <cmath>
#include <cstddef>

#include "indoorfuse/base/status.hpp"

namespace indoorfuse::dense {

/// Solves A x = b for symmetric positive definite A (only the lower triangle is read).
/// kIllConditioned when a pivot falls below max_pivot * min_pivot_ratio (the square of the
/// pivot ratio bounds the condition number from below), in which case x is untouched.
template <std::size_t N, typename T>
[[nodiscard]] Status cholesky_solve(const T (&a)[N][N], const T (&b)[N], T (&x)[N],
                                    T min_pivot_ratio = T(1e-12)) {
  T l[N][N]{};
  T max_pivot = 0;
  for (std::size_t j = 0; j < N; ++j) {
    T d = a[j][j];
    for (std::size_t k = 0; k < j; ++k) d -= l[j][k] * l[j][k];
    if (!(d > T(0))) return Status::kIllConditioned;
    if (d > max_pivot) max_pivot = d;
    l[j][j] = std::sqrt(d);
    for (std::size_t i = j + 1; i < N; ++i) {
      T s = a[i][j];
      for (std::size_t k = 0; k < j; ++k) s -= l[i][k] * l[j][k];
      l[i][j] = s / l[j][j];
    }
  }
  for (std::size_t j = 0; j < N; ++j) {
    if (!(l[j][j] * l[j][j] > max_pivot * min_pivot_ratio)) return Status::kIllConditioned;
  }
  T y[N]{};
  for (std::size_t i = 0; i < N; ++i) {
    T s = b[i];
    for (std::size_t k = 0; k < i; ++k) s -= l[i][k] * y[k];
    y[i] = s / l[i][i];
  }
  for (std::size_t ii = N; ii-- > 0;) {
    T s = y[ii];
    for (std::size_t k = ii + 1; k < N; ++k) s -= l[k][ii] * x[k];
    x[ii] = s / l[ii][ii];
  }
  return Status::kOk;
}

/// Eigen-decomposition of a symmetric matrix: a = V diag(values) V^T, V's columns the
/// eigenvectors. Cyclic Jacobi rotations until the off-diagonal mass is negligible.
template <std::size_t N, typename T>
void symmetric_eigen(const T (&a)[N][N], T (&values)[N], T (&vectors)[N][N]) {
  T m[N][N];
  for (std::size_t i = 0; i < N; ++i) {
    for (std::size_t j = 0; j < N; ++j) {
      m[i][j] = a[i][j];
      vectors[i][j] = i == j ? T(1) : T(0);
    }
  }
  for (int sweep = 0; sweep < 64; ++sweep) {
    T off = 0;
    T diag = 0;
    for (std::size_t i = 0; i < N; ++i) {
      diag += m[i][i] * m[i][i];
      for (std::size_t j = i + 1; j < N; ++j) off += m[i][j] * m[i][j];
    }
    if (off <= diag * T(1e-30) || off == T(0)) break;
    for (std::size_t p = 0; p < N; ++p) {
      for (std::size_t q = p + 1; q < N; ++q) {
        if (m[p][q] == T(0)) continue;
        const T theta = (m[q][q] - m[p][p]) / (T(2) * m[p][q]);
        const T t = (theta >= 0 ? T(1) : T(-1)) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
        const T c = T(1) / std::sqrt(t * t + 1);
        const T s = t * c;
        for (std::size_t k = 0; k < N; ++k) {
          const T mkp = m[k][p];
          const T mkq = m[k][q];
          m[k][p] = c * mkp - s * mkq;
          m[k][q] = s * mkp + c * mkq;
        }
        for (std::size_t k = 0; k < N; ++k) {
          const T mpk = m[p][k];
          const T mqk = m[q][k];
          m[p][k] = c * mpk - s * mqk;
          m[q][k] = s * mpk + c * mqk;
        }
        for (std::size_t k = 0; k < N; ++k) {
          const T vkp = vectors[k][p];
          const T vkq = vectors[k][q];
          vectors[k][p] = c * vkp - s * vkq;
          vectors[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  for (std::size_t i = 0; i < N; ++i) values[i] = m[i][i];
}

}  // namespace indoorfuse::dense
