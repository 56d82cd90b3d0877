#include "solvers/continuation.h"

#include <algorithm>
#include <sstream>

#include "metrics/homotopy.h"

namespace geo {

std::optional<OptionError> ContinuationOptions::Check() const {
  if (!(initial_step > 0.0 && initial_step <= 1.0))
    return option_error("initial_step", "expected a value in (0, 1], got ", initial_step);
  if (!(min_step > 0.0 && min_step <= initial_step))
    return option_error("min_step", "expected a value in (0, initial_step], got ", min_step);
  if (max_steps < 1)
    return option_error("max_steps", "expected a positive integer, got ", max_steps);
  if (!(max_time_s > 0.0))
    return option_error("max_time_s", "expected a positive number, got ", max_time_s);
  if (guess_samples < 2)
    return option_error("guess_samples", "expected at least 2, got ", guess_samples);
  return std::nullopt;
}

bool ContinuationOptions::IsValid(std::string* error) const {
  const std::optional<OptionError> e = Check();
  if (e && error != nullptr) *error = e->text();
  return !e;
}

Continuation::Continuation(const ContinuationOptions& options, std::unique_ptr<BvpSolver> inner)
    : options_(options), inner_(std::move(inner)) {}

std::unique_ptr<BvpSolver> Continuation::from_params(Params& params, int dof,
                                                     std::unique_ptr<Integrator> integrator) {
  ContinuationOptions o;
  o.homotopy = params.choice("homotopy", {"metric", "goal"}, "metric") == "metric"
                   ? ContinuationOptions::Homotopy::kMetric
                   : ContinuationOptions::Homotopy::kGoal;
  o.initial_step = params.positive("initial_step", o.initial_step);
  o.min_step = params.positive("min_step", o.min_step);
  o.max_steps = params.integer("max_steps", o.max_steps, 1, 100000);
  o.max_time_s = params.bounded("max_time_s", o.max_time_s, kMinTimeS, kMaxTimeS);
  throw_if(o.Check(), params);
  std::unique_ptr<BvpSolver> inner;
  static const nlohmann::json kShooting = {{"type", "shooting"}};
  Params ip = params.object("inner", kShooting);
  const std::string type = ip.string("type");
  if (type == "continuation")
    throw ConfigError(ip.field("type"), "a continuation inside a continuation");
  inner = bvp_registry().find(type, ip.field("type")).make(ip, dof, std::move(integrator));
  ip.finish();
  return std::make_unique<Continuation>(o, std::move(inner));
}

BvpResult Continuation::solve(const BvpProblem& problem) {
  const Stopwatch clock;
  const SteadyClock::time_point deadline = solve_deadline(problem, clock, options_.max_time_s);
  BvpResult result;
  std::string error;
  if (!problem.IsValid(&error) || !options_.IsValid(&error)) {
    result.status = SolveStatus::kInvalidInput;
    result.message = error;
    return result;
  }
  const bool metric_homotopy = options_.homotopy == ContinuationOptions::Homotopy::kMetric;
  if (metric_homotopy && problem.no_slip != nullptr) {
    result.status = SolveStatus::kInvalidInput;
    result.message = "homotopy: the metric homotopy does not apply under no_slip (use \"goal\")";
    return result;
  }
  if (metric_homotopy && !problem.metric->has_tensor_derivatives()) {
    result.status = SolveStatus::kInvalidInput;
    result.message = "homotopy: the metric homotopy needs the metric's ∂G/∂q";
    return result;
  }
  std::unique_ptr<HomotopyMetric> homotopy;
  if (metric_homotopy) homotopy = std::make_unique<HomotopyMetric>(*problem.metric, 0.0);
  const Eigen::VectorXd dq = problem.q_goal - problem.q_start;
  std::vector<double> guess_times(static_cast<size_t>(options_.guess_samples));
  for (size_t i = 0; i < guess_times.size(); ++i)
    guess_times[i] = static_cast<double>(i) / static_cast<double>(guess_times.size() - 1);

  // s = 0: the metric homotopy's geodesic is the joint line, the goal homotopy's the point.
  double s = 0.0, ds = options_.initial_step;
  Trajectory guess;
  if (problem.initial_guess != nullptr) guess = *problem.initial_guess;
  int accepted = 0, rejected = 0;
  std::string last_failure;
  const auto sub_problem = [&](double s_try, const std::vector<double>& times) {
    BvpProblem sub = problem;
    sub.on_iteration = nullptr;
    sub.t_samples = times;
    sub.deadline = deadline;
    sub.estimate_error = false;  // only the last solve's accuracy matters
    if (metric_homotopy) {
      homotopy->set_s(s_try);
      sub.metric = homotopy.get();
    } else {
      sub.q_goal = problem.q_start + s_try * dq;
    }
    return sub;
  };
  const auto add_counts = [&](const BvpResult& r) {
    result.iterations += r.iterations;
    result.rhs_evaluations += r.rhs_evaluations;
  };
  while (s < 1.0) {
    const bool timed_out = past(deadline);
    if (accepted + rejected >= options_.max_steps || timed_out) {
      std::ostringstream msg;
      msg << "continuation stopped at s = " << s << " after " << accepted + rejected << " steps ("
          << (timed_out ? "time limit" : "max_steps") << ")";
      if (!last_failure.empty()) msg << "; last failure: " << last_failure;
      result.status = timed_out ? SolveStatus::kTimeLimit : SolveStatus::kMaxIterations;
      result.message = msg.str();
      break;
    }
    const double s_try = std::min(1.0, s + ds);
    BvpProblem sub = sub_problem(s_try, guess_times);
    // The goal homotopy moves the goal: the last solution, shifted linearly to the new one.
    Trajectory shifted;
    if (!guess.empty()) {
      shifted = guess;
      if (!metric_homotopy) {
        const Eigen::VectorXd shift = (s_try - s) * dq;
        for (size_t i = 0; i < shifted.t.size(); ++i) {
          shifted.q.row(static_cast<Eigen::Index>(i)) += shifted.t[i] * shift.transpose();
          shifted.qd.row(static_cast<Eigen::Index>(i)) += shift.transpose();
        }
      }
      sub.initial_guess = &shifted;
    }
    const BvpResult r = inner_->solve(sub);
    add_counts(r);
    if (r.status == SolveStatus::kConverged && !r.trajectory.empty()) {
      s = s_try;
      guess = r.trajectory;
      ++accepted;
      ds = std::min(1.5 * ds, 1.0);
      if (problem.on_iteration) problem.on_iteration(accepted, r.boundary_error);
    } else {
      ++rejected;
      last_failure = r.message;
      ds *= 0.5;
      if (ds < options_.min_step) {
        std::ostringstream msg;
        msg << "continuation stalled at s = " << s << ": the step fell below min_step "
            << options_.min_step << "; last failure at s = " << s_try << ": " << r.message;
        result.status = SolveStatus::kStalled;
        result.message = msg.str();
        break;
      }
    }
  }
  if (s >= 1.0) {
    // The real problem from the last solution, at the problem's own samples.
    BvpProblem final_problem = problem;
    final_problem.initial_guess = &guess;
    final_problem.deadline = deadline;
    BvpResult r = inner_->solve(final_problem);
    const int iterations = result.iterations;
    const long evaluations = result.rhs_evaluations;
    result = std::move(r);
    result.iterations += iterations;
    result.rhs_evaluations += evaluations;
    std::ostringstream msg;
    msg << "continuation (" << (metric_homotopy ? "metric" : "goal") << " homotopy) in " << accepted
        << " steps (" << rejected << " rejected); " << result.message;
    result.message = msg.str();
  }
  result.statistics.continuation = ContinuationStatistics{
      .continuation_steps = accepted, .rejected_steps = rejected, .final_s = s};
  result.solve_time_s = clock.elapsed_s();
  return result;
}

}  // namespace geo
