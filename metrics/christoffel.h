#pragma once

#include <vector>

#include <Eigen/Core>

#include "metrics/metric.h"

namespace geo {

/// The generic route from any metric's exact ∂G/∂q to its connection: the reference the sprays
/// are tested against (docs/theory.md eq T3), and the singularity test of endpoints. These
/// functions allocate; no solver calls them in a loop.

/// Reciprocal condition number (Eigen's 1-norm estimate) of G(q); 0 where G is not positive
/// definite. A metric counts as singular at q below its singular_rcond().
double metric_rcond(const Metric& metric, VecIn q);

/// Christoffel symbols of the first kind, gamma[m](k, j) = Γ_m,kj
/// = ½ (∂_j g_km + ∂_k g_jm − ∂_m g_kj); each gamma[m] is symmetric.
void christoffel_first_kind(const std::vector<Eigen::MatrixXd>& dG,
                            std::vector<Eigen::MatrixXd>& gamma);

/// Christoffel symbols of the second kind, gamma[i](k, j) = Γⁱ_kj = gⁱᵐ Γ_m,kj. Needs
/// metric.has_tensor_derivatives(). False where G is singular (reciprocal condition number below
/// the metric's singular_rcond()).
bool christoffel_second_kind(const Metric& metric, VecIn q, std::vector<Eigen::MatrixXd>& gamma);

/// qdd = −Γⁱ_kj v^k v^j from tensor_derivatives(), contracting first and solving once:
/// G qdd = −c with c_m = (Σ_k v_k ∂_k G) v − ½ vᵀ ∂_m G v. False where G is singular.
bool christoffel_acceleration(const Metric& metric, VecIn q, VecIn v, VecOut a);

}  // namespace geo
