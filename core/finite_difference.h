#pragma once

// The finite-difference step of the library: one rule for every central difference it takes
// (the shooting Jacobian's "finite_difference" option, the collocation Hessians).

#include <algorithm>
#include <cmath>
#include <limits>

namespace geo {

/// The step h of the central difference f'(x) ≈ (f(x + h) − f(x − h)) / 2h at x:
///
///   h = ε^(1/3) · max(1, |x|),   ε = 2⁻⁵² the machine epsilon (ε^(1/3) ≈ 6.1e-6).
///
/// Why ε^(1/3): the quotient's truncation error is (h²/6) |f'''| — O(h²) — and the rounding of
/// f(x ± h), each off by about ε |f|, adds about ε |f| / h. Their sum is least at
/// h = (3 ε |f| / |f'''|)^(1/3), that is h ∝ ε^(1/3) when f and its derivatives share one scale,
/// and there both errors are about ε^(2/3) ≈ 4e-11 relative to that scale (a forward difference,
/// whose truncation is O(h), would balance at √ε and be only √ε ≈ 1.5e-8 accurate). The factor
/// max(1, |x|) takes |x| as the scale of x beyond 1, so that the step stays ε^(1/3) relative to
/// x and far above the spacing of doubles near x (ε |x|); below 1 the step is absolute, so that
/// it does not vanish at x = 0.
inline double central_difference_step(double x) {
  return std::cbrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(x));
}

}  // namespace geo
