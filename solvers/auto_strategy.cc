#include "solvers/auto_strategy.h"

#include <sstream>

#include "solvers/collocation.h"
#include "solvers/continuation.h"
#include "solvers/shooting.h"

namespace geo {

namespace {

/// An integrator owned elsewhere (the auto strategy's), lent to one attempt.
class BorrowedIntegrator final : public Integrator {
 public:
  explicit BorrowedIntegrator(Integrator& inner) : inner_(inner) {}
  std::string_view name() const override { return inner_.name(); }
  IntegrationResult integrate(OdeSystem& ode, std::span<const double> t_out, VecOut y,
                              OdeObserver* observer) override {
    return inner_.integrate(ode, t_out, y, observer);
  }
  bool base_state_ignores_sensitivities() const override {
    return inner_.base_state_ignores_sensitivities();
  }
  std::unique_ptr<Integrator> halved_step() const override { return inner_.halved_step(); }
  int order() const override { return inner_.order(); }

 private:
  Integrator& inner_;
};

}  // namespace

AutoStrategy::AutoStrategy(std::vector<Attempt> attempts, std::unique_ptr<Integrator> integrator,
                           double max_time_s)
    : attempts_(std::move(attempts)), integrator_(std::move(integrator)), max_time_s_(max_time_s) {}

AutoStrategy::~AutoStrategy() = default;

std::unique_ptr<BvpSolver> AutoStrategy::from_params(Params& params, int /*dof*/,
                                                     std::unique_ptr<Integrator> integrator) {
  const double tol = params.bounded("tol", 1e-10, kMinTol, kMaxTol);
  const double max_time_s = params.bounded("max_time_s", 60.0, kMinTimeS, kMaxTimeS);
  Integrator& shared = *integrator;
  const auto lent = [&shared] { return std::make_unique<BorrowedIntegrator>(shared); };
  std::vector<Attempt> attempts;
  ShootingOptions single;
  single.tol = tol;
  attempts.push_back({"single shooting", std::make_unique<Shooting>(single, lent())});
  ShootingOptions multiple = single;
  multiple.segments = 4;
  attempts.push_back(
      {"multiple shooting (4 segments)", std::make_unique<Shooting>(multiple, lent())});
  CollocationOptions collocation;
  collocation.tol = tol;
  collocation.max_time_s = max_time_s;
  BvpSolver* polish = attempts.back().solver.get();
  attempts.push_back({"collocation (Hermite-Simpson, 50 nodes)",
                      std::make_unique<Collocation>(collocation), polish});
  ContinuationOptions continuation;
  continuation.max_time_s = max_time_s;
  attempts.push_back(
      {"continuation (metric homotopy, 4-segment shooting)",
       std::make_unique<Continuation>(continuation, std::make_unique<Shooting>(multiple, lent()))});
  return std::make_unique<AutoStrategy>(std::move(attempts), std::move(integrator), max_time_s);
}

BvpResult AutoStrategy::solve(const BvpProblem& problem) {
  const Stopwatch clock;
  // Every attempt, and its polish, ends by this.
  BvpProblem timed = problem;
  timed.deadline = solve_deadline(problem, clock, max_time_s_);
  BvpResult result;
  std::ostringstream tried;
  long iterations = 0, evaluations = 0;
  for (size_t k = 0; k < attempts_.size(); ++k) {
    if (k > 0 && past(timed.deadline)) {
      tried << "; stopped before " << attempts_[k].name << ": time limit";
      result.status = SolveStatus::kTimeLimit;
      break;
    }
    // Continuation's metric homotopy needs ∂G/∂q and does not apply under no_slip.
    if (attempts_[k].name.starts_with("continuation") &&
        (problem.no_slip != nullptr || !problem.metric->has_tensor_derivatives()))
      continue;
    // An attempt that is polished needs no error estimate of its own: the polish is checked.
    timed.estimate_error = problem.estimate_error && attempts_[k].polish == nullptr;
    result = attempts_[k].solver->solve(timed);
    iterations += result.iterations;
    evaluations += result.rhs_evaluations;
    tried << (k == 0 ? "" : "; ") << attempts_[k].name << ": " << ToString(result.status);
    if (result.status == SolveStatus::kConverged && attempts_[k].polish != nullptr &&
        !result.trajectory.empty() && problem.no_slip == nullptr) {
      BvpProblem from_here = timed;
      from_here.estimate_error = problem.estimate_error;
      from_here.initial_guess = &result.trajectory;
      BvpResult polished = attempts_[k].polish->solve(from_here);
      iterations += polished.iterations;
      evaluations += polished.rhs_evaluations;
      tried << ", polished by shooting: " << ToString(polished.status);
      if (polished.status == SolveStatus::kConverged) {
        polished.message = "from the collocation's trajectory: " + polished.message;
        result = std::move(polished);
      } else {
        result.status = SolveStatus::kInaccurate;
        result.message += "; its shooting polish ended " + std::string(ToString(polished.status)) +
                          ": " + polished.message;
      }
    }
    if (result.status == SolveStatus::kConverged) {
      result.statistics.auto_attempt = static_cast<int>(k + 1);
      result.message = "auto: " + attempts_[k].name + " (attempt " + std::to_string(k + 1) +
                       "): " + result.message;
      break;
    }
    if (result.status == SolveStatus::kInvalidInput) break;  // no other strategy will do better
  }
  if (result.status != SolveStatus::kConverged)
    result.message = "auto: no strategy converged (" + tried.str() + "); last: " + result.message;
  result.iterations = static_cast<int>(iterations);
  result.rhs_evaluations = evaluations;
  result.solve_time_s = clock.elapsed_s();
  return result;
}

}  // namespace geo
