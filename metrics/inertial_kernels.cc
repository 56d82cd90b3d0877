#include "metrics/inertial_kernels.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>

namespace geo::inertial {

namespace {

using ConstVecRef = Eigen::Ref<const Eigen::VectorXd>;

void check_size(Eigen::Index got, Eigen::Index want, const char* what) {
  if (got != want) {
    throw std::invalid_argument(std::string("geo::inertial: ") + what + " has size " +
                                std::to_string(got) + ", expected " + std::to_string(want));
  }
}

void check_state(const pinocchio::Model& model, VecIn q, VecIn v) {
  check_size(q.size(), model.nq, "q");
  check_size(v.size(), model.nv, "v");
}

/// Running min and max of the pivots, and whether all were finite.
struct PivotRange {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  bool finite = true;

  void add(double d) {
    if (!std::isfinite(d)) finite = false;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
};

/// Adds the pivots of one joint given the inverse Dinv of its pivot block. ABA in LOCAL
/// convention (JointModel::calc_aba) stores only Dinv, not the block StU itself, so the pivots
/// are read from Dinv in both conventions.
template <typename Derived>
void add_block_pivots(const Eigen::MatrixBase<Derived>& dinv, PivotRange& range) {
  const Eigen::Index k = dinv.rows();
  if (k == 0) return;
  if (k == 1) {
    // A vanishing pivot has Dinv = 1/0 = inf and reads back as D = 0; NaN stays NaN.
    range.add(1.0 / dinv(0, 0));
    return;
  }
  if (!dinv.allFinite()) {
    range.finite = false;
    return;
  }
  if (k <= 6) {
    // Eigenvalues of the block = reciprocals of those of Dinv; fixed capacity, no heap.
    using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
    const Block b = dinv;
    const Eigen::SelfAdjointEigenSolver<Block> eig(b, Eigen::EigenvaluesOnly);
    for (Eigen::Index i = 0; i < k; ++i) range.add(1.0 / eig.eigenvalues()(i));
    return;
  }
  // A composite joint with more than 6 degrees of freedom: 1/(Dinv)_ii lies between the
  // block's extreme eigenvalues, so the bound min D / max D ≥ 1/κ₂ still holds (the test is
  // weaker for such a joint).
  for (Eigen::Index i = 0; i < k; ++i) range.add(1.0 / dinv(i, i));
}

struct PivotVisitor : boost::static_visitor<void> {
  explicit PivotVisitor(PivotRange& r) : range(r) {}
  template <typename JointData>
  void operator()(const JointData& jdata) const {
    // Through the base: the concrete joint data types have a data member of the same name.
    add_block_pivots(static_cast<const pinocchio::JointDataBase<JointData>&>(jdata).Dinv(), range);
  }
  PivotRange& range;
};

bool regular(const pinocchio::Model& model, const KernelData& kd, VecOut a, double singular_rcond) {
  return pivot_ratio(kd.data, model) >= singular_rcond && a.allFinite();
}

}  // namespace

pinocchio::Model make_metric_model(const pinocchio::Model& robot, const MetricModelSpec& spec) {
  const double w = spec.orientation_weight;
  const double lambda = spec.regularization;
  if (!std::isfinite(lambda) || lambda < 0.0) {
    throw std::invalid_argument("make_metric_model: regularization must be finite and >= 0");
  }
  if (!std::isfinite(w) || w < 0.0) {
    throw std::invalid_argument("make_metric_model: orientation_weight must be finite and >= 0");
  }

  pinocchio::Model metric = robot;
  metric.gravity.setZero();
  if (spec.inertia == MetricInertia::kModel) {
    metric.armature = robot.armature.array() + lambda;
    return metric;
  }

  if (spec.frame >= robot.frames.size()) {
    throw std::invalid_argument("make_metric_model: frame index " + std::to_string(spec.frame) +
                                " out of range (the model has " +
                                std::to_string(robot.frames.size()) + " frames)");
  }
  const pinocchio::Frame& frame = robot.frames[spec.frame];
  if (frame.parentJoint == 0) {
    throw std::invalid_argument("make_metric_model: frame '" + frame.name +
                                "' is fixed to the universe: its metric is zero");
  }

  metric.armature.setConstant(lambda);
  for (pinocchio::Inertia& inertia : metric.inertias) inertia.setZero();
  // Frames carry a copy of their body's inertia since Pinocchio 3 (re-added to the joint by
  // addFrame(..., append_inertia) or model-editing algorithms): clear them so that the metric
  // model stays consistent under such edits.
  for (pinocchio::Frame& f : metric.frames) f.inertia.setZero();

  const double w2 = spec.inertia == MetricInertia::kFrameBody ? w * w : 0.0;
  const pinocchio::Inertia body(1.0, Eigen::Vector3d::Zero(), w2 * Eigen::Matrix3d::Identity());
  metric.appendBodyToJoint(frame.parentJoint, body, frame.placement);
  return metric;
}

KernelData::KernelData(const pinocchio::Model& model)
    : data(model),
      tau(Eigen::VectorXd::Zero(model.nv)),
      unit(Eigen::VectorXd::Zero(model.nv)),
      zero(Eigen::VectorXd::Zero(model.nv)),
      column(model.nv) {}

void tensor(const pinocchio::Model& model, KernelData& kd, VecIn q, MatOut G) {
  check_size(q.size(), model.nq, "q");
  check_size(G.rows(), model.nv, "G (rows)");
  check_size(G.cols(), model.nv, "G (cols)");
  pinocchio::crba(model, kd.data, q, pinocchio::Convention::WORLD);
  // crba fills the upper triangle only.
  G.triangularView<Eigen::Upper>() = kd.data.M;
  G.triangularView<Eigen::StrictlyLower>() = kd.data.M.transpose();
}

bool spray(const pinocchio::Model& model, KernelData& kd, VecIn q, VecIn v, VecOut a,
           double singular_rcond) {
  check_state(model, q, v);
  check_size(a.size(), model.nv, "a");
  const ConstVecRef tau(kd.tau);
  // WORLD measured 9-14 % faster than LOCAL for n = 7 … 100 (bench/), and it leaves kd.data in
  // the state that computeABADerivatives(model, data) expects.
  pinocchio::aba(model, kd.data, q, v, tau, pinocchio::Convention::WORLD);
  a = kd.data.ddq;
  return regular(model, kd, a, singular_rcond);
}

bool spray_tangent(const pinocchio::Model& model, KernelData& kd, VecIn q, VecIn v, MatIn dq,
                   MatIn dv, VecOut a, MatOut da, double singular_rcond) {
  check_state(model, q, v);
  check_size(a.size(), model.nv, "a");
  check_size(dq.rows(), model.nv, "dq (rows)");
  check_size(dv.rows(), model.nv, "dv (rows)");
  check_size(da.rows(), model.nv, "da (rows)");
  check_size(dv.cols(), dq.cols(), "dv (cols)");
  check_size(da.cols(), dq.cols(), "da (cols)");

  const ConstVecRef tau(kd.tau);
  // Also runs ABA (WORLD convention): data.ddq, the pivots, data.Minv.
  pinocchio::computeABADerivatives(model, kd.data, q, v, tau);
  a = kd.data.ddq;
  if (!regular(model, kd, a, singular_rcond)) return false;
  // Column by column: matrix-vector products never need Eigen's GEMM blocking workspace.
  for (Eigen::Index c = 0; c < dq.cols(); ++c) {
    da.col(c).noalias() = kd.data.ddq_dq * dq.col(c);
    da.col(c).noalias() += kd.data.ddq_dv * dv.col(c);
  }
  return true;
}

bool forced(const pinocchio::Model& model, KernelData& kd, VecIn q, VecIn v, VecIn tau, VecOut a,
            double singular_rcond) {
  check_state(model, q, v);
  check_size(tau.size(), model.nv, "tau");
  check_size(a.size(), model.nv, "a");
  pinocchio::aba(model, kd.data, q, v, tau, pinocchio::Convention::WORLD);
  a = kd.data.ddq;
  return regular(model, kd, a, singular_rcond);
}

bool forced_tangent(const pinocchio::Model& model, KernelData& kd, VecIn q, VecIn v, VecIn tau,
                    MatIn dq, MatIn dv, MatIn dtau, VecOut a, MatOut da, double singular_rcond) {
  check_state(model, q, v);
  check_size(tau.size(), model.nv, "tau");
  check_size(a.size(), model.nv, "a");
  check_size(dq.rows(), model.nv, "dq (rows)");
  check_size(dv.rows(), model.nv, "dv (rows)");
  check_size(dtau.rows(), model.nv, "dtau (rows)");
  check_size(da.rows(), model.nv, "da (rows)");
  check_size(dv.cols(), dq.cols(), "dv (cols)");
  check_size(dtau.cols(), dq.cols(), "dtau (cols)");
  check_size(da.cols(), dq.cols(), "da (cols)");
  pinocchio::computeABADerivatives(model, kd.data, q, v, tau);
  a = kd.data.ddq;
  if (!regular(model, kd, a, singular_rcond)) return false;
  // data.Minv holds G⁻¹ in its upper triangle.
  const auto Minv = kd.data.Minv.selfadjointView<Eigen::Upper>();
  for (Eigen::Index c = 0; c < dq.cols(); ++c) {
    kd.column.noalias() = Minv * dtau.col(c);
    da.col(c) = kd.column;
    da.col(c).noalias() += kd.data.ddq_dq * dq.col(c);
    da.col(c).noalias() += kd.data.ddq_dv * dv.col(c);
  }
  return true;
}

bool solve(const pinocchio::Model& model, KernelData& kd, VecIn q, VecIn b, VecOut x,
           double singular_rcond) {
  return forced(model, kd, q, kd.zero, b, x, singular_rcond);
}

void energy_gradient(const pinocchio::Model& model, KernelData& kd, VecIn q, VecIn v, VecOut g) {
  check_state(model, q, v);
  check_size(g.size(), model.nv, "g");
  const ConstVecRef zero(kd.zero);
  pinocchio::computeRNEADerivatives(model, kd.data, q, zero, v);
  // dtau_dq is D = ∂(G(q) v)/∂q (the model's gravity is zero).
  g.noalias() = 2.0 * kd.data.dtau_dq * v;
  pinocchio::rnea(model, kd.data, q, v, zero);
  g -= 2.0 * kd.data.tau;
}

void tensor_derivatives(const pinocchio::Model& model, KernelData& kd, VecIn q, MatOut G,
                        std::vector<Eigen::MatrixXd>& dG) {
  tensor(model, kd, q, G);
  const auto n = static_cast<std::size_t>(model.nv);
  dG.resize(n);
  const ConstVecRef unit(kd.unit);
  for (std::size_t k = 0; k < n; ++k) {
    kd.unit.setZero();
    kd.unit[static_cast<Eigen::Index>(k)] = 1.0;
    // C(q, v) is linear in v, and Ṁ = Σ_k v_k ∂_k M = C(q, v) + C(q, v)ᵀ; armature is constant.
    const Eigen::MatrixXd& C = pinocchio::computeCoriolisMatrix(model, kd.data, q, unit);
    dG[k] = C + C.transpose();
  }
  kd.unit.setZero();
}

double pivot_ratio(const pinocchio::Data& data, const pinocchio::Model& model) {
  if (model.nv == 0) return 1.0;
  PivotRange range;
  const PivotVisitor visitor(range);
  for (pinocchio::JointIndex i = 1; i < static_cast<pinocchio::JointIndex>(model.njoints); ++i) {
    boost::apply_visitor(visitor, data.joints[i]);
  }
  if (!range.finite || !(range.hi > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return range.lo / range.hi;
}

}  // namespace geo::inertial
