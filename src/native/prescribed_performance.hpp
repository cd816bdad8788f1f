// The model-free prescribed-performance controller, Eqs. (16)-(19), (24)-(28). It holds the
// controller's Kinematics (a model without dynamic parameters), the task and the gains.
#pragma once

#include <Eigen/Eigenvalues>
#include <memory>

#include "controller.hpp"
#include "kinematics.hpp"
#include "task.hpp"

namespace pp {

struct PPCGains {
  double alpha = 0, beta = 0, zeta_f = 0, zeta_r = 0;
  double jacobian_damping = 0;  // lambda of the damped pseudo-inverse
  double force_rate_floor = 0;  // c [N/s] of f_r^2 + c^2 (0: the paper's (18))
  double saturation_margin = 0; // delta of the saturate policy (0: stop)
  Vec damping;                  // diagonal of D [N m s/rad]
};

// D + (robustifying gain) I [N m s/rad]: the gain on s_q = dq - dq_r in (27), for D's
// diagonal `damping` [N m s/rad] and the bracket of (28) times zeta_r.
inline Mat velocity_gain(const Vec& damping, double robust_gain) {
  return (damping.array() + robust_gain).matrix().asDiagonal();
}

class PrescribedPerformance : public Controller {
 public:
  static constexpr int kSingular = -2;
  PrescribedPerformance(std::shared_ptr<Kinematics> kinematics, std::shared_ptr<const Task> task,
                        PPCGains gains, std::vector<std::string> names);
  // Rows rho0, rho_inf, l, lower and upper limit of xi, scale c; a column per error.
  void set_envelopes(const Mat& parameters);
  bool ready() const { return envelope_.cols() == task_->size(); }
  const PPCGains& gains() const { return gains_; }
  // One evaluation: -1, the index of the first error outside the domain of T, or kSingular.
  int evaluate(double t, CRef q, CRef dq, double f);

  ControlVerdict torque(double t, CRef q, CRef dq, double f, Vec& u) override;
  bool velocity_gain(Mat& K) override;
  const std::vector<std::string>& diagnostic_names() const override;
  void diagnostics(std::vector<double>& values) override;

  // The signals of the last evaluation (pp_pin.control.PPCSignals).
  Vec e, rho, xi, eps, v_r, dq_r, ddq_rk, s_q, u;
  double f_r = 0, dpf_df = 0, robust_gain = NAN, condition = NAN;
  unsigned clipped = 0;

 private:
  std::shared_ptr<Kinematics> kinematics_;
  std::shared_ptr<const Task> task_;
  PPCGains gains_;
  std::vector<std::string> names_;
  Mat envelope_;
  ReferenceRows position_ref_, force_ref_;
  // the intermediate quantities of `evaluate`, kept so that an evaluation allocates nothing
  struct Workspace {
    Mat A, dA, AAt, A_inv, W, work, J_o, dJ_o;
    Vec e_o, motion, ref_rate, ref_acc, drho, ddrho, dT, ddT, theta, g, dg, rate, feedback;
    Vec dfb_de, dfb_dt, dv_r, a, dA_inv_v_r, unknown, motion_force, projected;
    Eigen::SelfAdjointEigenSolver<Mat> eigen;
  } work_;
};

// J+ = J^T W with W = (J J^T + lambda^2 I)^-1, and whether W exists; JJt is J J^T.
bool pseudo_inverse(const Mat& J, double lambda, const Mat& JJt, Mat& J_pinv, Mat& W);
bool pseudo_inverse(const Mat& J, double lambda, const Mat& JJt, Mat& J_pinv, Mat& W,
                    Mat& work);
// d(J+)/dt v = dJ^T W v - J+ (dJ J^T + J dJ^T) W v (exact for constant lambda).
Vec pseudo_inverse_rate(const Mat& J, const Mat& dJ, const Mat& J_pinv, const Mat& W,
                        const Vec& v);

}  // namespace pp
