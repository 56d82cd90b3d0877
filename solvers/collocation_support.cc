#include "solvers/collocation_support.h"

namespace geo::collocation_support {

const char* status_name(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "unknown Ipopt status";
}

std::mutex& ipopt_mutex() {
  static std::mutex mutex;
  return mutex;
}

Ipopt::SmartPtr<Ipopt::IpoptApplication> make_application(const CollocationOptions& options,
                                                          std::string* error) {
  const std::lock_guard<std::mutex> lock(ipopt_mutex());
  // No console journal: Ipopt never writes to stdout. Above print_level 0 its journal goes
  // to stderr.
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
  if (options.print_level > 0) {
    Ipopt::SmartPtr<Ipopt::Journal> journal = app->Jnlst()->AddFileJournal(
        "console", "stderr", static_cast<Ipopt::EJournalLevel>(options.print_level));
    if (Ipopt::IsNull(journal)) {
      *error = "Ipopt: could not open its journal on stderr";
      return nullptr;
    }
  }
  Ipopt::OptionsList& o = *app->Options();
  o.SetStringValue("sb", "yes");
  o.SetIntegerValue("print_level", options.print_level);
  o.SetNumericValue("tol", options.tol);
  o.SetNumericValue("constr_viol_tol", options.tol);
  o.SetIntegerValue("max_iter", options.max_iterations);
  o.SetNumericValue("max_cpu_time", options.max_time_s);
  o.SetStringValue("hessian_approximation", options.hessian == CollocationOptions::Hessian::kExact
                                                ? "exact"
                                                : "limited-memory");
  o.SetStringValue("linear_solver", options.linear_solver);
  // "": no ipopt.opt from the working directory may change a run.
  if (app->Initialize("") != Ipopt::Solve_Succeeded) {
    *error = "Ipopt: initialisation failed";
    return nullptr;
  }
  return app;
}

bool IterationMonitor::after_iteration(int iteration, double constraint_violation) {
  iterations_ = iteration;
  if (problem_.on_iteration) problem_.on_iteration(iteration, constraint_violation);
  timed_out_ = past(deadline_);
  return !timed_out_;
}

SolveStatus solve_status(Ipopt::ApplicationReturnStatus status, bool timed_out, double max_defect,
                         const CollocationOptions& options, const char* infeasible_hint,
                         std::ostream& msg) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Feasible_Point_Found:
      if (max_defect <= options.tol) return SolveStatus::kConverged;
      msg << " (above tol " << options.tol << ")";
      return SolveStatus::kInaccurate;
    case Ipopt::Solved_To_Acceptable_Level:
      return SolveStatus::kInaccurate;
    case Ipopt::Maximum_Iterations_Exceeded:
      return SolveStatus::kMaxIterations;
    case Ipopt::Maximum_CpuTime_Exceeded:
      msg << " (CPU time above max_time_s " << options.max_time_s << " s)";
      return SolveStatus::kTimeLimit;
    case Ipopt::User_Requested_Stop:
      if (!timed_out) return SolveStatus::kStalled;
      msg << " (the time limit: max_time_s " << options.max_time_s
          << " s, or the calling strategy's)";
      return SolveStatus::kTimeLimit;
    case Ipopt::Invalid_Option:
    case Ipopt::Invalid_Problem_Definition:
      return SolveStatus::kInvalidInput;
    case Ipopt::Infeasible_Problem_Detected:
      if (infeasible_hint != nullptr) msg << infeasible_hint;
      return SolveStatus::kInfeasible;
    case Ipopt::Restoration_Failed:
    case Ipopt::Search_Direction_Becomes_Too_Small:
    case Ipopt::Diverging_Iterates:
    case Ipopt::Error_In_Step_Computation:
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      if (infeasible_hint != nullptr) msg << infeasible_hint;
      return SolveStatus::kStalled;
    default:
      return SolveStatus::kIntegrationFailed;
  }
}

void report_failed_evaluations(long failures, const Eigen::VectorXd& q, SolveStatus status,
                               const char* what, BvpResult& result, std::ostream& msg) {
  if (result.status == SolveStatus::kConverged || result.status == SolveStatus::kInvalidInput ||
      failures <= 0) {
    return;
  }
  result.status = status;
  msg << what << " at q = (" << q.transpose() << ")";
}

}  // namespace geo::collocation_support
