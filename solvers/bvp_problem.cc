#include "solvers/bvp_solver.h"

#include <algorithm>
#include <sstream>

namespace geo {

bool BvpProblem::IsValid(std::string* error) const {
  const BvpProblem& problem = *this;
  if (problem.metric == nullptr) {
    *error = "problem.metric: no metric given";
    return false;
  }
  const Eigen::Index n = problem.metric->dimension();
  std::ostringstream msg;
  const bool limited = problem.lower.size() > 0 || problem.upper.size() > 0;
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
  } else if (limited && (problem.lower.size() != n || problem.upper.size() != n)) {
    msg << "lower, upper: expected " << n << " joint limits each, got " << problem.lower.size()
        << " and " << problem.upper.size();
  } else if (limited && !(problem.lower.array() <= problem.upper.array()).all()) {
    msg << "lower, upper: expected lower <= upper";
  } else if (limited && !((problem.q_start.array() >= problem.lower.array()).all() &&
                          (problem.q_start.array() <= problem.upper.array()).all())) {
    msg << "q_start: (" << problem.q_start.transpose() << ") is outside the joint limits";
  } else if (limited && !((problem.q_goal.array() >= problem.lower.array()).all() &&
                          (problem.q_goal.array() <= problem.upper.array()).all())) {
    msg << "q_goal: (" << problem.q_goal.transpose() << ") is outside the joint limits";
  } else if (initial_guess != nullptr &&
             (initial_guess->t.size() < 2 || initial_guess->t.front() != 0.0 ||
              initial_guess->t.back() != 1.0 ||
              !std::is_sorted(initial_guess->t.begin(), initial_guess->t.end()) ||
              initial_guess->q.rows() != static_cast<Eigen::Index>(initial_guess->t.size()) ||
              initial_guess->qd.rows() != initial_guess->q.rows() || initial_guess->q.cols() != n ||
              initial_guess->qd.cols() != n || !initial_guess->q.allFinite() ||
              !initial_guess->qd.allFinite())) {
    msg << "initial_guess: expected finite q and q̇ of " << n
        << " joints at increasing times from 0 to 1";
  } else if (no_slip != nullptr &&
             (std::max({no_slip->x, no_slip->y, no_slip->phi}) >= n ||
              std::min({no_slip->x, no_slip->y, no_slip->phi}) < 0 || no_slip->x == no_slip->y ||
              no_slip->x == no_slip->phi || no_slip->y == no_slip->phi)) {
    msg << "no_slip: the drive's X, Y and Φ must be three distinct coordinates of the " << n
        << " joints";
  } else if (no_slip != nullptr && !problem.metric->has_forced_acceleration()) {
    msg << "no_slip: metric " << problem.metric->name()
        << " has no forced acceleration, which the constrained flow needs";
  } else {
    return true;
  }
  *error = msg.str();
  return false;
}

void guess_at(const Trajectory& guess, double t, VecOut q, VecOut qd) {
  const std::vector<double>& ts = guess.t;
  const auto it = std::upper_bound(ts.begin(), ts.end(), t);
  const auto hi = static_cast<Eigen::Index>(
      std::clamp<std::ptrdiff_t>(it - ts.begin(), 1, static_cast<std::ptrdiff_t>(ts.size()) - 1));
  const Eigen::Index lo = hi - 1;
  const double span = ts[static_cast<size_t>(hi)] - ts[static_cast<size_t>(lo)];
  const double s =
      span > 0.0 ? std::clamp((t - ts[static_cast<size_t>(lo)]) / span, 0.0, 1.0) : 0.0;
  q = (1.0 - s) * guess.q.row(lo).transpose() + s * guess.q.row(hi).transpose();
  qd = (1.0 - s) * guess.qd.row(lo).transpose() + s * guess.qd.row(hi).transpose();
}

}  // namespace geo

namespace geo {

SteadyClock::time_point solve_deadline(const BvpProblem& problem, const Stopwatch& clock,
                                       double max_time_s) {
  // max_time_s is at most a day (core/params.h kMaxTimeS): the sum cannot overflow.
  return std::min(clock.deadline_after(max_time_s), problem.deadline);
}

}  // namespace geo
