// The metric kernels (metrics/inertial_kernels.h) against independent routes, on the product's
// multibody robots (the registry's built-ins panda, ur5, puma560, paper_arm and the generated
// chain, through MultibodyRobot::model()): G against the frame Jacobians (JᵀJ, J_vᵀJ_v +
// w² J_ωᵀJ_ω) and CRBA of the robot itself, the metric model's kinetic energy against ½ vᵀGv, the
// spray against the frame route −G⁻¹Jᵀ(J̇q̇) (the frame's classical acceleration; the weighted
// 6-vector for the pose metric) and −M⁻¹ rnea(q, v, 0) for the kinetic energy, the tangent map
// against the RNEA-derivative route, and the articulated-body pivots behind the singularity
// test (pivot_ratio ≥ 1/κ₂, the pivots of the reverse factorisation, near the 3R arm's singular
// sets). Ported from the kernels' prototype (/work/proto-metrics, REPORT.md); what the
// conformance suite checks through the Metric interface on every robot × metric (finite
// differences of the spray and of G, the Christoffel route, speed conservation, allocation) is
// not repeated here.
//
// Tolerances: a backward-stable solve of G a = b has relative forward error ≲ c ε κ₂(G), so two
// exact routes through a solve are compared to max(floor, 100 ε κ₂) of the sample's κ₂ (c = 100
// is generous for two O(n)-deep computations; the prototype measured ≤ 2.5 ε κ₂), and to the
// plain floor on well-conditioned samples (κ₂ ≤ 100). Pinocchio's precompiled algorithms are
// called with Eigen::Ref<const VectorXd> arguments (their explicit instantiations).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>
#include <pinocchio/algorithm/cholesky.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/energy.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

#include "core/params.h"
#include "metrics/inertial.h"
#include "metrics/inertial_kernels.h"
#include "metrics/metric.h"
#include "multibody_support.h"
#include "robots/multibody.h"
#include "robots/robot_model.h"
#include "test_support.h"

namespace geo::inertial {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using multibody::testing::report;
using tests::make_robot;
using VectorRef = Eigen::Ref<const VectorXd>;

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kPi = std::numbers::pi;

/// The product's multibody robots, made once.
const MultibodyRobot& robot(const std::string& name) {
  static std::vector<std::pair<std::string, std::unique_ptr<RobotModel>>> robots;
  for (const auto& [n, r] : robots) {
    if (n == name) return *r->multibody();
  }
  nlohmann::json node = {{"model", name}};
  if (name == "chain") node["n"] = 10;
  robots.emplace_back(name, make_robot(node));
  const MultibodyRobot* multibody = robots.back().second->multibody();
  if (multibody == nullptr) throw std::logic_error(name + " is not a multibody robot");
  return *multibody;
}

/// One robot × metric: the robot's Pinocchio model, its tip frame and the metric model.
struct Case {
  std::string name;
  const pinocchio::Model* robot = nullptr;
  pinocchio::FrameIndex tool = 0;
  MetricModelSpec spec;
  pinocchio::Model metric;
};

Case make_case(const std::string& robot_name, MetricInertia inertia, double w, double lambda) {
  const MultibodyRobot& r = robot(robot_name);
  Case c;
  c.robot = &r.model();
  c.tool = r.frame_id(0);
  c.spec.inertia = inertia;
  c.spec.frame = c.tool;
  c.spec.orientation_weight = w;
  c.spec.regularization = lambda;
  c.metric = make_metric_model(r.model(), c.spec);
  const char* kind = inertia == MetricInertia::kModel        ? "ke"
                     : inertia == MetricInertia::kFramePoint ? "arc"
                                                             : "pose";
  char name[128];
  std::snprintf(name, sizeof name, "%s/%s(w=%g,lambda=%g)", robot_name.c_str(), kind, w, lambda);
  c.name = name;
  return c;
}

/// λ > 0 wherever G is rank-deficient everywhere (arc length on more than 3 joints, pose on more
/// than 6); the PUMA's kinetic energy adds λ to the robot's own armature (its motor inertias).
const std::vector<Case>& cases() {
  static const std::vector<Case> all = [] {
    std::vector<Case> c;
    c.push_back(make_case("panda", MetricInertia::kModel, 0.0, 0.0));
    c.push_back(make_case("panda", MetricInertia::kFramePoint, 0.0, 1e-2));
    c.push_back(make_case("panda", MetricInertia::kFrameBody, 0.3, 1e-2));
    c.push_back(make_case("puma560", MetricInertia::kModel, 0.0, 1e-2));
    c.push_back(make_case("puma560", MetricInertia::kFrameBody, 1.0, 0.0));
    c.push_back(make_case("ur5", MetricInertia::kModel, 0.0, 0.0));
    c.push_back(make_case("ur5", MetricInertia::kFramePoint, 0.0, 1e-2));
    c.push_back(make_case("ur5", MetricInertia::kFrameBody, 0.5, 0.0));
    c.push_back(make_case("paper_arm", MetricInertia::kModel, 0.0, 0.0));
    c.push_back(make_case("paper_arm", MetricInertia::kFramePoint, 0.0, 0.0));
    c.push_back(make_case("paper_arm", MetricInertia::kFrameBody, 1.0, 0.0));
    c.push_back(make_case("chain", MetricInertia::kModel, 0.0, 0.0));
    c.push_back(make_case("chain", MetricInertia::kFramePoint, 0.0, 1e-2));
    c.push_back(make_case("chain", MetricInertia::kFrameBody, 0.5, 1e-2));
    return c;
  }();
  return all;
}

/// Random configurations inside the limits ([−π, π] where unbounded) and unit velocities.
class Sampler {
 public:
  explicit Sampler(unsigned seed) : rng_(seed) {}
  VectorXd configuration(const pinocchio::Model& model) {
    return multibody::testing::random_configuration(model, rng_);
  }
  VectorXd direction(Eigen::Index n) {
    std::normal_distribution<double> normal;
    VectorXd x(n);
    for (Eigen::Index i = 0; i < n; ++i) x[i] = normal(rng_);
    return x / x.norm();
  }
  MatrixXd matrix(Eigen::Index rows, Eigen::Index cols) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    MatrixXd m(rows, cols);
    for (Eigen::Index j = 0; j < cols; ++j) {
      for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = u(rng_);
    }
    return m;
  }

 private:
  std::mt19937 rng_;
};

double condition(const MatrixXd& G) {
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(G, Eigen::EigenvaluesOnly);
  return eig.eigenvalues()[G.rows() - 1] / eig.eigenvalues()[0];
}

double rel(const VectorXd& x, const VectorXd& ref) {
  const double scale = ref.norm();
  return scale > 0.0 ? (x - ref).norm() / scale : x.norm();
}

double rel(const MatrixXd& x, const MatrixXd& ref) {
  const double scale = ref.cwiseAbs().maxCoeff();
  return scale > 0.0 ? (x - ref).cwiseAbs().maxCoeff() / scale : x.cwiseAbs().maxCoeff();
}

MatrixXd tensor_of(const Case& c, KernelData& kd, const VectorXd& q) {
  MatrixXd G(c.metric.nv, c.metric.nv);
  tensor(c.metric, kd, q, G);
  return G;
}

/// G and the right-hand side b of G a = b by the frame route: Jacobians and the frame's
/// classical acceleration at q̈ = 0 on the robot's own model, or its CRBA and RNEA (gravity off)
/// for the kinetic energy; both + λ.
struct Reference {
  MatrixXd G;
  VectorXd b;
};

Reference reference(const Case& c, const VectorXd& q, const VectorXd& v) {
  const pinocchio::Model& robot = *c.robot;
  const Eigen::Index n = robot.nv;
  const double lambda = c.spec.regularization;
  const VectorXd zero = VectorXd::Zero(n);
  Reference ref;
  if (c.spec.inertia == MetricInertia::kModel) {
    pinocchio::Model free = robot;
    free.gravity.setZero();
    ref.G = multibody::testing::mass_matrix(robot, q);  // the robot's armature included
    ref.G.diagonal().array() += lambda;
    ref.b = -multibody::testing::inverse_dynamics(free, q, v, zero);
    return ref;
  }
  const MatrixXd J = multibody::testing::frame_jacobian(robot, q, c.tool);  // LOCAL_WORLD_ALIGNED
  pinocchio::Data d(robot);
  pinocchio::forwardKinematics(robot, d, VectorRef(q), VectorRef(v), VectorRef(zero));
  const pinocchio::Motion h =
      pinocchio::getFrameClassicalAcceleration(robot, d, c.tool, pinocchio::LOCAL_WORLD_ALIGNED);
  const auto Jv = J.topRows(3);
  const auto Jw = J.bottomRows(3);
  ref.G = Jv.transpose() * Jv;
  ref.b = -Jv.transpose() * h.linear();
  if (c.spec.inertia == MetricInertia::kFrameBody) {
    const double w2 = c.spec.orientation_weight * c.spec.orientation_weight;
    ref.G += w2 * Jw.transpose() * Jw;
    ref.b -= w2 * Jw.transpose() * h.angular();
  }
  ref.G.diagonal().array() += lambda;
  return ref;
}

// ---------------------------------------------------------------------------------------------
// G and the kinetic energy

TEST(InertialKernels, TensorAndEnergyMatchTheFrameRoute) {
  // Both routes sum O(n) products of O(1) factors: rounding ~ n ε relative.
  double worst_G = 0.0, worst_T = 0.0;
  Sampler s(1);
  for (const Case& c : cases()) {
    KernelData kd(c.metric);
    pinocchio::Data d(c.metric);
    for (int k = 0; k < 20; ++k) {
      const VectorXd q = s.configuration(c.metric);
      const VectorXd v = s.direction(c.metric.nv);
      const MatrixXd G = tensor_of(c, kd, q);
      const double err = rel(G, reference(c, q, v).G);
      worst_G = std::max(worst_G, err);
      EXPECT_LE(err, 1e-13) << c.name;
      // The design: T(metric model) = ½ vᵀ G v (Pinocchio's energy includes the armature).
      const double T = pinocchio::computeKineticEnergy(c.metric, d, VectorRef(q), VectorRef(v));
      const double half = 0.5 * v.dot(G * v);
      const double e = std::abs(T - half) / half;
      worst_T = std::max(worst_T, e);
      EXPECT_LE(e, 1e-13) << c.name;
    }
  }
  report("G vs frame route (max-norm relative)", worst_G);
  report("kinetic energy of the metric model vs 1/2 vT G v (relative)", worst_T);
}

TEST(InertialKernels, RegistryMetricsCarryTheKernelsMetricModel) {
  // InertialMetric (what the registry makes) on make_metric_model of the same spec: the same
  // model, so the conformance suite's checks of the metrics are checks of these kernels.
  const MultibodyRobot& panda = robot("panda");
  const std::vector<std::pair<nlohmann::json, MetricModelSpec>> subjects = {
      {{{"type", "kinetic_energy"}}, {MetricInertia::kModel, 0, 0.0, 0.0}},
      {{{"type", "arc_length"}, {"regularization", 1e-3}},
       {MetricInertia::kFramePoint, panda.frame_id(0), 0.0, 1e-3}},
      {{{"type", "pose"}, {"orientation_weight", 0.4}, {"regularization", 1e-3}},
       {MetricInertia::kFrameBody, panda.frame_id(0), 0.4, 1e-3}},
  };
  Sampler s(2);
  for (const auto& [node, spec] : subjects) {
    Params params(node, "metric", nullptr);
    const auto metric =
        metric_registry().find(params.string("type"), params.field("type")).make(params, panda);
    const auto* inertial = dynamic_cast<const InertialMetric*>(metric.get());
    ASSERT_NE(inertial, nullptr) << node.dump();
    const pinocchio::Model model = make_metric_model(panda.model(), spec);
    KernelData kd_metric(inertial->metric_model()), kd_model(model);
    MatrixXd G1(7, 7), G2(7, 7);
    for (int k = 0; k < 5; ++k) {
      const VectorXd q = s.configuration(model);
      tensor(inertial->metric_model(), kd_metric, q, G1);
      tensor(model, kd_model, q, G2);
      EXPECT_EQ((G1 - G2).cwiseAbs().maxCoeff(), 0.0) << node.dump();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The spray and its tangent map against exact routes

TEST(InertialKernels, SprayMatchesTheFrameRoute) {
  double worst_scaled = 0.0, worst = 0.0, worst_good = 0.0;
  Sampler s(3);
  for (const Case& c : cases()) {
    KernelData kd(c.metric);
    for (int k = 0; k < 20; ++k) {
      const VectorXd q = s.configuration(c.metric);
      const VectorXd v = s.direction(c.metric.nv);
      const Reference ref = reference(c, q, v);
      const double kappa = condition(ref.G);
      const VectorXd a_ref = ref.G.llt().solve(ref.b);
      VectorXd a(c.metric.nv);
      ASSERT_TRUE(spray(c.metric, kd, q, v, a)) << c.name << " kappa " << kappa;
      const double err = rel(a, a_ref);
      const double tol = std::max(1e-13, 100 * kEps * kappa);
      worst_scaled = std::max(worst_scaled, err / tol);
      worst = std::max(worst, err);
      EXPECT_LE(err, tol) << c.name << " kappa " << kappa;
      if (kappa <= 100) {
        worst_good = std::max(worst_good, err);
        EXPECT_LE(err, 1e-13) << c.name;
      }
    }
  }
  report("spray vs frame route, err / max(1e-13, 100 eps kappa2)", worst_scaled);
  report("spray vs frame route (relative), all samples", worst);
  report("spray vs frame route (relative), kappa2 <= 100", worst_good);
}

TEST(InertialKernels, TangentMatchesTheRneaDerivativeRoute) {
  // G a + c(q, v) = 0 with τ = RNEA(q, v, a) of the metric model, so at fixed a the tangent is
  // da = −G⁻¹ (∂τ/∂q dq + ∂τ/∂v dv) (computeRNEADerivatives, Eigen's LLT of G): exact, and
  // independent of ABA's derivatives. Differentiating a solve amplifies rounding by up to κ₂²:
  // tolerance max(1e-12, 100 ε κ₂²), and 1e-12 where κ₂ ≤ 100. This route also reaches
  // near-singular samples, where finite differences (the conformance suite's) cannot.
  double worst_scaled = 0.0, worst = 0.0, worst_good = 0.0;
  Sampler s(4);
  for (const Case& c : cases()) {
    const Eigen::Index n = c.metric.nv;
    KernelData kd(c.metric);
    pinocchio::Data d(c.metric);
    for (int k = 0; k < 20; ++k) {
      const VectorXd q = s.configuration(c.metric);
      const VectorXd v = s.direction(n);
      const MatrixXd dq = s.matrix(n, 3), dv = s.matrix(n, 3);
      VectorXd a(n);
      MatrixXd da(n, 3);
      ASSERT_TRUE(spray_tangent(c.metric, kd, q, v, dq, dv, a, da)) << c.name;
      const MatrixXd G = tensor_of(c, kd, q);
      const double kappa = condition(G);
      pinocchio::computeRNEADerivatives(c.metric, d, VectorRef(q), VectorRef(v), VectorRef(a));
      const MatrixXd y = d.dtau_dq * dq + d.dtau_dv * dv;
      const MatrixXd da_ref = -G.llt().solve(y);
      const double err = rel(da, da_ref);
      const double tol = std::max(1e-12, 100 * kEps * kappa * kappa);
      worst_scaled = std::max(worst_scaled, err / tol);
      worst = std::max(worst, err);
      EXPECT_LE(err, tol) << c.name << " kappa " << kappa;
      if (kappa <= 100) {
        worst_good = std::max(worst_good, err);
        EXPECT_LE(err, 1e-12) << c.name;
      }
    }
  }
  report("tangent vs RNEA-derivative route, err / max(1e-12, 100 eps kappa2^2)", worst_scaled);
  report("tangent vs RNEA-derivative route (relative), all samples", worst);
  report("tangent vs RNEA-derivative route (relative), kappa2 <= 100", worst_good);
}

// ---------------------------------------------------------------------------------------------
// The pivots and the singularity test

TEST(InertialKernels, PivotRatioBoundsTheInverseCondition) {
  // min D / max D ≥ 1/κ₂(G): the pivots are Schur complements of principal submatrices. Both
  // sides are computed in floating point, with absolute errors ~ε on these O(1) ratios: slack
  // 1e-14 absolute. Samples of every κ₂, the near-singular ones included.
  Sampler s(5);
  double lowest = std::numeric_limits<double>::infinity();
  for (const Case& c : cases()) {
    KernelData kd(c.metric);
    std::vector<double> factor;  // (min D / max D) · κ₂ ≥ 1
    for (int k = 0; k < 200; ++k) {
      const VectorXd q = s.configuration(c.metric);
      VectorXd a(c.metric.nv);
      spray(c.metric, kd, q, s.direction(c.metric.nv), a);
      const double ratio = pivot_ratio(kd.data, c.metric);
      const double inv_kappa = 1.0 / condition(tensor_of(c, kd, q));
      EXPECT_GE(ratio, inv_kappa - 1e-14) << c.name << " q = " << q.transpose();
      factor.push_back(ratio / inv_kappa);
    }
    std::sort(factor.begin(), factor.end());
    lowest = std::min(lowest, factor.front());
    std::printf("[ measured ] %-34s pivot ratio * kappa2: min %.3g, median %.3g, max %.3g\n",
                c.name.c_str(), factor.front(), factor[factor.size() / 2], factor.back());
  }
  report("min over all samples of pivot ratio * kappa2 (>= 1)", lowest);
}

TEST(InertialKernels, AbaPivotsAreTheReverseFactorisationPivots) {
  // Pinocchio's cholesky::decompose factors M = U D Uᵀ from the leaves (U unit upper
  // triangular); ABA's pivots are the same D (serial models of 1-DoF joints: one per joint).
  double worst = 0.0;
  Sampler s(6);
  for (const Case& c : cases()) {
    KernelData kd(c.metric);
    pinocchio::Data d(c.metric);
    const VectorXd zero = VectorXd::Zero(c.metric.nv);
    for (int k = 0; k < 5; ++k) {
      const VectorXd q = s.configuration(c.metric);
      VectorXd a(c.metric.nv);
      spray(c.metric, kd, q, zero, a);
      pinocchio::crba(c.metric, d, VectorRef(q), pinocchio::Convention::WORLD);
      pinocchio::cholesky::decompose(c.metric, d);
      VectorXd D_aba(c.metric.nv);
      for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(c.metric.njoints);
           ++j) {
        D_aba[c.metric.joints[j].idx_v()] = 1.0 / kd.data.joints[j].Dinv()(0, 0);
      }
      const double err = (D_aba - d.D).cwiseAbs().maxCoeff() / d.D.cwiseAbs().maxCoeff();
      worst = std::max(worst, err);
      EXPECT_LE(err, 1e-12) << c.name;
    }
  }
  report("ABA pivots 1/Dinv vs cholesky::decompose D (relative)", worst);
}

/// The 3R arm's arc-length singular configurations: stretched, folded, the wrist on the waist
/// axis, both.
const std::vector<std::pair<std::string, Eigen::Vector3d>>& arm_singularities() {
  static const std::vector<std::pair<std::string, Eigen::Vector3d>> all = {
      {"theta3 = 0 (stretched)", Eigen::Vector3d(0.3, 0.4, 0.0)},
      {"theta3 = pi (folded)", Eigen::Vector3d(0.3, 0.4, kPi)},
      {"wrist on the waist axis", Eigen::Vector3d(0.3, kPi / 3, kPi / 3)},
      {"both", Eigen::Vector3d(0.3, kPi / 2, 0.0)},
  };
  return all;
}

TEST(InertialKernels, RegularizationRemovesTheArcLengthSingularities) {
  // The conformance suite checks that the metric refuses these configurations; with λ > 0 the
  // same kernels must accept them (G + λI is positive definite everywhere) and stay finite.
  const Case arc = make_case("paper_arm", MetricInertia::kFramePoint, 0.0, 0.0);
  const Case arc_reg = make_case("paper_arm", MetricInertia::kFramePoint, 0.0, 1e-3);
  KernelData kd(arc.metric), kd_reg(arc_reg.metric);
  const VectorXd v = VectorXd::Constant(3, 0.5);
  VectorXd a(3);
  const MatrixXd dq = MatrixXd::Identity(3, 3), dv = MatrixXd::Zero(3, 3);
  MatrixXd da(3, 3);
  for (const auto& [what, q] : arm_singularities()) {
    EXPECT_FALSE(spray(arc.metric, kd, q, v, a)) << what;
    std::printf("[ measured ] %-28s pivot ratio %.3g\n", what.c_str(),
                pivot_ratio(kd.data, arc.metric));
    EXPECT_FALSE(spray_tangent(arc.metric, kd, q, v, dq, dv, a, da)) << what;
    EXPECT_TRUE(spray(arc_reg.metric, kd_reg, q, v, a)) << what << " with lambda";
    EXPECT_TRUE(a.allFinite()) << what;
    EXPECT_TRUE(spray_tangent(arc_reg.metric, kd_reg, q, v, dq, dv, a, da)) << what;
    EXPECT_TRUE(da.allFinite()) << what;
  }
}

TEST(InertialKernels, PivotRatioNearTheStretched3rArm) {
  // As the arm stretches (θ3 → 0) and as the wrist approaches the waist axis (r = c2 + c23 → 0)
  // the pivot ratio shrinks like 1/κ₂, stays above it, and the spray turns singular exactly
  // where it falls below the threshold. Informative columns: Eigen's LLT rcond (a 1-norm
  // estimate), which the prototype found unreliable once the factorisation breaks down.
  const Case arc = make_case("paper_arm", MetricInertia::kFramePoint, 0.0, 0.0);
  KernelData kd(arc.metric);
  VectorXd a(3);
  std::printf("[ measured ] %-10s %-9s %-10s %-10s %-10s %s\n", "approach", "distance", "minD/maxD",
              "1/kappa2", "LLT rcond", "spray");
  for (int e = 1; e <= 9; ++e) {
    const double t = std::pow(10.0, -e);
    for (int which = 0; which < 2; ++which) {
      // θ2 = 0.4: r ≈ 1.84 while θ3 → 0;  θ2 = π/3, θ3 = π/3 + t: r ≈ −t sin(2π/3).
      const VectorXd q =
          which == 0 ? Eigen::Vector3d(0.3, 0.4, t) : Eigen::Vector3d(0.3, kPi / 3, kPi / 3 + t);
      const bool ok = spray(arc.metric, kd, q, Eigen::Vector3d(0.5, 0.5, 0.5), a);
      const double ratio = pivot_ratio(kd.data, arc.metric);
      const MatrixXd G = tensor_of(arc, kd, q);
      const double inv_kappa = 1.0 / condition(G);
      // rcond of a failed factorisation is undefined (Eigen asserts in a Debug build): 0 then.
      const Eigen::LLT<MatrixXd> llt(G);
      const double llt_rcond = llt.info() == Eigen::Success ? llt.rcond() : 0.0;
      std::printf("[ measured ] %-10s %-9.1e %-10.3e %-10.3e %-10.3e %s\n",
                  which == 0 ? "theta3->0" : "r->0", t, ratio, inv_kappa, llt_rcond,
                  ok ? "regular" : "singular");
      // 1/κ₂ from the eigen-solver is itself noise below ~ε: the bound is checked to 1e-16.
      EXPECT_GE(ratio, inv_kappa * (1 - 1e-6) - 1e-16) << "t = " << t;
      EXPECT_EQ(ok, ratio >= kDefaultSingularRcond) << "t = " << t;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Argument checks

TEST(InertialKernels, InvalidArgumentsThrow) {
  const MultibodyRobot& arm = robot("paper_arm");
  const pinocchio::Model& model = arm.model();
  MetricModelSpec spec;
  spec.inertia = MetricInertia::kFramePoint;
  spec.frame = model.frames.size();
  EXPECT_THROW(make_metric_model(model, spec), std::invalid_argument);
  spec.frame = 0;  // the universe
  EXPECT_THROW(make_metric_model(model, spec), std::invalid_argument);
  spec.frame = arm.frame_id(0);
  spec.regularization = -1.0;
  EXPECT_THROW(make_metric_model(model, spec), std::invalid_argument);
  spec.regularization = 0.0;
  spec.orientation_weight = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(make_metric_model(model, spec), std::invalid_argument);
  spec.orientation_weight = 0.0;
  const pinocchio::Model metric = make_metric_model(model, spec);
  EXPECT_EQ(metric.gravity.toVector().norm(), 0.0);
  KernelData kd(metric);
  VectorXd a(3);
  const VectorXd wrong(2);
  EXPECT_THROW(spray(metric, kd, wrong, VectorXd::Zero(3), a), std::invalid_argument);
  MatrixXd da(3, 2);
  EXPECT_THROW(spray_tangent(metric, kd, VectorXd::Zero(3), VectorXd::Zero(3), MatrixXd::Zero(3, 2),
                             MatrixXd::Zero(3, 1), a, da),
               std::invalid_argument);
  MatrixXd G(2, 3);
  EXPECT_THROW(tensor(metric, kd, VectorXd::Zero(3), G), std::invalid_argument);
}

}  // namespace
}  // namespace geo::inertial
