#pragma once

#include <memory>
#include <string>

#include "metrics/metric.h"

namespace geo {

/// The homotopy G_s = (1 − s) I + s G from the joint-space Euclidean metric (s = 0: its
/// geodesics are the joint lines) to a metric G (s = 1), the path of the continuation strategy
/// (solvers/continuation.h, docs/theory.md §12). Its spray follows from G's: with c = −G a_G
/// the Coriolis and centrifugal term of G,
///   G_s a_s = s G a_G,                                                         (T17)
///   δa_s = s G_s⁻¹ (δG (a_G − a_s) + G δa_G),   δG = Σ_k ∂_k G δq_k,
/// exact from G's spray tangent and ∂G/∂q (tensor_derivatives, which G must have). G_s is
/// positive definite for s < 1 wherever G is positive semi-definite; the spray is refused where
/// G's own spray is (its singular set), or where G_s's Cholesky factorisation fails.
class HomotopyMetric final : public Metric {
 public:
  /// `base` must outlive this metric and have tensor_derivatives(); 0 <= s <= 1.
  HomotopyMetric(const Metric& base, double s);

  void set_s(double s);
  double s() const { return s_; }
  const Metric& base() const { return base_; }

  std::string_view name() const override { return name_; }
  int dimension() const override { return base_.dimension(); }
  std::unique_ptr<MetricData> make_data() const override;
  bool has_tensor_derivatives() const override { return true; }

 protected:
  void compute_tensor(VecIn q, MatOut G, MetricData& data) const override;
  void compute_tensor_derivatives(VecIn q, MatOut G, std::vector<Eigen::MatrixXd>& dG,
                                  MetricData& data) const override;
  bool compute_acceleration(VecIn q, VecIn v, VecOut a, MetricData& data) const override;
  bool compute_acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a, MatOut da,
                                    MetricData& data) const override;

 private:
  struct Data;
  /// a_s and the pieces the tangent reuses; false where G's spray or G_s's Cholesky fails.
  bool values(VecIn q, VecIn v, Data& d) const;
  /// G_s, its Cholesky factor and a_s from G (d.Gb) and a_G (d.aG).
  bool solve_homotopy(Data& d) const;

  const Metric& base_;
  double s_;
  std::string name_;
};

}  // namespace geo
