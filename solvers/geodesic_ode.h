#pragma once

#include "metrics/metric.h"
#include "solvers/integrator.h"

namespace geo {

/// The geodesic equation as a first-order system, y = (q, v), ẏ = (v, −Γ(q)(v, v)), optionally
/// with its variational equations for the sensitivities S = ∂(q, v)/∂v(0):
///   y = (q, v, vec Sq, vec Sv),  Ṡq = Sv,  Ṡv = ∂a/∂q Sq + ∂a/∂v Sv,
/// with Sq(0) = 0, Sv(0) = I, so that Sq(1) is the exact Jacobian of the shooting residual.
/// A singular metric makes rhs() return −1 and is remembered for the status message.
class GeodesicOde final : public OdeSystem {
 public:
  GeodesicOde(const Metric& metric, bool with_sensitivities);

  int dimension() const override { return dimension_; }
  int rhs(double t, VecIn y, VecOut ydot) override;

  /// Writes (q0, v0) and, with sensitivities, S(0) = (0, I) into y (of size dimension()).
  void initial_state(VecIn q0, VecIn v0, VecOut y) const;

  bool hit_singularity() const { return singular_; }
  double singular_t() const { return singular_t_; }
  const Vec& singular_q() const { return singular_q_; }
  void clear_singularity() { singular_ = false; }

 private:
  const Metric& metric_;
  int n_;
  bool with_sensitivities_;
  int dimension_;
  bool singular_ = false;
  double singular_t_ = 0.0;
  Vec singular_q_;
};

}  // namespace geo
