#pragma once

#include <Eigen/Core>

namespace geo {

/// Cumulative integral of equally spaced samples g_i = g(t0 + i h): out_i = ∫_{t0}^{t_i} g, with
/// out_0 = 0. Each interval [t_i, t_{i+1}] integrates the cubic through four neighbouring samples
/// (i − 1 .. i + 2, shifted inwards at the ends):
///   interior  h/24 (−g_{i−1} + 13 g_i + 13 g_{i+1} − g_{i+2}),   error  (11/720) h⁵ g⁗,
///   first     h/24 (9 g_0 + 19 g_1 − 5 g_2 + g_3),                error −(19/720) h⁵ g⁗,
///   last      h/24 (g_{n−4} − 5 g_{n−3} + 19 g_{n−2} + 9 g_{n−1}), error −(19/720) h⁵ g⁗,
/// so the result is fourth order at every sample (|error| ≤ (19/720) h⁴ (t_i − t0) max |g⁗|),
/// like composite Simpson but without Simpson's restriction to even sample indices, and exact
/// for cubics. Fewer than four samples fall back to the trapezoid rule.
Eigen::VectorXd cumulative_integral(const Eigen::VectorXd& g, double h);

}  // namespace geo
