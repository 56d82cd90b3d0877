#include "robots/inverse_kinematics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/spatial/explog.hpp>

namespace geo::multibody {
namespace {

/// Damping relative to s = max diag(J Jᵀ) at the seed: the first λ; the smallest, which keeps
/// J Jᵀ + λI safely positive definite at singular configurations without slowing the final
/// convergence; and the largest, beyond which every step is below rounding (no step can decrease
/// F: the iteration has stalled).
constexpr double kInitialDamping = 1e-3;
constexpr double kMinDamping = 1e-15;
constexpr double kMaxDamping = 1e16;
/// Orthonormality tolerance of a target rotation.
constexpr double kRotationTolerance = 1e-9;

/// The error e(q), its Jacobian and the residual, at one configuration (see solve_ik).
struct Evaluation {
  Eigen::VectorXd e;
  Eigen::MatrixXd J;
  double position_error = 0.0;
  double rotation_error = 0.0;
  double residual = 0.0;
  double cost = 0.0;  ///< F = ½|e|²
};

class ErrorFunction {
 public:
  ErrorFunction(const pinocchio::Model& model, pinocchio::Data& data, pinocchio::FrameIndex frame,
                const IkTarget& target)
      : model_(model),
        data_(data),
        frame_(frame),
        target_(target),
        J_frame_(pinocchio::Data::Matrix6x::Zero(6, model.nv)) {}

  int dim() const { return target_.rotation ? 6 : 3; }

  void evaluate(const Eigen::VectorXd& q, Evaluation& out) {
    // Eigen::Ref<const VectorXd>: the argument type of the library's explicit instantiation.
    pinocchio::computeJointJacobians(model_, data_, Eigen::Ref<const Eigen::VectorXd>(q));
    const pinocchio::SE3& oMf = pinocchio::updateFramePlacement(model_, data_, frame_);
    J_frame_.setZero();
    pinocchio::getFrameJacobian(model_, data_, frame_, pinocchio::LOCAL_WORLD_ALIGNED, J_frame_);
    out.e.resize(dim());
    out.J.resize(dim(), model_.nv);
    out.e.head<3>() = oMf.translation() - target_.position;
    out.J.topRows<3>() = J_frame_.topRows<3>();
    out.position_error = out.e.head<3>().norm();
    out.residual = out.position_error;
    if (target_.rotation) {
      const Eigen::Matrix3d E = oMf.rotation() * target_.rotation->transpose();
      out.e.tail<3>() = pinocchio::log3(E);
      Eigen::Matrix3d Jlog;
      pinocchio::Jlog3(E, Jlog);
      out.J.bottomRows<3>() = Jlog * E.transpose() * J_frame_.bottomRows<3>();
      out.rotation_error = out.e.tail<3>().norm();
      out.residual = std::max(out.position_error, out.rotation_error);
    }
    out.cost = 0.5 * out.e.squaredNorm();
  }

 private:
  const pinocchio::Model& model_;
  pinocchio::Data& data_;
  const pinocchio::FrameIndex frame_;
  const IkTarget& target_;
  pinocchio::Data::Matrix6x J_frame_;
};

std::string scientific(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1e", x);
  return text;
}

void check_arguments(const pinocchio::Model& model, const pinocchio::Data& data,
                     pinocchio::FrameIndex frame, const IkTarget& target,
                     const Eigen::VectorXd& seed, const IkOptions& options) {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("solve_ik: " + what);
  };
  if (model.nq != model.nv) {
    fail("the model has nq = " + std::to_string(model.nq) + " != nv = " + std::to_string(model.nv) +
         "; only 1-DoF joints are supported");
  }
  if (data.oMi.size() != static_cast<std::size_t>(model.njoints)) fail("data is not of the model");
  if (seed.size() != model.nq) {
    fail("the seed has " + std::to_string(seed.size()) +
         " entries, the model nq = " + std::to_string(model.nq));
  }
  if (!seed.allFinite()) fail("the seed is not finite");
  if (frame >= model.frames.size()) {
    fail("frame index " + std::to_string(frame) + " out of range (the model has " +
         std::to_string(model.frames.size()) + " frames)");
  }
  if (!target.position.allFinite()) fail("the target position is not finite");
  if (target.rotation) {
    const Eigen::Matrix3d& R = *target.rotation;
    if (!R.allFinite() ||
        (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() >
            kRotationTolerance ||
        R.determinant() < 0.0) {
      fail("the target rotation is not orthonormal with determinant +1");
    }
  }
  if (options.max_iterations < 0) fail("max_iterations < 0");
  if (!(options.tolerance >= 0.0)) fail("tolerance < 0");
}

}  // namespace

IkOutcome solve_ik(const pinocchio::Model& model, pinocchio::Data& data,
                   pinocchio::FrameIndex frame, const IkTarget& target, const Eigen::VectorXd& seed,
                   const IkOptions& options) {
  check_arguments(model, data, frame, target, seed, options);
  const auto project = [&](const Eigen::VectorXd& q) -> Eigen::VectorXd {
    return q.cwiseMax(model.lowerPositionLimit).cwiseMin(model.upperPositionLimit);
  };
  ErrorFunction error(model, data, frame, target);
  IkOutcome outcome;
  outcome.q = project(seed);
  Evaluation current, trial;
  error.evaluate(outcome.q, current);

  const double max_diag = current.J.rowwise().squaredNorm().maxCoeff();
  const double scale = max_diag > 0.0 ? max_diag : 1.0;
  double lambda = kInitialDamping * scale;
  double nu = 2.0;
  bool stalled = false;
  Eigen::MatrixXd A(error.dim(), error.dim()), J_free;
  Eigen::VectorXd delta;
  while (current.residual > options.tolerance && outcome.iterations < options.max_iterations) {
    ++outcome.iterations;
    // δ = −J_freeᵀ (J_free J_freeᵀ + λI)⁻¹ e, where J_free lacks the columns of the joints held at
    // a limit that the step would push beyond it.
    J_free = current.J;
    for (Eigen::Index pass = 0; pass <= model.nv; ++pass) {
      A.noalias() = J_free * J_free.transpose();
      A.diagonal().array() += lambda;
      delta.noalias() = -J_free.transpose() * A.llt().solve(current.e);
      bool held = false;
      for (Eigen::Index i = 0; i < model.nv; ++i) {
        const bool outward = (outcome.q[i] <= model.lowerPositionLimit[i] && delta[i] < 0.0) ||
                             (outcome.q[i] >= model.upperPositionLimit[i] && delta[i] > 0.0);
        if (outward && !J_free.col(i).isZero(0.0)) {
          J_free.col(i).setZero();
          held = true;
        }
      }
      if (!held) break;
    }
    const Eigen::VectorXd q_trial = project(outcome.q + delta);
    const Eigen::VectorXd J_step = current.J * (q_trial - outcome.q);
    // F(q) − ½|e + J δp|², the decrease the linear model predicts.
    const double predicted = -(current.e.dot(J_step) + 0.5 * J_step.squaredNorm());
    bool accepted = false;
    if (predicted > 0.0) {
      error.evaluate(q_trial, trial);
      const double actual = current.cost - trial.cost;
      if (actual > 0.0) {
        const double rho = actual / predicted;
        lambda = std::max(kMinDamping * scale,
                          lambda * std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3)));
        nu = 2.0;
        outcome.q = q_trial;
        std::swap(current, trial);
        accepted = true;
      }
    }
    if (!accepted) {
      lambda *= nu;
      nu *= 2.0;
      if (lambda > kMaxDamping * scale) {
        stalled = true;
        break;
      }
    }
  }
  outcome.residual = current.residual;
  outcome.ok = current.residual <= options.tolerance;
  if (!outcome.ok) {
    std::string residual = scientific(current.residual);
    residual += target.rotation ? " (position " + scientific(current.position_error) +
                                      " m, rotation " + scientific(current.rotation_error) + " rad)"
                                : " m";
    outcome.message = "IK did not converge: residual " + residual + " after " +
                      std::to_string(outcome.iterations) + " iterations";
    if (stalled) {
      outcome.message +=
          " (no step decreases the error: a local minimum within the joint limits, or a target "
          "out of reach)";
    }
  }
  return outcome;
}

}  // namespace geo::multibody
