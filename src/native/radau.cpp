#include "radau.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pp {
namespace {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
using cd = std::complex<double>;

const double S6 = std::sqrt(6.0);
const double EPS = std::numeric_limits<double>::epsilon();
const double C[3] = {(4 - S6) / 10, (4 + S6) / 10, 1};
const double E[3] = {(-13 - 7 * S6) / 3, (-13 + 7 * S6) / 3, -1.0 / 3};
const double MU_REAL = 3 + std::pow(3.0, 2.0 / 3) - std::pow(3.0, 1.0 / 3);
const cd MU_COMPLEX(3 + 0.5 * (std::pow(3.0, 1.0 / 3) - std::pow(3.0, 2.0 / 3)),
                    -0.5 * (std::pow(3.0, 5.0 / 6) + std::pow(3.0, 7.0 / 6)));
const double T[3][3] = {{0.09443876248897524, -0.14125529502095421, 0.03002919410514742},
                        {0.25021312296533332, 0.20412935229379994, -0.38294211275726192},
                        {1, 1, 0}};
const double TI[3][3] = {{4.17871859155190428, 0.32768282076106237, 0.52337644549944951},
                         {-4.17871859155190428, -0.32768282076106237, 0.47662355450055044},
                         {0.50287263494578682, -2.57192694985560522, 0.59603920482822492}};
const double P[3][3] = {{13.0 / 3 + 7 * S6 / 3, -23.0 / 3 - 22 * S6 / 3, 10.0 / 3 + 5 * S6},
                        {13.0 / 3 - 7 * S6 / 3, -23.0 / 3 + 22 * S6 / 3, 10.0 / 3 - 5 * S6},
                        {1.0 / 3, -8.0 / 3, 10.0 / 3}};
const int NEWTON_MAXITER = 6;
const double MIN_FACTOR = 0.2, MAX_FACTOR = 10;

// scipy's RMS norm: ||x|| / sqrt(size).
double rms(const Eigen::Ref<const Mat>& x) {
  return std::sqrt(x.squaredNorm()) / std::sqrt(static_cast<double>(x.size()));
}

double predict_factor(double h_abs, std::optional<double> h_abs_old, double error_norm,
                      std::optional<double> error_norm_old) {
  double multiplier = 1;
  if (error_norm_old && h_abs_old && error_norm != 0)
    multiplier = h_abs / *h_abs_old * std::pow(*error_norm_old / error_norm, 0.25);
  return std::min(1.0, multiplier) * std::pow(error_norm, -0.25);
}

// scipy's select_initial_step for the error order 3.
double initial_step(const Radau::Function& fun, long& nfev, double t0, const Vec& y0,
                    double t_bound, double max_step, const Vec& f0, double rtol, double atol) {
  if (y0.size() == 0) return INFINITY;
  const double interval = std::abs(t_bound - t0);
  if (interval == 0.0) return 0.0;
  const Vec scale = (atol + y0.array().abs() * rtol).matrix();
  const double d0 = rms(y0.cwiseQuotient(scale)), d1 = rms(f0.cwiseQuotient(scale));
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  h0 = std::min(h0, interval);
  const Vec y1 = y0 + h0 * f0;
  Vec f1(y0.size());
  ++nfev;
  fun(t0 + h0, y1, f1);
  const double d2 = rms((f1 - f0).cwiseQuotient(scale)) / h0;
  const double h1 = (d1 <= 1e-15 && d2 <= 1e-15) ? std::max(1e-6, h0 * 1e-3)
                                                 : std::pow(0.01 / std::max(d1, d2), 1.0 / 4);
  return std::min({100 * h0, h1, interval, max_step});
}

}  // namespace

Radau::Radau(Function fun, Jacobian jac, double t0, const Vec& y0, double t_bound, double rtol,
             double atol, double max_step, int max_retries)
    : fun_(std::move(fun)),
      jac_(std::move(jac)),
      t_bound_(t_bound),
      rtol_(std::max(rtol, 100 * EPS)),
      atol_(atol),
      max_step_(max_step),
      max_retries_(max_retries) {
  s.t = t0;
  s.y = y0;
  s.f.resize(y0.size());
  evaluate(t0, y0, s.f);
  s.h_abs = initial_step(fun_, nfev, t0, y0, t_bound, max_step, s.f, rtol_, atol_);
  newton_tol_ = std::max(10 * EPS / rtol_, std::min(0.03, std::sqrt(rtol_)));
  s.J = jac_(t0, y0);
  njev = 1;
}

void Radau::restart(double shrink) {
  s.status = kRunning;
  s.J = jac_(s.t, s.y);
  ++njev;
  s.current_jac = true;
  forget_factorisations();
  s.h_abs_old.reset();
  s.error_norm_old.reset();
  s.has_dense = false;
  s.h_abs = initial_step(fun_, nfev, s.t, s.y, t_bound_, max_step_, s.f, rtol_, atol_) / shrink;
}

void Radau::evaluate(double t, const Vec& y, Vec& out) {
  ++nfev;
  fun_(t, y, out);
}

void Radau::factorise(double h) {
  const long n = s.y.size();
  ++nlu;
  s.lu_real.emplace(MU_REAL / h * Mat::Identity(n, n) - s.J);
  ++nlu;
  s.lu_complex.emplace(MU_COMPLEX / h * Eigen::MatrixXcd::Identity(n, n) -
                       s.J.cast<cd>());
}

bool Radau::solve_collocation(double h, const Mat& Z0, const Vec& scale, int& n_iter, Mat& Z,
                              std::optional<double>& rate) {
  const long n = s.y.size();
  const double M_real = MU_REAL / h;
  const cd M_complex = MU_COMPLEX / h;
  Mat W(3, n);
  for (int i = 0; i < 3; ++i)
    W.row(i) = TI[i][0] * Z0.row(0) + TI[i][1] * Z0.row(1) + TI[i][2] * Z0.row(2);
  Z = Z0;
  Mat F(3, n), dW(3, n);
  Vec stage(n), f_real(n);
  Eigen::VectorXcd f_complex(n);
  std::optional<double> dW_norm_old;
  rate.reset();
  bool converged = false;
  int k = 0;
  for (; k < NEWTON_MAXITER; ++k) {
    bool finite = true;
    for (int i = 0; i < 3; ++i) {
      evaluate(s.t + h * C[i], s.y + Z.row(i).transpose(), stage);
      F.row(i) = stage.transpose();
      finite = finite && stage.allFinite();
    }
    if (!finite) break;
    for (long j = 0; j < n; ++j) {
      f_real[j] = F(0, j) * TI[0][0] + F(1, j) * TI[0][1] + F(2, j) * TI[0][2] - M_real * W(0, j);
      const cd g(F(0, j) * TI[1][0] + F(1, j) * TI[1][1] + F(2, j) * TI[1][2],
                 F(0, j) * TI[2][0] + F(1, j) * TI[2][1] + F(2, j) * TI[2][2]);
      f_complex[j] = g - M_complex * cd(W(1, j), W(2, j));
    }
    const Vec dW_real = s.lu_real->solve(f_real);
    const Eigen::VectorXcd dW_complex = s.lu_complex->solve(f_complex);
    dW.row(0) = dW_real.transpose();
    dW.row(1) = dW_complex.real().transpose();
    dW.row(2) = dW_complex.imag().transpose();
    Mat scaled = dW;
    for (int i = 0; i < 3; ++i) scaled.row(i).array() /= scale.transpose().array();
    const double dW_norm = rms(scaled);
    if (dW_norm_old) rate = dW_norm / *dW_norm_old;
    if (rate && (*rate >= 1 ||
                 std::pow(*rate, NEWTON_MAXITER - k) / (1 - *rate) * dW_norm > newton_tol_))
      break;
    W += dW;
    for (int i = 0; i < 3; ++i) Z.row(i) = T[i][0] * W.row(0) + T[i][1] * W.row(1) + T[i][2] * W.row(2);
    if (dW_norm == 0 || (rate && *rate / (1 - *rate) * dW_norm < newton_tol_)) {
      converged = true;
      break;
    }
    dW_norm_old = dW_norm;
  }
  n_iter = std::min(k + 1, NEWTON_MAXITER);
  return converged;
}

std::string Radau::step() {
  if (s.status != kRunning) throw std::logic_error("Radau::step on a finished solver");
  if (s.y.size() == 0 || s.t == t_bound_) {
    s.t_old = s.t;
    s.t = t_bound_;
    s.status = kFinished;
    return "";
  }
  const double t = s.t;
  const Vec y = s.y, f = s.f;
  const long n = y.size();
  const double min_step = 10 * std::abs(std::nextafter(t, INFINITY) - t);
  double h_abs;
  std::optional<double> h_abs_old, error_norm_old;
  if (s.h_abs > max_step_) {
    h_abs = max_step_;
  } else if (s.h_abs < min_step) {
    h_abs = min_step;
  } else {
    h_abs = s.h_abs;
    h_abs_old = s.h_abs_old;
    error_norm_old = s.error_norm_old;
  }
  bool current_jac = s.current_jac, rejected = false, accepted = false;
  double h = 0, t_new = 0, error_norm = 0, safety = 0;
  int n_iter = 0;
  std::optional<double> rate;
  Mat Z;
  Vec y_new, error, ZE(n), scale(n), stage(n);
  while (!accepted) {
    if (h_abs < min_step) {
      if (static_cast<int>(retries.size()) < max_retries_) {
        // a restart from the state of the last failed one would repeat it: its initial
        // step is 10x shorter for each restart already made from this state
        const auto same = std::count(retries.begin(), retries.end(), t);
        retries.push_back(t);
        restart(std::pow(10.0, static_cast<double>(same)));
        return step();
      }
      s.status = kFailed;
      return "Required step size is less than spacing between numbers.";
    }
    h = h_abs;
    t_new = t + h;
    if (t_new - t_bound_ > 0) t_new = t_bound_;
    h = t_new - t;
    h_abs = std::abs(h);
    Mat Z0 = Mat::Zero(3, n);
    if (s.has_dense)
      for (int i = 0; i < 3; ++i) Z0.row(i) = (dense(t + h * C[i]) - y).transpose();
    scale = (atol_ + y.array().abs() * rtol_).matrix();
    bool converged = false;
    while (!converged) {
      if (!s.lu_real || !s.lu_complex) factorise(h);
      converged = solve_collocation(h, Z0, scale, n_iter, Z, rate);
      if (!converged) {
        if (current_jac) break;
        s.J = jac_(t, y);
        ++njev;
        current_jac = true;
        forget_factorisations();
      }
    }
    if (!converged) {
      h_abs *= 0.5;
      forget_factorisations();
      continue;
    }
    y_new = y + Z.row(2).transpose();
    for (long j = 0; j < n; ++j) ZE[j] = (Z(0, j) * E[0] + Z(1, j) * E[1] + Z(2, j) * E[2]) / h;
    error = s.lu_real->solve(f + ZE);
    scale = (atol_ + y.array().abs().max(y_new.array().abs()) * rtol_).matrix();
    error_norm = rms(error.cwiseQuotient(scale));
    safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter);
    if (rejected && error_norm > 1) {
      evaluate(t, y + error, stage);
      error = s.lu_real->solve(stage + ZE);
      error_norm = rms(error.cwiseQuotient(scale));
    }
    if (error_norm > 1) {
      const double factor = predict_factor(h_abs, h_abs_old, error_norm, error_norm_old);
      h_abs *= std::max(MIN_FACTOR, safety * factor);
      forget_factorisations();
      rejected = true;
    } else {
      accepted = true;
    }
  }
  const bool recompute_jac = n_iter > 2 && rate && *rate > 1e-3;
  double factor = predict_factor(h_abs, h_abs_old, error_norm, error_norm_old);
  factor = std::min(MAX_FACTOR, safety * factor);
  if (!recompute_jac && factor < 1.2) {
    factor = 1;
  } else {
    forget_factorisations();
  }
  Vec f_new(n);
  evaluate(t_new, y_new, f_new);
  if (recompute_jac) {
    s.J = jac_(t_new, y_new);
    ++njev;
    current_jac = true;
  } else {
    current_jac = false;
  }
  s.h_abs_old = s.h_abs;
  s.error_norm_old = error_norm;
  s.h_abs = h_abs * factor;
  s.y_old = y;
  s.t = t_new;
  s.y = y_new;
  s.f = f_new;
  s.Z = Z;
  s.current_jac = current_jac;
  s.t_old = t;
  s.Q = Z.transpose() * Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(&P[0][0]);
  s.has_dense = true;
  if (s.t - t_bound_ >= 0) s.status = kFinished;
  return "";
}

Vec Radau::dense(double t) const {
  const double x = (t - s.t_old) / (s.t - s.t_old);
  const double x2 = x * x;
  return s.Q.col(0) * x + s.Q.col(1) * x2 + s.Q.col(2) * (x2 * x) + s.y_old;
}

}  // namespace pp
