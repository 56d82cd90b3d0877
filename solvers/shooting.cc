#include "solvers/shooting.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/LU>

namespace geo {

namespace {

/// Integrates geodesics from q_start with a given initial velocity and measures the miss.
class Shooter {
 public:
  Shooter(const BvpProblem& problem, Integrator& integrator)
      : problem_(problem),
        integrator_(integrator),
        n_(problem.metric->dimension()),
        sensitive_(*problem.metric, GeodesicOde::Sensitivity::kVelocity),
        plain_(*problem.metric, GeodesicOde::Sensitivity::kNone),
        y_sensitive_(sensitive_.dimension()),
        y_plain_(plain_.dimension()),
        G_start_(n_, n_) {
    problem.metric->tensor(problem.q_start, G_start_);
  }

  /// R = q(1; v0) − q_goal and, when `jacobian` is given, ∂R/∂v0 = Sq(1).
  /// False when the integration failed; `failure` and `message` then say how.
  bool shoot(VecIn v0, Vec& residual, Mat* jacobian) {
    GeodesicOde& ode = jacobian != nullptr ? sensitive_ : plain_;
    Eigen::VectorXd& y = jacobian != nullptr ? y_sensitive_ : y_plain_;
    ode.clear_singularity();
    ode.initial_state(problem_.q_start, v0, y);
    const double ends[2] = {0.0, 1.0};
    const IntegrationResult r = integrator_.integrate(ode, ends, y, nullptr);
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
      message = r.message;
      failure = SolveStatus::kIntegrationFailed;
      return false;
    }
    residual = y.head(n_) - problem_.q_goal;
    if (jacobian != nullptr) {
      *jacobian = ode.sensitivity_q(y);
    }
    speed_drift = relative_speed_drift(v0, y.head(n_), y.segment(n_, n_));
    return true;
  }

  /// |s(1) − s(0)| / s(0) for the speed s = q̇ᵀ G q̇, constant along an exact geodesic: an
  /// a-posteriori check that the integrator resolved the shot.
  double relative_speed_drift(VecIn v0, VecIn q1, VecIn v1) const {
    const double s0 = v0.dot(G_start_ * v0);
    Mat G(n_, n_);
    problem_.metric->tensor(q1, G);
    const double s1 = v1.dot(G * v1);
    return s0 > 0.0 ? std::abs(s1 - s0) / s0 : std::abs(s1);
  }

  /// Central-difference ∂R/∂v0 with steps ε^(1/3)·max(1, |v0_j|), which balance the O(h²)
  /// truncation error against round-off.
  bool shoot_finite_difference(VecIn v0, Vec& residual, Mat& jacobian) {
    if (!shoot(v0, residual, nullptr)) return false;
    const double drift = speed_drift;  // of the shot itself, not of the perturbed ones
    jacobian.resize(n_, n_);
    Vec v = v0, r_plus(n_), r_minus(n_);
    for (int j = 0; j < n_; ++j) {
      const double h =
          std::cbrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(v0[j]));
      v[j] = v0[j] + h;
      if (!shoot(v, r_plus, nullptr)) return false;
      v[j] = v0[j] - h;
      if (!shoot(v, r_minus, nullptr)) return false;
      v[j] = v0[j];
      jacobian.col(j) = (r_plus - r_minus) / (2.0 * h);
    }
    speed_drift = drift;
    return true;
  }

  /// Samples the geodesic from (q_start, v0) at problem.t_samples, with the exact jerk.
  /// On failure `out` is left empty and `message` says why.
  bool sample(VecIn v0, Trajectory& out) {
    class Sampler final : public OdeObserver {
     public:
      Sampler(const Metric& metric, int n, Trajectory& traj)
          : metric_(metric), n_(n), traj_(traj) {}
      void at(int i, double t, VecIn y, VecIn ydot) override {
        traj_.t[i] = t;
        traj_.q.row(i) = y.head(n_);
        traj_.qd.row(i) = y.segment(n_, n_);
        traj_.qdd.row(i) = ydot.segment(n_, n_);
        // d/dt a(q, v) = ∂a/∂q v + ∂a/∂v a: the tangent map along the flow itself.
        Vec a(n_), jerk(n_);
        const Vec v = y.segment(n_, n_), acc = ydot.segment(n_, n_);
        ok_ = metric_.acceleration_tangent(y.head(n_), v, v, acc, a, jerk) && ok_;
        traj_.qddd.row(i) = jerk;
      }
      bool ok() const { return ok_; }

     private:
      const Metric& metric_;
      int n_;
      Trajectory& traj_;
      bool ok_ = true;
    };
    const size_t m = problem_.t_samples.size();
    out.t.assign(m, 0.0);
    for (Eigen::MatrixXd* M : {&out.q, &out.qd, &out.qdd, &out.qddd}) M->resize(m, n_);
    Sampler sampler(*problem_.metric, n_, out);
    plain_.clear_singularity();
    plain_.initial_state(problem_.q_start, v0, y_plain_);
    const IntegrationResult r =
        integrator_.integrate(plain_, problem_.t_samples, y_plain_, &sampler);
    if (!r.ok() || !sampler.ok()) {
      out = Trajectory{};
      message += "; the trajectory could not be sampled (" +
                 (r.ok() ? std::string("singular metric") : r.message) + ")";
      return false;
    }
    return true;
  }

  /// Adds one integration's counters to the solve's.
  void count(const IntegrationResult& r) {
    rhs_evaluations += r.rhs_evaluations;
    integrator_steps += r.steps;
    jacobian_evaluations += r.jacobian_evaluations;
    error_test_failures += r.error_test_failures;
    nonlinear_solver_failures += r.nonlinear_solver_failures;
    ++integrations;
  }

  long rhs_evaluations = 0, integrator_steps = 0, jacobian_evaluations = 0, error_test_failures = 0,
       nonlinear_solver_failures = 0, integrations = 0;
  double speed_drift = 0.0;  ///< of the last successful shot
  SolveStatus failure = SolveStatus::kNotRun;
  std::string message;

 private:
  const BvpProblem& problem_;
  Integrator& integrator_;
  int n_;
  GeodesicOde sensitive_, plain_;
  Eigen::VectorXd y_sensitive_, y_plain_;
  Mat G_start_;  // G(q_start), the same for every shot
};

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

namespace {

/// Checks what solve() relies on; the message names the broken rule.
bool valid_problem(const BvpProblem& problem, std::string* error) {
  if (problem.metric == nullptr) {
    *error = "problem.metric: no metric given";
    return false;
  }
  const Eigen::Index n = problem.metric->dimension();
  std::ostringstream msg;
  if (problem.q_start.size() != n || problem.q_goal.size() != n) {
    msg << "q_start, q_goal: expected " << n << " values each, got " << problem.q_start.size()
        << " and " << problem.q_goal.size();
  } else if (!problem.q_start.allFinite() || !problem.q_goal.allFinite()) {
    msg << "q_start, q_goal: expected finite values";
  } else if (!problem.t_samples.empty() &&
             (problem.t_samples.size() < 2 || problem.t_samples.front() != 0.0 ||
              problem.t_samples.back() != 1.0 ||
              !std::is_sorted(problem.t_samples.begin(), problem.t_samples.end()))) {
    msg << "t_samples: expected at least two increasing times from 0 to 1";
  } else {
    return true;
  }
  *error = msg.str();
  return false;
}

}  // namespace

Shooting::Shooting(const ShootingOptions& options, std::unique_ptr<Integrator> integrator)
    : options_(options), integrator_(std::move(integrator)) {}

std::unique_ptr<BvpSolver> Shooting::from_params(Params& params, int dof,
                                                 std::unique_ptr<Integrator> integrator) {
  ShootingOptions o;
  o.tol = params.positive("tol", o.tol);
  o.max_iterations = params.integer("max_iterations", o.max_iterations, 0, 100000);
  o.jacobian = params.choice("jacobian", {"variational", "finite_difference"}, "variational") ==
                       "variational"
                   ? ShootingOptions::Jacobian::kVariational
                   : ShootingOptions::Jacobian::kFiniteDifference;
  o.min_step = params.positive("min_step", o.min_step);
  o.speed_tol = params.positive("speed_tol", o.speed_tol);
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
  if (!valid_problem(problem, &error) || !options_.IsValid(problem.metric->dimension(), &error)) {
    result.status = SolveStatus::kInvalidInput;
    result.message = error;
    return result;
  }
  const int n = problem.metric->dimension();
  Shooter shooter(problem, *integrator_);
  Vec v = options_.initial_velocity ? Vec(*options_.initial_velocity)
                                    : Vec(problem.q_goal - problem.q_start);
  const auto finish = [&](SolveStatus status, std::string message) {
    result.status = status;
    result.initial_velocity = v;
    result.message = std::move(message);
    result.rhs_evaluations = shooter.rhs_evaluations;
    result.statistics = {
        {"integrations", static_cast<double>(shooter.integrations)},
        {"integrator_steps", static_cast<double>(shooter.integrator_steps)},
        {"jacobian_evaluations", static_cast<double>(shooter.jacobian_evaluations)},
        {"error_test_failures", static_cast<double>(shooter.error_test_failures)},
        {"nonlinear_solver_failures", static_cast<double>(shooter.nonlinear_solver_failures)},
    };
    result.solve_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  const bool exact = options_.jacobian == ShootingOptions::Jacobian::kVariational;
  auto evaluate = [&](VecIn v0, Vec& r, Mat& jac) {
    return exact ? shooter.shoot(v0, r, &jac) : shooter.shoot_finite_difference(v0, r, jac);
  };

  Vec R(n), R_trial(n), v_trial(n), delta(n);
  Mat J(n, n), J_trial(n, n);
  if (!evaluate(v, R, J)) {
    result.boundary_error = std::numeric_limits<double>::infinity();  // no iterate reached t = 1
    finish(shooter.failure, shooter.message + " (initial guess)");
    return result;
  }
  for (;;) {
    result.boundary_error = R.cwiseAbs().maxCoeff();
    if (problem.on_iteration) problem.on_iteration(result.iterations, result.boundary_error);
    if (result.boundary_error <= options_.tol) {
      if (shooter.speed_drift > options_.speed_tol) {
        std::ostringstream msg;
        msg << brief("Newton converged", result.iterations, result.boundary_error)
            << ", but the speed q̇ᵀGq̇ drifts by " << shooter.speed_drift
            << " (relative) from t = 0 to 1, above speed_tol " << options_.speed_tol
            << ": the integrator does not resolve this geodesic (more steps; or the path passes "
               "close to the metric's singular set)";
        finish(SolveStatus::kInaccurate, msg.str());
      } else {
        finish(SolveStatus::kConverged,
               brief("converged", result.iterations, result.boundary_error));
      }
      break;
    }
    if (result.iterations >= options_.max_iterations) {
      finish(SolveStatus::kMaxIterations,
             brief("iteration cap reached", result.iterations, result.boundary_error));
      break;
    }
    // Below this the Newton step is mostly round-off: R(v0) has lost rank.
    constexpr double kSingularJacobianRcond = 1e-14;
    Eigen::PartialPivLU<Mat> lu(J);
    if (!(lu.rcond() > kSingularJacobianRcond)) {
      std::ostringstream msg;
      msg << "shooting Jacobian ∂q(1)/∂q̇(0) is singular (rcond " << lu.rcond() << ") after "
          << result.iterations
          << " iterations (q_goal is conjugate to q_start along this geodesic)";
      finish(SolveStatus::kSingularJacobian, msg.str());
      break;
    }
    delta = -lu.solve(R);
    ++result.iterations;
    // Backtracking on |R|₂ with the Armijo condition for the Newton direction.
    const double norm = R.norm();
    double lambda = 1.0;
    std::string last_failure;
    for (;;) {
      v_trial = v + lambda * delta;
      const bool integrated = evaluate(v_trial, R_trial, J_trial);
      if (integrated && R_trial.norm() <= (1.0 - 1e-4 * lambda) * norm) break;
      if (!integrated) last_failure = shooter.message;
      lambda *= 0.5;
      if (lambda < options_.min_step) break;
    }
    if (lambda < options_.min_step) {
      std::string message = brief("line search stalled", result.iterations, result.boundary_error);
      if (!last_failure.empty()) message += "; last trial: " + last_failure;
      finish(SolveStatus::kStalled, message);
      break;
    }
    v.swap(v_trial);
    R.swap(R_trial);
    J.swap(J_trial);
  }
  if (!problem.t_samples.empty()) {
    shooter.message = result.message;
    if (!shooter.sample(result.initial_velocity, result.trajectory))
      result.message = shooter.message;
  }
  return result;
}

}  // namespace geo
