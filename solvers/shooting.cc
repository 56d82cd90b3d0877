#include "solvers/shooting.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include <Eigen/LU>

#include "metrics/christoffel.h"
#include "solvers/no_slip_flow.h"

namespace geo {

namespace {

/// Reports the samples of one segment: output k of the segment's integration is sample
/// index[k], or no sample (the segment's own start or end) when index[k] < 0. The kinematics
/// (q̇, q̈ and the exact jerk) come from `flow`, a flow of its own: evaluating them does not
/// disturb the one being integrated.
class Sampler final : public OdeObserver {
 public:
  Sampler(ShootingFlow& flow, int n, Trajectory& traj, const std::vector<int>& index)
      : index_(index), flow_(flow), n_(n), traj_(traj), qd_(n), qdd_(n), qddd_(n) {}
  void at(int k, double t, VecIn y, VecIn ydot) override {
    const int i = index_[static_cast<size_t>(k)];
    if (i < 0) return;
    traj_.t[static_cast<size_t>(i)] = t;
    traj_.q.row(i) = y.head(n_);
    ok_ = flow_.kinematics(y.head(2 * n_), ydot.head(2 * n_), qd_, qdd_, qddd_) && ok_;
    traj_.qd.row(i) = qd_;
    traj_.qdd.row(i) = qdd_;
    traj_.qddd.row(i) = qddd_;
  }
  bool ok() const { return ok_; }

 private:
  const std::vector<int>& index_;
  ShootingFlow& flow_;
  int n_;
  Trajectory& traj_;
  Eigen::VectorXd qd_, qdd_, qddd_;
  bool ok_ = true;
};

}  // namespace

ShootingSystem::ShootingSystem(const BvpProblem& problem, Integrator& integrator, int segments,
                               ShootingOptions::Jacobian jacobian)
    : problem_(problem),
      integrator_(integrator),
      n_(problem.metric->dimension()),
      S_(segments),
      exact_(jacobian == ShootingOptions::Jacobian::kVariational),
      sensitive_v_(make_flow(problem, ShootingFlow::Sensitivity::kVelocity)),
      sensitive_x_(make_flow(problem, ShootingFlow::Sensitivity::kState)),
      plain_(make_flow(problem, ShootingFlow::Sensitivity::kNone)),
      y_v_(segments == 1 ? sensitive_v_->dimension() : 0),
      y_x_(segments > 1 ? sensitive_x_->dimension() : 0),
      y_plain_(plain_->dimension()),
      phi_(Eigen::MatrixXd::Zero(2 * n_, 2 * n_ * segments)),
      ends_(2 * n_, segments),
      x_(2 * n_),
      x_plus_(2 * n_),
      x_minus_(2 * n_),
      r_plus_(2 * n_),
      r_minus_(2 * n_),
      A_(2 * n_, n_),
      A_next_(2 * n_, n_),
      a_(2 * n_),
      a_next_(2 * n_),
      M_(n_, n_),
      M_inverse_(n_, n_),
      identity_(Eigen::MatrixXd::Identity(n_, n_)),
      rhs_(n_),
      dv_(n_),
      lu_(n_) {}

void ShootingSystem::initial_guess(const std::optional<Eigen::VectorXd>& v0, VecOut z) {
  const Eigen::VectorXd dq = problem_.q_goal - problem_.q_start;
  const Trajectory* guess = problem_.initial_guess;
  Eigen::VectorXd q(n_), qd(n_);
  if (v0) {
    qd = *v0;
  } else if (guess != nullptr) {
    guess_at(*guess, 0.0, q, qd);
  } else {
    qd = dq;
  }
  plain_->unknowns_for_velocity(problem_.q_start, qd, z.head(n_));
  for (int j = 1; j < S_; ++j) {
    auto q_j = z.segment(n_ + 2 * n_ * (j - 1), n_);
    if (guess != nullptr) {
      guess_at(*guess, node_time(j), q_j, qd);
    } else {
      q_j = problem_.q_start + node_time(j) * dq;
      qd = dq;
    }
    plain_->unknowns_for_velocity(q_j, qd, z.segment(2 * n_ * j, n_));
  }
}

Eigen::VectorXd ShootingSystem::initial_velocity(VecIn z) {
  start_state(0, z, x_);
  Eigen::VectorXd qd(n_);
  plain_->velocity(x_, qd);
  return qd;
}

void ShootingSystem::start_state(int j, VecIn z, VecOut x) const {
  if (j == 0) {
    x.head(n_) = problem_.q_start;
    x.tail(n_) = z.head(n_);
  } else {
    x = z.segment(n_ + 2 * n_ * (j - 1), 2 * n_);
  }
}

void ShootingSystem::segment_residual(int j, VecIn z, VecIn end, VecOut r) const {
  if (j + 1 < S_) {
    r = end - z.segment(n_ + 2 * n_ * j, 2 * n_);
  } else {
    r = end.head(n_) - problem_.q_goal;
  }
}

bool ShootingSystem::shoot(int j, VecIn x, bool with_jacobian, VecOut end, OdeObserver* observer,
                           std::span<const double> outputs) {
  // Single shooting needs ∂/∂v(0) only. With segments, every shot (the first too) integrates
  // all 2n state sensitivities, so that the integrator's workspace keeps one size and the
  // Newton iterations do not reallocate it.
  ShootingFlow& ode = !with_jacobian ? *plain_ : (S_ == 1 ? *sensitive_v_ : *sensitive_x_);
  Eigen::VectorXd& y = !with_jacobian ? y_plain_ : (S_ == 1 ? y_v_ : y_x_);
  ode.clear_singularity();
  ode.initial_state(x.head(n_), x.tail(n_), y);
  const double ends[2] = {node_time(j), node_time(j + 1)};
  const IntegrationResult r = observer != nullptr ? integrator_.integrate(ode, outputs, y, observer)
                                                  : integrator_.integrate(ode, ends, y, nullptr);
  count(r);
  if (!r.ok()) {
    if (ode.hit_singularity()) {
      std::ostringstream msg;
      msg << "metric singular at t = " << ode.singular_t() << ", q = ("
          << ode.singular_q().transpose() << ")";
      message = msg.str();
      failure = SolveStatus::kSingularMetric;
      return false;
    }
    // An adaptive integrator stalls short of a singular set it cannot cross (CVODE shrinks its
    // steps until max_steps), and RK4 overflows just past one: if the state reached is
    // nearly singular (rcond below √singular_rcond), say so.
    const auto q_reached = y.head(n_);
    const double rcond = q_reached.allFinite() ? metric_rcond(*problem_.metric, q_reached) : 1.0;
    if (rcond < std::sqrt(problem_.metric->singular_rcond())) {
      std::ostringstream msg;
      msg << "the metric is nearly singular where the integration stopped, t = " << r.t_reached
          << ", q = (" << q_reached.transpose() << ") (reciprocal condition " << rcond
          << "): " << r.message;
      message = msg.str();
      failure = SolveStatus::kSingularMetric;
      return false;
    }
    message = r.message;
    failure = SolveStatus::kIntegrationFailed;
    return false;
  }
  end = y.head(2 * n_);
  if (with_jacobian) {
    // Block j holds Φ_j = ∂φ_j/∂x_j (for S = 1 only its v columns, Φ_0 (0; I), are computed).
    const int cols = S_ == 1 ? n_ : 2 * n_;
    const int first = 2 * n_ * j + (S_ == 1 ? n_ : 0);
    phi_.block(0, first, n_, cols) = ode.sensitivity_q(y);
    phi_.block(n_, first, n_, cols) = ode.sensitivity_w(y);
  }
  return true;
}

bool ShootingSystem::shoot_finite_difference(int j, VecIn z, VecIn x) {
  // Central differences of the segment's residual with steps ε^(1/3)·max(1, |x_k|), which
  // balance the O(h²) truncation error against round-off; q_0 = q_start is not an unknown.
  const int rows = j + 1 < S_ ? 2 * n_ : n_;
  for (int k = j == 0 ? n_ : 0; k < 2 * n_; ++k) {
    const double h =
        std::cbrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(x[k]));
    x_plus_ = x;
    x_plus_[k] = x[k] + h;
    if (!shoot(j, x_plus_, false, x_minus_)) return false;
    segment_residual(j, z, x_minus_, r_plus_.head(rows));
    x_plus_[k] = x[k] - h;
    if (!shoot(j, x_plus_, false, x_minus_)) return false;
    segment_residual(j, z, x_minus_, r_minus_.head(rows));
    phi_.block(0, 2 * n_ * j + k, rows, 1) = (r_plus_.head(rows) - r_minus_.head(rows)) / (2.0 * h);
  }
  return true;
}

bool ShootingSystem::evaluate(VecIn z, VecOut R, bool with_jacobian, Trajectory* samples) {
  sampled_ = false;
  const bool sampling = samples != nullptr && !with_jacobian &&
                        integrator_.base_state_ignores_sensitivities() &&
                        !problem_.t_samples.empty();
  // The samples' kinematics come from a flow that is not the one integrated (plain_), as in
  // sample().
  std::optional<Sampler> sampler;
  if (sampling) {
    size_samples(*samples);
    sampler.emplace(S_ == 1 ? *sensitive_x_ : *sensitive_v_, n_, *samples, index_);
  }
  size_t next = 0;
  for (int j = 0; j < S_; ++j) {
    start_state(j, z, x_);
    const bool variational = with_jacobian && exact_;
    const bool outputs = sampling && segment_outputs(j, next);
    if (!shoot(j, x_, variational, ends_.col(j), outputs ? &*sampler : nullptr, times_))
      return false;
    const int rows = j + 1 < S_ ? 2 * n_ : n_;
    segment_residual(j, z, ends_.col(j), R.segment(2 * n_ * j, rows));
    if (with_jacobian && !exact_ && !shoot_finite_difference(j, z, x_)) return false;
  }
  sampled_ = sampling && sampler->ok();
  return true;
}

void ShootingSystem::assemble_jacobian(MatOut J) const {
  J.setZero();
  for (int j = 0; j < S_; ++j) {
    const int rows = j + 1 < S_ ? 2 * n_ : n_;
    if (j == 0) {
      J.block(0, 0, rows, n_) = phi_.block(0, n_, rows, n_);
    } else {
      J.block(2 * n_ * j, n_ + 2 * n_ * (j - 1), rows, 2 * n_) =
          phi_.block(0, 2 * n_ * j, rows, 2 * n_);
    }
    if (j + 1 < S_)
      J.block(2 * n_ * j, n_ + 2 * n_ * j, 2 * n_, 2 * n_).diagonal().setConstant(-1.0);
  }
}

double ShootingSystem::factor_newton_matrix() {
  lu_.compute(M_);
  // The exact 1-norm reciprocal condition number from M⁻¹ (n × n, once per iteration): Eigen's
  // estimator (PartialPivLU::rcond) allocates its work vectors at dynamic sizes.
  M_inverse_ = lu_.solve(identity_);
  const auto norm1 = [](const Eigen::MatrixXd& A) {
    return A.cwiseAbs().colwise().sum().maxCoeff();
  };
  return 1.0 / (norm1(M_) * norm1(M_inverse_));
}

double ShootingSystem::newton_step(VecIn R, VecOut dz, double min_rcond) {
  if (S_ == 1) {  // single shooting: M = ∂q(1)/∂q̇(0)
    M_ = phi_.block(0, n_, n_, n_);
    const double rcond = factor_newton_matrix();
    if (rcond > min_rcond) {
      dv_ = lu_.solve(R);
      dz = -dv_;
    }
    return rcond;
  }
  // Forward elimination: δx_j = A_j δv_0 + a_j with A_1 = Φ_0 (0; I), a_1 = c_0,
  // A_{j+1} = Φ_j A_j, a_{j+1} = Φ_j a_j + c_j.
  const int s = 2 * n_;
  A_ = phi_.block(0, n_, s, n_);
  a_ = R.head(s);
  for (int j = 1; j + 1 < S_; ++j) {
    const auto phi = phi_.block(0, s * j, s, s);
    A_next_.noalias() = phi * A_;
    a_next_.noalias() = phi * a_;
    a_next_ += R.segment(s * j, s);
    A_.swap(A_next_);
    a_.swap(a_next_);
  }
  const auto phi_last = phi_.block(0, s * (S_ - 1), n_, s);  // its q rows
  M_.noalias() = phi_last * A_;
  rhs_ = R.tail(n_);
  rhs_.noalias() += phi_last * a_;
  const double rcond = factor_newton_matrix();
  if (!(rcond > min_rcond)) return rcond;
  dv_ = lu_.solve(rhs_);
  dz.head(n_) = -dv_;
  // Back-substitution: δx_{j+1} = Φ_j δx_j + c_j.
  a_.noalias() = phi_.block(0, n_, s, n_) * dz.head(n_);
  a_ += R.head(s);
  dz.segment(n_, s) = a_;
  for (int j = 1; j + 1 < S_; ++j) {
    a_next_.noalias() = phi_.block(0, s * j, s, s) * a_;
    a_next_ += R.segment(s * j, s);
    a_.swap(a_next_);
    dz.segment(n_ + s * j, s) = a_;
  }
  return rcond;
}

double ShootingSystem::speed_drift(VecIn z) {
  ShootingFlow& flow = *plain_;
  start_state(0, z, x_);
  const double s0 = flow.invariant(x_);
  double drift = 0.0;
  for (int j = 0; j < S_; ++j) {
    if (j > 0) {
      drift = std::max(drift, relative_speed_change(
                                  flow.invariant(z.segment(n_ + 2 * n_ * (j - 1), 2 * n_)), s0));
    }
    drift = std::max(drift, relative_speed_change(flow.invariant(ends_.col(j)), s0));
  }
  return drift;
}

void ShootingSystem::size_samples(Trajectory& out) const {
  const size_t m = problem_.t_samples.size();
  out.t.assign(m, 0.0);
  for (Eigen::MatrixXd* M : {&out.q, &out.qd, &out.qdd, &out.qddd}) {
    M->resize(static_cast<Eigen::Index>(m), n_);
  }
}

bool ShootingSystem::segment_outputs(int j, size_t& next) {
  const std::vector<double>& ts = problem_.t_samples;
  const size_t m = ts.size();
  const double t0 = node_time(j), t1 = node_time(j + 1);
  const bool last = j + 1 == S_;
  times_.clear();
  index_.clear();
  if (next >= m || ts[next] != t0) {
    times_.push_back(t0);
    index_.push_back(-1);
  }
  for (; next < m && (ts[next] < t1 || (last && ts[next] <= t1)); ++next) {
    times_.push_back(ts[next]);
    index_.push_back(static_cast<int>(next));
  }
  if (index_.back() < 0) return false;  // no sample in this segment
  if (times_.back() != t1) {
    times_.push_back(t1);
    index_.push_back(-1);
  }
  return true;
}

bool ShootingSystem::sample(VecIn z, Trajectory& out) {
  size_samples(out);
  // The kinematics come from a flow that is not the one integrated (sample() integrates plain_
  // for fixed-step integrators): sensitive_x_ for single shooting, where it is otherwise unused.
  Sampler sampler(integrator_.base_state_ignores_sensitivities()
                      ? (S_ == 1 ? *sensitive_x_ : *sensitive_v_)
                      : *plain_,
                  n_, out, index_);
  times_.reserve(problem_.t_samples.size() + 2);
  index_.reserve(problem_.t_samples.size() + 2);
  size_t next = 0;
  IntegrationResult r;
  for (int j = 0; j < S_ && r.ok(); ++j) {
    if (!segment_outputs(j, next)) continue;
    start_state(j, z, x_);
    // The same system as the converged shots, sensitivities included, for an integrator whose
    // base state depends on them: it then takes the same steps, so the samples lie on the
    // trajectory whose boundary error Newton measured, not on a re-integration with its own
    // error. An integrator whose base state ignores the sensitivities (every one here:
    // Integrator::base_state_ignores_sensitivities) gives that trajectory without them, at a
    // fraction of the cost.
    const bool plain = integrator_.base_state_ignores_sensitivities();
    ShootingFlow& ode = plain ? *plain_ : S_ == 1 ? *sensitive_v_ : *sensitive_x_;
    Eigen::VectorXd& y = plain ? y_plain_ : S_ == 1 ? y_v_ : y_x_;
    ode.clear_singularity();
    ode.initial_state(x_.head(n_), x_.tail(n_), y);
    r = integrator_.integrate(ode, times_, y, &sampler);
  }
  if (!r.ok() || !sampler.ok()) {
    out = Trajectory{};
    message += "; the trajectory could not be sampled (" +
               (r.ok() ? std::string("singular metric") : r.message) + ")";
    return false;
  }
  return true;
}

void ShootingSystem::count(const IntegrationResult& r) {
  rhs_evaluations += r.rhs_evaluations;
  integrator_steps += r.steps;
  jacobian_evaluations += r.jacobian_evaluations;
  error_test_failures += r.error_test_failures;
  nonlinear_solver_failures += r.nonlinear_solver_failures;
  ++integrations;
}

namespace {

std::string brief(const char* what, int iterations, double error) {
  std::ostringstream msg;
  msg << what << " after " << iterations << " Newton iteration" << (iterations == 1 ? "" : "s")
      << ", boundary error " << error;
  return msg.str();
}

}  // namespace

bool ShootingOptions::IsValid(int dof, std::string* error) const {
  std::ostringstream msg;
  if (!(tol > 0.0)) {
    msg << "tol: expected a positive number, got " << tol;
  } else if (max_iterations < 0) {
    msg << "max_iterations: expected a non-negative integer, got " << max_iterations;
  } else if (segments < 1 || segments > kMaxSegments) {
    msg << "segments: expected an integer in [1, " << kMaxSegments << "], got " << segments;
  } else if (!(speed_tol > 0.0)) {
    msg << "speed_tol: expected a positive number, got " << speed_tol;
  } else if (!(min_step > 0.0 && min_step < 1.0)) {
    msg << "min_step: expected a value in (0, 1), got " << min_step;
  } else if (initial_velocity && initial_velocity->size() != dof) {
    msg << "initial_velocity: expected " << dof << " values, got " << initial_velocity->size();
  } else if (initial_velocity && !initial_velocity->allFinite()) {
    msg << "initial_velocity: expected finite values";
  } else {
    return true;
  }
  if (error != nullptr) *error = msg.str();
  return false;
}

Shooting::Shooting(const ShootingOptions& options, std::unique_ptr<Integrator> integrator)
    : options_(options), integrator_(std::move(integrator)) {}

std::unique_ptr<BvpSolver> Shooting::from_params(Params& params, int dof,
                                                 std::unique_ptr<Integrator> integrator) {
  ShootingOptions o;
  o.tol = params.bounded("tol", o.tol, kMinTol, kMaxTol);
  o.max_iterations = params.integer("max_iterations", o.max_iterations, 0, 100000);
  o.segments = params.integer("segments", o.segments, 1, ShootingOptions::kMaxSegments);
  o.jacobian = params.choice("jacobian", {"variational", "finite_difference"}, "variational") ==
                       "variational"
                   ? ShootingOptions::Jacobian::kVariational
                   : ShootingOptions::Jacobian::kFiniteDifference;
  o.min_step = params.positive("min_step", o.min_step);
  o.speed_tol = params.bounded("speed_tol", o.speed_tol, kMinTol, 1.0);
  if (params.has("initial_velocity")) o.initial_velocity = params.vector("initial_velocity", dof);
  std::string error;
  if (!o.IsValid(dof, &error)) {
    const size_t colon = error.find(':');
    throw ConfigError(params.field(error.substr(0, colon)), error.substr(colon + 2));
  }
  return std::make_unique<Shooting>(o, std::move(integrator));
}

BvpResult Shooting::solve(const BvpProblem& problem) {
  const auto started = std::chrono::steady_clock::now();
  BvpResult result;
  std::string error;
  if (!problem.IsValid(&error) || !options_.IsValid(problem.metric->dimension(), &error)) {
    result.status = SolveStatus::kInvalidInput;
    result.message = error;
    return result;
  }
  const int n = problem.metric->dimension();
  ShootingSystem system(problem, *integrator_, options_.segments, options_.jacobian);
  const int S = system.segments(), N = system.unknowns();
  // z = (v_0, x_1, ..., x_{S−1}); R = (c_0, ..., c_{S−2}, b) (ShootingSystem).
  Eigen::VectorXd z(N), z_trial(N), R(N), R_trial(N), delta(N);
  system.initial_guess(options_.initial_velocity, z);
  double defect = std::numeric_limits<double>::infinity();  // max |c_j| of the last iterate
  const auto finish = [&](SolveStatus status, std::string message) {
    result.status = status;
    result.initial_velocity = system.initial_velocity(z);
    if (auto* no_slip = dynamic_cast<NoSlipFlow*>(&system.flow())) {
      Eigen::VectorXd x0(2 * n);
      x0.head(n) = problem.q_start;
      x0.tail(n) = z.head(n);
      result.initial_costate = no_slip->costate(x0);
    }
    result.message = std::move(message);
    result.rhs_evaluations = system.rhs_evaluations;
    result.statistics = {
        {"segments", static_cast<double>(S)},
        {"max_continuity_defect", S == 1 ? 0.0 : defect},
        {"integrations", static_cast<double>(system.integrations)},
        // Summed over the segments: a fixed-step integrator takes S·steps per shot.
        {"integrator_steps", static_cast<double>(system.integrator_steps)},
        {"jacobian_evaluations", static_cast<double>(system.jacobian_evaluations)},
        {"error_test_failures", static_cast<double>(system.error_test_failures)},
        {"nonlinear_solver_failures", static_cast<double>(system.nonlinear_solver_failures)},
    };
    result.solve_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  // "converged after 3 Newton iterations, boundary error 1e-13[, continuity defect 2e-14]"
  const auto summary = [&](const char* what) {
    std::string text = brief(what, result.iterations, result.boundary_error);
    if (S > 1) {
      std::ostringstream msg;
      msg << ", continuity defect " << defect << " (" << S << " segments)";
      text += msg.str();
    }
    return text;
  };
  // The residual's parts: max |b| is the boundary error, max |c_j| the continuity defect.
  const auto measure = [&](const Eigen::VectorXd& r) {
    result.boundary_error = r.tail(n).cwiseAbs().maxCoeff();
    defect = S > 1 ? r.head(N - n).cwiseAbs().maxCoeff() : 0.0;
  };

  // The largest of the boundary error and the continuity defect, as measure() splits it.
  const auto error_of = [&](const Eigen::VectorXd& r) {
    return std::max(r.tail(n).cwiseAbs().maxCoeff(),
                    S > 1 ? r.head(N - n).cwiseAbs().maxCoeff() : 0.0);
  };
  double previous_norm = std::numeric_limits<double>::infinity();  // |R| of the last iterate

  // Samples taken by the plain shots of an integrator whose base state ignores the
  // sensitivities (ShootingSystem::evaluate): those of a trial predicted to converge, and of a
  // given first guess, which is often the solution (docs/theory.md §11: the task line of a
  // square arc-length metric, eq T6). When that shot converges they are the answer's samples,
  // and the sampling pass is not integrated again.
  const bool plain_shots = integrator_->base_state_ignores_sensitivities();
  Trajectory trial_samples;
  Trajectory* const sample_into = problem.t_samples.empty() ? nullptr : &trial_samples;
  bool samples_of_z = false;  // trial_samples holds the samples of z
  // On a metric whose geodesics are straight task lines a given first guess (the task line,
  // eq T6) is likely the solution: it is shot without its Jacobian first, which is integrated
  // (again) only when that shot has not converged. Elsewhere a guess is only near the solution,
  // and the first shot takes its Jacobian.
  const bool guessed =
      (options_.initial_velocity.has_value() || problem.initial_guess != nullptr) &&
      problem.metric->straight_line_geodesics();
  bool guess_converged = false;
  if (guessed && plain_shots && system.evaluate(z, R, false, sample_into) &&
      error_of(R) <= options_.tol) {
    guess_converged = true;
    samples_of_z = system.sampled();
  }
  if (!guess_converged && !system.evaluate(z, R, true)) {
    result.boundary_error = std::numeric_limits<double>::infinity();  // no iterate reached t = 1
    finish(system.failure, system.message + " (initial guess)");
    return result;
  }
  for (;;) {
    measure(R);
    if (problem.on_iteration) problem.on_iteration(result.iterations, result.boundary_error);
    if (std::max(result.boundary_error, defect) <= options_.tol) {
      const double drift = system.speed_drift(z);
      if (drift > options_.speed_tol) {
        std::ostringstream msg;
        msg << summary("Newton converged") << ", but the speed q̇ᵀGq̇ drifts by " << drift
            << " (relative) from t = 0 to 1, above speed_tol " << options_.speed_tol
            << ": the integrator does not resolve this geodesic (more steps; or the path passes "
               "close to the metric's singular set)";
        finish(SolveStatus::kInaccurate, msg.str());
      } else {
        finish(SolveStatus::kConverged, summary("converged"));
      }
      break;
    }
    if (result.iterations >= options_.max_iterations) {
      finish(SolveStatus::kMaxIterations, summary("iteration cap reached"));
      break;
    }
    // Below this the Newton step is mostly round-off: R has lost rank.
    constexpr double kSingularJacobianRcond = 1e-14;
    const double rcond = system.newton_step(R, delta, kSingularJacobianRcond);
    if (!(rcond > kSingularJacobianRcond)) {
      std::ostringstream msg;
      msg << "shooting Jacobian ∂q(1)/∂" << system.flow().unknowns_name()
          << (S > 1 ? " (condensed from the segments)" : "") << " is singular (rcond " << rcond
          << ") after " << result.iterations
          << " iterations (q_goal is conjugate to q_start along this geodesic)";
      finish(SolveStatus::kSingularJacobian, msg.str());
      break;
    }
    ++result.iterations;
    // Backtracking on |R|₂ with the Armijo condition for the Newton direction.
    const double norm = R.norm();
    // A converged iterate needs no Jacobian. Quadratic convergence predicts |R_trial| ≈
    // |R| (|R| / |R_previous|)²; when that is below tol the trials are integrated without
    // their Jacobian, and an accepted trial that has not converged after all is integrated
    // again with it. Only for integrators whose base state does not depend on the
    // sensitivities (Integrator::base_state_ignores_sensitivities: fixed steps, or an error
    // control on the base state alone): the iterates and residuals are then the same, and the
    // guess changes only the work done. Such a trial also takes the samples.
    const double ratio = norm / previous_norm;
    const bool skip_jacobian =
        plain_shots && std::isfinite(previous_norm) && norm * ratio * ratio <= options_.tol;
    previous_norm = norm;
    double lambda = 1.0;
    std::string last_failure;
    for (;;) {
      z_trial = z + lambda * delta;
      bool integrated =
          system.evaluate(z_trial, R_trial, !skip_jacobian, skip_jacobian ? sample_into : nullptr);
      bool accepted = integrated && R_trial.norm() <= (1.0 - 1e-4 * lambda) * norm;
      samples_of_z = accepted && system.sampled();
      if (accepted && skip_jacobian && error_of(R_trial) > options_.tol) {
        integrated = accepted = system.evaluate(z_trial, R_trial, true);
        samples_of_z = false;
      }
      if (accepted) break;
      if (!integrated) last_failure = system.message;
      lambda *= 0.5;
      if (lambda < options_.min_step) break;
    }
    if (lambda < options_.min_step) {
      std::string message = summary("line search stalled");
      if (!last_failure.empty()) message += "; last trial: " + last_failure;
      finish(SolveStatus::kStalled, message);
      break;
    }
    z.swap(z_trial);
    R.swap(R_trial);
  }
  if (samples_of_z) {
    result.trajectory = std::move(trial_samples);
  } else if (!problem.t_samples.empty()) {
    system.message = result.message;
    if (!system.sample(z, result.trajectory)) result.message = system.message;
  }
  return result;
}

}  // namespace geo
