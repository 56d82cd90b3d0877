#pragma once

namespace geo {

/// The cubic Hermite basis of an interval [t_k, t_k + h], at s = (t − t_k) / h ∈ [0, 1]: the
/// cubic p with p(t_k) = y0, p'(t_k) = m0, p(t_k + h) = y1, p'(t_k + h) = m1 is
///
///   p(t)   = p[0] y0 + p[1] m0 + p[2] y1 + p[3] m1,
///   p'(t)  = dp[0] y0 + dp[1] m0 + dp[2] y1 + dp[3] m1,
///   p''(t) = ddp[0] y0 + ddp[1] m0 + ddp[2] y1 + ddp[3] m1,
///
/// with the weights of the slopes scaled by h (so m0, m1 are derivatives in t, not in s):
///
///   p   = 2s³ − 3s² + 1,      h (s³ − 2s² + s),   3s² − 2s³,        h (s³ − s²),
///   dp  = (6s² − 6s) / h,     3s² − 4s + 1,       (6s − 6s²) / h,   3s² − 2s,
///   ddp = (12s − 6) / h²,     (6s − 4) / h,       (6 − 12s) / h²,   (6s − 2) / h,
///
/// that is p[0] = (1 + 2s)(1 − s)², p[1] = h s (1 − s)², p[2] = s² (3 − 2s), p[3] = h s² (s − 1).
/// It reproduces every cubic exactly, and interpolates a smooth curve from its values and
/// derivatives at the ends with an O(h⁴) error. Used by RK4's dense output between its steps
/// (solvers/rk4.h; the order 4 of docs/theory.md eq T19 includes it) and by the Hermite–Simpson
/// collocation's interpolant of its nodes (solvers/collocation.h, solvers/no_slip_collocation.h).
///
/// The weights are evaluated as the expanded polynomials of the first three lines, which are
/// exact at both ends: p is y0 at s = 0 and y1 at s = 1, and p' is m0 and m1 there, without
/// round-off.
struct CubicHermite {
  double p[4];    ///< weights of (y0, m0, y1, m1) in p(t)
  double dp[4];   ///< in p'(t)
  double ddp[4];  ///< in p''(t)

  CubicHermite(double s, double h) {
    const double s2 = s * s, s3 = s2 * s;
    p[0] = 2 * s3 - 3 * s2 + 1;
    p[1] = (s3 - 2 * s2 + s) * h;
    p[2] = -2 * s3 + 3 * s2;
    p[3] = (s3 - s2) * h;
    dp[0] = (6 * s2 - 6 * s) / h;
    dp[1] = 3 * s2 - 4 * s + 1;
    dp[2] = (-6 * s2 + 6 * s) / h;
    dp[3] = 3 * s2 - 2 * s;
    ddp[0] = (12 * s - 6) / (h * h);
    ddp[1] = (6 * s - 4) / h;
    ddp[2] = (-12 * s + 6) / (h * h);
    ddp[3] = (6 * s - 2) / h;
  }

  /// p(t) from the ends' values y0, y1 and derivatives m0, m1 (scalars or Eigen vectors; an
  /// Eigen expression, to be assigned before its operands go).
  template <class Y0, class M0, class Y1, class M1>
  auto value(const Y0& y0, const M0& m0, const Y1& y1, const M1& m1) const {
    return p[0] * y0 + p[1] * m0 + p[2] * y1 + p[3] * m1;
  }
};

}  // namespace geo
