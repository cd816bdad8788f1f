// T_s lambda_max(M^-1 K): the discrete velocity loop's gain, which the sampled loop watches
// and pp_pin.tuning.linear_loop predicts (the one implementation).
#pragma once

#include <Eigen/Eigenvalues>

#include "description.hpp"

namespace pp {

// T_s [s] times the largest eigenvalue of M^-1 K for a velocity gain K [N m s/rad] and mass
// matrix M [kg m^2]; above about 2 the sampled loop diverges (explicit Euler on M q'' = -K q').
inline double loop_gain_ratio(double period, const Mat& gain, const Mat& mass) {
  const double top =
      Eigen::GeneralizedSelfAdjointEigenSolver<Mat>(gain, mass, Eigen::EigenvaluesOnly)
          .eigenvalues()
          .maxCoeff();
  return period * top;
}

}  // namespace pp
