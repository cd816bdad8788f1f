// Radau IIA of order 5 with step-size control, after scipy.integrate.Radau (scipy 1.17:
// Hairer & Wanner's algorithm as scipy implements it: the same simplified Newton iteration,
// error estimate, step-size prediction, Jacobian reuse and dense output), for a dense
// Jacobian supplied by the caller. A right-hand side that returns a non-finite value makes
// the iteration fail, so the step is retried shorter. Beyond scipy: when the step size
// underflows, the solver may start again from the last accepted state (`max_retries`).
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace pp {

class Radau {
 public:
  using Vec = Eigen::VectorXd;
  using Mat = Eigen::MatrixXd;
  using Function = std::function<void(double, const Vec&, Vec&)>;
  using Jacobian = std::function<Mat(double, const Vec&)>;
  enum Status { kRunning, kFinished, kFailed };

  // Everything that defines the solver between steps (a step can be undone by restoring it).
  struct State {
    Status status = kRunning;
    double t = 0, t_old = 0, h_abs = 0;
    std::optional<double> h_abs_old, error_norm_old;
    Vec y, f, y_old;
    Mat J, Z, Q;  // Z: the stages of the last step; Q: its dense-output coefficients
    std::optional<Eigen::PartialPivLU<Mat>> lu_real;
    std::optional<Eigen::PartialPivLU<Eigen::MatrixXcd>> lu_complex;
    bool current_jac = true, has_dense = false;
  };

  // `max_retries`: how often in a run a step-size underflow restarts the solver from the last
  // accepted state (`restart`) instead of failing (0: scipy's behaviour).
  Radau(Function fun, Jacobian jac, double t0, const Vec& y0, double t_bound, double rtol,
        double atol, double max_step, int max_retries = 0);
  // One step; the failure message ("Required step size is less than spacing between
  // numbers.") when the status becomes kFailed. An underflow with retries left restarts
  // the solver (recorded in `retries`) and tries the step again.
  std::string step();
  // Start again from the last accepted state as at t0: a fresh Jacobian, no factorisations,
  // no step history (the Newton iteration starts from zero stages, not the dense output),
  // the initial step selected as at a start, divided by `shrink`.
  void restart(double shrink = 1);
  // The dense output of the last step at t.
  Vec dense(double t) const;
  // Drop the factorisations (they belong to another step size).
  void forget_factorisations() {
    s.lu_real.reset();
    s.lu_complex.reset();
  }

  State s;
  long nfev = 0, njev = 0, nlu = 0;
  std::vector<double> retries;  // [s] the time of each restart after an underflow

 private:
  bool solve_collocation(double h, const Mat& Z0, const Vec& scale, int& n_iter, Mat& Z,
                         std::optional<double>& rate);
  void evaluate(double t, const Vec& y, Vec& out);
  void factorise(double h);
  Function fun_;
  Jacobian jac_;
  double t_bound_, rtol_, atol_, max_step_, newton_tol_;
  int max_retries_;
};

}  // namespace pp
