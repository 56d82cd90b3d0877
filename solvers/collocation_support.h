#pragma once

// The pieces shared by the two direct transcriptions of collocation (the Riemannian one,
// solvers/collocation.h, and the no-slip one, solvers/no_slip_collocation.h): the application
// with CollocationOptions' settings, the iteration callback's wall-time stop, the mapping of
// Ipopt's return status to a SolveStatus, and the cubic Hermite basis of the interpolants.

#include <chrono>
#include <ostream>
#include <string>

#include "IpIpoptApplication.hpp"
#include "solvers/bvp_solver.h"
#include "solvers/collocation.h"

namespace geo::collocation_support {

/// The enumerator's name ("Solve_Succeeded"), for messages.
const char* status_name(Ipopt::ApplicationReturnStatus status);

/// An initialised Ipopt application with the options' tol (also constr_viol_tol),
/// max_iterations, max_time_s (max_cpu_time), hessian, linear_solver and print_level; no
/// console journal (above print_level 0 the journal goes to stderr, never stdout) and no
/// ipopt.opt read from the working directory. Null, with `error` set, when that fails.
Ipopt::SmartPtr<Ipopt::IpoptApplication> make_application(const CollocationOptions& options,
                                                          std::string* error);

/// The deadline of a solve started at `started` that may take `max_time_s` seconds.
std::chrono::steady_clock::time_point deadline(std::chrono::steady_clock::time_point started,
                                               double max_time_s);

/// What a TNLP's intermediate_callback does: keep the iteration count, report it to
/// BvpProblem::on_iteration, and stop past the deadline (Ipopt 3.11 limits CPU time only; this
/// stops it, as User_Requested_Stop, on wall time too).
class IterationMonitor {
 public:
  IterationMonitor(const BvpProblem& problem, std::chrono::steady_clock::time_point deadline)
      : problem_(problem), deadline_(deadline) {}
  /// False when the solve must stop.
  bool after_iteration(int iteration, double constraint_violation);
  int iterations() const { return iterations_; }
  bool timed_out() const { return timed_out_; }

 private:
  const BvpProblem& problem_;
  std::chrono::steady_clock::time_point deadline_;
  int iterations_ = 0;
  bool timed_out_ = false;
};

/// How a solve that ended with `status` and a largest defect `max_defect` ended: kConverged only
/// for a solved (or feasible) point within options.tol; kInaccurate for an acceptable level or
/// a defect above tol; kMaxIterations for the iteration, CPU-time and wall-time caps;
/// kInvalidInput for a problem or option Ipopt refuses; kStalled for infeasibility and the
/// other failures of the line search or restoration (followed by `infeasible_hint` when not
/// null); kIntegrationFailed otherwise (non-finite values, exceptions). Appends to `msg` what
/// the status needs explained (the tol exceeded, the wall time).
SolveStatus solve_status(Ipopt::ApplicationReturnStatus status, bool timed_out, double max_defect,
                         const CollocationOptions& options, const char* infeasible_hint,
                         std::ostream& msg);

/// Cubic Hermite basis on [0, 1] at s, scaled for an interval of length h: p(s) = h00 y0 +
/// h10 h m0 + h01 y1 + h11 h m1, with its first two time derivatives.
struct Hermite {
  double p[4], dp[4], ddp[4];
  Hermite(double s, double h);
};

}  // namespace geo::collocation_support
