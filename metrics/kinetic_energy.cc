#include "metrics/kinetic_energy.h"

#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "metrics/inertial.h"
#include "metrics/pullback.h"

namespace geo {

namespace {

using closed_form::TaskJet;
using closed_form::TaskMat;
using pullback::kMaxDof;

using Point = KineticEnergyMetric::Point;

/// The spray of G = Σᵢ mᵢ Jᵢᵀ Jᵢ and, on request, its derivatives ∂a/∂q and ∂a/∂v, for points
/// with M outputs and N joints (pullback::Sizes); everything lives on the stack.
template <int M, int N>
struct KineticSpray {
  using S = pullback::Sizes<M, N>;
  using VecN = typename S::VecN;
  using MatN = typename S::MatN;
  using MatMN = typename S::MatMN;

  int n = 0;
  MatN G;
  VecN a;
  Eigen::LLT<MatN> llt;
  MatN a_q, a_v;  // ∂a/∂q and ∂a/∂v, when solved with the tangent

  /// One pass over the points accumulates G, c = Σᵢ mᵢ Jᵢᵀ hᵢ and, with `tangent`, ∂_k G,
  /// ∂c/∂q and ∂c/∂v; then G a = −c is solved. False where G is singular.
  bool solve(const std::vector<Point>& points, VecIn q, VecIn v_in, double singular_rcond,
             bool tangent) {
    n = static_cast<int>(v_in.size());
    const VecN v = v_in;
    G.setZero(n, n);
    VecN c = VecN::Zero(n);
    std::array<MatN, pullback::bound(N, kMaxDof)> dG;
    MatN c_q, c_v;
    if (tangent) {
      for (int k = 0; k < n; ++k) dG[k].setZero(n, n);
      c_q.setZero(n, n);
      c_v.setZero(n, n);
    }
    TaskJet jet;
    TaskMat T_dynamic;
    pullback::VelocityJet<M, N> p;
    for (const Point& point : points) {
      if (tangent) {
        point.map->evaluate_with_third(q, v_in, jet, T_dynamic);
      } else {
        point.map->evaluate(q, jet);
      }
      p.load(jet, v);
      const double m = point.mass;
      G.noalias() += m * (p.J.transpose() * p.J);
      c.noalias() += m * (p.J.transpose() * p.h);
      if (!tangent) continue;
      const MatMN T = T_dynamic;
      for (int k = 0; k < n; ++k) {
        const MatN term = m * (p.dJ[k].transpose() * p.J);
        dG[k] += term + term.transpose();
        c_q.col(k).noalias() += m * (p.dJ[k].transpose() * p.h);
      }
      c_q.noalias() += m * (p.J.transpose() * T);
      c_v.noalias() += (2.0 * m) * (p.J.transpose() * p.J_dot);
    }
    llt.compute(G);
    if (llt.info() != Eigen::Success) return false;
    if (!(pullback::reciprocal_condition<N>(G, llt) >= singular_rcond)) return false;
    a = -llt.solve(c);
    if (tangent) {
      for (int k = 0; k < n; ++k) c_q.col(k).noalias() += dG[k] * a;  // ∂_k(G a) at fixed a
      a_q = -llt.solve(c_q);
      a_v = -llt.solve(c_v);
    }
    return true;
  }
};

template <int M, int N>
bool kinetic_acceleration(const std::vector<Point>& points, double rcond, VecIn q, VecIn v,
                          VecOut a) {
  KineticSpray<M, N> s;
  if (!s.solve(points, q, v, rcond, false)) return false;
  a = s.a;
  return true;
}

template <int M, int N>
bool kinetic_tangent(const std::vector<Point>& points, double rcond, VecIn q, VecIn v, MatIn dq,
                     MatIn dv, VecOut a, MatOut da) {
  KineticSpray<M, N> s;
  if (!s.solve(points, q, v, rcond, true)) return false;
  // Column by column into stack vectors: a product with the dynamic (dq, dv) could allocate.
  typename KineticSpray<M, N>::VecN dq_c, dv_c, da_c;
  for (Eigen::Index c = 0; c < dq.cols(); ++c) {
    dq_c = dq.col(c);
    dv_c = dv.col(c);
    da_c.noalias() = s.a_q * dq_c;
    da_c.noalias() += s.a_v * dv_c;
    da.col(c) = da_c;
  }
  a = s.a;
  return true;
}

}  // namespace

std::string KineticEnergyMetric::mass_error(const closed_form::ClosedFormRobot& robot,
                                            const Eigen::VectorXd& masses) {
  std::ostringstream msg;
  const auto count = static_cast<Eigen::Index>(robot.point_masses().size());
  if (count == 0) {
    msg << "kinetic_energy needs a robot model with point masses or inertias; " << robot.name()
        << " has none";
  } else if (masses.size() != count) {
    msg << "expected " << count << " masses (one per point mass of " << robot.name() << "), got "
        << masses.size();
  } else if (!(masses.array() >= 0.0).all() || !masses.allFinite()) {
    msg << "expected finite masses >= 0, got (" << masses.transpose() << ")";
  } else if (!(masses.array() > 0.0).any()) {
    msg << "expected at least one positive mass, got all zero";
  }
  return msg.str();
}

KineticEnergyMetric::KineticEnergyMetric(const closed_form::ClosedFormRobot& robot,
                                         const Eigen::VectorXd& masses)
    : n_(robot.dof()), fixed_3x3_(n_ == 3) {
  if (const std::string error = mass_error(robot, masses); !error.empty()) {
    throw std::invalid_argument(error);
  }
  const std::vector<closed_form::PointMass> points = robot.point_masses();
  for (size_t i = 0; i < points.size(); ++i) {
    const closed_form::TaskMap& map = *points[i].map;
    if (map.dof() != n_) {
      throw std::invalid_argument("point mass " + points[i].name + " of " +
                                  std::string(robot.name()) + " has " + std::to_string(map.dof()) +
                                  " joints, the robot " + std::to_string(n_));
    }
    fixed_3x3_ = fixed_3x3_ && map.task_dim() == 3;
    const double m = masses[static_cast<Eigen::Index>(i)];
    if (m > 0.0) points_.push_back({&map, m});
  }
}

std::unique_ptr<Metric> KineticEnergyMetric::from_params(Params& params, const RobotModel& robot) {
  const auto* closed = dynamic_cast<const closed_form::ClosedFormRobot*>(&robot);
  if (closed == nullptr) return InertialMetric::kinetic_energy_from_params(params, robot);
  const auto count = static_cast<int>(closed->point_masses().size());
  if (count == 0) throw ConfigError(params.path(), mass_error(*closed, Eigen::VectorXd()));
  const Eigen::VectorXd masses =
      params.has("masses") ? params.vector("masses", count) : Eigen::VectorXd::Ones(count);
  if (const std::string error = mass_error(*closed, masses); !error.empty()) {
    throw ConfigError(params.field("masses"), error);
  }
  auto metric = std::make_unique<KineticEnergyMetric>(*closed, masses);
  metric->set_singular_rcond(params.positive("singular_rcond", metric->singular_rcond()));
  return metric;
}

std::unique_ptr<MetricData> KineticEnergyMetric::make_data() const {
  return std::make_unique<MetricData>(n_);
}

void KineticEnergyMetric::compute_tensor(VecIn q, MatOut G, MetricData&) const {
  TaskJet jet;
  G.setZero();
  for (const Point& point : points_) {
    point.map->evaluate(q, jet);
    pullback::add_pullback(jet, point.mass, n_, G, nullptr);
  }
}

void KineticEnergyMetric::compute_tensor_derivatives(VecIn q, MatOut G,
                                                     std::vector<Eigen::MatrixXd>& dG,
                                                     MetricData&) const {
  TaskJet jet;
  G.setZero();
  for (int k = 0; k < n_; ++k) dG[static_cast<size_t>(k)].setZero();
  for (const Point& point : points_) {
    point.map->evaluate(q, jet);
    pullback::add_pullback(jet, point.mass, n_, G, &dG);
  }
}

bool KineticEnergyMetric::compute_acceleration(VecIn q, VecIn v, VecOut a, MetricData&) const {
  return fixed_3x3_ ? kinetic_acceleration<3, 3>(points_, singular_rcond(), q, v, a)
                    : kinetic_acceleration<Eigen::Dynamic, Eigen::Dynamic>(
                          points_, singular_rcond(), q, v, a);
}

bool KineticEnergyMetric::compute_acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv,
                                                       VecOut a, MatOut da, MetricData&) const {
  return fixed_3x3_ ? kinetic_tangent<3, 3>(points_, singular_rcond(), q, v, dq, dv, a, da)
                    : kinetic_tangent<Eigen::Dynamic, Eigen::Dynamic>(points_, singular_rcond(), q,
                                                                      v, dq, dv, a, da);
}

}  // namespace geo
