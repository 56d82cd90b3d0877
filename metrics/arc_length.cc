#include "metrics/arc_length.h"

#include <Eigen/Cholesky>

namespace geo {

namespace {

/// J̇ = Σ_k v_k ∂_k J, so that J̇ x = Σ_kj ∂²f/∂q_k∂q_j v_k x_j.
void directional(const TaskJet& jet, VecIn v, TaskMat& out) {
  out.setZero(jet.J.rows(), jet.J.cols());
  for (int k = 0; k < v.size(); ++k) out += v[k] * jet.dJ[k];
}

}  // namespace

std::unique_ptr<Metric> ArcLengthMetric::from_params(Params& params, const RobotModel& robot) {
  auto metric = std::make_unique<ArcLengthMetric>(robot.task_map());
  metric->set_singular_rcond(params.positive("singular_rcond", metric->singular_rcond()));
  return metric;
}

void ArcLengthMetric::tensor(VecIn q, MatOut G) const {
  TaskJet jet;
  task_.evaluate(q, jet);
  G.noalias() = jet.J.transpose() * jet.J;
}

void ArcLengthMetric::tensor_derivatives(VecIn q, MatOut G, MatArray& dG) const {
  TaskJet jet;
  task_.evaluate(q, jet);
  G.noalias() = jet.J.transpose() * jet.J;
  for (int k = 0; k < task_.dof(); ++k) {
    dG[k].noalias() = jet.dJ[k].transpose() * jet.J;
    dG[k] += dG[k].transpose().eval();
  }
}

bool ArcLengthMetric::acceleration(VecIn q, VecIn v, VecOut a) const {
  TaskJet jet;
  task_.evaluate(q, jet);
  TaskMat J_dot;
  directional(jet, v, J_dot);
  const TaskVec h = J_dot * v;
  const Mat G = jet.J.transpose() * jet.J;
  Eigen::LLT<Mat> llt(G);
  if (llt.info() != Eigen::Success || llt.rcond() < singular_rcond()) return false;
  a = -llt.solve(jet.J.transpose() * h);
  return true;
}

bool ArcLengthMetric::acceleration_tangent(VecIn q, VecIn v, MatIn dq, MatIn dv, VecOut a,
                                           MatOut da) const {
  TaskJet jet;
  task_.evaluate(q, jet);
  TaskMat J_dot, T, dJ;
  directional(jet, v, J_dot);
  task_.third_derivative_vv(q, v, T);
  const TaskVec h = J_dot * v;
  const Mat G = jet.J.transpose() * jet.J;
  Eigen::LLT<Mat> llt(G);
  if (llt.info() != Eigen::Success || llt.rcond() < singular_rcond()) return false;
  a = -llt.solve(jet.J.transpose() * h);
  const TaskVec task_accel = jet.J * a + h;  // zero when J is square and invertible
  Vec rhs(dimension());
  for (int c = 0; c < dq.cols(); ++c) {
    directional(jet, dq.col(c), dJ);
    const TaskVec dh = T * dq.col(c) + 2.0 * (J_dot * dv.col(c));
    rhs.noalias() = -dJ.transpose() * task_accel;
    rhs.noalias() -= jet.J.transpose() * (dJ * a + dh);
    da.col(c) = llt.solve(rhs);
  }
  return true;
}

}  // namespace geo
