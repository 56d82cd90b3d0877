// Shared helpers of the unit tests: random configurations of the paper's 3R arm, the paper's
// reachable case (model.md Finding 1) and central finite differences.
#pragma once

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include <Eigen/Core>

#include "metrics/arc_length.h"
#include "robots/paper_mobile_3r.h"

namespace geo::tests {

inline constexpr double kEps = std::numeric_limits<double>::epsilon();
/// Step of central differences: truncation (h²/6)|f'''| balances round-off ε|f|/h at h = ε^(1/3),
/// where both are ≈ ε^(2/3) ≈ 4e-11 relative to the scale of f and its derivatives.
inline const double kFdStep = std::cbrt(kEps);
/// Tolerance for central differences with kFdStep: √ε, some 400 times the ε^(2/3) error bound,
/// which leaves room for derivative scales of O(10) yet still exposes any mistake in a
/// derivative larger than ~1e-8 (a missing term or a wrong sign shows as O(1)).
inline constexpr double kFdTol = 1.5e-8;

/// The paper's end-effector targets (Section 5).
inline const Eigen::Vector3d kP1(1.1422, 0.0414, 1.4506);
inline const Eigen::Vector3d kP2(0.9327, 0.1968, 1.5304);

inline double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

inline Eigen::Vector3d random_angles(std::mt19937& rng) {
  const double pi = std::numbers::pi;
  return Eigen::Vector3d(uniform(rng, -pi, pi), uniform(rng, -pi, pi), uniform(rng, -pi, pi));
}

inline Eigen::Vector3d random_vector(std::mt19937& rng, double scale = 1.0) {
  return Eigen::Vector3d(uniform(rng, -scale, scale), uniform(rng, -scale, scale),
                         uniform(rng, -scale, scale));
}

/// Arbitrary link lengths, arm offset and platform pose.
inline PaperMobile3rParams random_params(std::mt19937& rng) {
  PaperMobile3rParams p;
  p.l2 = uniform(rng, 0.4, 1.6);
  p.l3 = uniform(rng, 0.4, 1.6);
  p.d = uniform(rng, -1.5, 1.5);
  p.h = uniform(rng, -1.5, 1.5);
  p.x = uniform(rng, -2.0, 2.0);
  p.y = uniform(rng, -2.0, 2.0);
  p.z = uniform(rng, -2.0, 2.0);
  p.phi = uniform(rng, -std::numbers::pi, std::numbers::pi);
  return p;
}

/// r = l2 c2 + l3 c23, the wrist's distance from the waist axis; det G = r² (l2 l3 s3)².
inline double wrist_radius(const PaperMobile3rParams& p, const Eigen::Vector3d& q) {
  return p.l2 * std::cos(q[1]) + p.l3 * std::cos(q[1] + q[2]);
}

/// True when q keeps `margin` (relative to the link lengths) away from both singular sets of
/// the arc-length metric: θ3 ∈ {0, π} and the wrist on the waist axis.
inline bool away_from_singularities(const PaperMobile3rParams& p, const Eigen::Vector3d& q,
                                    double margin) {
  return std::abs(std::sin(q[2])) > margin && std::abs(wrist_radius(p, q)) > margin * (p.l2 + p.l3);
}

/// A configuration drawn until it is `margin` away from the singular sets (margin <= 0.25, so
/// that such configurations exist for any link lengths).
inline Eigen::Vector3d random_regular_angles(std::mt19937& rng, const PaperMobile3rParams& p,
                                             double margin) {
  for (;;) {
    const Eigen::Vector3d q = random_angles(rng);
    if (away_from_singularities(p, q, margin)) return q;
  }
}

/// Central difference of a vector- or matrix-valued f along direction dir, step kFdStep.
template <class F>
auto central_difference(const F& f, const Eigen::VectorXd& x, const Eigen::VectorXd& dir)
    -> decltype(f(x)) {
  const Eigen::VectorXd plus = x + kFdStep * dir, minus = x - kFdStep * dir;
  return (f(plus) - f(minus)) / (2.0 * kFdStep);
}

/// Fourth-order central difference, step ε^(1/5): truncation (h⁴/30)|f⁽⁵⁾| and round-off
/// ~1.5 ε|f|/h are both ≈ ε^(4/5) ≈ 3e-13 relative, so functions whose higher derivatives are
/// large (the geodesic spray, which inverts G) keep a wide margin below kFdTol.
template <class F>
auto central_difference4(const F& f, const Eigen::VectorXd& x, const Eigen::VectorXd& dir)
    -> decltype(f(x)) {
  const double h = std::pow(kEps, 0.2);
  const Eigen::VectorXd p1 = x + h * dir, m1 = x - h * dir;
  const Eigen::VectorXd p2 = x + 2.0 * h * dir, m2 = x - 2.0 * h * dir;
  return (8.0 * (f(p1) - f(m1)) - (f(p2) - f(m2))) / (12.0 * h);
}

/// The paper's reachable reading: arm base at the platform centroid (d = h = 0), unit links.
struct PaperCase {
  PaperMobile3r robot{PaperMobile3rParams{.d = 0.0, .h = 0.0}};
  ArcLengthMetric metric{robot};

  Eigen::VectorXd ik(const Eigen::Vector3d& p, const char* elbow) const {
    const IkResult r = robot.inverse_kinematics(p, {{"elbow", elbow}});
    return r.ok ? Eigen::VectorXd(r.q) : Eigen::VectorXd();
  }
};

/// The paper's arm with the elbow locked at θ3: a task map R² → R³ (m > n), so that the
/// arc-length metric takes its general (non-3×3) code path. Its image is the sphere of radius
/// ρ = |l2 + l3 e^{iθ3}| about the shoulder, so pullback geodesics are great circles: their task
/// acceleration is centripetal, −(|ṗ|² / ρ²) (p − shoulder).
class FixedElbow final : public TaskMap {
 public:
  /// `arm` must outlive this map.
  FixedElbow(const PaperMobile3r& arm, double theta3) : arm_(arm), theta3_(theta3) {}
  int dof() const override { return 2; }
  int task_dim() const override { return 3; }
  void evaluate(VecIn q, TaskJet& jet) const override {
    TaskJet full;
    arm_.evaluate(Eigen::Vector3d(q[0], q[1], theta3_), full);
    jet.p = full.p;
    jet.J = full.J.leftCols(2);
    for (int k = 0; k < 2; ++k) jet.dJ[k] = full.dJ[k].leftCols(2);
  }
  void third_derivative_vv(VecIn q, VecIn v, TaskMat& T) const override {
    TaskMat full;
    arm_.third_derivative_vv(Eigen::Vector3d(q[0], q[1], theta3_), Eigen::Vector3d(v[0], v[1], 0.0),
                             full);
    T = full.leftCols(2);
  }
  double theta3() const { return theta3_; }

 private:
  const PaperMobile3r& arm_;
  double theta3_;
};

inline double max_abs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

/// Records a measured worst-case error in the test's XML report (--gtest_output=xml), so the
/// margin between an observed error and its tolerance stays visible.
inline void record(const std::string& key, double value) {
  std::ostringstream text;
  text.precision(3);
  text << value;
  ::testing::Test::RecordProperty(key, text.str());
}

}  // namespace geo::tests
