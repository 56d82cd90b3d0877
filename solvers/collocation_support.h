#pragma once

// The pieces shared by the two direct transcriptions of collocation (the Riemannian one,
// solvers/collocation.h, and the no-slip one, solvers/no_slip_collocation.h): the application
// with CollocationOptions' settings, the iteration callback's wall-time stop, the mapping of
// Ipopt's return status to a SolveStatus, the transcription as Ipopt's TNLP and the steps of a
// solve that both kinds report alike.

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "IpIpoptApplication.hpp"
#include "IpTNLP.hpp"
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

/// Held around every call into Ipopt: Ipopt 3.11's MUMPS (Debian's libmumps-seq) keeps global
/// state and is not thread-safe, so the solves of a multi-threaded batch take turns.
std::mutex& ipopt_mutex();

/// What a TNLP's intermediate_callback does: keep the iteration count, report it to
/// BvpProblem::on_iteration, and stop past the deadline (Ipopt 3.11 limits CPU time only; this
/// stops it, as User_Requested_Stop, on wall time too).
class IterationMonitor {
 public:
  IterationMonitor(const BvpProblem& problem, SteadyClock::time_point deadline)
      : problem_(problem), deadline_(deadline) {}
  /// False when the solve must stop.
  bool after_iteration(int iteration, double constraint_violation);
  int iterations() const { return iterations_; }
  bool timed_out() const { return timed_out_; }

 private:
  const BvpProblem& problem_;
  SteadyClock::time_point deadline_;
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

/// A direct transcription as Ipopt's TNLP. Transcription (CollocationTranscription,
/// NoSlipTranscription) lays node k's q_k out at node_offset(k) and provides the sizes,
/// initial_guess(), evaluate(), defects() and the sparse Jacobian and Hessian; its
/// kHasObjective says which Lagrangian it has:
///  - false: the objective is zero, and hessian(x, λ, values) (of λᵀd alone) evaluates at its
///    own x;
///  - true: objective(), gradient() and hessian(σ, λ, values) read the last evaluate().
/// q_0 = q_start and q_{N−1} = q_goal are fixed by equal bounds, the joint limits
/// (problem.lower, upper) bound the q of every other node, and every defect must be 0.
template <class Transcription>
class TranscriptionTnlp final : public Ipopt::TNLP {
 public:
  using Index = Ipopt::Index;
  using Number = Ipopt::Number;

  /// The transcription is made of `args`; Ipopt's iterations stop past `deadline`.
  template <class... Args>
  TranscriptionTnlp(const BvpProblem& problem, SteadyClock::time_point deadline, Args&&... args)
      : problem_(problem),
        monitor_(problem, deadline),
        nlp_(std::forward<Args>(args)...),
        g_(static_cast<size_t>(nlp_.constraints())),
        solution_(static_cast<size_t>(nlp_.variables())) {}

  Transcription& nlp() { return nlp_; }
  const std::vector<double>& solution() const { return solution_; }
  bool have_solution() const { return have_solution_; }
  int iterations() const { return monitor_.iterations(); }
  bool timed_out() const { return monitor_.timed_out(); }
  double objective = 0.0;  ///< Ipopt's at the solution
  long objective_evaluations = 0, gradient_evaluations = 0, constraint_evaluations = 0,
       jacobian_evaluations = 0, hessian_evaluations = 0;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = nlp_.variables();
    m = nlp_.constraints();
    nnz_jac_g = nlp_.jacobian_nonzeros();
    nnz_h_lag = nlp_.hessian_nonzeros();
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    constexpr double kInf = 2e19;  // beyond Ipopt's nlp_{lower,upper}_bound_inf: no bound
    const int dof = nlp_.dof(), last = nlp_.nodes() - 1;
    std::fill(x_l, x_l + n, -kInf);
    std::fill(x_u, x_u + n, kInf);
    const bool limited = problem_.lower.size() == dof;
    for (int k = 1; k < last && limited; ++k) {
      for (int i = 0; i < dof; ++i) {
        x_l[nlp_.node_offset(k) + i] = problem_.lower[i];
        x_u[nlp_.node_offset(k) + i] = problem_.upper[i];
      }
    }
    for (int i = 0; i < dof; ++i) {
      x_l[i] = x_u[i] = problem_.q_start[i];
      x_l[nlp_.node_offset(last) + i] = x_u[nlp_.node_offset(last) + i] = problem_.q_goal[i];
    }
    std::fill(g_l, g_l + m, 0.0);
    std::fill(g_u, g_u + m, 0.0);
    return true;
  }

  bool get_starting_point(Index /*n*/, bool init_x, Number* x, bool init_z, Number* /*z_L*/,
                          Number* /*z_U*/, Index /*m*/, bool init_lambda,
                          Number* /*lambda*/) override {
    if (!init_x || init_z || init_lambda) return false;
    nlp_.initial_guess(problem_.q_start, problem_.q_goal, problem_.initial_guess, x);
    return true;
  }

  bool eval_f(Index /*n*/, const Number* x, bool new_x, Number& obj_value) override {
    if constexpr (Transcription::kHasObjective) {
      ++objective_evaluations;
      if (!update(x, new_x)) return false;
      obj_value = nlp_.objective();
    } else {
      obj_value = 0.0;
    }
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool new_x, Number* grad_f) override {
    if constexpr (Transcription::kHasObjective) {
      ++gradient_evaluations;
      if (!update(x, new_x)) return false;
      nlp_.gradient(grad_f);
    } else {
      std::fill(grad_f, grad_f + n, 0.0);
    }
    return true;
  }

  bool eval_g(Index /*n*/, const Number* x, bool new_x, Index /*m*/, Number* g) override {
    ++constraint_evaluations;
    if (!update(x, new_x)) return false;
    nlp_.defects(g);
    return true;
  }

  bool eval_jac_g(Index /*n*/, const Number* x, bool new_x, Index /*m*/, Index /*nele_jac*/,
                  Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      nlp_.jacobian_structure(iRow, jCol);
      return true;
    }
    ++jacobian_evaluations;
    if (!update(x, new_x)) return false;
    nlp_.jacobian(values);
    return true;
  }

  bool eval_h(Index /*n*/, const Number* x, bool new_x, Number obj_factor, Index /*m*/,
              const Number* lambda, bool /*new_lambda*/, Index /*nele_hess*/, Index* iRow,
              Index* jCol, Number* values) override {
    if (values == nullptr) {
      nlp_.hessian_structure(iRow, jCol);
      return true;
    }
    ++hessian_evaluations;
    if constexpr (Transcription::kHasObjective) {
      if (!update(x, new_x)) return false;
      return nlp_.hessian(obj_factor, lambda, values);
    } else {
      if (new_x) evaluated_ = false;
      return nlp_.hessian(x, lambda, values);
    }
  }

  void finalize_solution(Ipopt::SolverReturn /*status*/, Index n, const Number* x,
                         const Number* /*z_L*/, const Number* /*z_U*/, Index /*m*/,
                         const Number* /*g*/, const Number* /*lambda*/, Number obj_value,
                         const Ipopt::IpoptData* /*ip_data*/,
                         Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    std::copy(x, x + n, solution_.begin());
    objective = obj_value;
    have_solution_ = true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode /*mode*/, Index iter, Number /*obj_value*/,
                             Number inf_pr, Number /*inf_du*/, Number /*mu*/, Number /*d_norm*/,
                             Number /*regularization_size*/, Number /*alpha_du*/,
                             Number /*alpha_pr*/, Index /*ls_trials*/,
                             const Ipopt::IpoptData* /*ip_data*/,
                             Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    return monitor_.after_iteration(iter, inf_pr);
  }

  /// max |d| at the solution, by a fresh evaluation (which the sampling then reads); infinity
  /// when it fails.
  double max_defect() {
    evaluated_ = false;
    if (!have_solution_ || !nlp_.evaluate(solution_.data())) {
      return std::numeric_limits<double>::infinity();
    }
    nlp_.defects(g_.data());
    double worst = 0.0;
    for (double d : g_) worst = std::max(worst, std::abs(d));
    return worst;
  }

 private:
  /// Ipopt evaluates f, g and their derivatives at the same x: one pass of the metric serves
  /// them all.
  bool update(const Number* x, bool new_x) {
    if (new_x || !evaluated_) {
      evaluated_ = false;
      evaluation_ok_ = nlp_.evaluate(x);
      evaluated_ = true;
    }
    return evaluation_ok_;
  }

  const BvpProblem& problem_;
  IterationMonitor monitor_;
  Transcription nlp_;
  std::vector<double> g_, solution_;
  bool evaluated_ = false, evaluation_ok_ = false, have_solution_ = false;
};

/// One Ipopt solve of a transcription and the parts of its BvpResult that both kinds of
/// collocation report alike. A solve reads: construct (Ipopt runs), report_status(), the kind's
/// own checks on nlp() (report_failed_evaluations(), the speed drift, the initial velocity),
/// finish().
template <class Transcription>
class IpoptSolve {
 public:
  /// Solves the transcription made of `args` with Ipopt on `app`, stopping past
  /// options.max_time_s from the solve's start (`clock`'s), and evaluates it afresh at the
  /// solution (max_defect()): nlp() then holds the solution's values.
  template <class... Args>
  IpoptSolve(Ipopt::IpoptApplication& app, const BvpProblem& problem,
             const CollocationOptions& options, const Stopwatch& clock, Args&&... args)
      : problem_(problem),
        options_(options),
        clock_(clock),
        tnlp_(new TranscriptionTnlp<Transcription>(
            problem, solve_deadline(problem, clock, options.max_time_s),
            std::forward<Args>(args)...)) {
    {
      const std::lock_guard<std::mutex> lock(ipopt_mutex());
      ipopt_status_ = app.OptimizeTNLP(tnlp_);
    }
    max_defect_ = tnlp_->max_defect();
  }

  Transcription& nlp() { return tnlp_->nlp(); }
  const TranscriptionTnlp<Transcription>& tnlp() const { return *tnlp_; }
  double max_defect() const { return max_defect_; }

  /// result.iterations, and result.status by solve_status() (with `limits_hint` when the
  /// problem has joint limits); `msg` starts "Ipopt: <status> after <k> iterations, max defect
  /// <d>" and says what the status needs explained.
  void report_status(const char* limits_hint, BvpResult& result, std::ostream& msg) const {
    result.iterations = tnlp_->iterations();
    msg << "Ipopt: " << status_name(ipopt_status_) << " after " << result.iterations << " iteration"
        << (result.iterations == 1 ? "" : "s") << ", max defect " << max_defect_;
    const bool limited = problem_.lower.size() == problem_.metric->dimension();
    result.status = solve_status(ipopt_status_, tnlp_->timed_out(), max_defect_, options_,
                                 limited ? limits_hint : nullptr, msg);
  }

  /// The rest of result: `message`, boundary_error (infinity without a solution),
  /// rhs_evaluations, statistics.collocation (`statistics` with the sizes, max_defect, Ipopt's
  /// status, iterations and counters filled in: the kind sets objective, speed_drift and its
  /// own fields), solve_time_s and, at the problem's t_samples, the trajectory
  /// `sample(nlp, x, t, trajectory)` of the solution x (when its defects could be evaluated).
  template <class Sample>
  void finish(CollocationStatistics statistics, std::string message, const Sample& sample,
              BvpResult& result) {
    const Transcription& nlp = tnlp_->nlp();
    const std::vector<double>& x = tnlp_->solution();
    result.message = std::move(message);
    if (tnlp_->have_solution()) {
      const int n = nlp.dof();
      const Eigen::Map<const Eigen::VectorXd> q_last(x.data() + nlp.node_offset(nlp.nodes() - 1),
                                                     n);
      result.boundary_error = (q_last - problem_.q_goal).cwiseAbs().maxCoeff();
    } else {
      result.boundary_error = std::numeric_limits<double>::infinity();
    }
    result.rhs_evaluations = nlp.metric_evaluations();
    statistics.nodes = nlp.nodes();
    statistics.variables = nlp.variables();
    statistics.constraints = nlp.constraints();
    statistics.jacobian_nonzeros = nlp.jacobian_nonzeros();
    statistics.hessian_nonzeros = nlp.hessian_nonzeros();
    statistics.max_defect = max_defect_;
    statistics.ipopt_iterations = result.iterations;
    statistics.ipopt_status = static_cast<int>(ipopt_status_);
    statistics.constraint_evaluations = tnlp_->constraint_evaluations;
    statistics.jacobian_evaluations = tnlp_->jacobian_evaluations;
    statistics.hessian_evaluations = tnlp_->hessian_evaluations;
    result.statistics.collocation = statistics;
    result.solve_time_s = clock_.elapsed_s();

    if (!problem_.t_samples.empty()) {
      if (std::isfinite(max_defect_)) {
        sample(nlp, x, problem_.t_samples, result.trajectory);
      } else {
        result.message += "; the trajectory could not be sampled (no finite nodal solution)";
      }
    }
  }

 private:
  const BvpProblem& problem_;
  const CollocationOptions& options_;
  Stopwatch clock_;  // the solve's start
  Ipopt::SmartPtr<TranscriptionTnlp<Transcription>> tnlp_;
  Ipopt::ApplicationReturnStatus ipopt_status_ = Ipopt::Internal_Error;
  double max_defect_ = std::numeric_limits<double>::infinity();
};

/// When a solve neither converged nor had invalid input and `failures` evaluations failed (the
/// last at `q`): result.status becomes `status` and `msg` says "<what> at q = (…)".
void report_failed_evaluations(long failures, const Eigen::VectorXd& q, SolveStatus status,
                               const char* what, BvpResult& result, std::ostream& msg);

}  // namespace geo::collocation_support
