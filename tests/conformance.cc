// The properties of the conformance suite (tests/conformance.h, where each tolerance is
// derived), as TEST_Ps of MetricConformance, and the coverage test of the registries.
#include "conformance.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "allocation_counter.h"
#include "core/params.h"
#include "metrics/christoffel.h"
#include "metrics/metric.h"
#include "robots/robot_model.h"
#include "solvers/geodesic_ode.h"
#include "solvers/integrator.h"
#include "solvers/rk4.h"

namespace geo::conformance {

void PrintTo(const MetricCase& c, std::ostream* os) { *os << c.name; }

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<MetricCase>& cases() {
  static std::vector<MetricCase> all;
  return all;
}

}  // namespace

const MetricCase& registered(const MetricCase& c) {
  cases().push_back(c);
  return c;
}

Regular paper_arm_regular(double margin, double l2, double l3) {
  return [=](const VectorXd& q) {
    const double r = l2 * std::cos(q[1]) + l3 * std::cos(q[1] + q[2]);
    return std::abs(std::sin(q[2])) > margin && std::abs(r) > margin * (l2 + l3);
  };
}

Regular wheel_regular(double margin) {
  return [=](const VectorXd& q) { return std::abs(q[0] + q[1]) > margin; };
}

namespace {

// ---------------------------------------------------------------------------------------------
// The robot and metric of a case, and its samples (both made once per case and process)

struct Subject {
  std::unique_ptr<RobotModel> robot;
  std::unique_ptr<Metric> metric;
};

const Subject& subject(const MetricCase& c) {
  static std::map<std::string, Subject> cache;
  if (const auto it = cache.find(c.name); it != cache.end()) return it->second;
  Subject s;
  const nlohmann::json robot = nlohmann::json::parse(c.robot);
  const nlohmann::json metric = nlohmann::json::parse(c.metric);
  Params rp(robot, "robot", nullptr);
  s.robot = robot_registry().find(rp.string("model"), rp.field("model")).make(rp, "");
  rp.finish();
  Params mp(metric, "metric", nullptr);
  s.metric = metric_registry().find(mp.string("type"), mp.field("type")).make(mp, *s.robot);
  mp.finish();
  return cache.emplace(c.name, std::move(s)).first->second;
}

struct Sample {
  VectorXd q, v;
  double kappa = 0.0;  ///< κ₂(G(q))
};

struct Samples {
  std::vector<Sample> accepted;
  int draws = 0;
  int rejected_regular = 0;       ///< by the case's predicate
  int rejected_condition = 0;     ///< κ₂ > max_condition
  int not_positive = 0;           ///< λ_min(G) <= 0 on a draw the predicate accepts
  double min_eigen_ratio = kInf;  ///< λ_min / λ_max over the draws the predicate accepts
  VectorXd not_positive_q;
};

/// FNV-1a of the case's name: the same draws on every run (std::hash may differ by build).
std::uint64_t seed_of(const std::string& name) {
  std::uint64_t h = 1469598103934665603ull;
  for (const char ch : name) {
    h ^= static_cast<unsigned char>(ch);
    h *= 1099511628211ull;
  }
  return h;
}

std::pair<double, double> extreme_eigenvalues(const MatrixXd& G) {
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(G, Eigen::EigenvaluesOnly);
  return {eig.eigenvalues()[0], eig.eigenvalues()[G.rows() - 1]};
}

double condition(const MatrixXd& G) {
  const auto [lo, hi] = extreme_eigenvalues(G);
  return lo > 0.0 ? hi / lo : kInf;
}

const Samples& samples(const MetricCase& c) {
  static std::map<std::string, Samples> cache;
  if (const auto it = cache.find(c.name); it != cache.end()) return it->second;
  const Subject& s = subject(c);
  const Metric& metric = *s.metric;
  const int n = metric.dimension();
  const std::vector<JointInfo>& joints = s.robot->joints();
  std::mt19937_64 rng(seed_of(c.name));
  std::uniform_real_distribution<double> unit(-1.0, 1.0), fraction(0.0, 1.0);
  Samples out;
  MatrixXd G(n, n);
  const int max_draws = 50 * c.samples;
  while (static_cast<int>(out.accepted.size()) < c.samples && out.draws < max_draws) {
    ++out.draws;
    Sample x{VectorXd(n), VectorXd(n)};
    for (int i = 0; i < n; ++i) {
      const JointInfo& j = joints[static_cast<std::size_t>(i)];
      if (std::isfinite(j.lower) && std::isfinite(j.upper)) {
        const double margin = 0.01 * (j.upper - j.lower);
        x.q[i] = j.lower + margin + (j.upper - j.lower - 2.0 * margin) * fraction(rng);
      } else {
        x.q[i] = std::numbers::pi * unit(rng);
      }
      x.v[i] = unit(rng);
    }
    if (c.regular && !c.regular(x.q)) {
      ++out.rejected_regular;
      continue;
    }
    metric.tensor(x.q, G);
    const auto [lo, hi] = extreme_eigenvalues(G);
    out.min_eigen_ratio = std::min(out.min_eigen_ratio, lo / hi);
    if (!(lo > 0.0)) {
      ++out.not_positive;
      out.not_positive_q = x.q;
      continue;
    }
    x.kappa = hi / lo;
    if (x.kappa > c.max_condition) {
      ++out.rejected_condition;
      continue;
    }
    out.accepted.push_back(std::move(x));
  }
  return cache.emplace(c.name, std::move(out)).first->second;
}

// ---------------------------------------------------------------------------------------------
// Helpers

double max_abs(const MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

/// The worst value of an error over a test, with its tolerance: printed ("[ worst    ]") and
/// recorded in the XML report, so the margin stays visible.
class Worst {
 public:
  Worst(const MetricCase& c, std::string what) : case_(c.name), what_(std::move(what)) {}
  Worst(const Worst&) = delete;
  Worst& operator=(const Worst&) = delete;
  ~Worst() {
    if (count_ == 0) {
      std::printf("[ worst    ] %s %s: none compared\n", case_.c_str(), what_.c_str());
      return;
    }
    std::printf("[ worst    ] %s %s: %.3g (tolerance %.3g, ratio %.3g, %d compared)\n",
                case_.c_str(), what_.c_str(), worst_, tol_at_worst_, ratio_, count_);
    char text[64];
    std::snprintf(text, sizeof text, "%.3g", worst_);
    ::testing::Test::RecordProperty(what_, text);
  }
  /// Adds an error and its tolerance; returns whether it is within.
  bool add(double err, double tol) {
    // !(x <= y) rather than x > y, so that a NaN becomes the worst value.
    if (count_ == 0 || !(err / tol <= ratio_)) ratio_ = err / tol;
    if (count_ == 0 || !(err <= worst_)) {
      worst_ = err;
      tol_at_worst_ = tol;
    }
    ++count_;
    return err <= tol;
  }

 private:
  std::string case_, what_;
  double worst_ = 0.0, tol_at_worst_ = 0.0, ratio_ = 0.0;
  int count_ = 0;
};

/// Fourth-order central difference of f along t at 0 with step h: truncation (h⁴/30) |f⁽⁵⁾|,
/// rounding ~1.5 ε |f| / h.
template <class F>
VectorXd central4(const F& f, double h) {
  return (8.0 * (f(h) - f(-h)) - (f(2.0 * h) - f(-2.0 * h))) / (12.0 * h);
}
template <class F>
MatrixXd central4_matrix(const F& f, double h) {
  return (8.0 * (f(h) - f(-h)) - (f(2.0 * h) - f(-2.0 * h))) / (12.0 * h);
}

/// The relative tolerance of a comparison of two backward-stable solves with G (properties 2–4).
double solve_tolerance(const MetricCase& c, int n, double kappa) {
  return c.tol.solve * n * kEps * kappa;
}

/// Samples for the O(n⁴) compatibility test: all of them up to n ≈ 30, then a budget of
/// ~2e8 / n⁴ (at least 10).
int heavy_count(const MetricCase& c, int n) {
  const double n4 = std::pow(static_cast<double>(n), 4);
  return std::min(c.samples, std::max(10, static_cast<int>(2e8 / n4)));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// 1. G symmetric, positive definite, and the same from tensor() and tensor_derivatives()

TEST_P(MetricConformance, TensorIsSymmetricPositiveDefinite) {
  const MetricCase& c = GetParam();
  const Metric& metric = *subject(c).metric;
  const Samples& S = samples(c);
  const int n = metric.dimension();
  std::printf(
      "[ samples  ] %s: %zu accepted of %d draws (%d near declared singular sets, %d "
      "with kappa2 > %.0e); min lambda_min/lambda_max %.3g\n",
      c.name.c_str(), S.accepted.size(), S.draws, S.rejected_regular, S.rejected_condition,
      c.max_condition, S.min_eigen_ratio);
  EXPECT_EQ(S.not_positive, 0) << "G not positive definite at q = " << S.not_positive_q.transpose();
  ASSERT_EQ(static_cast<int>(S.accepted.size()), c.samples) << "too few regular samples";
  const auto data = metric.make_data();
  MatrixXd G(n, n), G2(n, n);
  std::vector<MatrixXd> dG(static_cast<std::size_t>(n), MatrixXd::Zero(n, n));
  Worst symmetry(c, "symmetry"), same(c, "tensor_vs_tensor_derivatives");
  for (const Sample& x : S.accepted) {
    metric.tensor(x.q, G, *data);
    const double scale = max_abs(G);
    EXPECT_TRUE(symmetry.add(max_abs(G - G.transpose()) / scale, c.tol.symmetry))
        << "q = " << x.q.transpose();
    if (metric.has_tensor_derivatives()) {
      metric.tensor_derivatives(x.q, G2, dG, *data);
      EXPECT_TRUE(same.add(max_abs(G2 - G) / scale, c.tol.symmetry)) << "q = " << x.q.transpose();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 2. The spray is a quadratic form in v (edge cases v = 0, −v, 2v)

TEST_P(MetricConformance, SprayIsQuadraticInVelocity) {
  const MetricCase& c = GetParam();
  const Metric& metric = *subject(c).metric;
  const Samples& S = samples(c);
  ASSERT_EQ(static_cast<int>(S.accepted.size()), c.samples);
  const int n = metric.dimension();
  const auto data = metric.make_data();
  VectorXd a(n), a_neg(n), a_two(n), a_zero(n);
  const VectorXd zero = VectorXd::Zero(n);
  Worst sign(c, "spray_even"), scale2(c, "spray_degree_2"), at_rest(c, "spray_at_rest");
  for (const Sample& x : S.accepted) {
    ASSERT_TRUE(metric.acceleration(x.q, x.v, a, *data)) << "q = " << x.q.transpose();
    ASSERT_TRUE(metric.acceleration(x.q, -x.v, a_neg, *data));
    ASSERT_TRUE(metric.acceleration(x.q, 2.0 * x.v, a_two, *data));
    ASSERT_TRUE(metric.acceleration(x.q, zero, a_zero, *data));
    const double tol = solve_tolerance(c, n, x.kappa);
    const double norm = a.norm();
    EXPECT_TRUE(sign.add((a_neg - a).norm() / norm, tol));
    EXPECT_TRUE(scale2.add((a_two - 4.0 * a).norm() / (4.0 * norm), tol));
    // a(q, 0) = 0: relative to the spray of a unit-size velocity.
    EXPECT_TRUE(at_rest.add(a_zero.norm() / (norm / x.v.squaredNorm()), tol));
  }
}

// ---------------------------------------------------------------------------------------------
// 3. spray = Christoffel route

TEST_P(MetricConformance, SprayEqualsChristoffelRoute) {
  const MetricCase& c = GetParam();
  const Metric& metric = *subject(c).metric;
  if (!metric.has_tensor_derivatives()) GTEST_SKIP() << "no tensor_derivatives()";
  const Samples& S = samples(c);
  ASSERT_EQ(static_cast<int>(S.accepted.size()), c.samples);
  const int n = metric.dimension();
  const auto data = metric.make_data();
  VectorXd a(n), a_christoffel(n);
  Worst worst(c, "spray_vs_christoffel");
  for (const Sample& x : S.accepted) {
    ASSERT_TRUE(metric.acceleration(x.q, x.v, a, *data)) << "q = " << x.q.transpose();
    ASSERT_TRUE(christoffel_acceleration(metric, x.q, x.v, a_christoffel));
    const double err = (a - a_christoffel).norm() / a_christoffel.norm();
    EXPECT_TRUE(worst.add(err, solve_tolerance(c, n, x.kappa)))
        << "kappa " << x.kappa << " q = " << x.q.transpose();
  }
}

// ---------------------------------------------------------------------------------------------
// 4. The tangent map against finite differences of the spray

TEST_P(MetricConformance, TangentMatchesFiniteDifferences) {
  const MetricCase& c = GetParam();
  const Metric& metric = *subject(c).metric;
  const Samples& S = samples(c);
  ASSERT_EQ(static_cast<int>(S.accepted.size()), c.samples);
  const int n = metric.dimension();
  constexpr int kRandom = 4;
  const int m = 2 * n + kRandom + 1;  // unit directions, random ones, then (0, v)
  const auto data = metric.make_data();
  const auto fd_data = metric.make_data();
  std::mt19937_64 rng(seed_of(c.name) + 4);
  std::normal_distribution<double> normal;
  VectorXd a(n), a_tangent(n);
  MatrixXd dq = MatrixXd::Zero(n, m), dv = MatrixXd::Zero(n, m), da(n, m);
  dq.leftCols(n).setIdentity();
  dv.middleCols(n, n).setIdentity();
  Worst value(c, "tangent_value"), euler(c, "tangent_euler"), unit(c, "tangent_fd_unit"),
      random(c, "tangent_fd_random");
  for (const Sample& x : S.accepted) {
    for (int j = 2 * n; j < 2 * n + kRandom; ++j) {
      VectorXd dir(2 * n);
      for (int i = 0; i < 2 * n; ++i) dir[i] = normal(rng);
      dir.normalize();
      dq.col(j) = dir.head(n);
      dv.col(j) = dir.tail(n);
    }
    dv.col(m - 1) = x.v;
    ASSERT_TRUE(metric.acceleration_tangent(x.q, x.v, dq, dv, a_tangent, da, *data))
        << "q = " << x.q.transpose();
    ASSERT_TRUE(metric.acceleration(x.q, x.v, a, *data));
    const double tol = solve_tolerance(c, n, x.kappa);
    EXPECT_TRUE(value.add((a_tangent - a).norm() / a.norm(), tol));
    double scale = 0.0;  // the largest column norm of [∂a/∂q ∂a/∂v]
    for (int j = 0; j < 2 * n; ++j) scale = std::max(scale, da.col(j).norm());
    EXPECT_TRUE(euler.add((da.col(m - 1) - 2.0 * a).norm() / (scale * x.v.norm()), tol));

    // The spray varies on the scale ℓ = κ^(-1/2); its rounding is ~ε κ relative: the step
    // (ε κ)^(1/5) ℓ balances truncation and rounding at ~(ε κ)^(4/5).
    const double h = std::pow(kEps * x.kappa, 0.2) / std::sqrt(x.kappa);
    const double fd_tol = c.tol.tangent * std::pow(kEps * x.kappa, 0.8);
    for (int j = 0; j < m - 1; ++j) {
      bool ok = true;
      const auto spray_at = [&](double t) {
        VectorXd out(n);
        ok = metric.acceleration(x.q + t * dq.col(j), x.v + t * dv.col(j), out, *fd_data) && ok;
        return out;
      };
      const VectorXd fd = central4(spray_at, h);
      ASSERT_TRUE(ok) << "spray refused near q = " << x.q.transpose();
      const double err = (fd - da.col(j)).norm() / scale;
      EXPECT_TRUE((j < 2 * n ? unit : random).add(err, fd_tol))
          << "column " << j << " kappa " << x.kappa << " q = " << x.q.transpose();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 5. ∂G/∂q_k against finite differences of G

TEST_P(MetricConformance, TensorDerivativesMatchFiniteDifferences) {
  const MetricCase& c = GetParam();
  const Metric& metric = *subject(c).metric;
  if (!metric.has_tensor_derivatives()) GTEST_SKIP() << "no tensor_derivatives()";
  const Samples& S = samples(c);
  ASSERT_EQ(static_cast<int>(S.accepted.size()), c.samples);
  const int n = metric.dimension();
  const auto data = metric.make_data();
  const auto fd_data = metric.make_data();
  MatrixXd G(n, n);
  std::vector<MatrixXd> dG(static_cast<std::size_t>(n), MatrixXd::Zero(n, n));
  const double h = std::pow(kEps, 0.2);
  const double tol = c.tol.tensor_derivative * std::pow(kEps, 0.8) * (32.0 / 30.0 + 1.5 * n);
  Worst worst(c, "dG_fd"), symmetric(c, "dG_symmetry");
  for (const Sample& x : S.accepted) {
    metric.tensor_derivatives(x.q, G, dG, *data);
    double scale = max_abs(G);
    for (const MatrixXd& d : dG) scale = std::max(scale, max_abs(d));
    for (int k = 0; k < n; ++k) {
      const MatrixXd& d = dG[static_cast<std::size_t>(k)];
      const auto tensor_at = [&](double t) {
        MatrixXd out(n, n);
        metric.tensor(x.q + t * VectorXd::Unit(n, k), out, *fd_data);
        return out;
      };
      EXPECT_TRUE(worst.add(max_abs(central4_matrix(tensor_at, h) - d) / scale, tol))
          << "k = " << k << " q = " << x.q.transpose();
      EXPECT_TRUE(symmetric.add(max_abs(d - d.transpose()) / scale, c.tol.symmetry));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 6. Metric compatibility and symmetry of the Christoffel symbols

TEST_P(MetricConformance, ChristoffelSymbolsAreMetricCompatibleAndSymmetric) {
  const MetricCase& c = GetParam();
  const Metric& metric = *subject(c).metric;
  if (!metric.has_tensor_derivatives()) GTEST_SKIP() << "no tensor_derivatives()";
  const Samples& S = samples(c);
  ASSERT_EQ(static_cast<int>(S.accepted.size()), c.samples);
  const int n = metric.dimension();
  const int count = heavy_count(c, n);
  MatrixXd G(n, n), A(n, n);
  std::vector<MatrixXd> dG, gamma;
  const double tol = c.tol.compatibility * n * kEps;
  Worst worst(c, "compatibility"), symmetric(c, "christoffel_symmetry");
  for (int s = 0; s < count; ++s) {
    const Sample& x = S.accepted[static_cast<std::size_t>(s)];
    metric.tensor_derivatives(x.q, G, dG);
    ASSERT_TRUE(christoffel_second_kind(metric, x.q, gamma)) << "q = " << x.q.transpose();
    double max_gamma = 0.0, max_dG = 0.0;
    for (int i = 0; i < n; ++i) {
      max_gamma = std::max(max_gamma, max_abs(gamma[static_cast<std::size_t>(i)]));
      max_dG = std::max(max_dG, max_abs(dG[static_cast<std::size_t>(i)]));
    }
    const double scale = n * max_abs(G) * max_gamma + max_dG;
    double err = 0.0, asym = 0.0;
    for (int k = 0; k < n; ++k) {
      // A(l, i) = Γˡ_ki: Γˡ_ki g_lj = (Aᵀ G)(i, j) and Γˡ_kj g_il = (G A)(i, j).
      for (int l = 0; l < n; ++l) A.row(l) = gamma[static_cast<std::size_t>(l)].row(k);
      const MatrixXd rhs = A.transpose() * G + G * A;
      err = std::max(err, max_abs(dG[static_cast<std::size_t>(k)] - rhs));
    }
    for (const MatrixXd& g : gamma) asym = std::max(asym, max_abs(g - g.transpose()));
    EXPECT_TRUE(worst.add(err / scale, tol)) << "q = " << x.q.transpose();
    EXPECT_TRUE(symmetric.add(asym / max_gamma, c.tol.christoffel_symmetry));
  }
}

// ---------------------------------------------------------------------------------------------
// 7. The speed is conserved along geodesics

namespace {

/// Max relative speed drift, max joint speed and max κ₂ at the output times of one integration.
class FlowObserver final : public OdeObserver {
 public:
  FlowObserver(const Metric& metric, int n) : metric_(metric), n_(n), data_(metric.make_data()) {}
  void at(int index, double, VecIn y, VecIn) override {
    const double s = metric_.speed(y.head(n_), y.segment(n_, n_), *data_);
    if (index == 0) s0_ = s;
    drift_ = std::max(drift_, relative_speed_change(s, s0_));
    v_max_ = std::max(v_max_, y.segment(n_, n_).norm());
    MatrixXd G(n_, n_);
    metric_.tensor(y.head(n_), G, *data_);
    kappa_max_ = std::max(kappa_max_, condition(G));
  }
  double drift() const { return drift_; }
  double v_max() const { return v_max_; }
  double kappa_max() const { return kappa_max_; }

 private:
  const Metric& metric_;
  int n_;
  std::unique_ptr<MetricData> data_;
  double s0_ = 0.0, drift_ = 0.0, v_max_ = 0.0, kappa_max_ = 0.0;
};

struct Flow {
  bool ok = false;
  double drift = 0.0, v_max = 0.0, kappa_max = 0.0;
};

Flow integrate(const Metric& metric, const VectorXd& q0, const VectorXd& v0, int steps) {
  const int n = metric.dimension();
  GeodesicOde ode(metric, GeodesicOde::Sensitivity::kNone);
  std::vector<double> t_out(11);
  for (std::size_t i = 0; i < t_out.size(); ++i) t_out[i] = 0.1 * static_cast<double>(i);
  t_out.back() = 1.0;
  FlowObserver observer(metric, n);
  Rk4 rk4(steps);
  VectorXd y(ode.dimension());
  ode.initial_state(q0, v0, y);
  const IntegrationResult r = rk4.integrate(ode, t_out, y, &observer);
  return {r.ok(), observer.drift(), observer.v_max(), observer.kappa_max()};
}

}  // namespace

TEST_P(MetricConformance, SpeedIsConservedAlongGeodesics) {
  const MetricCase& c = GetParam();
  const Metric& metric = *subject(c).metric;
  const Samples& S = samples(c);
  ASSERT_GE(static_cast<int>(S.accepted.size()), c.flows);
  int resolved = 0, fast = 0, singular = 0;
  Worst drift(c, "drift_400_resolved"), order(c, "drift_ratio_resolved");
  for (int r = 0; r < c.flows; ++r) {
    const Sample& x = S.accepted[static_cast<std::size_t>(r)];
    const VectorXd v0 = c.flow_speed * x.v / x.v.norm();
    const Flow coarse = integrate(metric, x.q, v0, 200);
    const Flow fine = integrate(metric, x.q, v0, 400);
    if (!coarse.ok || !fine.ok) {
      ++singular;
      continue;
    }
    std::printf(
        "[ flow     ] %s: drift %.3g (200 steps) %.3g (400 steps), max |v| / |v0| %.3g, "
        "max kappa2 %.3g\n",
        c.name.c_str(), coarse.drift, fine.drift, fine.v_max / c.flow_speed, fine.kappa_max);
    // drift(400) / drift(200) ≈ 1/16 at fourth order, unless already at round-off.
    const double ratio = fine.drift / coarse.drift;
    const bool at_roundoff = fine.drift <= c.tol.drift_floor;
    if (fine.v_max <= 4.0 * c.flow_speed && fine.kappa_max <= c.max_condition) {
      ++resolved;
      EXPECT_TRUE(drift.add(fine.drift, c.tol.drift)) << "q0 = " << x.q.transpose();
      EXPECT_TRUE(at_roundoff || order.add(ratio, 1.0 / c.tol.order_ratio))
          << "drift " << coarse.drift << " (200 steps), " << fine.drift
          << " (400 steps), q0 = " << x.q.transpose();
    } else {
      // Not resolved by 200 fixed steps (the joint speed grows, or G nears a singular set between
      // the output times): the integrator, not the metric, sets the drift. Reported only.
      ++fast;
      std::printf("[ flow     ] %s:   not resolved (drift ratio %.3g): not checked\n",
                  c.name.c_str(), ratio);
    }
  }
  std::printf("[ flows    ] %s: %d resolved, %d fast or ill-conditioned, %d met a singular G\n",
              c.name.c_str(), resolved, fast, singular);
  EXPECT_GE(resolved, 2) << fast << " runs not resolved, " << singular << " met a singular G";
}

// ---------------------------------------------------------------------------------------------
// 8. The MetricData forms do not allocate after warm-up

TEST_P(MetricConformance, WorkspaceFormsDoNotAllocate) {
#ifdef GEO_NO_ALLOCATION_COUNTER
  GTEST_SKIP() << "the sanitizer build has no counting allocator: ASan owns malloc "
                  "(docs/hardening.md)";
#endif
  const MetricCase& c = GetParam();
  const Metric& metric = *subject(c).metric;
  const Samples& S = samples(c);
  ASSERT_GE(S.accepted.size(), 5u);
  const int n = metric.dimension();
  const auto data = metric.make_data();
  MatrixXd G(n, n), dq = MatrixXd::Zero(n, 2 * n), dv = MatrixXd::Zero(n, 2 * n), da(n, 2 * n);
  dq.leftCols(n).setIdentity();
  dv.rightCols(n).setIdentity();
  VectorXd a(n);
  const Sample& first = S.accepted.front();
  // Warm-up: first calls may size workspaces (Pinocchio, Eigen).
  bool ok = metric.acceleration(first.q, first.v, a, *data) &&
            metric.acceleration_tangent(first.q, first.v, dq, dv, a, da, *data);
  metric.tensor(first.q, G, *data);
  double sink = metric.speed(first.q, first.v, *data);
  long tensor = 0, acceleration = 0, tangent = 0, speed = 0, control = 0;
  for (std::size_t s = 0; s < 5; ++s) {
    const Sample& x = S.accepted[s];
    {
      tests::Counting counting;
      metric.tensor(x.q, G, *data);
      tensor += counting.stop();
    }
    {
      tests::Counting counting;
      ok = metric.acceleration(x.q, x.v, a, *data) && ok;
      acceleration += counting.stop();
    }
    {
      tests::Counting counting;
      ok = metric.acceleration_tangent(x.q, x.v, dq, dv, a, da, *data) && ok;
      tangent += counting.stop();
    }
    {
      tests::Counting counting;
      sink += metric.speed(x.q, x.v, *data);
      speed += counting.stop();
    }
  }
  {
    // Positive control: the convenience form makes a MetricData, which the counter must see.
    tests::Counting counting;
    ok = metric.acceleration(first.q, first.v, a) && ok;
    control = counting.stop();
  }
  EXPECT_TRUE(ok);
  EXPECT_GT(sink, 0.0);
  EXPECT_GT(control, 0) << "the allocation counter is not live in this binary";
  EXPECT_EQ(tensor, 0) << "tensor";
  EXPECT_EQ(acceleration, 0) << "acceleration";
  EXPECT_EQ(tangent, 0) << "acceleration_tangent, 2n columns";
  EXPECT_EQ(speed, 0) << "speed";
}

// ---------------------------------------------------------------------------------------------
// 9. The spray refuses the declared singular configurations

TEST_P(MetricConformance, SprayRefusesSingularConfigurations) {
  const MetricCase& c = GetParam();
  if (c.singular.empty()) GTEST_SKIP() << "no singular configuration declared";
  const Metric& metric = *subject(c).metric;
  const int n = metric.dimension();
  const auto data = metric.make_data();
  std::mt19937_64 rng(seed_of(c.name) + 9);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  VectorXd a(n);
  MatrixXd dq = MatrixXd::Identity(n, n), dv = MatrixXd::Zero(n, n), da(n, n);
  for (const std::vector<double>& values : c.singular) {
    ASSERT_EQ(static_cast<int>(values.size()), n);
    const VectorXd q = Eigen::Map<const VectorXd>(values.data(), n);
    std::printf(
        "[ singular ] %s: q = (%s), metric_rcond %.3g\n", c.name.c_str(),
        [&] {
          std::string text;
          for (int i = 0; i < n; ++i) text += (i ? ", " : "") + std::to_string(q[i]);
          return text;
        }()
            .c_str(),
        metric_rcond(metric, q));
    for (int trial = 0; trial < 3; ++trial) {
      VectorXd v(n);
      for (int i = 0; i < n; ++i) v[i] = unit(rng);
      EXPECT_FALSE(metric.acceleration(q, v, a, *data)) << "q = " << q.transpose();
      EXPECT_FALSE(metric.acceleration(q, v, a)) << "q = " << q.transpose();
      EXPECT_FALSE(metric.acceleration_tangent(q, v, dq, dv, a, da, *data))
          << "q = " << q.transpose();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 10. Argument sizes are checked (metrics/metric.h: "The public methods check sizes and forward
// to the protected virtual ones"): every metric throws std::invalid_argument on a q, v, a, G or
// direction of the wrong size, instead of reading out of bounds.

TEST_P(MetricConformance, ArgumentSizesAreChecked) {
  const MetricCase& c = GetParam();
  const Metric& metric = *subject(c).metric;
  const int n = metric.dimension();
  const auto data = metric.make_data();
  // Every wrong-sized argument is a view into storage large enough for the right size, so a
  // metric that does not check writes and reads in bounds.
  const VectorXd q = VectorXd::Zero(n + 1), v = VectorXd::Ones(n + 1);
  VectorXd a(n), a_long(n + 1);
  MatrixXd G(n, n), G_big(n, n), dq = MatrixXd::Zero(n, 2), da(n, 2);
  const MatrixXd dv_wide = MatrixXd::Zero(n, 3);
  EXPECT_THROW(metric.tensor(q, G, *data), std::invalid_argument);
  EXPECT_THROW(metric.tensor(q.head(n), G_big.leftCols(n - 1), *data), std::invalid_argument);
  EXPECT_THROW((void)metric.acceleration(q, v.head(n), a, *data), std::invalid_argument);
  EXPECT_THROW((void)metric.acceleration(q.head(n), v, a, *data), std::invalid_argument);
  EXPECT_THROW((void)metric.acceleration(q.head(n), v.head(n), a_long, *data),
               std::invalid_argument);
  EXPECT_THROW((void)metric.acceleration_tangent(q.head(n), v.head(n), dq, dv_wide, a, da, *data),
               std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// The counter of property 8 sees both allocation routes in this binary

namespace {
/// Keeps a pointer observable so that the compiler cannot elide an allocation.
void* volatile g_sink = nullptr;
}  // namespace

TEST(MetricConformanceAllocationCounter, SeesOperatorNewAndEigensMalloc) {
#ifdef GEO_NO_ALLOCATION_COUNTER
  GTEST_SKIP() << "the sanitizer build has no counting allocator: ASan owns malloc "
                  "(docs/hardening.md)";
#endif
  long via_new = 0, via_eigen = 0, none = 0;
  {
    tests::Counting counting;
    auto p = std::make_unique<int>(3);
    g_sink = p.get();
    via_new = counting.stop();
  }
  {
    tests::Counting counting;
    VectorXd x(7);  // Eigen's dynamic storage: std::malloc
    g_sink = x.data();
    via_eigen = counting.stop();
  }
  {
    tests::Counting counting;
    Eigen::Matrix<double, 7, 1> x;  // fixed size, on the stack
    g_sink = x.data();
    none = counting.stop();
  }
  EXPECT_EQ(via_new, 1);
  EXPECT_EQ(via_eigen, 1);
  EXPECT_EQ(none, 0);
}

// ---------------------------------------------------------------------------------------------
// Coverage: every robot model and metric type of the registries has a case

TEST(MetricConformanceCoverage, EveryRobotModelAndMetricTypeHasACase) {
  std::set<std::string> robots, metrics;
  for (const MetricCase& c : cases()) {
    robots.insert(nlohmann::json::parse(c.robot).at("model").get<std::string>());
    metrics.insert(nlohmann::json::parse(c.metric).at("type").get<std::string>());
  }
  // The generic descriptions are exercised through the built-ins made from them: urdf (panda,
  // ur5) and dh (puma560, paper_arm).
  const std::set<std::string> generic = {"urdf", "dh"};
  for (const auto& entry : robot_registry().entries()) {
    if (generic.count(entry.name) == 0) {
      EXPECT_EQ(robots.count(entry.name), 1u) << "robot model " << entry.name << " has no case";
    }
  }
  for (const auto& entry : metric_registry().entries()) {
    EXPECT_EQ(metrics.count(entry.name), 1u) << "metric " << entry.name << " has no case";
  }
  EXPECT_GE(cases().size(), robots.size());
}

}  // namespace geo::conformance
