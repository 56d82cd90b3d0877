#include "solvers/collocation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "IpIpoptApplication.hpp"
#include "core/finite_difference.h"
#include "core/hermite.h"
#include "solvers/collocation_support.h"
#include "solvers/no_slip_collocation.h"

namespace geo {

// ---------------------------------------------------------------------------------------------
// The transcription

CollocationTranscription::CollocationTranscription(const Metric& metric, int nodes,
                                                   CollocationScheme scheme)
    : metric_(metric),
      n_(metric.dimension()),
      nodes_(nodes),
      scheme_(scheme),
      h_(1.0 / (nodes - 1)),
      dq_(Eigen::MatrixXd::Zero(n_, 2 * n_)),
      dv_(Eigen::MatrixXd::Zero(n_, 2 * n_)),
      da_(n_, 2 * n_),
      f_nodes_(2 * n_, nodes_),
      F_nodes_(2 * n_, 2 * n_ * nodes_),
      a_nodes_(n_, nodes_),
      f_mid_(2 * n_, nodes_ - 1),
      F_mid_(2 * n_, 2 * n_ * (nodes_ - 1)),
      x_(2 * n_, nodes_),
      z_(static_cast<size_t>(4 * n_)),
      hess_block_(4 * n_, 4 * n_),
      data_(metric.make_data()),
      a_(n_),
      xm_(2 * n_),
      Bk_(2 * n_, 2 * n_),
      Bk1_(2 * n_, 2 * n_),
      interval_(2 * n_),
      singular_q_(n_) {
  dq_.leftCols(n_).setIdentity();
  dv_.rightCols(n_).setIdentity();
}

CollocationTranscription::Interval::Interval(int s)
    : fk(s),
      fk1(s),
      fm(Eigen::VectorXd::Zero(s)),
      xm(s),
      g_plus(2 * s),
      g_minus(2 * s),
      Fk(s, s),
      Fk1(s, s),
      Fm(Eigen::MatrixXd::Zero(s, s)),
      Bk(s, s),
      Bk1(s, s) {}

void CollocationTranscription::initial_guess(VecIn q_start, VecIn q_goal, const Trajectory* guess,
                                             double* x) const {
  const int s = 2 * n_;
  const Eigen::VectorXd dq = q_goal - q_start;
  for (int k = 0; k < nodes_; ++k) {
    Eigen::Map<Eigen::VectorXd> xk(x + s * k, s);
    if (guess != nullptr) {
      guess_at(*guess, k * h_, xk.head(n_), xk.tail(n_));
    } else {
      xk.head(n_) = q_start + (k * h_) * dq;
      xk.tail(n_) = dq;
    }
  }
  Eigen::Map<Eigen::VectorXd>(x, n_) = q_start;
  // Exactly q_goal, not its rounded line value.
  Eigen::Map<Eigen::VectorXd>(x + node_offset(nodes_ - 1), n_) = q_goal;
}

int CollocationTranscription::hessian_nonzeros() const {
  const int s = 2 * n_;
  return nodes_ * s * (s + 1) / 2 + (nodes_ - 1) * s * s;
}

int CollocationTranscription::hessian_diagonal_offset(int k) const {
  const int s = 2 * n_;
  return k * (s * (s + 1) / 2 + s * s);
}

bool CollocationTranscription::jet(const double* x, VecOut f, MatOut F) {
  const int n = n_;
  const Eigen::Map<const Eigen::VectorXd> q(x, n), v(x + n, n);
  ++metric_evaluations_;
  if (!metric_.acceleration_tangent(q, v, dq_, dv_, a_, da_, *data_) || !a_.allFinite() ||
      !da_.allFinite()) {
    ++singular_evaluations_;
    singular_q_ = q;
    return false;
  }
  f.head(n) = v;
  f.tail(n) = a_;
  F.setZero();
  F.topRightCorner(n, n).setIdentity();
  F.bottomRows(n) = da_;
  return true;
}

void CollocationTranscription::midpoint(const double* xk, VecIn fk, const double* xk1, VecIn fk1,
                                        VecOut xm) const {
  const Eigen::Map<const Eigen::VectorXd> a(xk, 2 * n_), b(xk1, 2 * n_);
  xm = 0.5 * (a + b) + (h_ / 8.0) * (fk - fk1);
}

void CollocationTranscription::blocks(MatIn Fk, MatIn Fm, MatIn Fk1, MatOut Bk, MatOut Bk1) const {
  const int s = 2 * n_;
  const double h = h_;
  const auto I = Eigen::MatrixXd::Identity(s, s);  // an expression: nothing is allocated
  if (scheme_ == CollocationScheme::kTrapezoidal) {
    Bk = -I - (h / 2.0) * Fk;
    Bk1 = I - (h / 2.0) * Fk1;
    return;
  }
  Bk.noalias() = (-h * h / 12.0) * (Fm * Fk);
  Bk -= I + (h / 6.0) * Fk + (h / 3.0) * Fm;
  Bk1.noalias() = (h * h / 12.0) * (Fm * Fk1);
  Bk1 += I - (h / 6.0) * Fk1 - (h / 3.0) * Fm;
}

bool CollocationTranscription::evaluate(const double* x) {
  const int s = 2 * n_;
  x_ = Eigen::Map<const Eigen::MatrixXd>(x, s, nodes_);
  for (int k = 0; k < nodes_; ++k) {
    if (!jet(x + s * k, f_nodes_.col(k), F_nodes_.middleCols(s * k, s))) return false;
    a_nodes_.col(k) = f_nodes_.col(k).tail(n_);
  }
  if (scheme_ == CollocationScheme::kHermiteSimpson) {
    for (int k = 0; k + 1 < nodes_; ++k) {
      midpoint(x + s * k, f_nodes_.col(k), x + s * (k + 1), f_nodes_.col(k + 1), xm_);
      if (!jet(xm_.data(), f_mid_.col(k), F_mid_.middleCols(s * k, s))) return false;
    }
  }
  return true;
}

void CollocationTranscription::defects(double* g) const {
  const int s = 2 * n_;
  Eigen::Map<Eigen::MatrixXd> d(g, s, nodes_ - 1);
  for (int k = 0; k + 1 < nodes_; ++k) {
    if (scheme_ == CollocationScheme::kTrapezoidal) {
      d.col(k) = x_.col(k + 1) - x_.col(k) - (h_ / 2.0) * (f_nodes_.col(k) + f_nodes_.col(k + 1));
    } else {
      d.col(k) = x_.col(k + 1) - x_.col(k) -
                 (h_ / 6.0) * (f_nodes_.col(k) + 4.0 * f_mid_.col(k) + f_nodes_.col(k + 1));
    }
  }
}

void CollocationTranscription::jacobian(double* values) const {
  const int s = 2 * n_;
  for (int k = 0; k + 1 < nodes_; ++k) {
    const auto Fk = F_nodes_.middleCols(s * k, s), Fk1 = F_nodes_.middleCols(s * (k + 1), s);
    // Fm is not read by the trapezoidal scheme.
    const auto Fm = F_mid_.middleCols(scheme_ == CollocationScheme::kHermiteSimpson ? s * k : 0, s);
    blocks(Fk, Fm, Fk1, Bk_, Bk1_);
    // One 2n × 4n row-major block [Bk Bk1] per interval.
    double* out = values + static_cast<ptrdiff_t>(k) * s * 2 * s;
    for (int i = 0; i < s; ++i) {
      for (int j = 0; j < s; ++j) out[i * 2 * s + j] = Bk_(i, j);
      for (int j = 0; j < s; ++j) out[i * 2 * s + s + j] = Bk1_(i, j);
    }
  }
}

void CollocationTranscription::jacobian_structure(int* rows, int* cols) const {
  const int s = 2 * n_;
  int e = 0;
  for (int k = 0; k + 1 < nodes_; ++k) {
    for (int i = 0; i < s; ++i) {
      for (int j = 0; j < 2 * s; ++j, ++e) {
        rows[e] = s * k + i;
        cols[e] = s * k + j;
      }
    }
  }
}

bool CollocationTranscription::interval_gradient(const double* z, const double* lambda,
                                                 VecOut gradient) {
  const int s = 2 * n_;
  Interval& w = interval_;
  if (!jet(z, w.fk, w.Fk) || !jet(z + s, w.fk1, w.Fk1)) return false;
  if (scheme_ == CollocationScheme::kHermiteSimpson) {
    midpoint(z, w.fk, z + s, w.fk1, w.xm);
    if (!jet(w.xm.data(), w.fm, w.Fm)) return false;
  }
  blocks(w.Fk, w.Fm, w.Fk1, w.Bk, w.Bk1);
  const Eigen::Map<const Eigen::VectorXd> l(lambda, s);
  gradient.head(s).noalias() = w.Bk.transpose() * l;
  gradient.tail(s).noalias() = w.Bk1.transpose() * l;
  return true;
}

bool CollocationTranscription::hessian(const double* x, const double* lambda, double* values) {
  const int s = 2 * n_;
  std::fill(values, values + hessian_nonzeros(), 0.0);
  Eigen::VectorXd& g_plus = interval_.g_plus;
  Eigen::VectorXd& g_minus = interval_.g_minus;
  for (int k = 0; k + 1 < nodes_; ++k) {
    const double* l = lambda + s * k;
    if (std::all_of(l, l + s, [](double v) { return v == 0.0; })) continue;
    std::copy(x + s * k, x + s * (k + 2), z_.begin());
    for (int j = 0; j < 2 * s; ++j) {
      const double zj = z_[static_cast<size_t>(j)];
      const double step = central_difference_step(zj);
      z_[static_cast<size_t>(j)] = zj + step;
      if (!interval_gradient(z_.data(), l, g_plus)) return false;
      z_[static_cast<size_t>(j)] = zj - step;
      if (!interval_gradient(z_.data(), l, g_minus)) return false;
      z_[static_cast<size_t>(j)] = zj;
      hess_block_.col(j) = (g_plus - g_minus) / (2.0 * step);
    }
    // Lower triangle of the symmetrised 4n × 4n block, added to the node blocks
    // (k, k), (k + 1, k) and (k + 1, k + 1).
    for (int i = 0; i < 2 * s; ++i) {
      for (int j = 0; j <= i; ++j) {
        const double hij = 0.5 * (hess_block_(i, j) + hess_block_(j, i));
        const int row_node = k + i / s, col_node = k + j / s;
        const int r = i % s, c = j % s;
        int index;
        if (row_node == col_node) {
          index = hessian_diagonal_offset(row_node) + r * (r + 1) / 2 + c;
        } else {
          index = hessian_diagonal_offset(col_node) + s * (s + 1) / 2 + r * s + c;
        }
        values[index] += hij;
      }
    }
  }
  return true;
}

void CollocationTranscription::hessian_structure(int* rows, int* cols) const {
  const int s = 2 * n_;
  int e = 0;
  for (int k = 0; k < nodes_; ++k) {
    for (int r = 0; r < s; ++r) {
      for (int c = 0; c <= r; ++c, ++e) {
        rows[e] = s * k + r;
        cols[e] = s * k + c;
      }
    }
    if (k + 1 == nodes_) break;
    for (int r = 0; r < s; ++r) {
      for (int c = 0; c < s; ++c, ++e) {
        rows[e] = s * (k + 1) + r;
        cols[e] = s * k + c;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Options

std::optional<OptionError> CollocationOptions::Check() const {
  if (nodes < 3) return option_error("nodes", "expected an integer >= 3, got ", nodes);
  if (!(tol > 0.0)) return option_error("tol", "expected a positive number, got ", tol);
  if (max_iterations < 0)
    return option_error("max_iterations", "expected a non-negative integer, got ", max_iterations);
  if (linear_solver != "mumps")
    return option_error("linear_solver",
                        "expected \"mumps\" (the only linear solver of this Ipopt build), got \"",
                        linear_solver, "\"");
  if (print_level < 0 || print_level > 12)
    return option_error("print_level", "expected an integer in [0, 12], got ", print_level);
  if (!(max_time_s > 0.0))
    return option_error("max_time_s", "expected a positive number, got ", max_time_s);
  if (!(speed_tol > 0.0))
    return option_error("speed_tol", "expected a positive number, got ", speed_tol);
  if (!(path_tol > 0.0))
    return option_error("path_tol", "expected a positive number, got ", path_tol);
  if (max_nodes < nodes)
    return option_error("max_nodes", "expected at least nodes (", nodes, "), got ", max_nodes);
  return std::nullopt;
}

bool CollocationOptions::IsValid(std::string* error) const { return is_valid(Check(), error); }

// ---------------------------------------------------------------------------------------------
// The solver

namespace {

/// The scheme's own interpolant of the nodal solution at `t` (see Collocation).
void sample(const CollocationTranscription& nlp, const std::vector<double>& x,
            const std::vector<double>& t, Trajectory& out) {
  const int n = nlp.dof(), s = 2 * n, last = nlp.nodes() - 1;
  const double h = nlp.step();
  const Eigen::Map<const Eigen::MatrixXd> X(x.data(), s, nlp.nodes());
  const Eigen::MatrixXd& A = nlp.node_accelerations();
  const size_t m = t.size();
  out.t = t;
  for (Eigen::MatrixXd* M : {&out.q, &out.qd, &out.qdd, &out.qddd}) M->resize(m, n);
  for (size_t i = 0; i < m; ++i) {
    const int k = std::clamp(static_cast<int>(std::floor(t[i] / h)), 0, last - 1);
    const double tau = t[i] - k * h;
    const auto q0 = X.col(k).head(n), v0 = X.col(k).tail(n);
    const auto q1 = X.col(k + 1).head(n), v1 = X.col(k + 1).tail(n);
    const auto a0 = A.col(k), a1 = A.col(k + 1);
    const auto row = static_cast<Eigen::Index>(i);
    if (nlp.scheme() == CollocationScheme::kHermiteSimpson) {
      const CubicHermite b(tau / h, h);
      out.q.row(row) = (b.p[0] * q0 + b.p[1] * v0 + b.p[2] * q1 + b.p[3] * v1).transpose();
      out.qd.row(row) = (b.p[0] * v0 + b.p[1] * a0 + b.p[2] * v1 + b.p[3] * a1).transpose();
      out.qdd.row(row) = (b.dp[0] * v0 + b.dp[1] * a0 + b.dp[2] * v1 + b.dp[3] * a1).transpose();
      out.qddd.row(row) =
          (b.ddp[0] * v0 + b.ddp[1] * a0 + b.ddp[2] * v1 + b.ddp[3] * a1).transpose();
    } else {
      // ẋ interpolated linearly between f_k and f_{k+1}, x its integral (quadratic).
      const double w = tau * tau / (2.0 * h);
      out.q.row(row) = (q0 + tau * v0 + w * (v1 - v0)).transpose();
      out.qd.row(row) = (v0 + tau * a0 + w * (a1 - a0)).transpose();
      out.qdd.row(row) = (a0 + (tau / h) * (a1 - a0)).transpose();
      out.qddd.row(row) = ((a1 - a0) / h).transpose();
    }
  }
}

/// The speed q̇ᵀGq̇ at the nodes of the solution x: its largest change relative to the start's.
double nodal_speed_drift(const Metric& metric, const CollocationTranscription& nlp,
                         const std::vector<double>& x) {
  const int n = nlp.dof();
  double s0 = 0.0, drift = 0.0;
  for (int k = 0; k < nlp.nodes(); ++k) {
    const double* xk = x.data() + nlp.node_offset(k);
    const double speed = metric.speed(Eigen::Map<const Eigen::VectorXd>(xk, n),
                                      Eigen::Map<const Eigen::VectorXd>(xk + n, n));
    if (k == 0) s0 = speed;
    drift = std::max(drift, relative_speed_change(speed, s0));
  }
  return drift;
}

}  // namespace

struct Collocation::IpoptState {
  // The Riemannian and the no-slip transcriptions' (solve_no_slip sets options of its own).
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app, no_slip_app;
};

Collocation::Collocation(const CollocationOptions& options) : options_(options) {}
Collocation::~Collocation() = default;

std::unique_ptr<BvpSolver> Collocation::from_params(Params& params, int /*dof*/,
                                                    std::unique_ptr<Integrator> /*integrator*/) {
  CollocationOptions o;
  // 10⁵ nodes of the paper's arm took about 1.3 GB and 12 s in Ipopt and MUMPS; the error
  // estimate solves a grid of 2N − 1 nodes too.
  o.nodes = params.integer("nodes", o.nodes, 3, CollocationOptions::kMaxNodes / 2);
  o.scheme = params.choice("scheme", {"hermite_simpson", "trapezoidal"}, "hermite_simpson") ==
                     "hermite_simpson"
                 ? CollocationScheme::kHermiteSimpson
                 : CollocationScheme::kTrapezoidal;
  o.tol = params.bounded("tol", o.tol, kMinTol, kMaxTol);
  o.max_iterations = params.integer("max_iterations", o.max_iterations, 0, 100000);
  o.hessian = params.choice("hessian", {"exact", "limited-memory"}, "exact") == "exact"
                  ? CollocationOptions::Hessian::kExact
                  : CollocationOptions::Hessian::kLimitedMemory;
  o.linear_solver = params.string("linear_solver", o.linear_solver);
  o.print_level = params.integer("print_level", o.print_level, 0, 12);
  o.max_time_s = params.bounded("max_time_s", o.max_time_s, kMinTimeS, kMaxTimeS);
  o.speed_tol = params.bounded("speed_tol", o.speed_tol, kMinTol, 1.0);
  o.error_estimate = params.boolean("error_estimate", o.error_estimate);
  o.path_tol = params.bounded("path_tol", o.path_tol, kMinTol, 1.0);
  o.mesh_refinement = params.boolean("mesh_refinement", o.mesh_refinement);
  o.max_nodes = params.integer("max_nodes", std::max(o.max_nodes, 2 * o.nodes - 1), o.nodes,
                               CollocationOptions::kMaxNodes);
  throw_if(o.Check(), params);
  return std::make_unique<Collocation>(o);
}

struct Collocation::Grid {
  BvpProblem problem;  // the problem, with the grid's first guess
  Trajectory guess;
  std::unique_ptr<collocation_support::IpoptSolve<CollocationTranscription>> ipopt;
  BvpResult result;
};

BvpResult Collocation::solve(const BvpProblem& problem) {
  const Stopwatch clock;
  BvpResult result;
  std::string error;
  if (!problem.IsValid(&error) || !options_.IsValid(&error)) {
    result.status = SolveStatus::kInvalidInput;
    result.message = error;
    return result;
  }
  if (!ipopt_) ipopt_ = std::make_unique<IpoptState>();
  Ipopt::SmartPtr<Ipopt::IpoptApplication>& made =
      problem.no_slip != nullptr ? ipopt_->no_slip_app : ipopt_->app;
  if (Ipopt::IsNull(made)) {
    made = collocation_support::make_application(options_, &error);
    if (Ipopt::IsNull(made)) {
      result.status = SolveStatus::kInvalidInput;
      result.message = error;
      return result;
    }
  }
  Ipopt::IpoptApplication& app = *made;
  if (problem.no_slip != nullptr) return solve_no_slip(problem, options_, app, clock);

  std::unique_ptr<Grid> grid =
      solve_grid(app, problem, options_.nodes, problem.initial_guess, clock);
  if (grid->result.status == SolveStatus::kConverged && options_.error_estimate &&
      problem.estimate_error)
    grid = estimate_and_refine(app, problem, std::move(grid), clock);
  result = std::move(grid->result);
  result.solve_time_s = clock.elapsed_s();
  return result;
}

std::unique_ptr<Collocation::Grid> Collocation::solve_grid(Ipopt::IpoptApplication& app,
                                                           const BvpProblem& problem, int nodes,
                                                           const Trajectory* guess,
                                                           const Stopwatch& clock) {
  auto grid = std::make_unique<Grid>();
  grid->problem = problem;
  if (guess != nullptr && guess != problem.initial_guess) {
    grid->guess = *guess;
    grid->problem.initial_guess = &grid->guess;
  }
  const int n = problem.metric->dimension();
  grid->ipopt = std::make_unique<collocation_support::IpoptSolve<CollocationTranscription>>(
      app, grid->problem, options_, clock, *problem.metric, nodes, options_.scheme);
  collocation_support::IpoptSolve<CollocationTranscription>& ipopt = *grid->ipopt;
  BvpResult& result = grid->result;
  std::ostringstream msg;
  ipopt.report_status(
      "; the joint limits bound every node: a limit that cuts the collocated geodesic leaves the "
      "square defect system without a solution inside them",
      result, msg);
  CollocationTranscription& nlp = ipopt.nlp();
  collocation_support::report_failed_evaluations(
      nlp.singular_evaluations(), nlp.singular_q(), SolveStatus::kSingularMetric,
      "; the metric was singular (or a value not finite)", result, msg);
  const std::vector<double>& x = ipopt.tnlp().solution();
  const bool solved = ipopt.tnlp().have_solution();
  double speed_drift = 0.0;
  if (result.status == SolveStatus::kConverged && solved) {
    speed_drift = nodal_speed_drift(*problem.metric, nlp, x);
    if (!(speed_drift <= options_.speed_tol)) {
      result.status = SolveStatus::kInaccurate;
      msg << ", but the speed q̇ᵀGq̇ varies by " << speed_drift
          << " (relative) over the nodes, above speed_tol " << options_.speed_tol
          << ": the grid does not resolve this geodesic (more nodes; or it straddles the "
             "metric's singular set)";
    }
  }
  if (solved) result.initial_velocity = Eigen::Map<const Eigen::VectorXd>(x.data() + n, n);
  ipopt.finish({.objective = ipopt.tnlp().objective,
                .speed_drift = speed_drift,
                .singular_evaluations = nlp.singular_evaluations()},
               msg.str(), sample, result);
  return grid;
}

std::unique_ptr<Collocation::Grid> Collocation::estimate_and_refine(Ipopt::IpoptApplication& app,
                                                                    const BvpProblem& problem,
                                                                    std::unique_ptr<Grid> grid,
                                                                    const Stopwatch& clock) {
  const int n = problem.metric->dimension();
  const double two_p = options_.scheme == CollocationScheme::kHermiteSimpson ? 16.0 : 4.0;
  int refinements = 0;
  long iterations = grid->result.iterations, evaluations = grid->result.rhs_evaluations;
  std::ostringstream note;
  double estimate = -1.0;
  for (;;) {
    const int nodes = grid->ipopt->nlp().nodes(), finer = 2 * nodes - 1;
    if (finer > options_.max_nodes) {
      grid->result.status = SolveStatus::kInaccurate;
      note << (estimate < 0.0 ? "; its error cannot be estimated" : "; mesh refinement stopped")
           << ": the next grid, " << finer << " nodes, would exceed max_nodes "
           << options_.max_nodes;
      break;
    }
    // The finer grid starts from this one's interpolant at its nodes (guess_at() is exact there).
    std::vector<double> fine_times(static_cast<size_t>(finer));
    for (int k = 0; k < finer; ++k)
      fine_times[static_cast<size_t>(k)] = static_cast<double>(k) / (finer - 1);
    Trajectory guess;
    sample(grid->ipopt->nlp(), grid->ipopt->tnlp().solution(), fine_times, guess);
    std::unique_ptr<Grid> fine = solve_grid(app, problem, finer, &guess, clock);
    iterations += fine->result.iterations;
    evaluations += fine->result.rhs_evaluations;
    if (fine->result.status != SolveStatus::kConverged) {
      grid->result.status = fine->result.status == SolveStatus::kTimeLimit
                                ? SolveStatus::kTimeLimit
                                : SolveStatus::kInaccurate;
      note << "; its error could not be estimated: the grid of " << finer << " nodes ended "
           << ToString(fine->result.status) << " (" << fine->result.message << ")";
      break;
    }
    // q of this grid's interpolant against the finer grid's nodes: at the shared nodes (node k
    // of this grid is node 2k of the finer one) and at this grid's interval midpoints, where
    // the interpolant's own error shows (it is what the samples report).
    const std::vector<double>& y = fine->ipopt->tnlp().solution();
    double difference = 0.0;
    for (int k = 0; k < finer; ++k) {
      const Eigen::Map<const Eigen::VectorXd> q_fine(y.data() + fine->ipopt->nlp().node_offset(k),
                                                     n);
      difference =
          std::max(difference, (guess.q.row(k).transpose() - q_fine).cwiseAbs().maxCoeff());
    }
    estimate = difference * two_p / (two_p - 1.0);
    if (estimate <= options_.path_tol) {
      note << "; error estimate " << estimate << " (against " << finer << " nodes)";
      break;
    }
    if (!options_.mesh_refinement) {
      grid->result.status = SolveStatus::kInaccurate;
      note << ", but its error estimate " << estimate << " (against " << finer
           << " nodes) is above path_tol " << options_.path_tol
           << ": more nodes (or mesh_refinement)";
      break;
    }
    // The finer grid is the better answer; its own estimate from the same pair, eq T20.
    grid = std::move(fine);
    ++refinements;
    estimate = difference / (two_p - 1.0);
    if (estimate <= options_.path_tol) {
      note << "; error estimate " << estimate << " (against " << nodes << " nodes)";
      break;
    }
  }
  BvpResult& result = grid->result;
  if (estimate >= 0.0) result.statistics.error_estimate = estimate;
  result.statistics.collocation->refinements = refinements;
  if (refinements > 0)
    note << "; mesh refined " << refinements << " time" << (refinements == 1 ? "" : "s") << " from "
         << options_.nodes << " to " << grid->ipopt->nlp().nodes() << " nodes";
  result.message += note.str();
  result.iterations = static_cast<int>(iterations);
  result.rhs_evaluations = evaluations;
  return grid;
}

}  // namespace geo
