// The library's finite-difference step (core/finite_difference.h): the rule as documented, and
// the accuracy it promises for central differences — about ε^(2/3) relative to the scale of f
// and its derivatives, at every magnitude of x — with the step near the balance of truncation
// and round-off (a step 8 times larger or smaller does worse).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/finite_difference.h"
#include "test_support.h"

namespace geo {
namespace {

using tests::kEps;
using tests::record;

/// g(u) with its derivative, a function of unit scale: f(x) = g(x / s) varies on the scale s.
struct UnitFunction {
  std::string name;
  std::function<double(double)> g, dg;
  double u_lo, u_hi;  ///< the sampled u = x / s, both signs unless u_lo > 0 is required
  bool both_signs;
};

const std::vector<UnitFunction>& unit_functions() {
  static const std::vector<UnitFunction> functions = {
      {"sin", [](double u) { return std::sin(u); }, [](double u) { return std::cos(u); }, 0.5, 2.0,
       true},
      {"exp", [](double u) { return std::exp(u); }, [](double u) { return std::exp(u); }, 0.5, 2.0,
       true},
      {"log", [](double u) { return std::log(u); }, [](double u) { return 1.0 / u; }, 0.5, 2.0,
       false},
      {"cube", [](double u) { return u * u * u; }, [](double u) { return 3.0 * u * u; }, 0.5, 2.0,
       true},
  };
  return functions;
}

/// The worst error over 101 points x = ±s u, u in [u_lo, u_hi], of the central difference of
/// f(x) = g(x / s) with step factor × central_difference_step(x), relative to the derivative's
/// scale max(1, |g'(u)|) / s.
double worst_error(const UnitFunction& f, double s, double factor) {
  double worst = 0.0;
  for (int i = 0; i <= 100; ++i) {
    const double u = f.u_lo + (f.u_hi - f.u_lo) * i / 100.0;
    for (const double sign : {1.0, -1.0}) {
      if (sign < 0.0 && !f.both_signs) continue;
      const double x = sign * s * u;
      const double h = factor * central_difference_step(x);
      const double fd = (f.g((x + h) / s) - f.g((x - h) / s)) / (2.0 * h);
      const double exact = f.dg(x / s) / s;
      worst = std::max(worst, std::abs(fd - exact) / (std::max(1.0, std::abs(f.dg(x / s))) / s));
    }
  }
  return worst;
}

TEST(FiniteDifference, StepIsTheCubeRootOfEpsilonScaledByMaxOneAbsX) {
  const double cbrt_eps = std::cbrt(kEps);
  EXPECT_NEAR(cbrt_eps, 6.055454e-6, 1e-12);
  for (const double x : {0.0, 0.5, -0.5, 1.0, -1.0})
    EXPECT_EQ(central_difference_step(x), cbrt_eps);
  for (const double x : {2.0, -3.5, 1e3, -1e8, 1e300}) {
    EXPECT_EQ(central_difference_step(x), cbrt_eps * std::abs(x)) << "x = " << x;
  }
  // x ± h differ from x by about h, far above the spacing of doubles near x (ε |x|).
  for (const double x : {0.0, 1.0, 1e6, 1e300}) {
    const double h = central_difference_step(x);
    EXPECT_GT((x + h) - x, 0.99 * h) << "x = " << x;
    EXPECT_GT(x - (x - h), 0.99 * h) << "x = " << x;
  }
}

TEST(FiniteDifference, CentralDifferenceIsAccurateToAboutEpsilonTwoThirdsAtEveryMagnitude) {
  // Truncation (h²/6)|f'''| and round-off ~ε|f|/h are each ≈ ε^(2/3) ≈ 3.7e-11 relative to the
  // scale of f at h = ε^(1/3) s; 1e-10 allows the constants (1/6, the rounding of x ± h and of f).
  for (const UnitFunction& f : unit_functions()) {
    for (const double s : {1.0, 1e2, 1e4, 1e8}) {
      const double worst = worst_error(f, s, 1.0);
      record("fd_" + f.name + "_scale_1e" + std::to_string(std::lround(std::log10(s))), worst);
      EXPECT_LE(worst, 1e-10) << f.name << ", scale " << s;
    }
  }
  // Below |x| = 1 the step is absolute, ε^(1/3): functions of unit scale there.
  double worst = 0.0;
  for (int i = 0; i <= 100; ++i) {
    const double x = -1.0 + 2.0 * i / 100.0;
    const double h = central_difference_step(x);
    worst =
        std::max(worst, std::abs((std::sin(x + h) - std::sin(x - h)) / (2.0 * h) - std::cos(x)));
    worst =
        std::max(worst, std::abs((std::exp(x + h) - std::exp(x - h)) / (2.0 * h) - std::exp(x)) /
                            std::exp(x));
  }
  record("fd_unit_interval", worst);
  EXPECT_LE(worst, 1e-10);
}

TEST(FiniteDifference, StepBalancesTruncationAgainstRoundOff) {
  // Eight times the step: truncation 64 times larger; an eighth: round-off 8 times larger.
  for (const UnitFunction& f : unit_functions()) {
    for (const double s : {1.0, 1e4}) {
      const double at = worst_error(f, s, 1.0);
      EXPECT_LT(at, worst_error(f, s, 8.0)) << f.name << ", scale " << s;
      EXPECT_LT(at, worst_error(f, s, 1.0 / 8.0)) << f.name << ", scale " << s;
    }
  }
}

}  // namespace
}  // namespace geo
