// The conformance suite of the Metric interface (metrics/metric.h): every identity a metric
// promises, checked on random and edge-case inputs for one robot × metric at a time. A robot or
// metric joins with one line in tests/test_conformance.cc (manif's MANIF_TEST is the model):
//
//   GEO_METRIC_CONFORMANCE(PandaPose, .robot = R"({"model": "panda"})",
//                          .metric = R"({"type": "pose", "regularization": 1e-3})");
//
// and the coverage test fails while a robot model or metric type of the registries has no case.
//
// Properties (one TEST_P each, conformance.cc), each over `samples` random (q, v):
//  1. G is symmetric and positive definite; tensor() and tensor_derivatives() give the same G.
//  2. The spray is a quadratic form in v: a(q, 0) = 0, a(q, −v) = a(q, v), a(q, 2v) = 4 a(q, v).
//  3. The spray equals the Christoffel route christoffel_acceleration() (metrics/christoffel.h).
//  4. acceleration_tangent() equals 4th-order central differences of acceleration() in
//     x = (q, v) along the 2n unit directions and 4 random unit ones; its a is acceleration()'s;
//     along (δq, δv) = (0, v) it is 2a (Euler's identity for a form of degree 2).
//  5. tensor_derivatives() equals 4th-order central differences of tensor(), and is symmetric.
//  6. The Christoffel symbols are metric-compatible, ∂_k g_ij = Γˡ_ki g_lj + Γˡ_kj g_il, and
//     symmetric, Γⁱ_kj = Γⁱ_jk (christoffel_second_kind(), tensor_derivatives()).
//  7. The speed q̇ᵀ G q̇ is conserved along the flow: Rk4 over GeodesicOde with 200 and 400 steps
//     on [0, 1] from ‖v₀‖ = flow_speed, sampled at t = 0, 0.1, …, 1.
//  8. The MetricData forms (tensor, acceleration, acceleration_tangent with 2n columns, speed)
//     do not allocate after warm-up (tests/allocation_counter.h; the convenience form, which
//     makes a MetricData, is the positive control).
//  9. acceleration() (both forms) and acceleration_tangent() return false at the declared
//     singular configurations.
//
// Samples. q is uniform inside the joint limits (1 % of each range in from finite limits,
// [−π, π] where a joint is unbounded), v uniform in [−1, 1]ⁿ. A draw is redrawn when the case's
// `regular` predicate rejects it (a margin from the singular sets the case knows of) and — for
// every property but positive definiteness, which is checked on every draw the predicate
// accepts — when κ₂(G) > max_condition (1e6 by default). The bound keeps the rounding-limited
// comparisons meaningful (the κ-scaled tolerances below stay ≲ 1e-7 there, far below the O(1)
// error of a wrong term); the contract at the singular configurations themselves is property
// 9's. The draws are deterministic (seeded by the case's name).
//
// Tolerances (Tolerances below; no shipped case overrides them). κ = κ₂(G) of the sample, n the
// joint count, ε the double epsilon.
//  1, 5. Symmetry to 1e-14 of the largest entry: every implementation builds G and ∂G symmetric
//     by construction (a mirrored triangle, JᵀJ, C + Cᵀ), so more than a few ulps is a bug.
//  2, 3, 4 (values). Two backward-stable solves of G a = b with b summed over O(n) terms differ
//     by ≲ c n ε κ relative (Higham, Accuracy and Stability of Numerical Algorithms, §7.1 and
//     §10.1), c of order one plus the cancellation in b: tolerance 100 n ε κ (measured c ≤ 8.5,
//     the PUMA's regularized arc length). The quadratic-form identities are exact in practice
//     (scaling v by −1 or 2 is exact in floating point) and are held to the same bound.
//  4 (finite differences). A smooth positive semi-definite G loses its smallest eigenvalue
//     quadratically at a singular set, so κ ~ δ⁻² at distance δ and the spray varies on the scale
//     ℓ = κ^(−1/2) (in radians; O(1) far from singular sets). Its rounding is ~ε κ relative. The
//     step (ε κ)^(1/5) ℓ balances truncation (h/ℓ)⁴ and rounding ε κ ℓ/h at ~(ε κ)^(4/5)
//     (3e-13 at κ = 1, 2e-8 at κ = 1e6), relative to S, the largest column norm of the exact
//     [∂a/∂q ∂a/∂v]. Tolerance 300 (ε κ)^(4/5): the stencil's constants (truncation ~4 for a pole
//     at distance ℓ, rounding 1.5 c) give ~20–40; the worst measured is 43 (PUMA arc length).
//     A wrong term shows as an O(1) relative error.
//  5. h = ε^(1/5): G is a trigonometric polynomial of frequency ≤ 2 in each angle, whatever κ,
//     so truncation ≤ 2⁵ h⁴/30 = (32/30) ε^(4/5), and rounding is 1.5 · n ε / h = 1.5 n ε^(4/5)
//     (G's entries rounded to ~n ε), relative to max(‖G‖_max, max_k ‖∂_k G‖_max). Tolerance
//     10 ε^(4/5) (32/30 + 1.5 n), ten times that model (1.7e-11 at n = 3, 2.4e-10 at n = 50).
//  6. Γ = G⁻¹ Γ₁ multiplied back by G: the residual of a backward-stable solve is ≲ c n ε ‖G‖ ‖Γ‖
//     whatever κ, so |∂_k g_ij − Γˡ_ki g_lj − Γˡ_kj g_il| ≤ 10 n ε (n ‖G‖_max max|Γ| + max|∂G|)
//     (measured c ≤ 0.84). Γⁱ_kj = Γⁱ_jk to 1e-14 of max|Γ|: the first-kind symbols are
//     symmetric by construction and each column is solved alike.
//  7. RK4's speed error is C h⁴: doubling the steps cuts it by 16. A run counts as resolved when
//     its joint speed stays below 4 ‖v₀‖ and κ ≤ max_condition at the output times; a resolved
//     run must drift less than 1e-6 in 400 steps and by at least 8× less than in 200 steps,
//     unless its 400-step drift is already at round-off (1e-12: the measured round-off level is
//     ~1e-15 to 1e-14, n ε in the speed's evaluation and ε per step). Runs the fixed step cannot
//     resolve (the 3R arm's straight lines near the waist axis speed up its waist joint without
//     bound) and runs that meet a singular G (a straight task-space line leaving the workspace)
//     are reported, not checked: the integrator, not the metric, sets their drift. At least two
//     of the `flows` runs must be resolved.
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Core>

namespace geo::conformance {

/// True where q keeps the case's margin from the singular sets it knows of.
using Regular = std::function<bool(const Eigen::VectorXd& q)>;

/// The tolerances of the properties (see the file comment for each derivation).
struct Tolerances {
  double symmetry = 1e-14;              ///< 1, 5: relative to the largest entry
  double solve = 100.0;                 ///< 2, 3, 4: C of C n ε κ₂
  double tangent = 300.0;               ///< 4: C of C (ε κ₂)^(4/5)
  double tensor_derivative = 10.0;      ///< 5: K of K ε^(4/5) (32/30 + 1.5 n)
  double compatibility = 10.0;          ///< 6: c of c n ε
  double christoffel_symmetry = 1e-14;  ///< 6: relative to max |Γ|
  double drift = 1e-6;                  ///< 7: resolved runs, 400 steps
  double order_ratio = 8.0;             ///< 7: drift(200) / drift(400) at least
  double drift_floor = 1e-12;           ///< 7: the drift's round-off level, ×100
};

/// One robot × metric of the suite. Designated initializers in this order; only name, robot and
/// metric are required.
struct MetricCase {
  /// The test-name prefix (set by GEO_METRIC_CONFORMANCE).
  std::string name;
  /// The config's `robot` object (JSON), as robot_registry() reads it.
  std::string robot;
  /// The config's `metric` object (JSON), as metric_registry() reads it.
  std::string metric;
  /// Configurations where G is singular: the accelerations must refuse them (property 9).
  std::vector<std::vector<double>> singular = {};
  /// A margin from known singular sets; empty: every draw inside the limits.
  Regular regular = {};
  /// Draws with κ₂(G) above this are redrawn (positive definiteness excepted).
  double max_condition = 1e6;
  /// Random (q, v) per property.
  int samples = 100;
  /// Geodesics integrated by property 7, and their initial joint speed ‖v₀‖.
  int flows = 8;
  double flow_speed = 1.0;
  Tolerances tol = {};
};

/// gtest prints a case by its name.
void PrintTo(const MetricCase& c, std::ostream* os);

/// Registers a case for the coverage test (which checks that every robot model and metric type
/// has one); returns it. Called by GEO_METRIC_CONFORMANCE.
const MetricCase& registered(const MetricCase& c);

/// Known singular sets, as `regular` predicates.
/// The 3R arm with links l2, l3 (paper_mobile_3r, paper_arm): |sin θ3| > margin and the wrist
/// radius |l2 c2 + l3 c23| > margin (l2 + l3) (arc length's two singular surfaces).
Regular paper_arm_regular(double margin, double l2 = 1.0, double l3 = 1.0);
/// The differential drive: |θr + θl| > margin (the exact wheel metric is singular at s = 0).
Regular wheel_regular(double margin);

/// The suite: one TEST_P per property (conformance.cc), instantiated by GEO_METRIC_CONFORMANCE.
class MetricConformance : public ::testing::TestWithParam<MetricCase> {};

}  // namespace geo::conformance

/// One line per robot × metric, at namespace geo::conformance scope: the case's name (a C++
/// identifier, the prefix of its test names), then the MetricCase fields as designated
/// initializers (.robot, .metric, then any of .singular, .regular, .max_condition, .samples,
/// .flows, .flow_speed, .tol).
#define GEO_METRIC_CONFORMANCE(Name, ...)                                    \
  INSTANTIATE_TEST_SUITE_P(Name, MetricConformance,                          \
                           ::testing::Values(::geo::conformance::registered( \
                               ::geo::conformance::MetricCase{.name = #Name, __VA_ARGS__})))
