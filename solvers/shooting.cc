#include "solvers/shooting.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include <Eigen/LU>

#include "core/finite_difference.h"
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
    if (ode.timed_out()) {
      std::ostringstream msg;
      msg << "the time limit ran out during an integration, at t = " << r.t_reached;
      message = msg.str();
      failure = SolveStatus::kTimeLimit;
      return false;
    }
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
    const double h = central_difference_step(x[k]);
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

void ShootingSystem::set_deadline(SteadyClock::time_point deadline) {
  for (ShootingFlow* flow : {sensitive_v_.get(), sensitive_x_.get(), plain_.get()})
    flow->set_deadline(deadline);
}

bool ShootingSystem::timed_out() const {
  return sensitive_v_->timed_out() || sensitive_x_->timed_out() || plain_->timed_out();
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

std::optional<OptionError> ShootingOptions::Check(int dof) const {
  if (!(tol > 0.0)) return option_error("tol", "expected a positive number, got ", tol);
  if (max_iterations < 0)
    return option_error("max_iterations", "expected a non-negative integer, got ", max_iterations);
  if (segments < 1 || segments > kMaxSegments)
    return option_error("segments", "expected an integer in [1, ", kMaxSegments, "], got ",
                        segments);
  if (!(speed_tol > 0.0))
    return option_error("speed_tol", "expected a positive number, got ", speed_tol);
  if (!(min_step > 0.0 && min_step < 1.0))
    return option_error("min_step", "expected a value in (0, 1), got ", min_step);
  if (initial_velocity && initial_velocity->size() != dof)
    return option_error("initial_velocity", "expected ", dof, " values, got ",
                        initial_velocity->size());
  if (initial_velocity && !initial_velocity->allFinite())
    return option_error("initial_velocity", "expected finite values");
  if (!(max_time_s > 0.0))
    return option_error("max_time_s", "expected a positive number, got ", max_time_s);
  if (!(path_tol > 0.0))
    return option_error("path_tol", "expected a positive number, got ", path_tol);
  return std::nullopt;
}

bool ShootingOptions::IsValid(int dof, std::string* error) const {
  const std::optional<OptionError> e = Check(dof);
  if (e && error != nullptr) *error = e->text();
  return !e;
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
  o.max_time_s = params.bounded("max_time_s", o.max_time_s, kMinTimeS, kMaxTimeS);
  o.error_estimate = params.boolean("error_estimate", o.error_estimate);
  o.path_tol = params.bounded("path_tol", o.path_tol, kMinTol, 1.0);
  throw_if(o.Check(dof), params);
  return std::make_unique<Shooting>(o, std::move(integrator));
}

namespace {

/// One solve of Shooting, in the steps of Ceres' minimizer loop: start(), then, while
/// finalize_iteration_and_check_if_can_continue(), a Newton direction and a line search along
/// it; then sample() and check_accuracy(). Each step that ends the solve sets the status and
/// the message (finish()) and returns false.
class NewtonShooting {
 public:
  NewtonShooting(const BvpProblem& problem, const ShootingOptions& options, Integrator& integrator,
                 const Stopwatch& clock)
      : problem_(problem),
        options_(options),
        integrator_(integrator),
        clock_(clock),
        deadline_(solve_deadline(problem, clock, options.max_time_s)),
        n_(problem.metric->dimension()),
        system_(problem, integrator, options.segments, options.jacobian),
        S_(system_.segments()),
        N_(system_.unknowns()),
        z_(N_),
        z_trial_(N_),
        R_(N_),
        R_trial_(N_),
        delta_(N_),
        plain_shots_(integrator.base_state_ignores_sensitivities()),
        sample_into_(problem.t_samples.empty() ? nullptr : &trial_samples_) {
    system_.set_deadline(deadline_);
    system_.initial_guess(options.initial_velocity, z_);
  }

  /// The first shot. On a metric whose geodesics are straight task lines a given first guess
  /// (the task line, eq T6) is likely the solution: it is shot without its Jacobian first, which
  /// is integrated (again) only when that shot has not converged. Elsewhere a guess is only near
  /// the solution, and the first shot takes its Jacobian.
  bool start() {
    const bool guessed =
        (options_.initial_velocity.has_value() || problem_.initial_guess != nullptr) &&
        problem_.metric->straight_line_geodesics();
    if (guessed && plain_shots_ && system_.evaluate(z_, R_, false, sample_into_) &&
        error_of(R_) <= options_.tol) {
      samples_of_z_ = system_.sampled();
      return true;
    }
    if (!system_.evaluate(z_, R_, true)) {
      result_.boundary_error = std::numeric_limits<double>::infinity();  // no iterate reached 1
      finish(system_.failure, system_.message + " (initial guess)");
      return false;
    }
    have_jacobian_ = true;
    return true;
  }

  /// Measures the iterate; false, with the status set, when it has converged (or is
  /// inaccurate by its speed), the iteration cap is reached or the time is up.
  bool finalize_iteration_and_check_if_can_continue() {
    measure(R_);
    if (problem_.on_iteration) problem_.on_iteration(result_.iterations, result_.boundary_error);
    if (std::max(result_.boundary_error, defect_) <= options_.tol) {
      const double drift = system_.speed_drift(z_);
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
      return false;
    }
    if (result_.iterations >= options_.max_iterations) {
      finish(SolveStatus::kMaxIterations, summary("iteration cap reached"));
      return false;
    }
    if (past(deadline_)) {
      finish(SolveStatus::kTimeLimit, summary("time limit reached"));
      return false;
    }
    return true;
  }

  /// The Newton step δz (ShootingSystem::newton_step); false when the Jacobian lost rank.
  bool newton_direction() {
    // Below this the Newton step is mostly round-off: R has lost rank.
    const double rcond = system_.newton_step(R_, delta_, kSingularJacobianRcond);
    if (rcond > kSingularJacobianRcond) return true;
    std::ostringstream msg;
    msg << "shooting Jacobian ∂q(1)/∂" << system_.flow().unknowns_name()
        << (S_ > 1 ? " (condensed from the segments)" : "") << " is singular (rcond " << rcond
        << ") after " << result_.iterations
        << " iterations (q_goal is conjugate to q_start along this geodesic)";
    finish(SolveStatus::kSingularJacobian, msg.str());
    return false;
  }

  /// Backtracking on |R|₂ with the Armijo condition along δz; moves to the accepted trial, or
  /// returns false (stalled, or the time is up).
  bool line_search() {
    ++result_.iterations;
    const double norm = R_.norm();
    // A converged iterate needs no Jacobian. Quadratic convergence predicts |R_trial| ≈
    // |R| (|R| / |R_previous|)²; when that is below tol the trials are integrated without
    // their Jacobian, and an accepted trial that has not converged after all is integrated
    // again with it. Only for integrators whose base state does not depend on the
    // sensitivities (Integrator::base_state_ignores_sensitivities: fixed steps, or an error
    // control on the base state alone): the iterates and residuals are then the same, and the
    // guess changes only the work done. Such a trial also takes the samples.
    const double ratio = norm / previous_norm_;
    const bool skip_jacobian =
        plain_shots_ && std::isfinite(previous_norm_) && norm * ratio * ratio <= options_.tol;
    previous_norm_ = norm;
    std::string last_failure;
    for (double lambda = 1.0; lambda >= options_.min_step; lambda *= 0.5) {
      z_trial_ = z_ + lambda * delta_;
      bool integrated = system_.evaluate(z_trial_, R_trial_, !skip_jacobian,
                                         skip_jacobian ? sample_into_ : nullptr);
      bool accepted = integrated && R_trial_.norm() <= (1.0 - 1e-4 * lambda) * norm;
      samples_of_z_ = accepted && system_.sampled();
      if (integrated && !skip_jacobian) have_jacobian_ = true;
      if (accepted && skip_jacobian && error_of(R_trial_) > options_.tol) {
        integrated = accepted = system_.evaluate(z_trial_, R_trial_, true);
        samples_of_z_ = false;
        have_jacobian_ = have_jacobian_ || integrated;
      }
      if (accepted) {
        z_.swap(z_trial_);
        R_.swap(R_trial_);
        return true;
      }
      if (integrated) continue;
      last_failure = system_.message;
      if (system_.failure == SolveStatus::kTimeLimit) {
        finish(SolveStatus::kTimeLimit, summary("time limit reached") + "; " + last_failure);
        return false;
      }
    }
    std::string message = summary("line search stalled");
    if (!last_failure.empty()) message += "; last trial: " + last_failure;
    finish(SolveStatus::kStalled, message);
    return false;
  }

  /// The samples of the last iterate: those of the shot that reached it when it took them
  /// (ShootingSystem::evaluate), else one integration more, within the time limit (a solve that
  /// ran out of time is not sampled: the integration could take as long again).
  void sample() {
    if (samples_of_z_) {
      result_.trajectory = std::move(trial_samples_);
    } else if (!problem_.t_samples.empty() && result_.status != SolveStatus::kTimeLimit) {
      system_.message = result_.message;
      if (!system_.sample(z_, result_.trajectory)) {
        result_.message = system_.message;
        if (system_.timed_out()) result_.status = SolveStatus::kTimeLimit;
      }
    }
  }

  /// Eq T19 on a converged solve with a fixed-step integrator (ShootingOptions::error_estimate):
  /// kInaccurate when the estimate exceeds path_tol, or when it cannot be taken.
  void check_accuracy() {
    if (result_.status != SolveStatus::kConverged || !options_.error_estimate ||
        !problem_.estimate_error)
      return;
    std::unique_ptr<Integrator> halved = integrator_.halved_step();
    if (halved == nullptr) return;  // adaptive: its error is controlled by rtol and atol
    const Stopwatch estimate_clock;
    std::string why;
    if (!have_jacobian_ && !system_.evaluate(z_, R_, true)) why = system_.message;
    const double estimate = why.empty() ? error_estimate(*halved, why) : -1.0;
    result_.rhs_evaluations = system_.rhs_evaluations;
    std::ostringstream msg;
    if (estimate < 0.0) {
      result_.status = estimate_timed_out_ || system_.timed_out() ? SolveStatus::kTimeLimit
                                                                  : SolveStatus::kInaccurate;
      msg << "; but its error could not be estimated (the shot with half the step: " << why << ")";
    } else {
      result_.statistics.error_estimate = estimate;
      msg << ", error estimate " << estimate;
      if (estimate > options_.path_tol) {
        result_.status = SolveStatus::kInaccurate;
        msg << " (step doubling) above path_tol " << options_.path_tol
            << ": the integrator's steps do not resolve this geodesic (more steps, or an "
               "adaptive integrator)";
      }
    }
    result_.message += msg.str();
    result_.solve_time_s += estimate_clock.elapsed_s();
  }

  BvpResult& result() { return result_; }

 private:
  static constexpr double kSingularJacobianRcond = 1e-14;

  /// The result's status, message, q̇(0) (and the no-slip costate), counters and solve time.
  void finish(SolveStatus status, std::string message) {
    result_.status = status;
    result_.initial_velocity = system_.initial_velocity(z_);
    if (auto* no_slip = dynamic_cast<NoSlipFlow*>(&system_.flow())) {
      Eigen::VectorXd x0(2 * n_);
      x0.head(n_) = problem_.q_start;
      x0.tail(n_) = z_.head(n_);
      result_.initial_costate = no_slip->costate(x0);
    }
    result_.message = std::move(message);
    result_.rhs_evaluations = system_.rhs_evaluations;
    result_.statistics.shooting = ShootingStatistics{
        .segments = S_,
        .max_continuity_defect = S_ == 1 ? 0.0 : defect_,
        .integrations = system_.integrations,
        .integrator_steps = system_.integrator_steps,
        .jacobian_evaluations = system_.jacobian_evaluations,
        .error_test_failures = system_.error_test_failures,
        .nonlinear_solver_failures = system_.nonlinear_solver_failures,
    };
    result_.solve_time_s = clock_.elapsed_s();
  }

  /// "converged after 3 Newton iterations, boundary error 1e-13[, continuity defect 2e-14]"
  std::string summary(const char* what) const {
    std::string text = brief(what, result_.iterations, result_.boundary_error);
    if (S_ > 1) {
      std::ostringstream msg;
      msg << ", continuity defect " << defect_ << " (" << S_ << " segments)";
      text += msg.str();
    }
    return text;
  }

  /// The residual's parts: max |b| is the boundary error, max |c_j| the continuity defect.
  void measure(const Eigen::VectorXd& r) {
    result_.boundary_error = r.tail(n_).cwiseAbs().maxCoeff();
    defect_ = S_ > 1 ? r.head(N_ - n_).cwiseAbs().maxCoeff() : 0.0;
  }
  /// The larger of the two.
  double error_of(const Eigen::VectorXd& r) const {
    return std::max(r.tail(n_).cwiseAbs().maxCoeff(),
                    S_ > 1 ? r.head(N_ - n_).cwiseAbs().maxCoeff() : 0.0);
  }

  /// Eq T19: the solution z_h with step h and z_{h/2} = z_h + δz, one Newton step of the problem
  /// integrated with step h/2 from z_h with the last Jacobian (R_{h/2}(z_h) is O(hᵖ), so δz is,
  /// and the step's own error is O(h²ᵖ)); the largest difference of q between the two at the
  /// samples (of the unknowns when there are none), times 2ᵖ/(2ᵖ − 1). Negative, with `why`,
  /// when it cannot be taken.
  double error_estimate(Integrator& halved, std::string& why) {
    // The curves are compared at the run's samples when there are enough of them to see the
    // interior (both ends are pinned by the boundary conditions), else at kCheckSamples times.
    constexpr size_t kCheckSamples = 21;
    const bool own_samples =
        !result_.trajectory.empty() && problem_.t_samples.size() >= kCheckSamples;
    BvpProblem check = problem_;
    if (!own_samples) {
      check.t_samples.resize(kCheckSamples);
      for (size_t i = 0; i < kCheckSamples; ++i)
        check.t_samples[i] = static_cast<double>(i) / static_cast<double>(kCheckSamples - 1);
    }
    ShootingSystem fine(check, halved, S_, options_.jacobian);
    fine.set_deadline(deadline_);
    // The run's own curve at the check times, when its samples are not them.
    std::optional<ShootingSystem> coarse;
    if (!own_samples) {
      coarse.emplace(check, integrator_, S_, options_.jacobian);
      coarse->set_deadline(deadline_);
    }
    Eigen::VectorXd R(N_), dz(N_);
    // Their integrations count towards the solve's.
    const auto count = [&] {
      system_.rhs_evaluations += fine.rhs_evaluations + (coarse ? coarse->rhs_evaluations : 0);
    };
    const auto failed = [&](const ShootingSystem& by) {
      why = by.message;
      estimate_timed_out_ = by.timed_out();
      count();
      return -1.0;
    };
    if (!fine.evaluate(z_, R, false)) return failed(fine);
    if (!(system_.newton_step(R, dz, kSingularJacobianRcond) > kSingularJacobianRcond)) {
      why = "the Newton matrix is singular";
      return failed(fine);
    }
    Trajectory coarse_samples, fine_samples;
    if (coarse && !coarse->sample(z_, coarse_samples)) return failed(*coarse);
    if (!fine.sample(z_ + dz, fine_samples)) return failed(fine);
    count();
    const Trajectory& ours = own_samples ? result_.trajectory : coarse_samples;
    const double difference = (ours.q - fine_samples.q).cwiseAbs().maxCoeff();
    const double two_p = std::ldexp(1.0, std::max(1, halved.order()));
    return difference * two_p / (two_p - 1.0);
  }

  const BvpProblem& problem_;
  const ShootingOptions& options_;
  Integrator& integrator_;
  Stopwatch clock_;  // the solve's start
  SteadyClock::time_point deadline_;
  int n_;
  ShootingSystem system_;
  int S_, N_;
  // z = (v_0, x_1, ..., x_{S−1}); R = (c_0, ..., c_{S−2}, b) (ShootingSystem).
  Eigen::VectorXd z_, z_trial_, R_, R_trial_, delta_;
  double defect_ = std::numeric_limits<double>::infinity();         // max |c_j| of the last iterate
  double previous_norm_ = std::numeric_limits<double>::infinity();  // |R| of the last iterate
  // Samples taken by the plain shots of an integrator whose base state ignores the
  // sensitivities (ShootingSystem::evaluate): those of a trial predicted to converge, and of a
  // given first guess, which is often the solution (docs/theory.md §11: the task line of a
  // square arc-length metric, eq T6). When that shot converges they are the answer's samples,
  // and the sampling pass is not integrated again.
  bool plain_shots_;
  Trajectory trial_samples_;
  Trajectory* sample_into_;
  bool samples_of_z_ = false;   // trial_samples_ holds the samples of z_
  bool have_jacobian_ = false;  // the transition blocks of some iterate were integrated
  bool estimate_timed_out_ = false;
  BvpResult result_;
};

}  // namespace

BvpResult Shooting::solve(const BvpProblem& problem) {
  const Stopwatch clock;
  std::string error;
  if (!problem.IsValid(&error) || !options_.IsValid(problem.metric->dimension(), &error)) {
    BvpResult result;
    result.status = SolveStatus::kInvalidInput;
    result.message = error;
    return result;
  }
  NewtonShooting run(problem, options_, *integrator_, clock);
  if (run.start()) {
    while (run.finalize_iteration_and_check_if_can_continue()) {
      if (!run.newton_direction() || !run.line_search()) break;
    }
  }
  run.sample();
  run.check_accuracy();
  return std::move(run.result());
}

}  // namespace geo
