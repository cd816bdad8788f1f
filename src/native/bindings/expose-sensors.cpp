// The sampled loop's sensors and drives: the force sensor's and the encoders' settings, their
// random draws and their channels, the drives' limits.
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/tuple.h>

#include "../sampled_loop.hpp"
#include "../sensors.hpp"
#include "expose.hpp"

namespace pp::bindings {

using namespace nb::literals;
using Ref = Eigen::Ref<const Eigen::VectorXd>;

void expose_sensors(nb::module_& m) {
  m.def("low_pass_gain", &low_pass_gain, "cutoff"_a, "period"_a,
        "The force filter's gain a = 1 - exp(-2 pi f_c T_s) at cut-off f_c [Hz] and period "
        "T_s [s] (1 at f_c = inf: no filter).");
  m.def("filtered_noise_std", &filtered_noise_std, "sigma"_a, "gain"_a,
        "The standard deviation [N] of white noise sigma [N] after the low-pass of gain a: "
        "sigma sqrt(a / (2 - a)).");
  nb::enum_<DropoutPolicy>(m, "DropoutPolicy")
      .value("hold", DropoutPolicy::kHold)
      .value("skip", DropoutPolicy::kSkip)
      .value("stop", DropoutPolicy::kStop);

  nb::class_<ForceSensorSettings>(m, "ForceSensorSettings")
      .def(
          "__init__",
          [](ForceSensorSettings* self, double noise_std, double bias, double range,
             double cutoff_frequency, double period, int latency, double dropout_probability) {
            new (self) ForceSensorSettings{noise_std, bias, range,
                                           low_pass_gain(cutoff_frequency, period), latency,
                                           dropout_probability};
          },
          "noise_std"_a, "bias"_a, "range"_a, "cutoff_frequency"_a, "period"_a, "latency"_a,
          "dropout_probability"_a)
      .def_ro("noise_std", &ForceSensorSettings::noise_std)
      .def_ro("bias", &ForceSensorSettings::bias)
      .def_ro("range", &ForceSensorSettings::range)
      .def_ro("gain", &ForceSensorSettings::gain)
      .def_ro("latency", &ForceSensorSettings::latency)
      .def_ro("dropout_probability", &ForceSensorSettings::dropout_probability);
  nb::class_<EncoderSettings>(m, "EncoderSettings")
      .def(
          "__init__",
          [](EncoderSettings* self, double resolution, double noise_std,
             double velocity_noise_std, bool difference) {
            new (self) EncoderSettings{resolution, noise_std, velocity_noise_std, difference};
          },
          "resolution"_a, "noise_std"_a, "velocity_noise_std"_a, "difference"_a)
      .def_ro("resolution", &EncoderSettings::resolution)
      .def_ro("noise_std", &EncoderSettings::noise_std)
      .def_ro("velocity_noise_std", &EncoderSettings::velocity_noise_std)
      .def_ro("difference", &EncoderSettings::difference)
      .def("draws", &EncoderSettings::draws, "nq"_a, "nv"_a,
           "The noise draws of one read: nq with position noise, then nv with noisy measured "
           "velocities.");
  nb::class_<ForceDraws>(m, "ForceDraws")
      .def(
          "__init__",
          [](ForceDraws* self, const ForceSensorSettings& settings, DropoutPolicy policy,
             const Vec& normals, const Vec& uniforms) {
            new (self) ForceDraws{settings, policy, normals, uniforms};
          },
          "settings"_a, "dropout_policy"_a, "normals"_a, "uniforms"_a)
      .def_ro("settings", &ForceDraws::settings)
      .def_ro("dropout_policy", &ForceDraws::dropout_policy);
  nb::class_<EncoderDraws>(m, "EncoderDraws")
      .def(
          "__init__",
          [](EncoderDraws* self, const EncoderSettings& settings, const Mat& normals) {
            new (self) EncoderDraws{settings, normals};
          },
          "settings"_a, "normals"_a)
      .def_ro("settings", &EncoderDraws::settings);

  nb::class_<ForceChannel>(m, "ForceChannel")
      .def(nb::init<const ForceSensorSettings&, double>(), "settings"_a, "f0"_a)
      // (value [N], valid, saturated)
      .def("read", [](ForceChannel& c, double f, double normal, double uniform) {
        const ForceReading r = c.read(f, normal, uniform);
        return nb::make_tuple(r.value, r.valid, r.saturated);
      });
  nb::class_<EncoderChannel>(m, "EncoderChannel")
      .def(nb::init<const EncoderSettings&, double>(), "settings"_a, "period"_a)
      .def("read", [](EncoderChannel& c, Ref q, Ref dq, Ref noise) {
        Vec q_m, dq_m;
        c.read(q, dq, noise, q_m, dq_m);
        return nb::make_tuple(q_m, dq_m);
      });
  nb::class_<Drive>(m, "Drive")
      .def(nb::init<const Vec&, const Vec&>(), "effort"_a, "step"_a)
      // (u [N m], effort limited, rate limited)
      .def("apply", [](Drive& d, Ref command, Ref compensation) {
        const Vec u = d.apply(command, compensation);
        return nb::make_tuple(u, d.effort_limited, d.rate_limited);
      });
}

}  // namespace pp::bindings
