#pragma once
// Small numerical kernels used by the equation of state (internal to adh_eos, but header-only
// so tests can exercise them). No allocation in the hot paths beyond the node tables.
#include <functional>
#include <vector>

namespace adh::eos::detail {

// Gauss-Legendre nodes and weights on [-1, 1].
struct GaussLegendre {
  std::vector<double> x;
  std::vector<double> w;
  explicit GaussLegendre(int order);
};

// Brent's root finder on a bracket [a, b] with f(a) f(b) <= 0; returns the root to |Δx| <= xtol.
// Throws std::runtime_error if the bracket does not hold (a caller bug, never user input).
double brent_root(const std::function<double(double)>& f, double a, double b, double fa, double fb,
                  double xtol, int max_iter = 200);

// Brent's minimiser (golden section + parabolic steps) on [a, b]; returns the argmin.
double brent_minimize(const std::function<double(double)>& f, double a, double b, double xtol,
                      int max_iter = 200);

}  // namespace adh::eos::detail
