#include "solvers/no_slip_collocation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "IpIpoptApplication.hpp"
#include "core/finite_difference.h"
#include "core/hermite.h"
#include "solvers/collocation_support.h"

namespace geo {

// ---------------------------------------------------------------------------------------------
// The transcription

namespace {

/// The metric's dimension, after checking what the transcription relies on.
int checked_dimension(const Metric& metric, const DriveBase& drive, int nodes) {
  const int n = metric.dimension();
  if (nodes < 3) {
    throw std::invalid_argument("NoSlipTranscription: nodes: expected at least 3, got " +
                                std::to_string(nodes));
  }
  const int lo = std::min({drive.x, drive.y, drive.phi});
  const int hi = std::max({drive.x, drive.y, drive.phi});
  if (lo < 0 || hi >= n || drive.x == drive.y || drive.x == drive.phi || drive.y == drive.phi) {
    throw std::invalid_argument(
        "NoSlipTranscription: drive: X, Y and Φ must be three distinct coordinates of the " +
        std::to_string(n) + " joints");
  }
  if (!metric.has_forced_acceleration()) {
    throw std::invalid_argument("NoSlipTranscription: metric " + std::string(metric.name()) +
                                " has no energy gradient (has_forced_acceleration() is false)");
  }
  return n;
}

}  // namespace

NoSlipTranscription::Jet::Jet(int n, int m)
    : B(n, m), F(Eigen::MatrixXd::Zero(n, n)), G(n, n), v(n), Gv(n), g(n + m) {}

NoSlipTranscription::NoSlipTranscription(const Metric& metric, const DriveBase& drive, int nodes,
                                         CollocationScheme scheme)
    : metric_(metric),
      drive_(drive),
      n_(checked_dimension(metric, drive, nodes)),
      m_(n_ - 1),
      s_(2 * n_ - 1),
      c_(scheme == CollocationScheme::kHermiteSimpson ? n_ - 1 : 0),
      w_(2 * s_ + c_),
      nodes_(nodes),
      scheme_(scheme),
      h_(1.0 / (nodes - 1)),
      data_(metric.make_data()),
      x_(variables()),
      qm_(n_, nodes_ - 1),
      Y_(s_, w_),
      FB_(n_, s_),
      PY_(s_, w_),
      J_(n_, w_),
      BtG_(m_, n_),
      gz_(w_),
      node_hess_(s_, s_ * nodes_),
      interval_hess_(w_, w_),
      P_(s_, s_),
      D_(s_, n_),
      q_shift_(n_),
      c_vec_(n_),
      mu_(n_),
      plus_(n_, m_),
      minus_(n_, m_),
      nonfinite_q_(n_) {
  const int points = nodes_ + (scheme_ == CollocationScheme::kHermiteSimpson ? nodes_ - 1 : 0);
  jets_.reserve(static_cast<size_t>(points));
  for (int p = 0; p < points; ++p) jets_.emplace_back(n_, m_);
  if (scheme_ == CollocationScheme::kHermiteSimpson) {
    // Interval k's unknowns: z_k in [0, s), u_m in [s, s + c), z_{k+1} in [s + c, w).
    int own = 0;
    for (int i = 0; i < w_; ++i) {
      for (int j = 0; j <= i; ++j) {
        if (i < s_) {
          interval_entry_.push_back(-1);
        } else if (j >= s_ + c_) {
          interval_entry_.push_back(-2);
        } else {
          interval_entry_.push_back(own++);
        }
      }
    }
  }
}

int NoSlipTranscription::hessian_nonzeros() const {
  const int nodes = nodes_ * s_ * (s_ + 1) / 2;
  if (scheme_ == CollocationScheme::kTrapezoidal) return nodes;
  return nodes + (nodes_ - 1) * (c_ * s_ + c_ * (c_ + 1) / 2 + s_ * (s_ + c_));
}

int NoSlipTranscription::hessian_interval_offset(int k) const {
  return nodes_ * s_ * (s_ + 1) / 2 + k * (c_ * s_ + c_ * (c_ + 1) / 2 + s_ * (s_ + c_));
}

double NoSlipTranscription::node_weight(int k) const {
  const double end = scheme_ == CollocationScheme::kHermiteSimpson ? h_ / 6.0 : h_ / 2.0;
  return k == 0 || k == nodes_ - 1 ? end : 2.0 * end;
}

void NoSlipTranscription::initial_guess(VecIn q_start, VecIn q_goal, const Trajectory* guess,
                                        double* x) const {
  const Eigen::VectorXd dq = q_goal - q_start;
  if (guess != nullptr) {
    Eigen::VectorXd q(n_), qd(n_);
    for (int k = 0; k < nodes_; ++k) {
      guess_at(*guess, k * h_, q, qd);
      Eigen::Map<Eigen::VectorXd>(x + node_offset(k), n_) = q;
      drive_.controls(q, qd, Eigen::Map<Eigen::VectorXd>(x + node_offset(k) + n_, m_));
      if (scheme_ == CollocationScheme::kHermiteSimpson && k + 1 < nodes_) {
        guess_at(*guess, (k + 0.5) * h_, q, qd);
        drive_.controls(q, qd, Eigen::Map<Eigen::VectorXd>(x + midpoint_offset(k), m_));
      }
    }
    Eigen::Map<Eigen::VectorXd>(x, n_) = q_start;
    Eigen::Map<Eigen::VectorXd>(x + node_offset(nodes_ - 1), n_) = q_goal;
    return;
  }
  // A purely lateral move leaves the line's forward speed u₀ = f(Φ)·(ΔX, ΔY) zero everywhere:
  // then ∂f/∂Φ = −ℓ u₀ vanishes too, the linearised defects cannot move the platform sideways,
  // and the guess sits on the saddle between the mirror-image manoeuvres, where Ipopt's
  // restoration stops (Infeasible_Problem_Detected). A heading tilt of kTilt sin(πt) rad leaves
  // it.
  constexpr double kTilt = 1e-3;
  const double displacement = std::hypot(dq[drive_.x], dq[drive_.y]);
  double forward = 0.0;
  for (int k = 0; k < nodes_; ++k) {
    const Eigen::Vector2d f = drive_.forward(q_start[drive_.phi] + (k * h_) * dq[drive_.phi]);
    forward = std::max(forward, std::abs(f.x() * dq[drive_.x] + f.y() * dq[drive_.y]));
  }
  const double tilt = forward < kTilt * displacement ? kTilt : 0.0;
  const auto line = [&](double t, VecOut q) {
    q = q_start + t * dq;
    q[drive_.phi] += tilt * std::sin(std::numbers::pi * t);
  };
  for (int k = 0; k < nodes_; ++k) {
    Eigen::Map<Eigen::VectorXd> q(x + node_offset(k), n_), u(x + node_offset(k) + n_, m_);
    line(k * h_, q);
    drive_.controls(q, dq, u);
  }
  if (scheme_ == CollocationScheme::kHermiteSimpson) {
    Eigen::VectorXd q(n_);
    for (int k = 0; k + 1 < nodes_; ++k) {
      line((k + 0.5) * h_, q);
      Eigen::Map<Eigen::VectorXd> u(x + midpoint_offset(k), m_);
      drive_.controls(q, dq, u);
    }
  }
  // Exactly the ends, not their rounded line values.
  Eigen::Map<Eigen::VectorXd>(x, n_) = q_start;
  Eigen::Map<Eigen::VectorXd>(x + node_offset(nodes_ - 1), n_) = q_goal;
}

bool NoSlipTranscription::jet(const double* q_values, const double* u_values, Jet& j) {
  const Eigen::Map<const Eigen::VectorXd> q(q_values, n_), u(u_values, m_);
  drive_.allowed_velocities(q, j.B);
  j.v.noalias() = j.B * u;
  // F = ∂(B u)/∂q: only Φ's column, −ℓ(Φ) u₀ in the X, Y rows (the rest of F stays 0).
  const Eigen::Vector2d l = drive_.lateral(q[drive_.phi]);
  j.F(drive_.x, drive_.phi) = -l.x() * u[0];
  j.F(drive_.y, drive_.phi) = -l.y() * u[0];
  metric_.tensor(q, j.G, *data_);
  j.Gv.noalias() = j.G * j.v;
  j.L = j.v.dot(j.Gv);
  metric_.energy_gradient(q, j.v, j.g.head(n_), *data_);
  metric_evaluations_ += 2;
  j.g.head(n_).noalias() += 2.0 * j.F.transpose() * j.Gv;
  j.g.tail(m_).noalias() = 2.0 * j.B.transpose() * j.Gv;
  if (!std::isfinite(j.L) || !j.G.allFinite() || !j.g.allFinite()) {
    ++nonfinite_evaluations_;
    nonfinite_q_ = q;
    return false;
  }
  return true;
}

void NoSlipTranscription::midpoint(int k, const double* x, VecOut qm) const {
  const Eigen::Map<const Eigen::VectorXd> qk(x + node_offset(k), n_);
  const Eigen::Map<const Eigen::VectorXd> qk1(x + node_offset(k + 1), n_);
  const Jet &jk = jets_[static_cast<size_t>(k)], &jk1 = jets_[static_cast<size_t>(k + 1)];
  qm = 0.5 * (qk + qk1) + (h_ / 8.0) * (jk.v - jk1.v);
}

void NoSlipTranscription::midpoint_map(const Jet& jk, const Jet& jk1, MatOut Y) const {
  const auto I = Eigen::MatrixXd::Identity(n_, n_);  // an expression: nothing is allocated
  Y.setZero();
  Y.block(0, 0, n_, n_) = 0.5 * I + (h_ / 8.0) * jk.F;
  Y.block(0, n_, n_, m_) = (h_ / 8.0) * jk.B;
  Y.block(n_, s_, m_, m_).setIdentity();
  Y.block(0, s_ + c_, n_, n_) = 0.5 * I - (h_ / 8.0) * jk1.F;
  Y.block(0, s_ + c_ + n_, n_, m_) = (-h_ / 8.0) * jk1.B;
}

bool NoSlipTranscription::evaluate(const double* x) {
  x_ = Eigen::Map<const Eigen::VectorXd>(x, variables());
  for (int k = 0; k < nodes_; ++k) {
    const double* z = x + node_offset(k);
    if (!jet(z, z + n_, jets_[static_cast<size_t>(k)])) return false;
  }
  if (scheme_ == CollocationScheme::kHermiteSimpson) {
    for (int k = 0; k + 1 < nodes_; ++k) {
      midpoint(k, x, qm_.col(k));
      if (!jet(qm_.col(k).data(), x + midpoint_offset(k), jets_[static_cast<size_t>(nodes_ + k)])) {
        return false;
      }
    }
  }
  return true;
}

double NoSlipTranscription::objective() const {
  double E = 0.0;
  for (int k = 0; k < nodes_; ++k) E += node_weight(k) * jets_[static_cast<size_t>(k)].L;
  if (scheme_ == CollocationScheme::kHermiteSimpson) {
    for (int k = 0; k + 1 < nodes_; ++k) {
      E += (2.0 * h_ / 3.0) * jets_[static_cast<size_t>(nodes_ + k)].L;
    }
  }
  return E;
}

void NoSlipTranscription::gradient(double* grad) const {
  Eigen::Map<Eigen::VectorXd> out(grad, variables());
  out.setZero();
  for (int k = 0; k < nodes_; ++k) {
    out.segment(node_offset(k), s_) = node_weight(k) * jets_[static_cast<size_t>(k)].g;
  }
  if (scheme_ == CollocationScheme::kHermiteSimpson) {
    for (int k = 0; k + 1 < nodes_; ++k) {
      midpoint_map(jets_[static_cast<size_t>(k)], jets_[static_cast<size_t>(k + 1)], Y_);
      gz_.noalias() = Y_.transpose() * jets_[static_cast<size_t>(nodes_ + k)].g;
      out.segment(node_offset(k), w_) += (2.0 * h_ / 3.0) * gz_;
    }
  }
}

void NoSlipTranscription::defects(double* g) const {
  Eigen::Map<Eigen::MatrixXd> d(g, n_, nodes_ - 1);
  for (int k = 0; k + 1 < nodes_; ++k) {
    const auto qk = x_.segment(node_offset(k), n_), qk1 = x_.segment(node_offset(k + 1), n_);
    const Eigen::VectorXd &fk = jets_[static_cast<size_t>(k)].v,
                          &fk1 = jets_[static_cast<size_t>(k + 1)].v;
    if (scheme_ == CollocationScheme::kTrapezoidal) {
      d.col(k) = qk1 - qk - (h_ / 2.0) * (fk + fk1);
    } else {
      const Eigen::VectorXd& fm = jets_[static_cast<size_t>(nodes_ + k)].v;
      d.col(k) = qk1 - qk - (h_ / 6.0) * (fk + 4.0 * fm + fk1);
    }
  }
}

void NoSlipTranscription::jacobian(double* values) const {
  const double beta = scheme_ == CollocationScheme::kHermiteSimpson ? h_ / 6.0 : h_ / 2.0;
  const int next = s_ + c_;  // where z_{k+1} starts in the interval's unknowns
  for (int k = 0; k + 1 < nodes_; ++k) {
    const Jet &jk = jets_[static_cast<size_t>(k)], &jk1 = jets_[static_cast<size_t>(k + 1)];
    J_.setZero();
    J_.block(0, 0, n_, n_).diagonal().setConstant(-1.0);
    J_.block(0, next, n_, n_).diagonal().setConstant(1.0);
    J_.block(0, 0, n_, n_) -= beta * jk.F;
    J_.block(0, n_, n_, m_) -= beta * jk.B;
    J_.block(0, next, n_, n_) -= beta * jk1.F;
    J_.block(0, next + n_, n_, m_) -= beta * jk1.B;
    if (scheme_ == CollocationScheme::kHermiteSimpson) {
      const Jet& jm = jets_[static_cast<size_t>(nodes_ + k)];
      midpoint_map(jk, jk1, Y_);
      FB_.leftCols(n_) = jm.F;
      FB_.rightCols(m_) = jm.B;
      J_.noalias() -= (2.0 * h_ / 3.0) * FB_ * Y_;
    }
    // One n × w row-major block per interval.
    double* out = values + static_cast<ptrdiff_t>(k) * n_ * w_;
    for (int i = 0; i < n_; ++i) {
      for (int j = 0; j < w_; ++j) out[i * w_ + j] = J_(i, j);
    }
  }
}

void NoSlipTranscription::jacobian_structure(int* rows, int* cols) const {
  int e = 0;
  for (int k = 0; k + 1 < nodes_; ++k) {
    for (int i = 0; i < n_; ++i) {
      for (int j = 0; j < w_; ++j, ++e) {
        rows[e] = n_ * k + i;
        cols[e] = node_offset(k) + j;
      }
    }
  }
}

void NoSlipTranscription::add_velocity_hessian(const double* q, const double* u, VecIn c,
                                               double scale, MatOut H) const {
  // f_X = cos ψ u₀, f_Y = sin ψ u₀ are the only non-linear components of f = B(Φ) u:
  // Σ c_i ∂²f_i/∂Φ² = −u₀ c·f(Φ) and Σ c_i ∂²f_i/∂Φ∂u₀ = −c·ℓ(Φ).
  const Eigen::Vector2d f = drive_.forward(q[drive_.phi]), l = drive_.lateral(q[drive_.phi]);
  const double cf = c[drive_.x] * f.x() + c[drive_.y] * f.y();
  const double cl = c[drive_.x] * l.x() + c[drive_.y] * l.y();
  const int phi = drive_.phi, u0 = n_;
  H(phi, phi) -= scale * u[0] * cf;
  H(phi, u0) -= scale * cl;
  H(u0, phi) -= scale * cl;
}

bool NoSlipTranscription::add_energy_hessian(const double* q, const double* u, const Jet& j,
                                             double weight, MatOut H) {
  if (weight == 0.0) return true;
  // ∂²L/∂u² = 2 BᵀGB, exact.
  BtG_.noalias() = j.B.transpose() * j.G;
  H.bottomRightCorner(m_, m_).noalias() += (2.0 * weight) * BtG_ * j.B;
  // The q columns: central differences of the exact ∇L.
  q_shift_ = Eigen::Map<const Eigen::VectorXd>(q, n_);
  for (int i = 0; i < n_; ++i) {
    const double qi = q_shift_[i];
    const double step = central_difference_step(qi);
    q_shift_[i] = qi + step;
    if (!jet(q_shift_.data(), u, plus_)) return false;
    q_shift_[i] = qi - step;
    if (!jet(q_shift_.data(), u, minus_)) return false;
    q_shift_[i] = qi;
    D_.col(i) = (plus_.g - minus_.g) / (2.0 * step);
  }
  H.topLeftCorner(n_, n_) += (0.5 * weight) * (D_.topRows(n_) + D_.topRows(n_).transpose());
  H.bottomLeftCorner(m_, n_) += weight * D_.bottomRows(m_);
  H.topRightCorner(n_, m_) += weight * D_.bottomRows(m_).transpose();
  return true;
}

bool NoSlipTranscription::hessian(double obj_factor, const double* lambda, double* values) {
  std::fill(values, values + hessian_nonzeros(), 0.0);
  node_hess_.setZero();
  const bool hs = scheme_ == CollocationScheme::kHermiteSimpson;
  const double beta = hs ? h_ / 6.0 : h_ / 2.0;
  const Eigen::Map<const Eigen::MatrixXd> lam(lambda, n_, nodes_ - 1);
  for (int k = 0; k < nodes_; ++k) {
    const double* z = x_.data() + node_offset(k);
    // f_k enters d_{k−1} and d_k with the factor −β.
    mu_.setZero();
    if (k > 0) mu_ += lam.col(k - 1);
    if (k + 1 < nodes_) mu_ += lam.col(k);
    mu_ *= -beta;
    auto Hk = node_hess_.middleCols(s_ * k, s_);
    add_velocity_hessian(z, z + n_, mu_, 1.0, Hk);
    if (!add_energy_hessian(z, z + n_, jets_[static_cast<size_t>(k)], obj_factor * node_weight(k),
                            Hk)) {
      return false;
    }
  }
  if (hs) {
    const double weight = 2.0 * h_ / 3.0;  // of f_m in d_k and of L_m in E
    for (int k = 0; k + 1 < nodes_; ++k) {
      const Jet& jm = jets_[static_cast<size_t>(nodes_ + k)];
      const double* qm = qm_.col(k).data();
      const double* um = x_.data() + midpoint_offset(k);
      const double* zk = x_.data() + node_offset(k);
      const double* zk1 = x_.data() + node_offset(k + 1);
      // The midpoint's term φ(y_m) = σ ω_m L + μᵀ f, μ = −(2h/3) λ_k: its Hessian P at y_m and
      // its q-gradient c, which meets the curvature of q_m at the nodes.
      mu_ = -weight * lam.col(k);
      P_.setZero();
      add_velocity_hessian(qm, um, mu_, 1.0, P_);
      if (!add_energy_hessian(qm, um, jm, obj_factor * weight, P_)) return false;
      c_vec_.noalias() = (obj_factor * weight) * jm.g.head(n_);
      c_vec_.noalias() += jm.F.transpose() * mu_;
      add_velocity_hessian(zk, zk + n_, c_vec_, h_ / 8.0, node_hess_.middleCols(s_ * k, s_));
      add_velocity_hessian(zk1, zk1 + n_, c_vec_, -h_ / 8.0,
                           node_hess_.middleCols(s_ * (k + 1), s_));
      midpoint_map(jets_[static_cast<size_t>(k)], jets_[static_cast<size_t>(k + 1)], Y_);
      PY_.noalias() = P_ * Y_;
      interval_hess_.noalias() = Y_.transpose() * PY_;
      // Distribute the symmetrised lower triangle: node k's block, node k + 1's, or the
      // interval's own couplings.
      const int next = s_ + c_;
      auto Hk = node_hess_.middleCols(s_ * k, s_), Hk1 = node_hess_.middleCols(s_ * (k + 1), s_);
      double* own = values + hessian_interval_offset(k);
      size_t t = 0;
      for (int i = 0; i < w_; ++i) {
        for (int j = 0; j <= i; ++j, ++t) {
          const double hij = 0.5 * (interval_hess_(i, j) + interval_hess_(j, i));
          const int e = interval_entry_[t];
          if (e >= 0) {
            own[e] += hij;
          } else {
            auto& block = e == -1 ? Hk : Hk1;
            const int r = e == -1 ? i : i - next, c = e == -1 ? j : j - next;
            block(r, c) += hij;
            if (r != c) block(c, r) += hij;
          }
        }
      }
    }
  }
  for (int k = 0; k < nodes_; ++k) {
    const auto Hk = node_hess_.middleCols(s_ * k, s_);
    double* out = values + hessian_node_offset(k);
    for (int r = 0; r < s_; ++r) {
      for (int c = 0; c <= r; ++c) out[r * (r + 1) / 2 + c] = 0.5 * (Hk(r, c) + Hk(c, r));
    }
  }
  return true;
}

void NoSlipTranscription::hessian_structure(int* rows, int* cols) const {
  int e = 0;
  for (int k = 0; k < nodes_; ++k) {
    for (int r = 0; r < s_; ++r) {
      for (int c = 0; c <= r; ++c, ++e) {
        rows[e] = node_offset(k) + r;
        cols[e] = node_offset(k) + c;
      }
    }
  }
  if (scheme_ == CollocationScheme::kTrapezoidal) return;
  for (int k = 0; k + 1 < nodes_; ++k) {
    size_t t = 0;
    for (int i = 0; i < w_; ++i) {
      for (int j = 0; j <= i; ++j, ++t) {
        if (interval_entry_[t] < 0) continue;
        rows[e] = node_offset(k) + i;
        cols[e] = node_offset(k) + j;
        ++e;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The solve

namespace {

/// The scheme's interpolant of the solution x at `t` (see solve_no_slip), from the node
/// velocities of the last evaluate() of `nlp` at x.
void sample(const NoSlipTranscription& nlp, const std::vector<double>& x,
            const std::vector<double>& t, Trajectory& out) {
  const int n = nlp.dof(), m = nlp.controls(), last = nlp.nodes() - 1;
  const double h = nlp.step();
  const DriveBase& drive = nlp.drive();
  const bool hs = nlp.scheme() == CollocationScheme::kHermiteSimpson;
  const size_t count = t.size();
  out.t = t;
  for (Eigen::MatrixXd* M : {&out.q, &out.qd, &out.qdd, &out.qddd}) M->resize(count, n);
  Eigen::VectorXd q(n), v(n), u(m), ud(m), udd(m);
  for (size_t i = 0; i < count; ++i) {
    const int k = std::clamp(static_cast<int>(std::floor(t[i] / h)), 0, last - 1);
    const double tau = t[i] - k * h, s = tau / h;
    const Eigen::Map<const Eigen::VectorXd> q0(x.data() + nlp.node_offset(k), n);
    const Eigen::Map<const Eigen::VectorXd> u0(x.data() + nlp.node_offset(k) + n, m);
    const Eigen::Map<const Eigen::VectorXd> q1(x.data() + nlp.node_offset(k + 1), n);
    const Eigen::Map<const Eigen::VectorXd> u1(x.data() + nlp.node_offset(k + 1) + n, m);
    const Eigen::VectorXd &f0 = nlp.node_velocity(k), &f1 = nlp.node_velocity(k + 1);
    if (hs) {
      const CubicHermite b(s, h);
      q = b.p[0] * q0 + b.p[1] * f0 + b.p[2] * q1 + b.p[3] * f1;
      // The quadratic through u_k, u_m, u_{k+1} at s = 0, 1/2, 1.
      const Eigen::Map<const Eigen::VectorXd> um(x.data() + nlp.midpoint_offset(k), m);
      u = (2 * s * s - 3 * s + 1) * u0 + (4 * s - 4 * s * s) * um + (2 * s * s - s) * u1;
      ud = ((4 * s - 3) * u0 + (4 - 8 * s) * um + (4 * s - 1) * u1) / h;
      udd = (4 * u0 - 8 * um + 4 * u1) / (h * h);
    } else {
      q = q0 + tau * f0 + (tau * tau / (2.0 * h)) * (f1 - f0);
      u = u0 + s * (u1 - u0);
      ud = (u1 - u0) / h;
      udd.setZero();
    }
    drive.velocity(q, u, v);
    const auto row = static_cast<Eigen::Index>(i);
    out.q.row(row) = q.transpose();
    out.qd.row(row) = v.transpose();
    // The derivatives of B(q) u along q̇ = B(q) u: Φ̇ is Φ's control.
    const int cphi = drive.control_index(drive.phi);
    for (int j = 0; j < n; ++j) {
      if (j == drive.x || j == drive.y) continue;
      out.qdd(row, j) = ud[drive.control_index(j)];
      out.qddd(row, j) = udd[drive.control_index(j)];
    }
    const Eigen::Vector2d f = drive.forward(q[drive.phi]), l = drive.lateral(q[drive.phi]);
    const double w = u[cphi], wd = ud[cphi];
    const Eigen::Vector2d qdd = f * ud[0] - l * (w * u[0]);
    const Eigen::Vector2d qddd = f * (udd[0] - w * w * u[0]) - l * (wd * u[0] + 2.0 * w * ud[0]);
    out.qdd(row, drive.x) = qdd.x();
    out.qdd(row, drive.y) = qdd.y();
    out.qddd(row, drive.x) = qddd.x();
    out.qddd(row, drive.y) = qddd.y();
  }
}

}  // namespace

BvpResult solve_no_slip(const BvpProblem& problem, const CollocationOptions& options,
                        Ipopt::IpoptApplication& app, const Stopwatch& clock) {
  BvpResult result;
  // Ipopt relaxes every bound by bound_relax_factor (1e-8 relative) and projects the solution
  // back onto the original bounds at the end: where a joint limit is active that moves a node
  // by up to 1e-8 and breaks its defects by as much, above tol. Limits are routinely active
  // here (unlike the Riemannian square system, which a limit can only make infeasible).
  app.Options()->SetNumericValue("bound_relax_factor", 0.0);
  collocation_support::IpoptSolve<NoSlipTranscription> ipopt(app, problem, options, clock,
                                                             *problem.metric, *problem.no_slip,
                                                             options.nodes, options.scheme);
  std::ostringstream msg;
  ipopt.report_status(
      "; the joint limits bound every node: no no-slip motion inside them was found", result, msg);
  NoSlipTranscription& nlp = ipopt.nlp();
  collocation_support::report_failed_evaluations(
      nlp.nonfinite_evaluations(), nlp.nonfinite_q(), SolveStatus::kIntegrationFailed,
      "; a value of the metric was not finite", result, msg);
  const bool evaluated = std::isfinite(ipopt.max_defect());
  // The speed q̇ᵀGq̇, constant along a normal extremal, at the nodes relative to the start's.
  double speed_drift = 0.0;
  for (int k = 0; evaluated && k < options.nodes; ++k) {
    speed_drift =
        std::max(speed_drift, relative_speed_change(nlp.node_speed(k), nlp.node_speed(0)));
  }
  // Only Hermite–Simpson's is an accuracy check: its nodal controls converge at order 2 (the
  // energy at 4), while the trapezoid's end controls are first order (u_0 meets the multiplier
  // of the first interval only, the costate of t = h/2), so its drift is O(h) at any grid.
  if (result.status == SolveStatus::kConverged &&
      options.scheme == CollocationScheme::kHermiteSimpson && !(speed_drift <= options.speed_tol)) {
    result.status = SolveStatus::kInaccurate;
    msg << ", but the speed q̇ᵀGq̇ varies by " << speed_drift
        << " (relative) over the nodes, above speed_tol " << options.speed_tol
        << ": the grid does not resolve this motion (more nodes)";
  }
  if (evaluated) result.initial_velocity = nlp.node_velocity(0);

  const auto& tnlp = ipopt.tnlp();
  const double energy = evaluated ? nlp.objective() : tnlp.objective;
  ipopt.finish(
      {.objective = energy,
       .speed_drift = speed_drift,
       .no_slip =
           NoSlipCollocationStatistics{.energy = energy,
                                       .objective_evaluations = tnlp.objective_evaluations,
                                       .gradient_evaluations = tnlp.gradient_evaluations,
                                       .nonfinite_evaluations = nlp.nonfinite_evaluations()}},
      msg.str(), sample, result);
  return result;
}

}  // namespace geo
