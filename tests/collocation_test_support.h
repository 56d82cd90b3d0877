// What the suites of the two transcriptions (test_collocation.cc, test_no_slip_collocation.cc)
// share: options, the dense matrices of a transcription's sparse derivatives, the
// second-difference check of its Lagrangian Hessian, observed orders and the reports of the caps
// (their grids are test_support.h's sample_times).
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Core>

#include "solvers/collocation.h"
#include "test_support.h"

namespace geo::tests {

/// The default options with `nodes` and `scheme`.
inline CollocationOptions collocation_options(int nodes, CollocationScheme scheme) {
  CollocationOptions o;
  o.nodes = nodes;
  o.scheme = scheme;
  return o;
}

/// "HermiteSimpson" or "Trapezoidal", for the names of parameterised tests.
inline std::string scheme_name(CollocationScheme scheme) {
  return scheme == CollocationScheme::kHermiteSimpson ? "HermiteSimpson" : "Trapezoidal";
}

/// The constraint Jacobian of `nlp` at x, dense.
template <class Transcription>
Eigen::MatrixXd dense_jacobian(Transcription& nlp, const Eigen::VectorXd& x) {
  const int nnz = nlp.jacobian_nonzeros();
  std::vector<int> rows(static_cast<size_t>(nnz)), cols(static_cast<size_t>(nnz));
  std::vector<double> values(static_cast<size_t>(nnz));
  nlp.jacobian_structure(rows.data(), cols.data());
  EXPECT_TRUE(nlp.evaluate(x.data()));
  nlp.jacobian(values.data());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nlp.constraints(), nlp.variables());
  for (size_t e = 0; e < values.size(); ++e) J(rows[e], cols[e]) += values[e];
  return J;
}

/// The symmetric Lagrangian Hessian whose lower triangle `fill(values)` writes in the order of
/// nlp.hessian_structure(), dense; checks that the structure names each entry once.
template <class Transcription, class Fill>
Eigen::MatrixXd dense_hessian(const Transcription& nlp, const Fill& fill) {
  const int nnz = nlp.hessian_nonzeros();
  std::vector<int> rows(static_cast<size_t>(nnz)), cols(static_cast<size_t>(nnz));
  std::vector<double> values(static_cast<size_t>(nnz));
  nlp.hessian_structure(rows.data(), cols.data());
  EXPECT_TRUE(fill(values.data()));
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nlp.variables(), nlp.variables());
  Eigen::MatrixXi seen = Eigen::MatrixXi::Zero(nlp.variables(), nlp.variables());
  for (size_t e = 0; e < values.size(); ++e) {
    EXPECT_GE(rows[e], cols[e]) << "lower triangle only";
    EXPECT_EQ(seen(rows[e], cols[e])++, 0) << "entry (" << rows[e] << ", " << cols[e] << ") twice";
    H(rows[e], cols[e]) += values[e];
    if (rows[e] != cols[e]) H(cols[e], rows[e]) += values[e];
  }
  return H;
}

/// The largest relative error of wᵀ H u against the polarised second difference of the
/// Lagrangian `L` at x, step ε^(1/4) (truncation and round-off both ~ε^(1/2) relative,
/// independent of the derivative code), over 20 random pairs (u, w) drawn from `rng`.
template <class Lagrangian>
double worst_hessian_error(const Lagrangian& L, const Eigen::MatrixXd& H, const Eigen::VectorXd& x,
                           std::mt19937& rng) {
  const double h = std::pow(kEps, 0.25);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd u(x.size()), w(x.size());
    for (int i = 0; i < u.size(); ++i) {
      u[i] = uniform(rng, -1.0, 1.0);
      w[i] = uniform(rng, -1.0, 1.0);
    }
    const double fd = (L(x + h * u + h * w) - L(x + h * u - h * w) - L(x - h * u + h * w) +
                       L(x - h * u - h * w)) /
                      (4.0 * h * h);
    worst = std::max(worst, std::abs(fd - w.dot(H * u)) / (1.0 + std::abs(fd)));
  }
  return worst;
}

/// The errors of successive halvings of h fall by 2^order: each observed order log2(e_i /
/// e_{i+1}), recorded as "<name>_order_<i>", within 0.5 of `order`.
inline void expect_observed_orders(const std::vector<double>& errors, double order,
                                   const std::string& name) {
  for (size_t i = 0; i + 1 < errors.size(); ++i) {
    const double observed = std::log2(errors[i] / errors[i + 1]);
    record(name + "_order_" + std::to_string(i), observed);
    EXPECT_GT(observed, order - 0.5) << "errors " << errors[i] << " -> " << errors[i + 1];
    EXPECT_LT(observed, order + 0.5) << "errors " << errors[i] << " -> " << errors[i + 1];
  }
}

/// A solve capped at one iteration says so.
inline void expect_iteration_cap(const BvpResult& r) {
  EXPECT_EQ(r.status, SolveStatus::kMaxIterations) << r.message;
  EXPECT_EQ(r.iterations, 1);
  EXPECT_NE(r.message.find("Maximum_Iterations_Exceeded"), std::string::npos) << r.message;
}

/// A solve past max_time_s says so: Ipopt's CPU-time cap or the wall-time stop of the iteration
/// callback.
inline void expect_time_limit(const BvpResult& r) {
  EXPECT_EQ(r.status, SolveStatus::kTimeLimit) << r.message;
  const bool named = r.message.find("Maximum_CpuTime_Exceeded") != std::string::npos ||
                     r.message.find("max_time_s") != std::string::npos;
  EXPECT_TRUE(named) << r.message;
}

}  // namespace geo::tests
