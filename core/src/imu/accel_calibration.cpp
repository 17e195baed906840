#include "indoorfuse/imu/accel_calibration.hpp"

#include <cmath>

#include "indoorfuse/base/dense.hpp"

namespace indoorfuse::imu {
namespace {

double component(const Vec3& v, int axis) {
  return static_cast<double>(axis == 0 ? v.x : (axis == 1 ? v.y : v.z));
}

Status check_poses(Span<const Vec3> poses, std::size_t min_count) {
  for (const Vec3& p : poses) {
    if (!p.finite()) return Status::kNonFiniteInput;
  }
  return poses.size() < min_count ? Status::kInsufficientData : Status::kOk;
}

double rms_residual(const double (&theta)[6], Span<const Vec3> poses, double g) {
  double sum = 0;
  for (const Vec3& p : poses) {
    double n2 = 0;
    for (int i = 0; i < 3; ++i) {
      const double u = theta[3 + i] * (component(p, i) - theta[i]);
      n2 += u * u;
    }
    const double r = std::sqrt(n2) - g;
    sum += r * r;
  }
  return std::sqrt(sum / static_cast<double>(poses.size()));
}

/// J^T J and J^T r of the residuals |S (a_k - b)| - g for theta = (b, s); false if a pose
/// maps to the origin (no gradient).
bool normal_equations(const double (&theta)[6], Span<const Vec3> poses, double g, double (&jtj)[6][6],
                      double (&jtr)[6]) {
  for (const Vec3& p : poses) {
    double u[3];
    double n2 = 0;
    for (int i = 0; i < 3; ++i) {
      u[i] = theta[3 + i] * (component(p, i) - theta[i]);
      n2 += u[i] * u[i];
    }
    const double n = std::sqrt(n2);
    if (!(n > 0)) return false;
    double j[6];
    for (int i = 0; i < 3; ++i) {
      j[i] = -theta[3 + i] * u[i] / n;
      j[3 + i] = (component(p, i) - theta[i]) * u[i] / n;
    }
    for (int a = 0; a < 6; ++a) {
      jtr[a] += j[a] * (n - g);
      for (int b = 0; b < 6; ++b) jtj[a][b] += j[a] * j[b];
    }
  }
  return true;
}

}  // namespace

Status fit_accel_six_pose(Span<const Vec3> poses, Real gravity_mps2, AccelCalibration* out) {
  const Status st = check_poses(poses, 6);
  if (st != Status::kOk) return st;
  AccelCalibration cal;
  for (int axis = 0; axis < 3; ++axis) {
    std::size_t hi = 0;
    std::size_t lo = 0;
    for (std::size_t k = 1; k < poses.size(); ++k) {
      if (component(poses[k], axis) > component(poses[hi], axis)) hi = k;
      if (component(poses[k], axis) < component(poses[lo], axis)) lo = k;
    }
    // Aligned means this axis carries most of gravity: cos(25 deg) ~ 0.9.
    const double up = component(poses[hi], axis);
    const double down = component(poses[lo], axis);
    if (!(up > 0.9 * static_cast<double>(poses[hi].norm())) ||
        !(-down > 0.9 * static_cast<double>(poses[lo].norm()))) {
      return Status::kInsufficientData;
    }
    const double bias = (up + down) / 2;
    const double scale = 2 * static_cast<double>(gravity_mps2) / (up - down);
    (axis == 0 ? cal.bias_mps2.x : (axis == 1 ? cal.bias_mps2.y : cal.bias_mps2.z)) =
        static_cast<Real>(bias);
    cal.matrix[axis][axis] = static_cast<Real>(scale);
  }
  *out = cal;
  return Status::kOk;
}

Status fit_accel_diagonal(Span<const Vec3> poses, Real gravity_mps2, AccelCalibration* out) {
  const Status st = check_poses(poses, 6);
  if (st != Status::kOk) return st;
  const double g = static_cast<double>(gravity_mps2);
  // Start: no bias, the common scale that makes the mean norm equal g.
  double mean_norm = 0;
  for (const Vec3& p : poses) mean_norm += static_cast<double>(p.norm());
  mean_norm /= static_cast<double>(poses.size());
  double theta[6] = {0, 0, 0, g / mean_norm, g / mean_norm, g / mean_norm};
  double cost = rms_residual(theta, poses, g);
  double lambda = 1e-3;
  bool converged = false;
  for (int it = 0; it < 100 && !converged; ++it) {
    double jtj[6][6]{};
    double jtr[6]{};
    if (!normal_equations(theta, poses, g, jtj, jtr)) return Status::kIllConditioned;
    // Levenberg-Marquardt: damp until the step lowers the cost.
    bool improved = false;
    for (int tries = 0; tries < 20 && !improved; ++tries) {
      double damped[6][6];
      for (int a = 0; a < 6; ++a) {
        for (int b = 0; b < 6; ++b) damped[a][b] = jtj[a][b] + (a == b ? lambda * jtj[a][a] : 0);
      }
      double step[6];
      if (dense::cholesky_solve(damped, jtr, step) != Status::kOk) return Status::kIllConditioned;
      double candidate[6];
      double step_norm = 0;
      for (int a = 0; a < 6; ++a) {
        candidate[a] = theta[a] - step[a];
        step_norm += step[a] * step[a];
      }
      const double c = rms_residual(candidate, poses, g);
      if (c <= cost) {
        for (int a = 0; a < 6; ++a) theta[a] = candidate[a];
        converged = std::sqrt(step_norm) < 1e-10 * (1 + g) || cost - c < 1e-14 * g;
        cost = c;
        lambda = lambda > 1e-9 ? lambda * 0.3 : lambda;
        improved = true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) converged = true;  // no descent direction left: at the minimum
  }
  // Poses that span too little of the sphere leave the bias/scale trade-off undetermined.
  double jtj_check[6][6]{};
  double jtr_unused[6]{};
  (void)normal_equations(theta, poses, g, jtj_check, jtr_unused);
  double rhs[6]{};
  double dummy[6];
  if (dense::cholesky_solve(jtj_check, rhs, dummy, 1e-10) != Status::kOk) {
    return Status::kIllConditioned;
  }
  if (!converged) return Status::kNotConverged;
  AccelCalibration cal;
  cal.bias_mps2 = {static_cast<Real>(theta[0]), static_cast<Real>(theta[1]),
                   static_cast<Real>(theta[2])};
  for (int i = 0; i < 3; ++i) cal.matrix[i][i] = static_cast<Real>(theta[3 + i]);
  *out = cal;
  return Status::kOk;
}

Status fit_accel_ellipsoid(Span<const Vec3> poses, Real gravity_mps2, AccelCalibration* out) {
  const Status st = check_poses(poses, 9);
  if (st != Status::kOk) return st;
  const double g = static_cast<double>(gravity_mps2);
  // Quadric A x^2 + B y^2 + C z^2 + 2D xy + 2E xz + 2F yz + 2G x + 2H y + 2I z = 1 in units
  // of g, fitted by linear least squares.
  double ata[9][9]{};
  double atb[9]{};
  for (const Vec3& p : poses) {
    const double x = static_cast<double>(p.x) / g;
    const double y = static_cast<double>(p.y) / g;
    const double z = static_cast<double>(p.z) / g;
    const double row[9] = {x * x, y * y, z * z, 2 * x * y, 2 * x * z, 2 * y * z, 2 * x, 2 * y, 2 * z};
    for (int a = 0; a < 9; ++a) {
      atb[a] += row[a];
      for (int b = 0; b < 9; ++b) ata[a][b] += row[a] * row[b];
    }
  }
  double q[9];
  if (dense::cholesky_solve(ata, atb, q, 1e-14) != Status::kOk) return Status::kIllConditioned;
  const double m[3][3] = {{q[0], q[3], q[4]}, {q[3], q[1], q[5]}, {q[4], q[5], q[2]}};
  const double u[3] = {q[6], q[7], q[8]};
  // Centre c = -M^-1 u, then (x - c)^T M (x - c) = 1 + c^T M c.
  double c[3];
  const double neg_u[3] = {-u[0], -u[1], -u[2]};
  if (dense::cholesky_solve(m, neg_u, c, 1e-12) != Status::kOk) return Status::kInsufficientData;
  double k = 1;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) k += c[i] * m[i][j] * c[j];
  }
  if (!(k > 0)) return Status::kInsufficientData;
  // S = sqrt(M / k): symmetric square root through the eigen-decomposition.
  double scaled[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) scaled[i][j] = m[i][j] / k;
  }
  double values[3];
  double vectors[3][3];
  dense::symmetric_eigen(scaled, values, vectors);
  for (double v : values) {
    if (!(v > 0)) return Status::kInsufficientData;
  }
  AccelCalibration cal;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int e = 0; e < 3; ++e) s += vectors[i][e] * std::sqrt(values[e]) * vectors[j][e];
      cal.matrix[i][j] = static_cast<Real>(s);
    }
  }
  cal.bias_mps2 = {static_cast<Real>(c[0] * g), static_cast<Real>(c[1] * g),
                   static_cast<Real>(c[2] * g)};
  *out = cal;
  return Status::kOk;
}

}  // namespace indoorfuse::imu
