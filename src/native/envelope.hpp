// rho(t) and T(xi) with their derivatives (paper Sec. II): the one implementation, used by
// the controller, the envelope monitor and pp_pin.performance.
#pragma once

#include <cmath>

namespace pp {

// rho(t) = (rho0 - rho_inf) e^{-l t} + rho_inf, and its first two time derivatives.
inline void performance(double t, double rho0, double rho_inf, double decay, double& rho,
                        double& rho_dot, double& rho_ddot) {
  const double decaying = (rho0 - rho_inf) * std::exp(-decay * t);
  rho = decaying + rho_inf;
  rho_dot = -decay * decaying;
  rho_ddot = decay * decay * decaying;
}

// xi strictly inside (lower, upper), the domain of T (false for NaN).
inline bool inside_domain(double xi, double lower, double upper) {
  return lower < xi && xi < upper;
}

// T(xi) = c ln((xi - a)/(b - xi)) on (a, b) = (lower, upper), and T', T''.
inline void transformation(double xi, double lower, double upper, double scale, double& T,
                           double& dT, double& ddT) {
  const double below = xi - lower;
  const double above = upper - xi;
  T = scale * std::log(below / above);
  dT = scale * (1.0 / below + 1.0 / above);
  ddT = scale * (1.0 / (above * above) - 1.0 / (below * below));
}

}  // namespace pp
