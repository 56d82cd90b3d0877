// The cubic Hermite basis (core/hermite.h) of RK4's dense output and of Hermite–Simpson
// collocation's interpolant: its end conditions, that it reproduces cubics and their first two
// derivatives, and that its derivative weights are those of its values.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include <Eigen/Core>

#include "core/hermite.h"

namespace geo {
namespace {

/// c(t) = a + b t + c t² + d t³ and its first two derivatives.
struct Cubic {
  double a, b, c, d;
  double value(double t) const { return a + t * (b + t * (c + t * d)); }
  double slope(double t) const { return b + t * (2.0 * c + t * 3.0 * d); }
  double curvature(double t) const { return 2.0 * c + 6.0 * d * t; }
};

TEST(CubicHermite, InterpolatesTheEndsExactly) {
  for (double h : {1.0, 0.25, 3.7e-3}) {
    const CubicHermite start(0.0, h), end(1.0, h);
    // p(t_k) = y0, p'(t_k) = m0; p(t_k + h) = y1, p'(t_k + h) = m1, with no round-off.
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(start.p[i], i == 0 ? 1.0 : 0.0) << "h " << h << ", i " << i;
      EXPECT_EQ(end.p[i], i == 2 ? 1.0 : 0.0) << "h " << h << ", i " << i;
      EXPECT_EQ(start.dp[i], i == 1 ? 1.0 : 0.0) << "h " << h << ", i " << i;
      EXPECT_EQ(end.dp[i], i == 3 ? 1.0 : 0.0) << "h " << h << ", i " << i;
    }
  }
}

TEST(CubicHermite, ReproducesCubicsAndTheirDerivatives) {
  // Any cubic on [t_k, t_k + h] is its own cubic Hermite interpolant: p, p' and p'' from the
  // ends' values and slopes are the cubic's at every s, up to round-off.
  const Cubic cubics[] = {{1.0, 0.0, 0.0, 0.0}, {0.0, 1.0, 0.0, 0.0},   {0.0, 0.0, 1.0, 0.0},
                          {0.0, 0.0, 0.0, 1.0}, {0.3, -1.7, 2.9, -0.8}, {-2.0, 0.5, 4.0, 3.25}};
  for (const Cubic& f : cubics) {
    for (const auto& [t_k, h] : {std::pair{0.0, 1.0}, std::pair{0.4, 0.2}, std::pair{-1.3, 2.5}}) {
      const double t1 = t_k + h;
      const double y0 = f.value(t_k), m0 = f.slope(t_k), y1 = f.value(t1), m1 = f.slope(t1);
      for (double s : {0.0, 0.1, 0.25, 1.0 / 3.0, 0.5, 0.77, 0.999, 1.0}) {
        SCOPED_TRACE(testing::Message() << "cubic (" << f.a << ", " << f.b << ", " << f.c << ", "
                                        << f.d << "), t_k " << t_k << ", h " << h << ", s " << s);
        const CubicHermite b(s, h);
        const double t = t_k + s * h;
        const double p = b.value(y0, m0, y1, m1);
        const double dp = b.dp[0] * y0 + b.dp[1] * m0 + b.dp[2] * y1 + b.dp[3] * m1;
        const double ddp = b.ddp[0] * y0 + b.ddp[1] * m0 + b.ddp[2] * y1 + b.ddp[3] * m1;
        const double scale = 1.0 + std::abs(y0) + std::abs(y1) + h * (std::abs(m0) + std::abs(m1));
        EXPECT_NEAR(p, f.value(t), 1e-14 * scale);
        EXPECT_NEAR(dp, f.slope(t), 1e-13 * scale / h);
        EXPECT_NEAR(ddp, f.curvature(t), 1e-12 * scale / (h * h));
      }
    }
  }
}

TEST(CubicHermite, DerivativeWeightsAreThoseOfTheValues) {
  // d/dt = (1/h) d/ds: central differences of p in s against dp, and of dp against ddp. The
  // weights are cubics in s, so the differences are exact up to a step² term of the third
  // derivative (and round-off).
  const double h = 0.3, step = 1e-5;
  for (double s : {0.05, 0.2, 0.5, 0.61, 0.95}) {
    const CubicHermite b(s, h), minus(s - step, h), plus(s + step, h);
    for (int i = 0; i < 4; ++i) {
      const double dp = (plus.p[i] - minus.p[i]) / (2.0 * step * h);
      const double ddp = (plus.dp[i] - minus.dp[i]) / (2.0 * step * h);
      EXPECT_NEAR(dp, b.dp[i], 1e-8 * (1.0 + std::abs(b.dp[i]))) << "s " << s << ", i " << i;
      EXPECT_NEAR(ddp, b.ddp[i], 1e-6 * (1.0 + std::abs(b.ddp[i]))) << "s " << s << ", i " << i;
    }
    // The values' weights of y0 and y1 sum to 1 (constants are reproduced), and so their
    // derivatives to 0.
    EXPECT_NEAR(b.p[0] + b.p[2], 1.0, 1e-15) << "s " << s;
    EXPECT_NEAR(b.dp[0] + b.dp[2], 0.0, 1e-14) << "s " << s;
    EXPECT_NEAR(b.ddp[0] + b.ddp[2], 0.0, 1e-12) << "s " << s;
  }
}

TEST(CubicHermite, CombinesVectorsElementwise) {
  // value() on Eigen vectors is value() on each element.
  Eigen::Vector3d y0(1.0, -2.0, 0.5), m0(0.1, 3.0, -1.0), y1(2.0, 0.0, 4.0), m1(-0.3, 1.0, 2.0);
  const CubicHermite b(0.37, 0.8);
  const Eigen::Vector3d p = b.value(y0, m0, y1, m1);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(p[i], b.value(y0[i], m0[i], y1[i], m1[i])) << i;
}

}  // namespace
}  // namespace geo
