// Eqs. (16)-(19), (24)-(28). Matrices are small (<= 6 x 7): explicit loops, in the order of
// the equations, beat library calls.
#include "prescribed_performance.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "envelope.hpp"

namespace pp {
namespace {

// Gauss-Jordan inverse with partial pivoting; false when a pivot is below 1e-12 of the
// largest entry (singular).
bool inverse(const Mat& a, Mat& inv, Mat& m) {
  const int n = static_cast<int>(a.rows());
  m = a;
  inv.setIdentity(n, n);
  const double tiny = 1e-12 * a.cwiseAbs().maxCoeff();
  for (int col = 0; col < n; ++col) {
    int pivot = col;
    for (int row = col + 1; row < n; ++row)
      if (std::abs(m(row, col)) > std::abs(m(pivot, col))) pivot = row;
    if (pivot != col) {
      m.row(col).swap(m.row(pivot));
      inv.row(col).swap(inv.row(pivot));
    }
    const double d = m(col, col);
    if (!(std::abs(d) > tiny)) return false;
    for (int k = 0; k < n; ++k) {
      m(col, k) /= d;
      inv(col, k) /= d;
    }
    for (int row = 0; row < n; ++row) {
      if (row == col) continue;
      const double factor = m(row, col);
      for (int k = 0; k < n; ++k) {
        m(row, k) -= factor * m(col, k);
        inv(row, k) -= factor * inv(col, k);
      }
    }
  }
  return true;
}

using MatRef = Eigen::Ref<const Mat>;

void matvec(const MatRef& a, const CRef& x, Vec& out) {
  out.setZero(a.rows());
  for (int i = 0; i < a.rows(); ++i)
    for (int j = 0; j < a.cols(); ++j) out[i] += a(i, j) * x[j];
}

void tmatvec(const MatRef& a, const CRef& x, Vec& out) {
  out.setZero(a.cols());
  for (int i = 0; i < a.rows(); ++i)
    for (int j = 0; j < a.cols(); ++j) out[j] += a(i, j) * x[i];
}

// a b^T for two matrices with the same number of columns.
void gram(const MatRef& a, const MatRef& b, Mat& out) {
  out.setZero(a.rows(), b.rows());
  for (int i = 0; i < a.rows(); ++i)
    for (int j = 0; j < b.rows(); ++j)
      for (int k = 0; k < a.cols(); ++k) out(i, j) += a(i, k) * b(j, k);
}

double dot(const CRef& a, const CRef& b) {
  double s = 0.0;
  for (int i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

}  // namespace

bool pseudo_inverse(const Mat& J, double lambda, const Mat& JJt, Mat& J_pinv, Mat& W) {
  Mat work;
  return pseudo_inverse(J, lambda, JJt, J_pinv, W, work);
}

bool pseudo_inverse(const Mat& J, double lambda, const Mat& JJt, Mat& J_pinv, Mat& W,
                    Mat& work) {
  const long m = J.rows();
  J_pinv = JJt;  // as workspace: JJ^T + lambda^2 I
  J_pinv.diagonal().array() += lambda * lambda;
  if (!inverse(Mat(J_pinv), W, work)) return false;
  J_pinv.setZero(J.cols(), m);
  for (int i = 0; i < J.cols(); ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k) J_pinv(i, j) += J(k, i) * W(k, j);
  return true;
}

Vec pseudo_inverse_rate(const Mat& J, const Mat& dJ, const Mat& J_pinv, const Mat& W,
                        const Vec& v) {
  Vec w, a, b, out;
  Mat dgram;
  matvec(W, v, w);
  gram(dJ, J, dgram);
  matvec(dgram, w, a);
  tmatvec(dgram, w, b);
  a += b;
  matvec(J_pinv, a, b);
  tmatvec(dJ, w, out);
  return out - b;
}

PrescribedPerformance::PrescribedPerformance(std::shared_ptr<Kinematics> kinematics,
                                             std::shared_ptr<const Task> task, PPCGains gains,
                                             std::vector<std::string> names)
    : kinematics_(std::move(kinematics)),
      task_(std::move(task)),
      gains_(std::move(gains)),
      names_(std::move(names)) {
  const int m = task_->size(), nv = kinematics_->nv();
  for (Vec* v : {&e, &rho, &xi, &eps, &v_r}) *v = Vec::Zero(m);
  for (Vec* v : {&dq_r, &ddq_rk, &s_q, &u}) *v = Vec::Zero(nv);
}

void PrescribedPerformance::set_envelopes(const Mat& parameters) {
  if (parameters.rows() != 6 || parameters.cols() != task_->size())
    throw std::invalid_argument("the envelope parameters need 6 rows and a column per error");
  envelope_ = parameters;
}

int PrescribedPerformance::evaluate(double t, CRef q, CRef dq, double f) {
  if (!ready()) throw std::logic_error("call reset() with the initial measurement before torque()");
  const Task& task = *task_;
  const TipKinematics& tip = kinematics_->evaluate(q, dq);
  const int k = task.turns(), m = 3 + k, nv = kinematics_->nv(), n = m - 1;
  Workspace& w = work_;
  task.references(t, position_ref_, force_ref_);
  task.errors(position_ref_, force_ref_, tip.position, f, tip.rotation, e);
  if (k > 0)
    task.orientation()->jacobians(tip.rotation, tip.jacobian.bottomRows<3>(),
                                  tip.jacobian_dot.bottomRows<3>(), dq, w.e_o, w.J_o, w.dJ_o);
  const auto J = tip.jacobian.topRows<3>();
  const auto dJ = tip.jacobian_dot.topRows<3>();
  const double fd = force_ref_(0, 0), dfd = force_ref_(1, 0), ddfd = force_ref_(2, 0);
  // the task matrix A = [E^T J_v; J_o; n^T J_v] and its derivative
  Mat& A = w.A;
  Mat& dA = w.dA;
  A.resize(m, nv);
  dA.resize(m, nv);
  for (int j = 0; j < nv; ++j) {
    A.col(j).head<2>() = task.tangent(J.col(j));
    dA.col(j).head<2>() = task.tangent(dJ.col(j));
    for (int i = 0; i < k; ++i) {
      A(2 + i, j) = w.J_o(i, j);
      dA(2 + i, j) = w.dJ_o(i, j);
    }
    A(m - 1, j) = task.along_normal(J.col(j));
    dA(m - 1, j) = task.along_normal(dJ.col(j));
  }
  matvec(A, dq, w.motion);  // E^T dp, de_o, dchi along the measured motion
  Vec& ref_rate = w.ref_rate;
  Vec& ref_acc = w.ref_acc;
  ref_rate.setZero(m);
  ref_acc.setZero(m);
  ref_rate.head<2>() = task.tangent(position_ref_.row(1).transpose());
  ref_acc.head<2>() = task.tangent(position_ref_.row(2).transpose());
  ref_rate[n] = dfd;
  ref_acc[n] = ddfd;
  const double zeta_f = gains_.zeta_f, zeta_r = gains_.zeta_r;
  const double floor_sq = gains_.force_rate_floor * gains_.force_rate_floor;
  for (Vec* v : {&w.drho, &w.ddrho, &w.dT, &w.ddT, &w.theta, &w.g, &w.dg, &w.rate,
                 &w.feedback, &w.dfb_de, &w.dfb_dt, &w.dv_r})
    v->resize(m);
  for (int i = 0; i < m; ++i) {
    performance(t, envelope_(0, i), envelope_(1, i), envelope_(2, i), rho[i], w.drho[i],
                w.ddrho[i]);
    xi[i] = e[i] / rho[i];
  }
  const double margin = gains_.saturation_margin;
  unsigned saturated = 0;
  for (int i = 0; i < m; ++i) {
    const double lower = envelope_(3, i), upper = envelope_(4, i);
    if (!inside_domain(xi[i], lower, upper)) {
      if (margin == 0.0 || !std::isfinite(xi[i])) return i;
    }
    const double width = margin * (upper - lower);
    if (margin > 0.0 && !(lower + width <= xi[i] && xi[i] <= upper - width)) {
      xi[i] = std::min(std::max(xi[i], lower + width), upper - width);
      saturated |= 1u << i;
    }
  }
  for (int i = 0; i < m; ++i) {
    transformation(xi[i], envelope_(3, i), envelope_(4, i), envelope_(5, i), eps[i], w.dT[i],
                   w.ddT[i]);
    const double gain = i == n ? gains_.beta : gains_.alpha;
    w.theta[i] = w.dT[i] / rho[i];  // theta_T, Eq. (4)
    w.g[i] = eps[i] / w.dT[i];      // eps/(rho theta) = T/T'
    w.dg[i] = 1.0 - eps[i] * w.ddT[i] / (w.dT[i] * w.dT[i]);
    w.rate[i] = w.drho[i] / rho[i];
    w.feedback[i] = w.rate[i] * e[i] - gain * rho[i] * w.g[i];  // (rho'/rho) e - gamma eps/theta
    w.dfb_de[i] = w.rate[i] - gain * w.dg[i];
    w.dfb_dt[i] = (w.ddrho[i] / rho[i] - w.rate[i] * w.rate[i]) * e[i] -
                  gain * w.drho[i] * (w.g[i] - xi[i] * w.dg[i]);
  }
  // Eq. (17) for every motion row, and its total derivative along the measured motion
  for (int i = 0; i < n; ++i) {
    v_r[i] = ref_rate[i] + w.feedback[i];
    w.dv_r[i] = ref_acc[i] + w.dfb_dt[i] + w.dfb_de[i] * (w.motion[i] - ref_rate[i]);
  }
  // Eqs. (19), (18) and their partial derivatives at fixed f and at fixed t
  f_r = dfd + w.feedback[n];
  const double df_r_dt = ddfd + w.dfb_dt[n] - w.dfb_de[n] * dfd;
  const double df_r_df = w.dfb_de[n];
  const double th = w.theta[n], ep = eps[n], r_f = rho[n];
  const double dxi_dt = -dfd / r_f - xi[n] * w.rate[n];
  const double dth_dt = w.ddT[n] * dxi_dt / r_f - th * w.rate[n];
  const double dth_df = w.ddT[n] / (r_f * r_f);
  const double rate_sq = f_r * f_r + floor_sq;  // f_r^2 (18), or f_r^2 + c^2
  v_r[n] = -zeta_f * th * rate_sq * ep;        // p_f
  w.dv_r[n] = -zeta_f * (dth_dt * rate_sq * ep + 2.0 * th * f_r * df_r_dt * ep +
                         th * rate_sq * w.dT[n] * dxi_dt);
  dpf_df = -zeta_f * (dth_df * rate_sq * ep + 2.0 * th * f_r * df_r_df * ep + th * th * rate_sq);
  // Eqs. (24)-(26)
  gram(A, A, w.AAt);
  w.eigen.compute(w.AAt, Eigen::EigenvaluesOnly);
  const Vec& eigenvalues = w.eigen.eigenvalues();
  const double norm_A_sq = eigenvalues[m - 1];  // ||A||_2^2
  const double condition_number =
      eigenvalues[0] > 0 ? std::sqrt(eigenvalues[m - 1] / eigenvalues[0])
                         : std::numeric_limits<double>::infinity();
  const double lambda = gains_.jacobian_damping;
  Mat& A_inv = w.A_inv;
  if (m == nv && lambda == 0.0) {
    if (!inverse(A, A_inv, w.work)) return kSingular;  // A^-1 (24)
    matvec(A_inv, v_r, dq_r);
    matvec(dA, dq_r, w.a);
    matvec(A_inv, w.a, w.dA_inv_v_r);
    w.dA_inv_v_r = -w.dA_inv_v_r;  // -A^-1 dA A^-1 v_r (26)
  } else {
    if (!pseudo_inverse(A, lambda, w.AAt, A_inv, w.W, w.work)) return kSingular;
    matvec(A_inv, v_r, dq_r);
    w.dA_inv_v_r = pseudo_inverse_rate(A, dA, A_inv, w.W, v_r);
  }
  s_q = dq - dq_r;
  matvec(A_inv, w.dv_r, w.a);
  ddq_rk = w.dA_inv_v_r + w.a;
  // Eq. (28)
  const auto A_f = A.row(n);  // J^T n, the force row
  const double chi_dot = w.motion[n];
  w.unknown = A_inv.col(n) * (dpf_df * chi_dot);
  double nn = 0.0;
  for (int j = 0; j < nv; ++j) nn += A_f[j] * A_f[j];
  const double the = th * ep;
  const double gain = zeta_r * (nn * (the * the) + dot(ddq_rk, ddq_rk) + dot(w.unknown, w.unknown) +
                                dot(dq, dq) * (dot(dq_r, dq_r) + 1.0) +
                                nn * (envelope_(0, n) * envelope_(0, n)) + norm_A_sq + 1.0);
  // Eq. (27)
  w.motion_force.resize(n);
  for (int i = 0; i < n; ++i) w.motion_force[i] = w.theta[i] * eps[i];
  tmatvec(A.topRows(n), w.motion_force, w.projected);
  for (int j = 0; j < nv; ++j)
    u[j] = -w.projected[j] + A_f[j] * fd - (gains_.damping[j] + gain) * s_q[j];
  // the diagnostics change only with a complete evaluation
  robust_gain = gain;
  condition = condition_number;
  clipped = saturated;
  return -1;
}

ControlVerdict PrescribedPerformance::torque(double t, CRef q, CRef dq, double f, Vec& out) {
  ControlVerdict verdict;
  const int outside = evaluate(t, q, dq, f);
  if (outside == kSingular) {
    verdict.kind = ControlVerdict::kSingular;
  } else if (outside >= 0) {
    verdict.kind = ControlVerdict::kOutsideDomain;
    verdict.signal = names_[outside];
    verdict.xi = xi[outside];
  } else {
    out = u;
  }
  return verdict;
}

bool PrescribedPerformance::velocity_gain(Mat& K) {
  K = pp::velocity_gain(gains_.damping, robust_gain);
  return true;
}

const std::vector<std::string>& PrescribedPerformance::diagnostic_names() const {
  static const std::vector<std::string> names = {"robust_gain", "condition_number",
                                                 "saturated"};
  return names;
}

void PrescribedPerformance::diagnostics(std::vector<double>& values) {
  values.assign({robust_gain, condition, static_cast<double>(__builtin_popcount(clipped))});
}

}  // namespace pp
