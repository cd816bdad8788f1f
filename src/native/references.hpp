// Desired trajectories r(t) with their first two time derivatives (pp_pin.trajectories).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace pp {

// Rows r, dr/dt, d2r/dt2 of a reference of dimension `dim`.
using ReferenceRows = Eigen::Matrix<double, 3, Eigen::Dynamic>;

class Reference {
 public:
  explicit Reference(int dim) : dim_(dim) {}
  virtual ~Reference() = default;
  int dim() const { return dim_; }
  // Fills `out` (3 x dim).
  virtual void evaluate(double t, ReferenceRows& out) const = 0;

 private:
  int dim_;
};

using ReferencePtr = std::shared_ptr<const Reference>;

// s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = (t - start)/duration clipped to [0, 1], and
// ds/dt, d2s/dt2.
void minimum_jerk(double t, double start, double duration, double& s, double& ds, double& dds);

class Constant : public Reference {
 public:
  explicit Constant(const Eigen::VectorXd& value);
  void evaluate(double t, ReferenceRows& out) const override;

 private:
  Eigen::VectorXd value_;
};

class Sinusoid : public Reference {
 public:
  Sinusoid(const Eigen::VectorXd& offset, const Eigen::VectorXd& amplitude, double frequency,
           double phase);
  void evaluate(double t, ReferenceRows& out) const override;

 private:
  Eigen::VectorXd offset_, amplitude_;
  double frequency_, phase_;
};

class Circle : public Reference {
 public:
  Circle(const Eigen::Vector3d& centre, double radius, double frequency, double phase,
         const Eigen::Vector3d& u, const Eigen::Vector3d& v, double ramp_time);
  void evaluate(double t, ReferenceRows& out) const override;

 private:
  Eigen::Vector3d centre_, u_, v_;
  double radius_, frequency_, phase_, ramp_;
};

// before + s(tau) (after - before): Line and SmoothStep.
class MinimumJerkRamp : public Reference {
 public:
  MinimumJerkRamp(const Eigen::VectorXd& before, const Eigen::VectorXd& after, double start,
                  double duration);
  void evaluate(double t, ReferenceRows& out) const override;

 private:
  Eigen::VectorXd before_, delta_;
  double start_, duration_;
};

class Piecewise : public Reference {
 public:
  Piecewise(const std::vector<double>& times, const Eigen::MatrixXd& values);
  void evaluate(double t, ReferenceRows& out) const override;

 private:
  std::vector<double> times_;
  Eigen::MatrixXd values_;  // one row per breakpoint
};

class Shifted : public Reference {
 public:
  Shifted(ReferencePtr base, const Eigen::VectorXd& offset);
  void evaluate(double t, ReferenceRows& out) const override;

 private:
  ReferencePtr base_;
  Eigen::VectorXd offset_;
};

}  // namespace pp
