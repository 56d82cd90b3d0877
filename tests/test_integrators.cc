// The classical RK4 integrator (observed order, its stability polynomial, node and dense output,
// failure statuses) and the quadrature and straightness measures.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <Eigen/Core>

#include "experiments/measures.h"
#include "integrator_test_support.h"
#include "solvers/rk4.h"
#include "test_support.h"

namespace geo {
namespace {

using tests::kEps;
using tests::Linear;
using tests::linspace;
using tests::Oscillator;
using tests::record;
using tests::Recorder;

/// Max error at t1 of RK4 with `steps` steps on the oscillator over [0, t1].
double oscillator_error(int steps, double t1) {
  Oscillator ode(1.3);
  Rk4 rk4(steps);
  Eigen::VectorXd y = ode.exact(0.0);
  const double ends[2] = {0.0, t1};
  const IntegrationResult r = rk4.integrate(ode, ends, y, nullptr);
  EXPECT_TRUE(r.ok()) << r.message;
  return (y - ode.exact(t1)).cwiseAbs().maxCoeff();
}

// ---------------------------------------------------------------------------------------------
// Accuracy

TEST(Rk4, ObservedOrderFourOnHarmonicOscillator) {
  // Global error C h⁴: halving h divides it by 16. The errors stay far above round-off
  // (≥ 1e-10 ≫ 400 steps · ε), so the ratio measures truncation only.
  const double t1 = 10.0;
  for (int steps : {50, 100, 200, 400}) {
    const double coarse = oscillator_error(steps, t1), fine = oscillator_error(2 * steps, t1);
    const double order = std::log2(coarse / fine);
    record("order_" + std::to_string(steps), order);
    EXPECT_GE(order, 3.8) << "steps " << steps << ": errors " << coarse << ", " << fine;
    EXPECT_LE(order, 4.2) << "steps " << steps << ": errors " << coarse << ", " << fine;
  }
}

TEST(Rk4, LinearProblemFollowsStabilityPolynomial) {
  // On y' = λy one RK4 step multiplies y by R(z) = 1 + z + z²/2 + z³/6 + z⁴/24, z = λh,
  // so after N steps y = R(z)^N y0 up to a few ε per step.
  Eigen::VectorXd lambda(4);
  lambda << -1.0, 0.5, -7.0, 2.0;
  Linear ode(lambda);
  const int steps = 16;
  const double t1 = 2.0, h = t1 / steps;
  Rk4 rk4(steps);
  Eigen::VectorXd y = Eigen::VectorXd::Ones(4);
  const double ends[2] = {0.0, t1};
  ASSERT_TRUE(rk4.integrate(ode, ends, y, nullptr).ok());
  for (int i = 0; i < 4; ++i) {
    const double z = lambda[i] * h;
    const double R = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
    const double expected = std::pow(R, steps);
    EXPECT_NEAR(y[i], expected, 8.0 * steps * kEps * std::abs(expected)) << "λ = " << lambda[i];
  }
}

TEST(Rk4, CountsOneRightHandSidePerStage) {
  // Four stages per step; the derivative at the end of a step is the next step's first stage.
  Oscillator ode(1.0);
  Rk4 rk4(37);
  Eigen::VectorXd y = ode.exact(0.0);
  const double ends[2] = {0.0, 1.0};
  const IntegrationResult r = rk4.integrate(ode, ends, y, nullptr);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.steps, 37);
  EXPECT_EQ(r.rhs_evaluations, 4 * 37);
  EXPECT_EQ(ode.calls, r.rhs_evaluations);
  EXPECT_EQ(r.t_reached, 1.0);
  EXPECT_TRUE(r.message.empty());
}

// ---------------------------------------------------------------------------------------------
// Output

TEST(Rk4, ObserverReportsNodeValuesExactly) {
  // With h = 1 every node time k is exact, so the state the observer sees at node k must be,
  // bit for bit, the state a k-step integration over [0, k] ends with; and the derivative it
  // receives must be F at that state.
  Oscillator ode(0.7);
  const int steps = 8;
  Rk4 rk4(steps);
  Eigen::VectorXd y = ode.exact(0.0);
  const std::vector<double> t_out = linspace(0.0, steps, steps);
  Recorder recorder;
  ASSERT_TRUE(rk4.integrate(ode, t_out, y, &recorder).ok());
  ASSERT_EQ(recorder.indices.size(), t_out.size());
  for (int k = 0; k <= steps; ++k) {
    const size_t i = static_cast<size_t>(k);
    EXPECT_EQ(recorder.indices[i], k);
    EXPECT_EQ(recorder.times[i], t_out[i]);
    Eigen::VectorXd y_k = ode.exact(0.0);
    if (k > 0) {
      Rk4 partial(k);
      const double ends[2] = {0.0, static_cast<double>(k)};
      ASSERT_TRUE(partial.integrate(ode, ends, y_k, nullptr).ok());
    }
    EXPECT_EQ(recorder.states[i], y_k) << "node " << k;
    Eigen::VectorXd f(2);
    ode.rhs(t_out[i], recorder.states[i], f);
    EXPECT_EQ(recorder.derivatives[i], f) << "node " << k;
  }
  EXPECT_EQ(recorder.states.back(), y) << "the last output is the returned state";
}

TEST(Rk4, DenseOutputBetweenNodesIsFourthOrder) {
  // Output times at fractions 0.3, 0.6, 0.2, 0.4, 0.8 of a step as the step halves: never a
  // node. Hermite interpolation of O(h⁴) node values is O(h⁴), so the max error over the
  // outputs must also fall 16-fold per halving.
  Oscillator ode(1.3);
  const double t1 = 6.0;
  const int outputs = 20;
  std::vector<double> t_out{0.0};
  for (int j = 0; j < outputs; ++j) t_out.push_back(t1 * (j + 0.3) / outputs);
  t_out.push_back(t1);
  double previous = 0.0;
  for (int steps = outputs; steps <= 16 * outputs; steps *= 2) {
    Rk4 rk4(steps);
    Eigen::VectorXd y = ode.exact(0.0);
    Recorder recorder;
    ASSERT_TRUE(rk4.integrate(ode, t_out, y, &recorder).ok());
    ASSERT_EQ(recorder.times.size(), t_out.size());
    double error = 0.0;
    for (size_t i = 1; i + 1 < t_out.size(); ++i) {
      EXPECT_EQ(recorder.times[i], t_out[i]);
      error = std::max(error, (recorder.states[i] - ode.exact(t_out[i])).cwiseAbs().maxCoeff());
      Eigen::VectorXd f(2);
      ode.rhs(t_out[i], recorder.states[i], f);
      EXPECT_EQ(recorder.derivatives[i], f) << "ydot is F at the interpolated state";
    }
    if (previous > 0.0) {
      const double order = std::log2(previous / error);
      record("order_" + std::to_string(steps), order);
      EXPECT_GE(order, 3.8) << "steps " << steps << ": errors " << previous << ", " << error;
      EXPECT_LE(order, 4.2) << "steps " << steps << ": errors " << previous << ", " << error;
    }
    previous = error;
  }
}

TEST(Rk4, DenseOutputReproducesCubicsExactly) {
  // y' = (1, 2t, 3t²) has the cubic solution (t, t², t³); RK4 is exact on it (its error term
  // involves the fourth derivative) and so is cubic Hermite interpolation, at any output time.
  class Polynomial final : public OdeSystem {
   public:
    int dimension() const override { return 3; }
    int rhs(double t, VecIn, VecOut ydot) override {
      ydot << 1.0, 2.0 * t, 3.0 * t * t;
      return 0;
    }
  } ode;
  Rk4 rk4(7);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(3);
  const std::vector<double> t_out{0.0, 0.05, 0.31, 0.5, 0.77, 1.0, 1.234, 1.5};
  Recorder recorder;
  ASSERT_TRUE(rk4.integrate(ode, t_out, y, &recorder).ok());
  ASSERT_EQ(recorder.states.size(), t_out.size());
  for (size_t i = 0; i < t_out.size(); ++i) {
    const double t = t_out[i];
    const Eigen::Vector3d expected(t, t * t, t * t * t);
    EXPECT_LE((recorder.states[i] - expected).cwiseAbs().maxCoeff(), 1e-14) << "t = " << t;
  }
}

// ---------------------------------------------------------------------------------------------
// Failures are statuses

/// The oscillator, failing with `code` (or returning NaN when code == 0) once t > t_fail.
class FailingOde final : public OdeSystem {
 public:
  FailingOde(double t_fail, int code) : t_fail_(t_fail), code_(code) {}
  int dimension() const override { return 2; }
  int rhs(double t, VecIn y, VecOut ydot) override {
    if (t > t_fail_ && code_ != 0) return code_;
    ydot[0] = y[1];
    ydot[1] = t > t_fail_ ? std::numeric_limits<double>::quiet_NaN() : -y[0];
    return 0;
  }

 private:
  double t_fail_;
  int code_;
};

TEST(Rk4, RightHandSideFailurePropagates) {
  for (int code : {1, -2}) {
    FailingOde ode(4.2, code);
    Rk4 rk4(8);  // h = 1: the step from t = 4 to 5 evaluates F at 4.5 > 4.2
    Eigen::VectorXd y(2);
    y << 1.0, 0.0;
    const double ends[2] = {0.0, 8.0};
    const IntegrationResult r = rk4.integrate(ode, ends, y, nullptr);
    EXPECT_EQ(r.status, IntegrationStatus::kRhsFailed);
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.message.find("right-hand side failed"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("code " + std::to_string(code)), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("t = 4.5"), std::string::npos) << r.message;
    EXPECT_EQ(r.t_reached, 4.0);
    EXPECT_EQ(r.steps, 4);
    // y is the state at t_reached, the same as integrating to t = 4 directly.
    Eigen::VectorXd y4(2);
    y4 << 1.0, 0.0;
    const double to4[2] = {0.0, 4.0};
    FailingOde healthy(100.0, code);
    Rk4 four(4);
    ASSERT_TRUE(four.integrate(healthy, to4, y4, nullptr).ok());
    EXPECT_EQ(y, y4);
  }
}

TEST(Rk4, NonFiniteStateReported) {
  {
    FailingOde ode(2.5, 0);  // F turns NaN past t = 2.5
    Rk4 rk4(8);
    Eigen::VectorXd y(2);
    y << 1.0, 0.0;
    const double ends[2] = {0.0, 8.0};
    const IntegrationResult r = rk4.integrate(ode, ends, y, nullptr);
    EXPECT_EQ(r.status, IntegrationStatus::kNonFinite);
    EXPECT_NE(r.message.find("non-finite"), std::string::npos) << r.message;
    EXPECT_EQ(r.t_reached, 2.0);
    EXPECT_TRUE(y.allFinite()) << "y keeps the last finite state";
  }
  {
    // y' = y², y(0) = 1 blows up at t = 1; fixed steps run on past it and overflow.
    class Blowup final : public OdeSystem {
     public:
      int dimension() const override { return 1; }
      int rhs(double, VecIn y, VecOut ydot) override {
        ydot[0] = y[0] * y[0];
        return 0;
      }
    } ode;
    Rk4 rk4(20);
    Eigen::VectorXd y = Eigen::VectorXd::Ones(1);
    const double ends[2] = {0.0, 10.0};
    const IntegrationResult r = rk4.integrate(ode, ends, y, nullptr);
    EXPECT_EQ(r.status, IntegrationStatus::kNonFinite) << r.message;
    EXPECT_LT(r.t_reached, 10.0);
  }
}

TEST(Rk4, InvalidArgumentsAreStatuses) {
  Oscillator ode(1.0);
  Eigen::VectorXd y = ode.exact(0.0);
  const double ends[2] = {0.0, 1.0}, backwards[2] = {1.0, 0.0}, one[1] = {0.0};
  Rk4 no_steps(0), rk4(10);
  for (const IntegrationResult& r :
       {no_steps.integrate(ode, ends, y, nullptr), rk4.integrate(ode, backwards, y, nullptr),
        rk4.integrate(ode, one, y, nullptr)}) {
    EXPECT_EQ(r.status, IntegrationStatus::kStepFailed);
    EXPECT_FALSE(r.message.empty());
    EXPECT_EQ(r.rhs_evaluations, 0);
  }
  EXPECT_EQ(ode.calls, 0);
  EXPECT_EQ(y, ode.exact(0.0)) << "y is left alone";
}

// ---------------------------------------------------------------------------------------------
// Measures (docs/theory.md §8)

TEST(Measures, IntegrateSamplesExactForCubics) {
  // ∫ (a + b t + c t² + d t³) over [t0, t1]; Simpson and its 3/8 closure are exact for cubics,
  // so only round-off (a few ε per sample) separates the sum from the antiderivative.
  const double a = 0.7, b = -1.3, c = 2.1, d = -0.9, t0 = -0.4, t1 = 1.1;
  const auto F = [&](double t) { return t * (a + t * (b / 2.0 + t * (c / 3.0 + t * d / 4.0))); };
  const double exact = F(t1) - F(t0);
  for (int intervals = 2; intervals <= 41; ++intervals) {
    Eigen::VectorXd f(intervals + 1);
    for (int i = 0; i <= intervals; ++i) {
      const double t = t0 + (t1 - t0) * i / intervals;
      f[i] = a + t * (b + t * (c + t * d));
    }
    EXPECT_NEAR(integrate_samples(f, t0, t1), exact, 1e-14)
        << intervals << " intervals (" << (intervals % 2 == 0 ? "even" : "odd") << ")";
  }
  // A single interval is the trapezoid rule: exact for lines.
  EXPECT_NEAR(integrate_samples(Eigen::Vector2d(1.0, 3.0), 0.0, 2.0), 4.0, 1e-15);
  EXPECT_EQ(integrate_samples(Eigen::VectorXd::Ones(1), 0.0, 1.0), 0.0);
}

TEST(Measures, IntegrateSamplesQuarticErrorConstants) {
  // For f = t⁴ on [0, 1] the rules' errors are exact multiples of f⁽⁴⁾ = 24 (the error terms
  // involve f⁽⁴⁾ only): a Simpson panel (width 2h) adds h⁵/90 · 24, a 3/8 panel (width 3h)
  // adds 3h⁵/80 · 24. This pins the weights and which panels are used, not just exactness.
  for (int intervals = 2; intervals <= 21; ++intervals) {
    const double h = 1.0 / intervals;
    Eigen::VectorXd f(intervals + 1);
    for (int i = 0; i <= intervals; ++i) f[i] = std::pow(i * h, 4);
    const int simpson_panels = intervals % 2 == 0 ? intervals / 2 : (intervals - 3) / 2;
    const int three_eighths_panels = intervals % 2 == 0 ? 0 : 1;
    const double h5 = std::pow(h, 5);
    const double expected =
        0.2 + simpson_panels * 24.0 * h5 / 90.0 + three_eighths_panels * 72.0 * h5 / 80.0;
    EXPECT_NEAR(integrate_samples(f, 0.0, 1.0), expected, 1e-15) << intervals << " intervals";
  }
}

TEST(Measures, StraightnessClosedForms) {
  // Points on a segment: 0, however they are spaced.
  Eigen::MatrixXd line(5, 3);
  const Eigen::RowVector3d a(1.0, -2.0, 0.5), b(-0.3, 0.4, 2.0);
  const double s[5] = {0.0, 0.1, 0.7, 0.4, 1.0};
  for (int i = 0; i < 5; ++i) line.row(i) = a + s[i] * (b - a);
  EXPECT_LE(straightness(line), 1e-15);

  // A circular arc of radius R through angle θ: the sagitta R (1 − cos(θ/2)) at the midpoint.
  const double R = 1.7, theta = 1.2;
  const int m = 41;  // odd, so the midpoint is a sample
  Eigen::MatrixXd arc(m, 3);
  for (int i = 0; i < m; ++i) {
    const double phi = -theta / 2.0 + theta * i / (m - 1);
    arc.row(i) << R * std::cos(phi), R * std::sin(phi), 0.3;
  }
  EXPECT_NEAR(straightness(arc), R * (1.0 - std::cos(theta / 2.0)), 1e-15);

  // The distance is to the segment, not the line: a point behind the start is measured from
  // the start.
  Eigen::MatrixXd behind(3, 3);
  behind << 0.0, 0.0, 0.0,  //
      -1.0, 1.0, 0.0,       //
      1.0, 0.0, 0.0;
  EXPECT_NEAR(straightness(behind), std::sqrt(2.0), 1e-15);

  // A closed path (the ends coincide): the largest distance from the common end, a diameter
  // for a full circle sampled through its antipode.
  Eigen::MatrixXd circle(9, 2);
  for (int i = 0; i < 9; ++i) {
    const double phi = 2.0 * std::numbers::pi * i / 8;
    circle.row(i) << std::cos(phi), std::sin(phi);
  }
  circle.row(8) = circle.row(0);
  EXPECT_NEAR(straightness(circle), 2.0, 1e-15);
}

}  // namespace
}  // namespace geo
